// grainscale/collision_report.hpp — one run of `grainscale collide` as a library call: the collision
// of a contact pair at an impact speed (or of a dimensionless beta) under one or both end
// criteria, with the model-validity warnings of limits.hpp, and its JSON document (the keys of
// `collide --json`, docs/collision.md). The CLI and the Python module both render through here.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"
#include "grainscale/limits.hpp"

namespace grainscale {

/// What to collide: either `beta` (the dimensionless Eq. 6 alone), or two bodies and a speed.
struct CollisionRequest {
  std::optional<double> beta;                                ///< dimensionless damping, finite and >= 0
  std::optional<Body> body1, body2;                          ///< both or neither; their pair must know its damping A
  double impact_speed_m_s = 0.0;                             ///< > 0 with bodies
  std::vector<EndCriterion> criteria{kDefaultEndCriterion};  ///< one or both, in this order
  CollisionOptions options;
  CollisionLimitInputs limits;     ///< yield strengths for the first-yield warning
  bool record_trajectory = false;  ///< fill CollisionRun::trajectory (every integrator step)

  /// Throws InputError naming the field (beta, body2, impact_speed_m_s, damping_s, criteria, ...).
  void validate() const;
};

/// One end criterion's outcome.
struct CollisionRun {
  CollisionResult result;                     ///< dimensionless
  std::optional<PhysicalCollision> physical;  ///< SI, with bodies
  std::vector<TrajectorySample> trajectory;   ///< with record_trajectory
};

struct CollisionReport {
  double beta = 0.0;
  std::optional<ContactPair> pair;        ///< with bodies
  std::optional<CollisionScales> scales;  ///< with bodies
  std::vector<CollisionRun> runs;         ///< one per requested criterion
  std::vector<std::string> warnings;      ///< collision_warnings() of limits.hpp (bodies only)
};

/// Solves every requested criterion with one solver (and the force end once more for the
/// warnings when it was not requested). Throws InputError for an invalid request.
CollisionReport run_collisions(const CollisionRequest& request);

/// The JSON document of `collide --json` (indented by 2; keys in docs/collision.md): with one
/// criterion the result keys sit at the top level, with two they are under "results".
std::string collision_report_json(const CollisionReport& report);

}  // namespace grainscale
