#include <catch2/catch.hpp>

#include <cmath>

#include "grainscale/error.hpp"
#include "grainscale/master_curve.hpp"
#include "grainscale/verlet.hpp"

using namespace grainscale;

TEST_CASE("Verlet converges to the master curve as the step shrinks") {
  // Elastic: second order. Damped: first order, because the damping force sees the half-step
  // velocity, which lags by dt/2 (as in LAMMPS-style DEM codes). Measured constants: err * N^2
  // <= 0.02 (beta = 0) and err * N <= 0.3 (beta <= 1); the checks leave a margin of 3-5.
  for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
    for (double beta : {0.0, 0.1, 1.0}) {
      const MasterCurvePoint exact = master_curve(beta, c);
      for (long n : {20L, 200L, 2000L}) {
        VerletOptions o;
        o.steps_per_collision = n;
        const VerletResult r = verlet_collision(beta, c, o);
        REQUIRE(r.ended);
        const double err = std::fabs(r.restitution - exact.restitution) / exact.restitution;
        const double dn = static_cast<double>(n);
        CHECK(err < (beta == 0.0 ? 0.1 / (dn * dn) : 1.0 / dn));
        CHECK(std::fabs(r.duration - exact.duration) / exact.duration < 2.0 / dn);
        CHECK(r.steps == r.force_evals);
      }
    }
  }
}

TEST_CASE("Verlet reports a collision that does not end") {
  VerletOptions o;
  o.max_steps = 10;
  const VerletResult r = verlet_collision(1.0, EndCriterion::overlap, o);
  CHECK_FALSE(r.ended);
  CHECK(r.steps == 10);
  o.steps_per_collision = 1;
  CHECK_THROWS_AS(verlet_collision(1.0, EndCriterion::overlap, o), InputError);
  CHECK_THROWS_AS(verlet_collision(-1.0, EndCriterion::overlap), InputError);
}
