// Test helpers for the materials database: a valid user row, a database on a given user file,
// and the number of user rows it holds.
#pragma once

#include <cstddef>
#include <string>

#include "grainscale/materials.hpp"

namespace grainscale::test {

/// A valid polymer row (PMMA-like values) named `name`.
inline Material sample_material(const std::string& name) {
  Material m;
  m.name = name;
  m.category = "polymer";
  m.youngs_modulus_pa = 3.1e9;
  m.poisson_ratio = 0.37;
  m.density_kg_m3 = 1190.0;
  m.source = "test fixture";
  return m;
}

inline MaterialDatabase user_db(const std::string& path, int busy_timeout_ms = 5000) {
  MaterialDatabaseOptions o;
  o.user_db_path = path;
  o.busy_timeout_ms = busy_timeout_ms;
  return MaterialDatabase(o);
}

inline std::size_t user_count(const MaterialDatabase& db) {
  MaterialFilter f;
  f.origin = MaterialOrigin::user;
  return db.list(f).size();
}

}  // namespace grainscale::test
