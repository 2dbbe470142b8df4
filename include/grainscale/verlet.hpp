// grainscale/verlet.hpp — the dimensionless collision (Eq. 6) integrated the way a DEM code does
// it: velocity Verlet with a fixed step dt = T_estimate / N, the end detected by a sign change
// between two steps and placed by linear interpolation. It exists to measure what DEM-style
// integration costs in accuracy (grainscale accuracy, docs/PERFORMANCE.md), not to replace the
// CVODE solver.
#pragma once

#include "grainscale/collision.hpp"

namespace grainscale {

struct VerletOptions {
  /// N: steps per estimated collision duration, >= 2.
  long steps_per_collision = 50;
  /// T_estimate in units of tau0, > 0. Default: the elastic Hertz duration (4/5) B(2/5, 1/2),
  /// the estimate DEM codes base their step on; damped collisions last longer (overlap end).
  double duration_estimate = 2.9432751843240953;
  /// Upper bound on steps per collision, >= 10; a collision that does not end is reported.
  long max_steps = 100'000'000;

  /// Throws InputError naming the field, its value and the allowed range.
  void validate() const;
};

struct VerletResult {
  bool ended = false;
  double restitution = 0.0;  ///< -x' at the interpolated end
  double duration = 0.0;     ///< interpolated s_end
  double max_overlap = 0.0;  ///< largest x at a step (no sub-step refinement, as in DEM)
  long steps = 0;
  long force_evals = 0;  ///< one per step
};

/// Half-step velocity form (as in LAMMPS/LIGGGHTS): v += a dt/2; x += v dt; a = a(x, v);
/// v += a dt/2, the damping force evaluated with the half-step velocity. Force zero for x <= 0.
/// Overlap end: x changes sign. Force end: the force (5/4) x^(3/2) + beta sqrt(x) x' changes
/// sign (or x does, whichever comes first). beta must be finite and >= 0.
VerletResult verlet_collision(double beta, EndCriterion criterion, const VerletOptions& options = {});

}  // namespace grainscale
