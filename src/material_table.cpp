#include "material_table.hpp"

#include <algorithm>
#include <cstdlib>

#include "grainscale/error.hpp"
#include "grainscale/terminal_text.hpp"
#include "name_key.hpp"

namespace grainscale::detail {
namespace {

#define GRAINSCALE_MATERIAL_COLUMNS                                                                         \
  "name, aliases, category, youngs_modulus_pa, poisson_ratio, density_kg_m3, damping_s, "                   \
  "damping_source, friction, friction_source, surface_energy_j_m2, surface_energy_source, restitution, "    \
  "restitution_speed_m_s, restitution_radius_m, restitution_source, source, notes, damping_uncertainty_s, " \
  "damping_flag, yield_strength_pa, yield_strength_uncertainty_pa, yield_strength_source, "                 \
  "surface_energy_uncertainty_j_m2"
// A version-1 database lacks the last six columns: they read as NULL.
#define GRAINSCALE_MATERIAL_COLUMNS_V1                                                                   \
  "name, aliases, category, youngs_modulus_pa, poisson_ratio, density_kg_m3, damping_s, "                \
  "damping_source, friction, friction_source, surface_energy_j_m2, surface_energy_source, restitution, " \
  "restitution_speed_m_s, restitution_radius_m, restitution_source, source, notes, NULL, NULL, NULL, "   \
  "NULL, NULL, NULL"

// Every SELECT reads the row's id after the data columns (kIdColumn), to name the row in errors.
#define GRAINSCALE_SELECT_ALL(columns) "SELECT " columns ", id FROM materials ORDER BY id"
// `name` is declared COLLATE NOCASE, so `=` ignores ASCII case.
#define GRAINSCALE_SELECT_BY_NAME(columns) "SELECT " columns ", id FROM materials WHERE name = ?1 ORDER BY id"
// Candidates only; the alias match is confirmed in C++ on the split list.
#define GRAINSCALE_SELECT_BY_ALIAS(columns)                                                                  \
  "SELECT " columns                                                                                          \
  ", id FROM materials WHERE instr(';' || lower(coalesce(aliases, '')) || ';', ';' || lower(?1) || ';') > 0" \
  " ORDER BY id"
constexpr const char* kInsert = "INSERT INTO materials (" GRAINSCALE_MATERIAL_COLUMNS
                                ") VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, "
                                "?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24)";

bool is_version_one(const Connection& db) {
  const auto v = schema_version(db);
  return v && *v == 1;
}
const char* select_all(const Connection& db) {
  return is_version_one(db) ? GRAINSCALE_SELECT_ALL(GRAINSCALE_MATERIAL_COLUMNS_V1)
                            : GRAINSCALE_SELECT_ALL(GRAINSCALE_MATERIAL_COLUMNS);
}
const char* select_by_name(const Connection& db) {
  return is_version_one(db) ? GRAINSCALE_SELECT_BY_NAME(GRAINSCALE_MATERIAL_COLUMNS_V1)
                            : GRAINSCALE_SELECT_BY_NAME(GRAINSCALE_MATERIAL_COLUMNS);
}
const char* select_by_alias(const Connection& db) {
  return is_version_one(db) ? GRAINSCALE_SELECT_BY_ALIAS(GRAINSCALE_MATERIAL_COLUMNS_V1)
                            : GRAINSCALE_SELECT_BY_ALIAS(GRAINSCALE_MATERIAL_COLUMNS);
}

constexpr int kIdColumn = static_cast<int>(kMaterialColumns.size());  // selected after the data columns

constexpr const char* kFixHint = " (correct or delete the row, e.g. with the sqlite3 shell)";

// "user database '/x.db' row id 3 ('name'): ", naming the row of a database another tool may
// have written.
std::string row_context(const Connection& db, const Statement& s, int id_column, const std::string& name) {
  return db.label() + " row id " + std::to_string(s.column_int(id_column)) +
         (name.empty() ? std::string() : " ('" + escape_control_characters(name) + "')") + ": ";
}

// A number column: text in it ('abc', 'inf': SQLite keeps text that does not look like a number as
// TEXT even in a REAL column) is an error naming the row, not the 0 of sqlite3_column_double.
std::optional<double> checked_number(const Statement& s, int column, const std::string& ctx, const char* name) {
  if (s.is_null(column)) return std::nullopt;
  if (!s.is_number(column)) {
    const std::string shown = escape_control_characters(s.column_text(column).substr(0, 40));
    throw DatabaseError(ctx + name + " = '" + shown + "' is text, not a number" + kFixHint);
  }
  return s.column_double(column);
}

double required_number(const Statement& s, int column, const std::string& ctx, const char* name) {
  const std::optional<double> v = checked_number(s, column, ctx, name);
  if (!v) throw DatabaseError(ctx + name + " is NULL: a value is required" + kFixHint);
  return *v;
}

// The rules of an import, for a row read back: an InputError of validate() becomes a
// DatabaseError (the file is at fault, not the command line).
template <class Record>
void validate_row(const Record& r, const std::string& ctx) {
  try {
    r.validate(ctx);
  } catch (const InputError& e) {
    throw DatabaseError(e.what() + std::string(kFixHint));
  }
}

// Reads the columns of one materials row.
class RowReader {
 public:
  RowReader(const Connection& db, const Statement& s) : s_(s), ctx_(row_context(db, s, kIdColumn, s.column_text(0))) {}
  const std::string& context() const { return ctx_; }
  std::string text(int column) const { return s_.column_text(column); }
  std::optional<double> number(int column) const { return checked_number(s_, column, ctx_, name(column)); }
  double required(int column) const { return required_number(s_, column, ctx_, name(column)); }

