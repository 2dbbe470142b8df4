// Build step: turns materials_db/ (schema.sql, materials.csv and the per-property files
// yield_strength.csv, surface_energy.csv, damping_fits.csv, plus the tables restitution.csv and
// fluids.csv) into an SQLite database, validates it, and writes a C++ source holding the database
// bytes and the schema text (declared in src/shipped_materials.hpp).
//
//   embed_materials_db MATERIALS_DB_DIR OUT.cpp
//
// Each per-property file names materials by their exact `name`; an unknown name, a value given
// twice or a value that materials.csv already holds stops the build (materials_db/README.md).
// The rows go through the same parser, validation and INSERT as a user import
// (parse_materials_csv, NameRegistry, MaterialInserter), all inside one transaction; the
// schema's CHECK constraints are the second line of defence. Any failure stops the build.
#include <sqlite3.h>

#include <cstdio>
#include <map>
#include <set>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "grainscale/error.hpp"
#include "csv.hpp"
#include "grainscale/material_formats.hpp"
#include "grainscale/numeric_format.hpp"
#include "material_names.hpp"
#include "material_table.hpp"
#include "sqlite_handles.hpp"

namespace {

using namespace grainscale;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void require_exact_header(const std::string& csv, const std::string& label) {
  std::string expected;
  for (std::size_t i = 0; i < detail::kShippedCsvColumns; ++i) {
    expected += (expected.empty() ? "" : ",") + std::string(detail::kMaterialColumns[i]);
  }
  const std::string header = csv.substr(0, csv.find('\n'));
  if (header != expected) {
    throw InputError(label +
                     " line 1: the shipped file must have exactly the 18 columns in the documented "
                     "order:\n  " +
                     expected + "\ngot\n  " + header);
  }
}

std::string c_bytes(const unsigned char* data, std::size_t size) {
  std::string out;
  out.reserve(size * 5 + size / 16 * 3);
  char buf[8];
  for (std::size_t i = 0; i < size; ++i) {
    std::snprintf(buf, sizeof buf, "%u,", static_cast<unsigned>(data[i]));
    out += buf;
    if (i % 24 == 23) out += "\n  ";
  }
  return out;
}

struct SqliteFree {
  void operator()(unsigned char* p) const { sqlite3_free(p); }
};

// A per-property file: header line, then one row per material (by exact name).
struct PropertyRow {
  std::map<std::string, std::string> fields;
  std::string label;
};

// Exactly the columns of `header` (any order), through the reader of the shipped tables.
std::vector<PropertyRow> read_property_file(const std::string& path, const std::string& label,
                                            const std::vector<std::string>& header) {
  const detail::CsvTable t =
      detail::read_csv_table(read_file(path), label, std::set<std::string>(header.begin(), header.end()), header);
  std::vector<PropertyRow> out;
  for (std::size_t i = 0; i < t.rows.size(); ++i) out.push_back({t.rows[i], t.labels[i]});
  return out;
}

std::optional<double> number_field(const PropertyRow& r, const std::string& column) {
  const std::string& t = r.fields.at(column);
  if (t.empty()) return std::nullopt;
  std::string problem;
  const std::optional<double> v = parse_decimal(t, problem);
  if (!v) throw InputError(r.label + ": " + column + " = '" + t + "' " + problem);
  return v;
}

Material& material_named(std::vector<Material>& rows, const PropertyRow& r) {
  const std::string& name = r.fields.at("material");
  for (Material& m : rows) {
    if (m.name == name) return m;
  }
  throw InputError(r.label + ": material '" + name + "' is not a name in materials_db/materials.csv");
}

void merge_yield_strengths(std::vector<Material>& rows, const std::string& dir) {
  for (const PropertyRow& r : read_property_file(dir + "/yield_strength.csv", "materials_db/yield_strength.csv",
                                                 {"material", "yield_strength_pa", "yield_strength_uncertainty_pa",
                                                  "yield_kind", "source", "provenance", "notes"})) {
    Material& m = material_named(rows, r);
    if (m.yield_strength_pa) throw InputError(r.label + ": a second yield strength for '" + m.name + "'");
    m.yield_strength_pa = number_field(r, "yield_strength_pa");
    m.yield_strength_uncertainty_pa = number_field(r, "yield_strength_uncertainty_pa");
    m.yield_strength_source =
        r.fields.at("provenance") + " " + r.fields.at("yield_kind") + ": " + r.fields.at("source");
  }
}

// Several sources per material are allowed; the one shipped is the most direct quantity
// (a surface free energy before a Zisman critical surface tension), then the better provenance
// ([V] before [D] and [H]), then the first in the file (materials_db/README.md).
void merge_surface_energies(std::vector<Material>& rows, const std::string& dir) {
  std::map<std::string, std::pair<int, const PropertyRow*>> best;
  const auto file = read_property_file(dir + "/surface_energy.csv", "materials_db/surface_energy.csv",
                                       {"material", "surface_energy_j_m2", "surface_energy_uncertainty_j_m2",
                                        "quantity", "source", "provenance", "notes"});
  for (const PropertyRow& r : file) {
    Material& m = material_named(rows, r);
    if (m.surface_energy_j_m2)
      throw InputError(r.label + ": materials.csv already holds a surface energy of '" + m.name + "'");
    const std::string& q = r.fields.at("quantity");
    if (q != "surface_free_energy" && q != "critical_surface_tension") {
      throw InputError(r.label + ": quantity = '" + q +
                       "' is not allowed: surface_free_energy or critical_surface_tension");
    }
    const int rank = (q == "surface_free_energy" ? 0 : 2) + (r.fields.at("provenance") == "[V]" ? 0 : 1);
    const auto it = best.find(m.name);
    if (it == best.end() || rank < it->second.first) best[m.name] = {rank, &r};
  }
  for (const auto& [name, chosen] : best) {
    const PropertyRow& r = *chosen.second;
    Material& m = material_named(rows, r);
    m.surface_energy_j_m2 = number_field(r, "surface_energy_j_m2");
    m.surface_energy_uncertainty_j_m2 = number_field(r, "surface_energy_uncertainty_j_m2");
    m.surface_energy_source = r.fields.at("provenance") + " " + r.fields.at("quantity") + ": " + r.fields.at("source");
  }
}

// Written by tools/fit_shipped_damping.cpp from restitution.csv (test_shipped_damping checks it).
void merge_damping_fits(std::vector<Material>& rows, const std::string& dir) {
  for (const PropertyRow& r : read_property_file(dir + "/damping_fits.csv", "materials_db/damping_fits.csv",
                                                 {"material", "damping_s", "damping_uncertainty_s", "damping_flag",
                                                  "measurements", "reduced_chi2", "damping_source"})) {
    Material& m = material_named(rows, r);
    if (m.damping_s) throw InputError(r.label + ": materials.csv already holds a damping constant of '" + m.name + "'");
    m.damping_s = number_field(r, "damping_s");
    m.damping_uncertainty_s = number_field(r, "damping_uncertainty_s");
    m.damping_flag = r.fields.at("damping_flag");
    m.damping_source = r.fields.at("damping_source");
  }
}

int run(const std::string& dir, const std::string& out_path) {
  const std::string schema = read_file(dir + "/schema.sql");
  const std::string csv = read_file(dir + "/materials.csv");
  const std::string label = "materials_db/materials.csv";
  require_exact_header(csv, label);

  std::vector<std::string> row_labels;
  std::vector<Material> rows = parse_materials_csv(csv, label, &row_labels);
  merge_yield_strengths(rows, dir);
  merge_surface_energies(rows, dir);
  merge_damping_fits(rows, dir);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].validate(row_labels[i] + " (merged): ");
  const std::vector<RestitutionRecord> measurements =
      parse_restitution_records_csv(read_file(dir + "/restitution.csv"), "materials_db/restitution.csv");
  for (const RestitutionRecord& r : measurements) {
    bool known = false, counterpart_known = r.counterpart_kind != "sphere";
    for (const Material& m : rows) {
      known = known || m.name == r.material;
      counterpart_known = counterpart_known || m.name == r.counterpart;
    }
    if (!known || !counterpart_known) {
      throw InputError("materials_db/restitution.csv: material '" + (known ? r.counterpart : r.material) +
                       "' is not a name in materials_db/materials.csv");
    }
  }
  const std::vector<FluidRecord> fluids = parse_fluids_csv(read_file(dir + "/fluids.csv"), "materials_db/fluids.csv");
  detail::NameRegistry names;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].origin = MaterialOrigin::shipped;
    names.claim(rows[i], row_labels[i]);
  }

  detail::Connection db(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, "shipped materials database");
  db.exec(schema.c_str(), "schema.sql failed");
  const auto version = detail::schema_version(db);
  if (!version || *version != detail::kNewestSchemaVersion) {
    throw DatabaseError("schema.sql records schema_version " + (version ? std::to_string(*version) : "none") +
                        " but the code supports " + std::to_string(detail::kNewestSchemaVersion));
  }
  {
    detail::Transaction tx(db);
    detail::MaterialInserter inserter(db);
    for (const auto& m : rows) inserter.insert(m);
    detail::insert_restitution_records(db, measurements);
    detail::insert_fluids(db, fluids);
    tx.commit();
  }
  const auto stored = detail::read_all_materials(db, MaterialOrigin::shipped);
  if (stored.size() != rows.size()) {
    throw DatabaseError("stored " + std::to_string(stored.size()) + " rows, expected " + std::to_string(rows.size()));
  }
  {
    detail::Statement check(db, "PRAGMA integrity_check");
    check.step("integrity check");
    if (check.column_text(0) != "ok") throw DatabaseError("integrity check: " + check.column_text(0));
  }
  db.exec("VACUUM", "VACUUM failed");

  sqlite3_int64 size = 0;
  std::unique_ptr<unsigned char, SqliteFree> bytes(sqlite3_serialize(db.get(), "main", &size, 0));
  if (!bytes || size <= 0) throw DatabaseError("sqlite3_serialize failed");

  std::ostringstream out;
  out << "// Generated by tools/embed_materials_db.cpp from materials_db/. Do not edit.\n"
      << "#include \"shipped_materials.hpp\"\n\n"
      << "namespace grainscale::detail {\n\n"
      << "alignas(8) const unsigned char kShippedMaterialsDb[] = {\n  "
      << c_bytes(bytes.get(), static_cast<std::size_t>(size)) << "\n};\n"
      << "const std::size_t kShippedMaterialsDbSize = sizeof(kShippedMaterialsDb);\n\n"
      << "const char kMaterialsSchemaSql[] = {\n  "
      << c_bytes(reinterpret_cast<const unsigned char*>(schema.data()), schema.size()) << "0\n};\n\n"
      << "const int kShippedMaterialsCount = " << rows.size() << ";\n\n"
      << "}  // namespace grainscale::detail\n";

  const std::string tmp = out_path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << out.str();
    if (!f.flush()) throw Error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), out_path.c_str()) != 0) throw Error("cannot rename " + tmp + " to " + out_path);
  std::cerr << "embed_materials_db: " << rows.size() << " materials, " << measurements.size()
            << " restitution measurements, " << fluids.size() << " fluids, " << size << " bytes\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: embed_materials_db MATERIALS_DB_DIR OUT.cpp\n";
    return 2;
  }
  try {
    return run(argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "embed_materials_db: error: " << e.what() << '\n';
    return 1;
  }
}
