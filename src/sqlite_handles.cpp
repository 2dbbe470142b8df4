#include "sqlite_handles.hpp"

#include "grainscale/error.hpp"

namespace grainscale::detail {

Connection::Connection(const std::string& path, int flags, std::string label) : label_(std::move(label)) {
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_EXRESCODE, nullptr);
  if (rc != SQLITE_OK) {
    // sqlite3_open_v2 allocates a handle even on failure; it carries the error text.
    const std::string text = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw DatabaseError(label_ + ": cannot open: " + text);
  }
}

Connection::~Connection() {
  if (db_) sqlite3_close_v2(db_);
}

Connection& Connection::operator=(Connection&& o) noexcept {
  if (this != &o) {
    if (db_) sqlite3_close_v2(db_);
    db_ = std::exchange(o.db_, nullptr);
    label_ = std::move(o.label_);
    busy_timeout_ms_ = o.busy_timeout_ms_;
  }
  return *this;
}

void Connection::exec(const char* sql, const char* what) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    const std::string text = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    if ((rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED) throw_locked();
    throw DatabaseError(label_ + ": " + what + ": " + text);
  }
}

void Connection::fail(int rc, const std::string& what) const {
  const int primary = rc & 0xff;  // of an extended result code
  if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED) throw_locked();
  const std::string text = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
  throw DatabaseError(label_ + ": " + what + ": " + text);
}

void Connection::throw_locked() const {
  // One message whatever the operation that met the lock, so every verb says the same.
  const std::string timeout = busy_timeout_ms_ ? " of " + std::to_string(busy_timeout_ms_) + " ms" : "";
  throw DatabaseLockedError(label_ +
                            ": database is locked (another process holds a write transaction; waited for "
                            "the busy timeout" +
                            timeout + "): try again later, or raise the busy timeout");
}

void Connection::set_busy_timeout(int milliseconds) {
  busy_timeout_ms_ = milliseconds;
  sqlite3_busy_timeout(db_, milliseconds);
}

Statement::Statement(const Connection& db, const char* sql) : db_(&db) {
  const int rc = sqlite3_prepare_v3(db.get(), sql, -1, 0, &stmt_, nullptr);
  if (rc != SQLITE_OK) db.fail(rc, "cannot prepare a query");
}

Statement::~Statement() {
  if (stmt_) sqlite3_finalize(stmt_);
}

void Statement::bind(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_, index, value);
  if (rc != SQLITE_OK) db_->fail(rc, "cannot bind a value");
}

void Statement::bind(int index, const std::optional<double>& value) {
  const int rc = value ? sqlite3_bind_double(stmt_, index, *value) : sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK) db_->fail(rc, "cannot bind a value");
}

void Statement::bind(int index, const std::string& text) {
  const int rc = sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
  if (rc != SQLITE_OK) db_->fail(rc, "cannot bind a value");
}

void Statement::bind_text_or_null(int index, const std::string& text) {
  if (!text.empty()) {
    bind(index, text);
    return;
  }
  const int rc = sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK) db_->fail(rc, "cannot bind a value");
}

bool Statement::step(const char* what) {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_->fail(rc, what);
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::is_null(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }

bool Statement::is_number(int column) const {
  const int type = sqlite3_column_type(stmt_, column);
  return type == SQLITE_INTEGER || type == SQLITE_FLOAT;
}

double Statement::column_double(int column) const { return sqlite3_column_double(stmt_, column); }

std::optional<double> Statement::column_optional_double(int column) const {
  if (is_null(column)) return std::nullopt;
  return sqlite3_column_double(stmt_, column);
}

long long Statement::column_int(int column) const { return sqlite3_column_int64(stmt_, column); }

std::string Statement::column_text(int column) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  if (!text) return {};
  return std::string(text, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)));
}

Transaction::Transaction(Connection& db) : db_(db) {
  const int rc = sqlite3_exec(db_.get(), "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) db_.fail(rc, "cannot start a write transaction");
  open_ = true;
}

Transaction::~Transaction() {
  if (open_) sqlite3_exec(db_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  const int rc = sqlite3_exec(db_.get(), "COMMIT", nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) db_.fail(rc, "cannot commit");
  open_ = false;
}

}  // namespace grainscale::detail