 private:
  static const char* name(int column) { return kMaterialColumns[static_cast<std::size_t>(column)]; }
  const Statement& s_;
  std::string ctx_;
};

Material material_of_row(const Connection& db, const Statement& s, MaterialOrigin origin) {
  const RowReader row(db, s);
  Material m;
  m.name = row.text(0);
  m.aliases = split_aliases(row.text(1));
  m.category = row.text(2);
  m.youngs_modulus_pa = row.required(3);
  m.poisson_ratio = row.number(4);
  m.density_kg_m3 = row.required(5);
  m.damping_s = row.number(6);
  m.damping_source = row.text(7);
  m.friction = row.number(8);
  m.friction_source = row.text(9);
  m.surface_energy_j_m2 = row.number(10);
  m.surface_energy_source = row.text(11);
  const std::optional<double> speed = row.number(13), radius = row.number(14);
  if (auto e = row.number(12)) m.restitution = MeasuredRestitution{*e, speed, radius};
  m.restitution_source = row.text(15);
  m.source = row.text(16);
  m.notes = row.text(17);
  m.damping_uncertainty_s = row.number(18);
  m.damping_flag = row.text(19);
  m.yield_strength_pa = row.number(20);
  m.yield_strength_uncertainty_pa = row.number(21);
  m.yield_strength_source = row.text(22);
  m.surface_energy_uncertainty_j_m2 = row.number(23);
  m.origin = origin;
  // The rules of an import (Material::validate), so a row another tool wrote (inf, 0, a bad
  // category) fails here, naming the row and the file, not as 0 Pa or deep inside a plan.
  validate_row(m, row.context());
  if ((speed || radius) && !m.restitution) {
    throw DatabaseError(row.context() + "restitution_speed_m_s or restitution_radius_m is set but restitution is NULL" +
                        kFixHint);
  }
  return m;
}

}  // namespace

std::string join_aliases(const std::vector<std::string>& aliases) {
  std::string joined;
  for (const auto& a : aliases) joined += (joined.empty() ? "" : ";") + a;
  return joined;
}

std::vector<std::string> split_aliases(const std::string& joined) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= joined.size() && !joined.empty()) {
    const std::size_t end = joined.find(';', start);
    const std::string part = joined.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!part.empty()) out.push_back(part);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

std::vector<Material> read_all_materials(const Connection& db, MaterialOrigin origin) {
  std::vector<Material> out;
  append_all_materials(db, origin, out);
  return out;
}

void append_all_materials(const Connection& db, MaterialOrigin origin, std::vector<Material>& out) {
  // Room for every row first: a large user database is not moved row by row on each growth.
  Statement count(db, "SELECT count(*) FROM materials");
  if (count.step("cannot read the materials")) {
    out.reserve(out.size() + static_cast<std::size_t>(std::max(0LL, count.column_int(0))));
  }
  Statement s(db, select_all(db));
  while (s.step("cannot read the materials")) out.push_back(material_of_row(db, s, origin));
}

std::optional<Material> find_material(const Connection& db, const std::string& name, MaterialOrigin origin) {
  {
    Statement s(db, select_by_name(db));
    s.bind(1, name);
    if (s.step("cannot look up a material")) return material_of_row(db, s, origin);
  }
  // An alias never contains ';', so a query with one can only be a name.
  if (name.find(';') != std::string::npos) return std::nullopt;
  Statement s(db, select_by_alias(db));
  s.bind(1, name);
  const std::string key = name_key(name);
  while (s.step("cannot look up a material")) {
    Material m = material_of_row(db, s, origin);
    for (const auto& a : m.aliases) {
      if (name_key(a) == key) return m;
    }
  }
  return std::nullopt;
}

