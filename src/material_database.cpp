// MaterialDatabase: the embedded shipped table (read-only, in memory) plus the user database file.
#include "grainscale/material_database.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "grainscale/error.hpp"
#include "grainscale/input_file.hpp"
#include "grainscale/material_formats.hpp"
#include "material_names.hpp"
#include "material_table.hpp"
#include "grainscale/numeric_format.hpp"
#include "grainscale/validation.hpp"
#include "shipped_materials.hpp"
#include "sqlite_handles.hpp"

namespace grainscale {
namespace {

namespace fs = std::filesystem;
using detail::Connection;
using detail::Statement;

Connection open_shipped() {
  Connection db(":memory:", SQLITE_OPEN_READWRITE, "shipped materials database");
  // sqlite3_deserialize takes a mutable buffer; give it its own copy, freed with the connection.
  const auto size = static_cast<sqlite3_int64>(detail::kShippedMaterialsDbSize);
  auto* copy = static_cast<unsigned char*>(sqlite3_malloc64(static_cast<sqlite3_uint64>(size)));
  if (!copy) throw DatabaseError("shipped materials database: out of memory");
  std::memcpy(copy, detail::kShippedMaterialsDb, detail::kShippedMaterialsDbSize);
  const int rc = sqlite3_deserialize(db.get(), "main", copy, size, size,
                                     SQLITE_DESERIALIZE_READONLY | SQLITE_DESERIALIZE_FREEONCLOSE);
  if (rc != SQLITE_OK) db.fail(rc, "cannot load the embedded data");
  db.exec("PRAGMA query_only = 1", "cannot make the shipped data read-only");
  return db;
}

bool has_any_table(const Connection& db) {
  Statement s(db, "SELECT count(*) FROM sqlite_master");
  s.step("cannot read the schema");
  return s.column_int(0) > 0;
}

// Edit distance over ASCII-lowered text, for "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string read_text_file(const std::string& path) {
  return read_input_file(path, "materials file", kMaxDataFileBytes);
}

std::string lower_extension(const std::string& path) { return detail::name_key(fs::path(path).extension().string()); }

}  // namespace

static_assert(MaterialDatabase::kSchemaVersion == detail::kNewestSchemaVersion,
              "the public schema version is the one of the table code (material_table.hpp)");

bool ValueRange::contains(double value) const { return (!min || value >= *min) && (!max || value <= *max); }

void MaterialFilter::validate() const {
  if (category) {
    const auto& cats = material_categories();
    if (std::find(cats.begin(), cats.end(), *category) == cats.end()) {
      std::string allowed;
      for (const auto& c : cats) allowed += (allowed.empty() ? "" : ", ") + c;
      throw InputError("category = '" + *category + "' is not allowed: must be one of " + allowed, "category");
    }
  }
  auto check = [](const ValueRange& r, const char* field) {
    for (const auto& bound : {r.min, r.max}) {
      if (bound && std::isnan(*bound)) throw InputError(std::string(field) + " range bound is not a number", field);
    }
    if (r.min && r.max && *r.min > *r.max) {
      throw InputError(std::string(field) + " range is empty: min = " + format_number(*r.min) +
                           " > max = " + format_number(*r.max),
                       field);
    }
  };
  check(youngs_modulus_pa, "youngs_modulus_pa");
  check(poisson_ratio, "poisson_ratio");
  check(density_kg_m3, "density_kg_m3");
  check(elastic_constant_m2_s2, "elastic_constant_m2_s2");
}

void MaterialDatabaseOptions::validate() const {
  require_integer(busy_timeout_ms >= 0 && busy_timeout_ms <= 600000, "busy_timeout_ms", busy_timeout_ms,
                  "must lie in [0, 600000] ms");
  if (user_db_path && user_db_path->empty()) {
    throw InputError("user_db_path is empty: give a file path, or no user database at all", "user_db_path");
  }
}

struct MaterialDatabase::Impl {
  MaterialDatabaseOptions options;
  Connection shipped;
  Connection user;  // empty until the file exists

  bool user_has_schema() const { return user && detail::schema_version(user).has_value(); }

