// Private (src/matcher.cpp, src/plan.cpp): match_materials on rows the caller has already read.
#pragma once

#include <vector>

#include "grainscale/matcher.hpp"

namespace grainscale::detail {

/// match_materials(scene, db, options) with `rows` = db.all() (read once by make_plan, which
/// needs them too; a large user database is not read twice). The fluids come from `db`.
MatchResult match_materials_in(const Scene& scene, std::vector<Material> rows, const MaterialDatabase& db,
                               const MatchOptions& options);

}  // namespace grainscale::detail
