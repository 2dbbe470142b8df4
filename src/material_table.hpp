// Private: the `materials` table of materials_db/schema.sql seen from C++ — its columns, reading a
// row into a Material and inserting one. Used by the build step (tools/) and by MaterialDatabase.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "grainscale/materials.hpp"
#include "sqlite_handles.hpp"

namespace grainscale::detail {

/// The 18 data columns, in the order of materials_db/materials.csv (the table adds `id`).
inline constexpr std::array<const char*, 18> kMaterialColumns{
    "name",                "aliases",          "category",
    "youngs_modulus_pa",   "poisson_ratio",    "density_kg_m3",
    "damping_s",           "damping_source",   "friction",
    "friction_source",     "surface_energy_j_m2", "surface_energy_source",
    "restitution",         "restitution_speed_m_s", "restitution_radius_m",
    "restitution_source",  "source",           "notes"};

/// Aliases as stored: joined by ';' (empty when none).
std::string join_aliases(const std::vector<std::string>& aliases);
std::vector<std::string> split_aliases(const std::string& joined);

/// Every row, in id order.
std::vector<Material> read_all_materials(const Connection& db, MaterialOrigin origin);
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
void update_damping(const Connection& db, const std::string& name, double damping_s,
                    const std::string& damping_source);

/// The schema version recorded in `meta`, or empty when the database has no `meta` table.
std::optional<int> schema_version(const Connection& db);

}  // namespace grainscale::detail
