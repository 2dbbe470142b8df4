// The one place that knows both materials and scenes: database rows as scene materials.
#include "grainscale/resolver.hpp"

#include <optional>
#include <string>

#include "grainscale/error.hpp"

namespace grainscale {

MaterialResolver database_material_resolver(std::shared_ptr<const MaterialDatabase> db) {
  MaterialResolver r;
  r.description = db->has_user_db() ? "the shipped materials and the user database"
                                    : "the shipped materials (grainscale materials list)";
  r.find = [db](const std::string& name) -> std::optional<SceneMaterial> {
    const std::optional<Material> row = db->find(name);
    if (!row) return std::nullopt;
    return scene_material_from(*row);
  };
  return r;
}

SceneMaterial scene_material_from(const Material& row) {
  if (!row.poisson_ratio) {
    throw InputError("material '" + row.name +
                     "' has no Poisson ratio in the database; give it inline (\"poisson_ratio\")");
  }
  SceneMaterial m;
  m.name = row.name;
  m.youngs_modulus_pa = row.youngs_modulus_pa;
  m.poisson_ratio = *row.poisson_ratio;
  m.density_kg_m3 = row.density_kg_m3;
  m.damping_s = row.damping_s;
  m.friction = row.friction;
  m.surface_energy_j_m2 = row.surface_energy_j_m2;
  m.category = row.category;
  m.damping_uncertainty_s = row.damping_uncertainty_s;
  m.damping_flag = row.damping_flag;
  m.yield_strength_pa = row.yield_strength_pa;
  m.surface_energy_uncertainty_j_m2 = row.surface_energy_uncertainty_j_m2;
  m.source = "Y, nu, rho: " + row.source;
  if (row.damping_s && !row.damping_source.empty()) m.source += "; A: " + row.damping_source;
  if (row.friction && !row.friction_source.empty()) m.source += "; mu: " + row.friction_source;
  if (row.surface_energy_j_m2 && !row.surface_energy_source.empty()) {
    m.source += "; gamma: " + row.surface_energy_source;
  }
  if (row.yield_strength_pa && !row.yield_strength_source.empty()) m.source += "; yield: " + row.yield_strength_source;
  return m;
}

MaterialResolver shipped_material_resolver() {
  return database_material_resolver(std::make_shared<const MaterialDatabase>());
}

}  // namespace grainscale
