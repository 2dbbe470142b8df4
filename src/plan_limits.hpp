// Private: the physical limits of a plan (plasticity, fluids, adhesion, centrifuge, masses) and
// its mismatch budget, from the limits module's formulas (docs/limits.md).
#pragma once

#include <string>
#include <vector>

#include "grainscale/plan.hpp"

namespace grainscale::detail {

/// The rows assess_limits reads for `scene` (those with a yield strength that share the original's
/// name or category), in database order: assess_limits gives the same result with these as with all.
std::vector<Material> rows_for_limits(const Scene& scene, const std::vector<Material>& rows);

/// Limits of the original system and of `best`'s lab system; appends the warnings they raise.
/// `rows` (the database) bound the original's first-yield speed when its own yield strength is unknown.
PlanLimits assess_limits(const Scene& scene, const CandidateMatch& best, double tolerance,
                         const std::vector<Material>& rows, std::vector<std::string>& warnings);

/// The groups `best` does not hold exactly (|relative error| > 1e-9) or cannot check.
std::vector<MismatchEntry> mismatch_budget(const Scene& scene, const CandidateMatch& best, const PlanLimits& limits);

}  // namespace grainscale::detail