  std::string user_label() const { return "user database '" + *options.user_db_path + "'"; }

  void open_user(int flags) {
    user = Connection(*options.user_db_path, flags, user_label());
    user.set_busy_timeout(options.busy_timeout_ms);
  }

  // Refuses files that are not a grainscale materials database of a version we understand.
  void check_user_schema() {
    try {
      if (!has_any_table(user)) return;  // a new, empty file: the first write creates the schema
    } catch (const DatabaseLockedError&) {
      throw;
    } catch (const DatabaseError&) {
      const int code = sqlite3_errcode(user.get()) & 0xff;  // primary code of an extended one
      const char* hint = code == SQLITE_NOTADB || code == SQLITE_CORRUPT
                             ? " (the file is corrupt, or not an SQLite database)"
                         : code == SQLITE_CANTOPEN || code == SQLITE_READONLY
                             ? " (read-only file or directory? check the permissions of both: even reading a WAL "
                               "database needs to create its -shm file next to it)"
                             : "";
      throw DatabaseError(user_label() + " cannot be read: " + sqlite3_errmsg(user.get()) + hint);
    }
    // Throws for any version but the known ones (1 to kSchemaVersion), so a file of a newer
    // grainscale is never read as an older version nor written to.
    if (!detail::schema_version(user)) {
      throw DatabaseError(user_label() + " is not a grainscale materials database (it has no meta table)");
    }
    Statement s(user, "SELECT count(*) FROM materials");
    s.step("cannot read the materials table");
  }

  void open_existing_user_db() {
    if (!options.user_db_path) return;
    const std::string& path = *options.user_db_path;
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (status.type() == fs::file_type::not_found) return;
    if (fs::is_directory(status)) throw DatabaseError(user_label() + ": the path is a directory, not a file");
    // READWRITE falls back to read-only when the file is write-protected; writes then fail clearly.
    open_user(SQLITE_OPEN_READWRITE);
    check_user_schema();
  }