MaterialInserter::MaterialInserter(const Connection& db) : stmt_(db, kInsert) {}

void MaterialInserter::insert(const Material& m) {
  stmt_.reset();
  stmt_.bind(1, m.name);
  stmt_.bind_text_or_null(2, join_aliases(m.aliases));
  stmt_.bind(3, m.category);
  stmt_.bind(4, m.youngs_modulus_pa);
  stmt_.bind(5, m.poisson_ratio);
  stmt_.bind(6, m.density_kg_m3);
  stmt_.bind(7, m.damping_s);
  stmt_.bind_text_or_null(8, m.damping_source);
  stmt_.bind(9, m.friction);
  stmt_.bind_text_or_null(10, m.friction_source);
  stmt_.bind(11, m.surface_energy_j_m2);
  stmt_.bind_text_or_null(12, m.surface_energy_source);
  const std::optional<double> e = m.restitution ? std::optional<double>(m.restitution->value) : std::nullopt;
  stmt_.bind(13, e);
  stmt_.bind(14, m.restitution ? m.restitution->speed_m_s : std::nullopt);
  stmt_.bind(15, m.restitution ? m.restitution->radius_m : std::nullopt);
  stmt_.bind_text_or_null(16, m.restitution_source);
  stmt_.bind(17, m.source);
  stmt_.bind_text_or_null(18, m.notes);
  stmt_.bind(19, m.damping_uncertainty_s);
  stmt_.bind_text_or_null(20, m.damping_flag);
  stmt_.bind(21, m.yield_strength_pa);
  stmt_.bind(22, m.yield_strength_uncertainty_pa);
  stmt_.bind_text_or_null(23, m.yield_strength_source);
  stmt_.bind(24, m.surface_energy_uncertainty_j_m2);
  stmt_.step(("cannot insert material '" + m.name + "'").c_str());
}

void update_damping(const Connection& db, const std::string& name, double damping_s,
                    const std::string& damping_source) {
  Statement s(db, "UPDATE materials SET damping_s = ?1, damping_source = ?2 WHERE name = ?3");
  s.bind(1, damping_s);
  s.bind_text_or_null(2, damping_source);
  s.bind(3, name);
  const std::string what = "cannot update the damping of material '" + name + "'";
  s.step(what.c_str());
  const int changed = sqlite3_changes(db.get());
  if (changed != 1) {
    throw DatabaseError(db.label() + ": " + what + ": " + std::to_string(changed) + " rows matched, expected 1");
  }
}

