// Database faults (issue 7): a user database that is truncated, locked during an import, or
// whose importing process is killed with SIGKILL in the middle of its transaction. In each case
// the shipped data stays usable and no partial import is ever visible. (Missing, read-only,
// corrupt, foreign and newer-schema user databases: test_materials.cpp and test_materials_cli.cpp.)
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "grainscale/error.hpp"
#include "grainscale/materials.hpp"
#include "material_fixtures.hpp"
#include "temp_dir.hpp"

using namespace grainscale;
using grainscale::test::TempDir;

namespace {

Material sample(const std::string& name) { return test::sample_material(name); }
using test::user_count;
using test::user_db;

// A plain SQLite connection of its own, as another process would have one.
class RawConnection {
 public:
  explicit RawConnection(const std::string& path) {
    REQUIRE(sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK);
  }
  ~RawConnection() { sqlite3_close(db_); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  int exec(const char* sql) { return sqlite3_exec(db_, sql, nullptr, nullptr, nullptr); }
  std::string text(const char* sql) {
    sqlite3_stmt* st = nullptr;
    std::string out;
    if (sqlite3_prepare_v2(db_, sql, -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
      const unsigned char* t = sqlite3_column_text(st, 0);
      out = t ? reinterpret_cast<const char*>(t) : "";
    } else {
      out = std::string("error: ") + sqlite3_errmsg(db_);
    }
    sqlite3_finalize(st);
    return out;
  }
  long count() {
    const std::string n = text("SELECT count(*) FROM materials");
    return n.rfind("error", 0) == 0 ? -1 : std::stol(n);
  }

 private:
  sqlite3* db_ = nullptr;
};

// A CSV import of `rows` unique materials with long notes, so the import's transaction spills
// pages into the WAL before it commits.
std::string bulk_csv(const TempDir& dir, int rows) {
  std::ostringstream csv;
  csv << "name,category,youngs_modulus_pa,poisson_ratio,density_kg_m3,source,notes\n";
  const std::string notes(300, 'n');
  for (int i = 0; i < rows; ++i) csv << "bulk row " << i << ",polymer,3.1e9,0.37,1190,fixture," << notes << '\n';
  return dir.write("bulk.csv", csv.str());
}

long file_size(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : 0;
}

pid_t spawn_cli_import(const std::string& db, const std::string& csv) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(GRAINSCALE_CLI, "grainscale", "materials", "--db", db.c_str(), "import", csv.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

}  // namespace

TEST_CASE("a truncated user database is refused clearly, the shipped data stays usable, nothing is written") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  {
    MaterialDatabase db = user_db(path);
    std::vector<Material> rows;
    for (int i = 0; i < 200; ++i) rows.push_back(sample("row " + std::to_string(i)));
    db.add_all(rows);
  }
  {
    // Checkpoint the WAL into the main file, then cut the main file in half (a copy interrupted
    // half-way, a full disk).
    RawConnection raw(path);
    REQUIRE(raw.exec("PRAGMA wal_checkpoint(TRUNCATE)") == SQLITE_OK);
  }
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
  const auto full = std::filesystem::file_size(path);
  REQUIRE(full > 8192);
  std::filesystem::resize_file(path, full / 2);
  std::ifstream in(path, std::ios::binary);
  const std::string before((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  // Opening or reading it fails with a DatabaseError naming the file, never a crash or wrong rows.
  bool failed_clearly = false;
  try {
    MaterialDatabase db = user_db(path);
    (void)db.all();
    db.add(sample("after truncation"));
  } catch (const DatabaseError& e) {
    failed_clearly = true;
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find(path) != std::string::npos);
    CHECK((what.find("malformed") != std::string::npos || what.find("corrupt") != std::string::npos ||
           what.find("not a database") != std::string::npos));
  }
  CHECK(failed_clearly);
  CHECK(MaterialDatabase().get("steel").youngs_modulus_pa == 2.06e11);
  std::ifstream again(path, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
  CHECK(after == before);
}

TEST_CASE("an import into a database locked by another writer fails after the busy timeout and adds nothing") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  user_db(path).add(sample("before"));
  std::vector<Material> rows;
  for (int i = 0; i < 500; ++i) rows.push_back(sample("locked row " + std::to_string(i)));
  RawConnection other(path);
  REQUIRE(other.exec("BEGIN IMMEDIATE; INSERT INTO meta VALUES ('lock', 'held');") == SQLITE_OK);
  MaterialDatabase db = user_db(path, 150);
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(db.add_all(rows), Catch::Contains("database is locked"));
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(waited_s >= 0.1);  // it waited for the busy timeout (150 ms; 50 ms slack for the clock)
  CHECK(waited_s < 30.0);  // and did not hang
  CHECK(user_count(db) == 1);
  REQUIRE(other.exec("ROLLBACK") == SQLITE_OK);
  CHECK(db.add_all(rows) == 500);
  CHECK(user_count(db) == 501);
}

TEST_CASE("kill -9 during an import leaves the user database as before the import") {
  // The child is the real CLI running `materials import` of thousands of rows. The parent waits
  // until the child holds the write lock and its uncommitted pages are in the WAL, checks that a
  // reader still sees only the committed rows, then SIGKILLs it. If a child finishes before it
  // could be caught mid-transaction (a very fast machine), the import is retried twice as large.
  // 20000 rows of ~350 bytes exceed SQLite's default 2 MB page cache, so the transaction spills
  // uncommitted pages into the WAL long before its commit; the kill lands among those spills.
  for (int rows = 20000, attempt = 0; attempt < 3; rows *= 2, ++attempt) {
    TempDir dir;
    const std::string path = dir.file("user.db");
    const std::string wal = path + "-wal";
    {
      MaterialDatabase seed = user_db(path);
      seed.add_all({sample("seed 1"), sample("seed 2"), sample("seed 3")});
    }
    const std::string csv = bulk_csv(dir, rows);
    RawConnection watcher(path);
    REQUIRE(watcher.count() == 3);
    REQUIRE(watcher.exec("PRAGMA busy_timeout = 0") == SQLITE_OK);
    const long wal_before = file_size(wal);

    const pid_t child = spawn_cli_import(path, csv);
    REQUIRE(child > 0);
    bool caught_mid_transaction = false;
    long seen_during = -2;
    int status = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      if (::waitpid(child, &status, WNOHANG) == child) break;  // finished (or failed) on its own
      // BEGIN IMMEDIATE is refused while another connection holds the write lock.
      const int rc = watcher.exec("BEGIN IMMEDIATE");
      if (rc == SQLITE_OK) {
        watcher.exec("ROLLBACK");
      } else if (rc == SQLITE_BUSY && file_size(wal) > wal_before + 256 * 1024) {
        seen_during = watcher.count();  // a reader's snapshot: the committed rows only
        ::kill(child, SIGKILL);
        caught_mid_transaction = true;
        REQUIRE(::waitpid(child, &status, 0) == child);
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (!caught_mid_transaction) {
      if (::waitpid(child, &status, WNOHANG) == 0) {
        ::kill(child, SIGKILL);
        ::waitpid(child, &status, 0);
        FAIL("the import neither finished nor reached its transaction within 120 s");
      }
      WARN("import of " << rows << " rows finished before it could be killed; retrying larger");
      continue;
    }
    REQUIRE(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGKILL);
    CHECK(seen_during == 3);

    // Reopen: the rows are as before the import, the file is sound, and it takes new writes.
    MaterialDatabase db = user_db(path);
    CHECK(user_count(db) == 3);
    CHECK_FALSE(db.find("bulk row 0"));
    RawConnection check(path);
    CHECK(check.text("PRAGMA integrity_check") == "ok");
    CHECK(check.count() == 3);
    db.add(sample("after the crash"));
    CHECK(user_count(db) == 4);
    CHECK(db.get("steel").youngs_modulus_pa == 2.06e11);
    return;
  }
  FAIL("could not catch an import mid-transaction in 3 attempts");
}
