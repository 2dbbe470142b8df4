// Private: the `materials` table of materials_db/schema.sql seen from C++ — its columns, reading a
// row into a Material and inserting one. Used by the build step (tools/) and by MaterialDatabase.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "grainscale/fluids.hpp"
#include "grainscale/material.hpp"
#include "grainscale/measurements.hpp"
#include "sqlite_handles.hpp"

namespace grainscale::detail {

/// The 24 data columns (the table adds `id`): the 18 of materials_db/materials.csv, then the six
/// that schema version 2 added (the shipped CSV leaves them out: yield strengths, surface-energy
/// uncertainties and fitted damping come from their own files in materials_db/).
inline constexpr std::size_t kShippedCsvColumns = 18;
inline constexpr std::array<const char*, 24> kMaterialColumns{"name",
                                                              "aliases",
                                                              "category",
                                                              "youngs_modulus_pa",
                                                              "poisson_ratio",
                                                              "density_kg_m3",
                                                              "damping_s",
                                                              "damping_source",
                                                              "friction",
                                                              "friction_source",
                                                              "surface_energy_j_m2",
                                                              "surface_energy_source",
                                                              "restitution",
                                                              "restitution_speed_m_s",
                                                              "restitution_radius_m",
                                                              "restitution_source",
                                                              "source",
                                                              "notes",
                                                              "damping_uncertainty_s",
                                                              "damping_flag",
                                                              "yield_strength_pa",
                                                              "yield_strength_uncertainty_pa",
                                                              "yield_strength_source",
                                                              "surface_energy_uncertainty_j_m2"};

/// Aliases as stored: joined by ';' (empty when none).
std::string join_aliases(const std::vector<std::string>& aliases);
std::vector<std::string> split_aliases(const std::string& joined);

/// Every row, in id order.
std::vector<Material> read_all_materials(const Connection& db, MaterialOrigin origin);
/// The same rows appended to `out`.
void append_all_materials(const Connection& db, MaterialOrigin origin, std::vector<Material>& out);
/// The row whose name equals `name` (NOCASE), else the first whose aliases hold `name` (ignoring
/// ASCII case).
std::optional<Material> find_material(const Connection& db, const std::string& name, MaterialOrigin origin);

/// Prepared INSERT of one row; reusable inside one transaction.
class MaterialInserter {
 public:
  explicit MaterialInserter(const Connection& db);
  /// Throws DatabaseError with the row's name when SQLite refuses it (a CHECK or UNIQUE constraint).
  void insert(const Material& m);

 private:
  Statement stmt_;
};

/// Sets damping_s and damping_source of the row named `name` (NOCASE); DatabaseError unless
/// exactly one row changed.
void update_damping(const Connection& db, const std::string& name, double damping_s, const std::string& damping_source);

/// Restitution records (of `material` when given, NOCASE; all otherwise), in id order; none when
/// the database predates the table (schema version 1).
std::vector<RestitutionRecord> read_restitution_records(const Connection& db,
                                                        const std::optional<std::string>& material);
void insert_restitution_records(const Connection& db, const std::vector<RestitutionRecord>& records);
/// Fluids in id order; none before schema version 2.
std::vector<FluidRecord> read_fluids(const Connection& db);
void insert_fluids(const Connection& db, const std::vector<FluidRecord>& fluids);

/// Newest schema version of materials_db/schema.sql this code reads and writes; public as
/// MaterialDatabase::kSchemaVersion (material_database.cpp asserts that they agree).
inline constexpr int kNewestSchemaVersion = 2;

/// The schema version recorded in `meta`, or empty when the database has no `meta` table.
std::optional<int> schema_version(const Connection& db);

}  // namespace grainscale::detail
