#include "grainscale/verlet.hpp"

#include <cmath>
#include <string>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

// Eq. (6): the dimensionless contact force, zero without overlap.
double contact_force(double x, double v, double beta) {
  if (x <= 0.0) return 0.0;
  const double r = std::sqrt(x);
  return 1.25 * x * r + beta * r * v;
}

}  // namespace

void VerletOptions::validate() const {
  if (steps_per_collision < 2) {
    throw InputError("steps_per_collision = " + std::to_string(steps_per_collision) + " is out of range: must be >= 2");
  }
  if (!(duration_estimate > 0.0 && std::isfinite(duration_estimate))) {
    throw InputError("duration_estimate = " + format_number(duration_estimate) +
                     " is out of range: must be a finite number > 0");
  }
  if (max_steps < 10) {
    throw InputError("max_steps = " + std::to_string(max_steps) + " is out of range: must be >= 10");
  }
}

VerletResult verlet_collision(double beta, EndCriterion criterion, const VerletOptions& options) {
  options.validate();
  if (!(std::isfinite(beta) && beta >= 0.0)) {
    throw InputError("beta = " + format_number(beta) + " is out of range: must be a finite number >= 0");
  }
  const bool force_end = criterion == EndCriterion::force;
  const double dt = options.duration_estimate / static_cast<double>(options.steps_per_collision);
  VerletResult r;
  double x = 0.0, v = 1.0, a = 0.0, s = 0.0;
  double force = 0.0;
  while (r.steps < options.max_steps) {
    const double v_half = v + 0.5 * dt * a;
    const double x_new = x + dt * v_half;
    const double f_new = contact_force(x_new, v_half, beta);
    const double a_new = -f_new;
    const double v_new = v_half + 0.5 * dt * a_new;
    ++r.steps;
    ++r.force_evals;
    if (x_new > r.max_overlap) r.max_overlap = x_new;
    // Linear interpolation between the two steps, as a DEM code's contact bookkeeping would.
    double theta = -1.0;
    if (x_new <= 0.0) {
      theta = x / (x - x_new);  // also ends the force criterion: no overlap, no force
    } else if (force_end && r.steps > 1 && force > 0.0 && f_new <= 0.0) {
      theta = force / (force - f_new);
    }
    if (theta >= 0.0) {
      r.ended = true;
      r.duration = s + theta * dt;
      r.restitution = -(v + theta * (v_new - v));
      return r;
    }
    x = x_new;
    v = v_new;
    a = a_new;
    force = f_new;
    s += dt;
  }
  return r;
}

}  // namespace grainscale
