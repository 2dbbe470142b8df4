// Private: a second, independent high-precision formulation of the dimensionless collision,
// used to build the master curve table and as the reference of the work-precision study.
//
// It differs from CollisionSolver (src/collision.cpp) in the one place where that solver is
// ill-conditioned: the force end. The force bracket w = (5/4) x + beta x' (force / sqrt(x)) is
// integrated as a state of its own,
//   dw/dsigma = (5/4) u v - beta u^2 w,
// instead of being formed as the difference of two nearly equal terms. For large beta the
// trajectory crosses w = 0 at a shallow angle (it runs close to the slow manifold on which the
// force vanishes), so forming w by cancellation loses about log10(beta |v| / |w|) digits of the
// end time; as a state, w keeps its own relative accuracy. Pure relative tolerances
// (abs_tol 1e-30) keep the tiny restitution of the large-beta overlap end (eps ~ 10 beta^-5)
// accurate in relative terms.
#pragma once

#include <string>

#include "grainscale/collision.hpp"

namespace grainscale::detail {

struct ReferenceCollision {
  bool ended = false;
  std::string message;
  double restitution = 0.0;
  double dissipated_fraction = 0.0;  ///< 1 - eps^2, accurate in relative terms for tiny beta
  double duration = 0.0;
  double max_overlap = 0.0;
  long steps = 0;
  long rhs_evals = 0;
  IntegrationMethod method = IntegrationMethod::adams;
};

/// Solves Eq. (6) at relative tolerance `rel_tol` (>= 1.1e-14) with pure relative error control.
/// `method` automatic: Adams, except BDF for the stiff long overlap end (beta >= 10).
ReferenceCollision reference_collision(double beta, EndCriterion criterion, double rel_tol = 1.1e-14,
                                       IntegrationMethod method = IntegrationMethod::automatic);

}  // namespace grainscale::detail