  void prepare_user_db_for_writing() {
    if (!options.user_db_path) {
      throw InputError("no user database to write to: give user_db_path (a file) or set GRAINSCALE_DB", "user_db_path");
    }
    if (!user) {
      const fs::path parent = fs::path(*options.user_db_path).parent_path();
      std::error_code ec;
      if (!parent.empty() && !fs::exists(parent, ec)) {
        if (!options.create_parent_directories) {
          throw DatabaseError(user_label() + ": cannot create it: directory '" + parent.string() + "' does not exist");
        }
        fs::create_directories(parent, ec);
        if (ec) {
          throw DatabaseError(user_label() + ": cannot create directory '" + parent.string() + "': " + ec.message());
        }
      }
      try {
        open_user(SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
      } catch (const DatabaseError& e) {
        throw DatabaseError(std::string(e.what()) + " (is the directory '" +
                            (parent.empty() ? std::string(".") : parent.string()) + "' writable?)");
      }
      check_user_schema();  // another process may have created it a moment ago
    }
    if (sqlite3_db_readonly(user.get(), "main") == 1) {
      throw DatabaseError(user_label() +
                          " is read-only (check the file's permissions): attempt to write a readonly database");
    }
    // WAL lets readers proceed while another process writes; the mode is stored in the file.
    Statement wal(user, "PRAGMA journal_mode = WAL");
    wal.step("cannot switch to WAL mode");
    if (detail::name_key(wal.column_text(0)) != "wal") {
      throw DatabaseError(user_label() + ": cannot switch to WAL mode (journal_mode is " + wal.column_text(0) + ")");
    }
  }

  // Inside the write transaction: create the schema of a new file.
  void create_schema_if_missing() {
    if (const auto version = detail::schema_version(user)) {
      if (*version == 1) upgrade_from_version_one();
      return;
    }
    if (has_any_table(user)) {
      throw DatabaseError(user_label() + " is not a grainscale materials database (it has no meta table)");
    }
    user.exec(detail::kMaterialsSchemaSql, "cannot create the schema");
  }

  // Inside the write transaction: version 1 -> 2 adds six nullable columns and two tables; the
  // rows stay as they are (their new fields are unknown).
  void upgrade_from_version_one() {
    for (const char* column :
         {"damping_uncertainty_s REAL CHECK (damping_uncertainty_s IS NULL OR damping_uncertainty_s > 0)",
          "damping_flag TEXT", "yield_strength_pa REAL CHECK (yield_strength_pa IS NULL OR yield_strength_pa > 0)",
          "yield_strength_uncertainty_pa REAL", "yield_strength_source TEXT", "surface_energy_uncertainty_j_m2 REAL"}) {
      user.exec(("ALTER TABLE materials ADD COLUMN " + std::string(column)).c_str(),
                "cannot upgrade the schema from version 1");
    }
    user.exec(detail::kMaterialsSchemaSql, "cannot upgrade the schema from version 1");
  }
};

MaterialDatabase::MaterialDatabase(std::optional<std::string> user_db_path)
    : MaterialDatabase(MaterialDatabaseOptions{std::move(user_db_path)}) {}

MaterialDatabase::MaterialDatabase(const MaterialDatabaseOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->options = options;
  impl_->shipped = open_shipped();
  impl_->open_existing_user_db();
}

MaterialDatabase::~MaterialDatabase() = default;
MaterialDatabase::MaterialDatabase(MaterialDatabase&&) noexcept = default;
MaterialDatabase& MaterialDatabase::operator=(MaterialDatabase&&) noexcept = default;

std::optional<Material> MaterialDatabase::find(const std::string& name) const {
  if (auto m = detail::find_material(impl_->shipped, name, MaterialOrigin::shipped)) return m;
  if (impl_->user_has_schema()) return detail::find_material(impl_->user, name, MaterialOrigin::user);
  return std::nullopt;
}

Material MaterialDatabase::get(const std::string& name) const {
  if (auto m = find(name)) return *m;
  const std::string key = detail::name_key(name);
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& m : all()) {
    std::size_t best = std::string::npos;
    std::vector<std::string> words = m.aliases;
    words.push_back(m.name);
    for (const auto& w : words) {
      const std::string wk = detail::name_key(w);
      std::size_t d = edit_distance(key, wk);
      if (key.size() >= 3 && wk.find(key) != std::string::npos) d = std::min<std::size_t>(d, 1);
      best = std::min(best, d);
    }
    if (best <= std::max<std::size_t>(2, key.size() / 4)) scored.emplace_back(best, m.name);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string hint;
  for (std::size_t i = 0; i < scored.size() && i < 3; ++i) hint += (i ? ", '" : "'") + scored[i].second + "'";
  throw InputError("unknown material '" + name + "'" +
                   (hint.empty() ? std::string(" (no similar name; `grainscale materials list` shows them all)")
                                 : " (did you mean " + hint + "?)"));
}

std::vector<RestitutionRecord> MaterialDatabase::restitution_measurements(
    const std::optional<std::string>& material) const {
  std::vector<RestitutionRecord> out = detail::read_restitution_records(impl_->shipped, material);
  if (impl_->user_has_schema()) {
    for (RestitutionRecord& r : detail::read_restitution_records(impl_->user, material)) out.push_back(std::move(r));
  }
  return out;
}

std::vector<FluidRecord> MaterialDatabase::fluids() const {
  std::vector<FluidRecord> out = detail::read_fluids(impl_->shipped);
  if (impl_->user_has_schema()) {
    for (FluidRecord& f : detail::read_fluids(impl_->user)) out.push_back(std::move(f));
  }
  return out;
}

std::vector<Material> MaterialDatabase::all() const {
  std::vector<Material> out = detail::read_all_materials(impl_->shipped, MaterialOrigin::shipped);
  if (impl_->user_has_schema()) detail::append_all_materials(impl_->user, MaterialOrigin::user, out);
  return out;
}

std::vector<Material> MaterialDatabase::list(const MaterialFilter& filter) const {
  filter.validate();
  std::vector<Material> out;
  for (auto& m : all()) {
    if (filter.category && m.category != *filter.category) continue;
    if (filter.origin && m.origin != *filter.origin) continue;
    if (!filter.youngs_modulus_pa.contains(m.youngs_modulus_pa)) continue;
    if (!filter.density_kg_m3.contains(m.density_kg_m3)) continue;
    if (!filter.poisson_ratio.is_open() && !(m.poisson_ratio && filter.poisson_ratio.contains(*m.poisson_ratio))) {
      continue;
    }
    const auto k = m.elastic_constant_m2_s2();
    if (!filter.elastic_constant_m2_s2.is_open() && !(k && filter.elastic_constant_m2_s2.contains(*k))) continue;
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<ElasticMatch> MaterialDatabase::search_by_elastic_constant(double target, std::optional<double> tolerance,
                                                                       std::size_t top) const {
  if (!(std::isfinite(target) && target > 0.0)) {
    throw InputError("elastic constant target = " + format_number(target) +
                     " m^2/s^2 is out of range: must be a finite number > 0");
  }
  if (tolerance && !(std::isfinite(*tolerance) && *tolerance > 0.0)) {
    throw InputError("tolerance = " + format_number(*tolerance) + " is out of range: must be a finite number > 0");
  }
  if (top == 0) throw InputError("top = 0 is out of range: must be >= 1");
  std::vector<ElasticMatch> matches;
  for (auto& m : all()) {
    const auto k = m.elastic_constant_m2_s2();
    if (!k) continue;  // nu unknown: K cannot be computed
    ElasticMatch match;
    match.elastic_constant_m2_s2 = *k;
    match.log_ratio = std::log(*k / target);
    match.mismatch_percent = 100.0 * (*k / target - 1.0);
    if (tolerance && std::abs(match.log_ratio) > std::log1p(*tolerance)) continue;
    match.material = std::move(m);
    matches.push_back(std::move(match));
  }
  std::stable_sort(matches.begin(), matches.end(), [](const ElasticMatch& a, const ElasticMatch& b) {
    return std::abs(a.log_ratio) < std::abs(b.log_ratio);
  });
  if (matches.size() > top) matches.resize(top);
  return matches;
}

void MaterialDatabase::add(Material material) {
  material.origin = MaterialOrigin::user;
  material.validate();  // unprefixed, so a caller can map the field to its own flag names
  const std::string label = "material '" + material.name + "'";
  std::vector<Material> one;
  one.push_back(std::move(material));
  add_all(std::move(one), {label});
}

std::size_t MaterialDatabase::add_all(std::vector<Material> materials, const std::vector<std::string>& row_labels) {
  auto label_of = [&](std::size_t i) { return i < row_labels.size() ? row_labels[i] : "row " + std::to_string(i + 1); };
  for (std::size_t i = 0; i < materials.size(); ++i) {
    materials[i].origin = MaterialOrigin::user;
    materials[i].validate(label_of(i) + ": ");
  }
  Impl& d = *impl_;
  d.prepare_user_db_for_writing();
  detail::Transaction tx(d.user);  // BEGIN IMMEDIATE: the check below and the inserts see one state
  d.create_schema_if_missing();
  detail::NameRegistry names;
  for (const auto& m : detail::read_all_materials(d.shipped, MaterialOrigin::shipped)) names.add(m);
  for (const auto& m : detail::read_all_materials(d.user, MaterialOrigin::user)) names.add(m);
  detail::MaterialInserter inserter(d.user);
  for (std::size_t i = 0; i < materials.size(); ++i) {
    names.claim(materials[i], label_of(i));
    inserter.insert(materials[i]);
  }
  tx.commit();
  return materials.size();
}

std::size_t MaterialDatabase::add_fluids(const std::vector<FluidRecord>& fluids) {
  if (fluids.empty()) throw InputError("no fluids to add");
  for (std::size_t i = 0; i < fluids.size(); ++i) fluids[i].validate("fluid " + std::to_string(i + 1) + ": ");
  Impl& d = *impl_;
  d.prepare_user_db_for_writing();
  detail::Transaction tx(d.user);
  d.create_schema_if_missing();
  detail::insert_fluids(d.user, fluids);  // UNIQUE (name, temperature_c) refuses a repeat
  tx.commit();
  return fluids.size();
}

std::size_t MaterialDatabase::add_restitution_measurements(const std::vector<RestitutionRecord>& records,
                                                           const std::string& label) {
  if (records.empty()) throw InputError(label + ": no restitution measurements to add");
  for (std::size_t i = 0; i < records.size(); ++i) {
    const std::string ctx = label + " row " + std::to_string(i + 1) + ": ";
    records[i].validate(ctx);
    if (!find(records[i].material)) {
      throw InputError(ctx + "material = '" + records[i].material + "' is not a material of the database");
    }
    if (records[i].counterpart_kind == "sphere" && !find(records[i].counterpart)) {
      throw InputError(ctx + "counterpart = '" + records[i].counterpart + "' is not a material of the database");
    }
  }
  Impl& d = *impl_;
  d.prepare_user_db_for_writing();
  detail::Transaction tx(d.user);
  d.create_schema_if_missing();
  detail::insert_restitution_records(d.user, records);
  tx.commit();
  return records.size();
}

Material MaterialDatabase::set_user_damping(const std::string& name, double damping_s,
                                            const std::string& damping_source) {
  if (auto shipped = detail::find_material(impl_->shipped, name, MaterialOrigin::shipped)) {
    throw InputError("material '" + shipped->name +
                     "' is a shipped material, which is read-only: store the value in a user copy instead");
  }
  Impl& d = *impl_;
  auto unknown = [&] {
    (void)get(name);  // throws "unknown material" with suggestions
    return InputError("unknown material '" + name + "'");
  };
  if (!d.user_has_schema()) throw unknown();
  d.prepare_user_db_for_writing();
  detail::Transaction tx(d.user);  // BEGIN IMMEDIATE: the lookup and the update see one state
  std::optional<Material> row = detail::find_material(d.user, name, MaterialOrigin::user);
  if (!row) throw unknown();
  row->damping_s = damping_s;
  row->damping_source = damping_source;
  row->validate("material '" + row->name + "': ");
  detail::update_damping(d.user, row->name, damping_s, damping_source);
  tx.commit();
  return *row;
}

std::size_t MaterialDatabase::import_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".csv" && ext != ".json") {
    throw InputError("import file '" + path + "': unknown format '" + ext + "': the name must end in .csv or .json");
  }
  const std::string text = read_text_file(path);
  // A CSV whose header names the columns of the fluids or the restitution table holds those rows
  // (materials_db/README.md): the same provenance rules, one transaction.
  if (ext == ".csv") {
    const std::string header = text.substr(0, text.find('\n'));
    if (header.find("dynamic_viscosity_pa_s") != std::string::npos) return add_fluids(parse_fluids_csv(text, path));
    if (header.find("counterpart_kind") != std::string::npos) {
      return add_restitution_measurements(parse_restitution_records_csv(text, path), path);
    }
  }
  std::vector<std::string> labels;
  std::vector<Material> rows =
      ext == ".csv" ? parse_materials_csv(text, path, &labels) : parse_materials_json(text, path, &labels);
  if (rows.empty()) throw InputError("import file '" + path + "' holds no materials");
  return add_all(std::move(rows), labels);
}

const std::optional<std::string>& MaterialDatabase::user_db_path() const { return impl_->options.user_db_path; }

bool MaterialDatabase::has_user_db() const { return static_cast<bool>(impl_->user); }

std::optional<std::string> default_user_db_path(const std::optional<std::string>& explicit_path) {
  if (explicit_path && !explicit_path->empty()) return explicit_path;
  auto env = [](const char* name) -> std::optional<std::string> {
    const char* v = std::getenv(name);
    if (v && *v) return std::string(v);
    return std::nullopt;
  };
  if (auto p = env("GRAINSCALE_DB")) return p;
  if (auto xdg = env("XDG_DATA_HOME")) return (fs::path(*xdg) / "grainscale" / "materials.db").string();
  if (auto home = env("HOME")) return (fs::path(*home) / ".local" / "share" / "grainscale" / "materials.db").string();
  return std::nullopt;
}

bool is_default_user_db_location(const std::optional<std::string>& explicit_path) {
  if (explicit_path && !explicit_path->empty()) return false;
  const char* v = std::getenv("GRAINSCALE_DB");
  return !(v && *v);
}

}  // namespace grainscale
