// The package consumer (tests/package_consumer/CMakeLists.txt): compiled against the installed
// headers and linked with the installed static library and its dependencies, it calls into the
// collision solver (SUNDIALS), the master curve table and the unit parser (UDUNITS-2), and checks
// each against a value that does not come from grainscale:
//  - the installed version header: EXPECTED_VERSION is ${PROJECT_VERSION} of the build;
//  - an elastic collision (beta = 0): restitution 1 and duration (4/5) B(2/5, 1/2) = 2.943275...
//    (docs/model.md §2.6), the closed form evaluated here with std::beta;
//  - "6.25 mm" is 6.25e-3 m.
// Prints "package consumer: ok" and exits 0, or names the failed check and exits 1.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "grainscale/collision.hpp"
#include "grainscale/master_curve.hpp"
#include "grainscale/units.hpp"
#include "grainscale/version.hpp"

namespace {
int failures = 0;
void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "package consumer: FAILED: %s\n", what);
    ++failures;
  }
}
}  // namespace

int main() {
  check(std::strcmp(grainscale::kVersion, EXPECTED_VERSION) == 0, "version.hpp holds the project version");
  const double s_elastic = 0.8 * std::beta(0.4, 0.5);
  grainscale::CollisionSolver solver;
  const grainscale::CollisionResult r = solver.solve(0.0, grainscale::EndCriterion::overlap);
  check(r.ended, "the elastic collision ends");
  check(std::fabs(r.restitution - 1.0) < 1e-6, "elastic restitution is 1");
  check(std::fabs(r.duration - s_elastic) < 1e-6 * s_elastic, "elastic duration is (4/5) B(2/5, 1/2)");
  const grainscale::MasterCurvePoint m = grainscale::master_curve(0.0, grainscale::EndCriterion::overlap);
  check(std::fabs(m.duration - s_elastic) < 1e-9 * s_elastic, "master curve duration at beta = 0");
  const double radius_m = grainscale::parse_quantity("6.25 mm", grainscale::Dimension::length);
  check(std::fabs(radius_m - 6.25e-3) < 1e-15, "6.25 mm = 6.25e-3 m");
  if (failures == 0) std::printf("package consumer: ok (grainscale %s)\n", grainscale::kVersion);
  return failures == 0 ? 0 : 1;
}