namespace {
bool has_table(const Connection& db, const char* table) {
  Statement s(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?1");
  s.bind(1, std::string(table));
  s.step("cannot read the schema");
  return s.column_int(0) > 0;
}
}  // namespace

std::vector<RestitutionRecord> read_restitution_records(const Connection& db,
                                                        const std::optional<std::string>& material) {
  std::vector<RestitutionRecord> out;
  if (!has_table(db, "restitution_measurements")) return out;
  const std::string sql =
      std::string(
          "SELECT material, counterpart_kind, counterpart, impact_speed_m_s, radius_m, restitution, "
          "restitution_uncertainty, source, provenance, notes, id FROM restitution_measurements") +
      (material ? " WHERE material = ?1" : "") + " ORDER BY id";
  Statement s(db, sql.c_str());
  if (material) s.bind(1, *material);
  while (s.step("cannot read the restitution measurements")) {
    RestitutionRecord r;
    const std::string ctx = row_context(db, s, 10, "") + "restitution measurement of '" +
                            escape_control_characters(s.column_text(0)) + "': ";
    r.material = s.column_text(0);
    r.counterpart_kind = s.column_text(1);
    r.counterpart = s.column_text(2);
    r.impact_speed_m_s = checked_number(s, 3, ctx, "impact_speed_m_s");
    r.radius_m = checked_number(s, 4, ctx, "radius_m");
    r.restitution = required_number(s, 5, ctx, "restitution");
    r.restitution_uncertainty = checked_number(s, 6, ctx, "restitution_uncertainty");
    r.source = s.column_text(7);
    r.provenance = s.column_text(8);
    r.notes = s.column_text(9);
    validate_row(r, ctx);
    out.push_back(std::move(r));
  }
  return out;
}

void insert_restitution_records(const Connection& db, const std::vector<RestitutionRecord>& records) {
  Statement s(db,
              "INSERT INTO restitution_measurements (material, counterpart_kind, counterpart, impact_speed_m_s, "
              "radius_m, restitution, restitution_uncertainty, source, provenance, notes) "
              "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  for (const RestitutionRecord& r : records) {
    s.reset();
    s.bind(1, r.material);
    s.bind(2, r.counterpart_kind);
    s.bind_text_or_null(3, r.counterpart);
    s.bind(4, r.impact_speed_m_s);
    s.bind(5, r.radius_m);
    s.bind(6, r.restitution);
    s.bind(7, r.restitution_uncertainty);
    s.bind(8, r.source);
    s.bind(9, r.provenance);
    s.bind_text_or_null(10, r.notes);
    s.step(("cannot insert a restitution measurement of '" + r.material + "'").c_str());
  }
}

std::vector<FluidRecord> read_fluids(const Connection& db) {
  std::vector<FluidRecord> out;
  if (!has_table(db, "fluids")) return out;
  Statement s(db,
              "SELECT name, temperature_c, density_kg_m3, dynamic_viscosity_pa_s, density_uncertainty_kg_m3, "
              "viscosity_uncertainty_pa_s, source, provenance, notes, id FROM fluids ORDER BY id");
  while (s.step("cannot read the fluids")) {
    FluidRecord f;
    const std::string ctx = row_context(db, s, 9, "") + "fluid '" + escape_control_characters(s.column_text(0)) + "': ";
    f.name = s.column_text(0);
    f.temperature_c = required_number(s, 1, ctx, "temperature_c");
    f.density_kg_m3 = checked_number(s, 2, ctx, "density_kg_m3");
    f.dynamic_viscosity_pa_s = checked_number(s, 3, ctx, "dynamic_viscosity_pa_s");
    f.density_uncertainty_kg_m3 = checked_number(s, 4, ctx, "density_uncertainty_kg_m3");
    f.viscosity_uncertainty_pa_s = checked_number(s, 5, ctx, "viscosity_uncertainty_pa_s");
    f.source = s.column_text(6);
    f.provenance = s.column_text(7);
    f.notes = s.column_text(8);
    validate_row(f, ctx);
    out.push_back(std::move(f));
  }
  return out;
}

void insert_fluids(const Connection& db, const std::vector<FluidRecord>& fluids) {
  Statement s(db,
              "INSERT INTO fluids (name, temperature_c, density_kg_m3, dynamic_viscosity_pa_s, "
              "density_uncertainty_kg_m3, viscosity_uncertainty_pa_s, source, provenance, notes) "
              "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  for (const FluidRecord& f : fluids) {
    s.reset();
    s.bind(1, f.name);
    s.bind(2, f.temperature_c);
    s.bind(3, f.density_kg_m3);
    s.bind(4, f.dynamic_viscosity_pa_s);
    s.bind(5, f.density_uncertainty_kg_m3);
    s.bind(6, f.viscosity_uncertainty_pa_s);
    s.bind(7, f.source);
    s.bind(8, f.provenance);
    s.bind_text_or_null(9, f.notes);
    s.step(("cannot insert fluid '" + f.name + "'").c_str());
  }
}

std::optional<int> schema_version(const Connection& db) {
  {
    Statement has_meta(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'meta'");
    has_meta.step("cannot read the schema");
    if (has_meta.column_int(0) == 0) return std::nullopt;
  }
  Statement s(db, "SELECT value FROM meta WHERE key = 'schema_version'");
  const bool present = s.step("cannot read the schema version");
  const std::string text = present ? s.column_text(0) : std::string();
  constexpr int newest = kNewestSchemaVersion;
  for (int known = 1; known <= newest; ++known) {
    if (text == std::to_string(known)) return known;
  }
  const std::string use_other = "use a newer grainscale, or another --db / GRAINSCALE_DB";
  const bool digits = !text.empty() && text[0] != '0' &&
                      std::all_of(text.begin(), text.end(), [](unsigned char c) { return c >= '0' && c <= '9'; });
  // Compared as text, not converted: '4294967297' must not wrap around to version 1.
  if (digits) {
    throw DatabaseError(db.label() + " has schema version " + text + ", newer than this grainscale supports (" +
                        std::to_string(newest) + "): " + use_other);
  }
  const std::string shown = present ? "meta.schema_version = '" + text + "'" : "no meta.schema_version";
  throw DatabaseError(db.label() + " has " + shown + ", not a schema version this grainscale knows (1 to " +
                      std::to_string(newest) + "; perhaps written by a newer version or another tool): " + use_other);
}

}  // namespace grainscale::detail
