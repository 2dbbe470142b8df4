// grainscale/resolver.hpp — the one place that knows both materials and scenes: resolves the
// material names of a scene file through the materials database.
//
//   auto db = std::make_shared<const grainscale::MaterialDatabase>(grainscale::default_user_db_path());
//   grainscale::Scene s = grainscale::load_scene("scene.json", grainscale::database_material_resolver(db));
#pragma once

#include <memory>

#include "grainscale/material.hpp"
#include "grainscale/material_database.hpp"
#include "grainscale/scene.hpp"

namespace grainscale {

/// Resolves names (and aliases, case-insensitively) through a materials database: the shipped
/// table plus the user database it was opened with. A row without a Poisson ratio is an
/// InputError naming it. Sources of A, mu and gamma are appended to `source`.
MaterialResolver database_material_resolver(std::shared_ptr<const MaterialDatabase> db);

/// A database row as a scene material (the resolver's conversion). Throws InputError naming the
/// row when its Poisson ratio is unknown.
SceneMaterial scene_material_from(const Material& row);

/// The shipped materials only (the database embedded in the library).
MaterialResolver shipped_material_resolver();

}  // namespace grainscale
