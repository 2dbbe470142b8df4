// Collision solver. Expected values come from (a) exact anchors (docs/model.md §2.6: the elastic
// Hertz collision and the first-order damping slope, both Beta-function closed forms evaluated
// here with std::tgamma), and (b) the independent high-precision table
// tests/data/collision_reference.csv (arbitrary-precision Taylor integration, see
// tests/reference/README.md), never from the code under test.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"
#include "grainscale/error.hpp"
#include "rk_table.hpp"

using namespace grainscale;
using Catch::Matchers::Contains;

namespace {

double beta_fn(double a, double b) { return std::tgamma(a) * std::tgamma(b) / std::tgamma(a + b); }

struct RefRow {
  double restitution, dissipated_fraction, duration, max_overlap, peak_force;
};

const std::map<std::pair<double, std::string>, RefRow>& reference() {
  static const auto table = [] {
    std::map<std::pair<double, std::string>, RefRow> t;
    std::ifstream in(std::string(GRAINSCALE_TEST_DATA_DIR) + "/collision_reference.csv");
    REQUIRE(in.good());
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::stringstream ss(line);
      std::vector<std::string> f;
      std::string cell;
      while (std::getline(ss, cell, ',')) f.push_back(cell);
      REQUIRE(f.size() >= 7);
      t[{std::stod(f[0]), f[1]}] = {std::stod(f[2]), std::stod(f[3]), std::stod(f[4]), std::stod(f[5]),
                                    std::stod(f[6])};
    }
    return t;
  }();
  return table;
}

const EndCriterion kBoth[] = {EndCriterion::overlap, EndCriterion::force};

}  // namespace

TEST_CASE("elastic anchor: beta = 0 gives eps = 1, s_end = (4/5) B(2/5,1/2), x_max = 1") {
  CollisionSolver solver;
  const double s_end = 0.8 * beta_fn(0.4, 0.5);  // 2.943275...
  for (EndCriterion c : kBoth) {
    const CollisionResult r = solver.solve(0.0, c);
    REQUIRE(r.ended);
    CHECK(std::fabs(r.restitution - 1.0) <= 1e-12);
    CHECK(r.dissipated_fraction == 0.0);
    CHECK(std::fabs(r.duration / s_end - 1.0) <= 1e-9);
    CHECK(std::fabs(r.max_overlap - 1.0) <= 1e-9);
    // Elastic peak force: (5/4) x_max^(3/2) at the turning point.
    CHECK(std::fabs(r.peak_force / 1.25 - 1.0) <= 1e-9);
  }
}

TEST_CASE("small-damping anchor: d eps / d beta at 0 is -(4/5) B(3/5, 3/2) = -1.008910...") {
  CollisionSolver solver;
  const double slope = -0.8 * beta_fn(0.6, 1.5);
  for (EndCriterion c : kBoth) {
    // Central-free one-sided difference at h = 1e-8: the O(h) term is ~1e-8, far below 1e-6.
    const double h = 1e-8;
    const double d = (solver.solve(h, c).restitution - solver.solve(0.0, c).restitution) / h;
    CHECK(std::fabs(d - slope) <= 1e-6);
    // Same slope from the integrated dissipation, 1 - eps^2 = -2 slope beta + O(beta^2).
    CHECK(std::fabs(solver.solve(1e-10, c).dissipated_fraction / 2e-10 + slope) <= 1e-6);
  }
}

TEST_CASE("default tolerance matches the high-precision reference (beta 1e-6 .. 30)") {
  CollisionSolver solver;
  int rows = 0;
  for (const auto& [key, ref] : reference()) {
    const auto& [beta, crit] = key;
    if (beta < 1e-6 || beta > 30) continue;
    const EndCriterion c = crit == "overlap" ? EndCriterion::overlap : EndCriterion::force;
    const CollisionResult r = solver.solve(beta, c);
    INFO("beta = " << beta << ", criterion " << crit);
    REQUIRE(r.ended);
    CHECK(std::fabs(r.restitution - ref.restitution) <= 1e-9);
    CHECK(std::fabs(r.duration / ref.duration - 1.0) <= 1e-9);
    CHECK(std::fabs(r.max_overlap / ref.max_overlap - 1.0) <= 1e-9);
    CHECK(std::fabs(r.peak_force / ref.peak_force - 1.0) <= 1e-9);
    CHECK(std::fabs(r.dissipated_fraction / ref.dissipated_fraction - 1.0) <= 1e-8);
    ++rows;
  }
  CHECK(rows >= 30);
}

TEST_CASE("tiny damping: the dissipated energy is right in relative terms (beta down to 1e-12)") {
  CollisionSolver solver;
  for (const auto& [key, ref] : reference()) {
    const auto& [beta, crit] = key;
    if (beta == 0.0 || beta > 1e-3) continue;
    const EndCriterion c = crit == "overlap" ? EndCriterion::overlap : EndCriterion::force;
    const CollisionResult r = solver.solve(beta, c);
    INFO("beta = " << beta << ", criterion " << crit);
    CHECK(std::fabs(r.dissipated_fraction / ref.dissipated_fraction - 1.0) <= 1e-6);
  }
}

TEST_CASE("hard cases: every beta of the matrix ends with a finite, reported result") {
  CollisionSolver solver;
  for (double beta : {0.0, 1e-12, 1e-8, 1e-3, 1.0, 10.0, 100.0, 1e4}) {
    for (EndCriterion c : kBoth) {
      const CollisionResult r = solver.solve(beta, c);
      INFO("beta = " << beta << ", criterion " << to_string(c) << ": " << r.message);
      REQUIRE(r.ended);
      CHECK(r.termination == Termination::ended);
      CHECK(std::isfinite(r.restitution));
      CHECK(r.restitution > 0.0);
      CHECK(r.restitution <= 1.0);
      CHECK(std::isfinite(r.duration));
      CHECK(r.solver.steps < CollisionOptions{}.max_steps);
      const auto it = reference().find({beta, to_string(c)});
      if (it != reference().end() && beta >= 100) {
        // Late overlap end: eps ~ 10.07 beta^-5, still right to 1e-6 relative.
        CHECK(std::fabs(r.restitution / it->second.restitution - 1.0) <= 1e-6);
        // The force end's time is ill-conditioned at large beta: in the overdamped creeping phase
        // the force stays within rounding of zero (the motion is quasi-static), so only the
        // overlap end's duration is held to 1e-6 here (docs/collision.md).
        if (c == EndCriterion::overlap) {
          CHECK(std::fabs(r.duration / it->second.duration - 1.0) <= 1e-6);
        } else {
          CHECK(std::fabs(r.duration / it->second.duration - 1.0) <= 1e-2);
        }
      }
    }
  }
}

TEST_CASE("restitution decreases monotonically with beta") {
  CollisionSolver solver;
  for (EndCriterion c : kBoth) {
    double previous = 1.0 + 1e-15;
    for (double lg = -6; lg <= 3.0001; lg += 0.125) {
      const double eps = solver.solve(std::pow(10.0, lg), c).restitution;
      INFO("log10 beta = " << lg << ", criterion " << to_string(c));
      CHECK(eps < previous);
      previous = eps;
    }
  }
}

TEST_CASE("a step limit is a reported outcome, not an error") {
  CollisionOptions o;
  o.max_steps = 20;
  CollisionSolver solver(o);
  const CollisionResult r = solver.solve(1.0, EndCriterion::overlap);
  CHECK_FALSE(r.ended);
  CHECK(r.termination == Termination::step_limit);
  CHECK_THAT(r.message, Contains("max_steps = 20"));
}

TEST_CASE("options and beta are validated, naming the field") {
  CollisionOptions o;
  o.rel_tol = 0.5;
  CHECK_THROWS_WITH(o.validate(), Contains("rel_tol = 0.5") && Contains("(1e-14, 1e-2]"));
  o = {};
  o.max_steps = 3;
  CHECK_THROWS_WITH(o.validate(), Contains("max_steps = 3"));
  CollisionSolver solver;
  CHECK_THROWS_AS(solver.solve(-1.0, EndCriterion::overlap), InputError);
  CHECK_THROWS_AS(solver.solve(std::nan(""), EndCriterion::force), InputError);
}

TEST_CASE("both methods agree with each other (independent integrators)") {
  CollisionOptions a, b;
  a.method = IntegrationMethod::adams;
  b.method = IntegrationMethod::bdf;
  a.rel_tol = b.rel_tol = 1e-11;
  CollisionSolver sa(a), sb(b);
  for (double beta : {0.01, 0.5, 5.0}) {
    for (EndCriterion c : kBoth) {
      CHECK(sa.solve(beta, c).restitution == Approx(sb.solve(beta, c).restitution).epsilon(1e-8));
    }
  }
}

TEST_CASE("SI conversion: duration = s_end tau0, max overlap = x_max xi0") {
  const ElasticMaterial steel{2.06e11, 0.29, 7700.0, 2e-5};
  const ContactPair p = make_contact(Body::sphere(steel, 0.1), Body::sphere(steel, 0.1));
  CollisionSolver solver;
  const PhysicalCollision c = collide(p, 1.0, EndCriterion::overlap, solver);
  const CollisionResult r = solver.solve(c.scales.beta, EndCriterion::overlap);
  CHECK(c.duration_s == Approx(r.duration * c.scales.tau0_s).epsilon(1e-15));
  CHECK(c.max_overlap_m == Approx(r.max_overlap * c.scales.xi0_m).epsilon(1e-15));
  CHECK(c.peak_force_n == Approx(r.peak_force * p.effective_mass_kg / c.scales.xi0_m).epsilon(1e-14));
}

TEST_CASE("physical extremes: radius ratio 1e-6, walls, speeds 1e-8..1e3 m/s, Y 1e5..1e12 Pa") {
  CollisionSolver solver;
  int cases = 0;
  for (double Y : {1e5, 1e8, 1e12}) {
    for (double ratio : {1.0, 1e-6}) {
      for (bool wall : {false, true}) {
        for (double g : {1e-8, 1e-3, 1.0, 1e3}) {
          const ElasticMaterial m{Y, 0.3, 2000.0, 1e-5};
          const Body a = Body::sphere(m, 0.01);
          const Body b = wall ? Body::wall(m) : Body::sphere(m, 0.01 * ratio);
          const ContactPair p = make_contact(a, b);
          for (EndCriterion c : kBoth) {
            const PhysicalCollision r = collide(p, g, c, solver);
            INFO("Y = " << Y << ", ratio " << ratio << ", wall " << wall << ", g = " << g
                        << ", beta = " << r.scales.beta << ": " << r.result.message);
            CHECK(std::isfinite(r.scales.beta));
            if (r.result.ended) {
              CHECK(r.result.restitution >= 0.0);
              CHECK(r.result.restitution <= 1.0);
              CHECK(std::isfinite(r.duration_s));
              CHECK(r.duration_s > 0.0);
              CHECK(std::isfinite(r.max_overlap_m));
              CHECK(std::isfinite(r.peak_force_n));
            } else {
              CHECK_FALSE(r.result.message.empty());
            }
            ++cases;
          }
        }
      }
    }
  }
  CHECK(cases == 96);
}

// Found by fuzzing (docs/ROBUSTNESS.md): max_steps applied to each CVode call (one per root and
// restart), so one collision could take several times the limit; with a trajectory, every
// sample was a call of its own and the limit did not apply at all.
TEST_CASE("max_steps bounds the whole collision, with and without a trajectory") {
  for (const long limit : {40L, 300L, 2000L}) {
    CollisionOptions o;
    o.max_steps = limit;
    CollisionSolver solver(o);
    for (const double beta : {0.0, 0.5, 30.0, 1e3}) {
      for (const EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
        INFO("max_steps " << limit << ", beta " << beta << ", " << to_string(c));
        const CollisionResult r = solver.solve(beta, c);
        CHECK(r.solver.steps <= limit);
        if (!r.ended) CHECK(r.termination == Termination::step_limit);
        std::vector<TrajectorySample> samples;
        const CollisionResult t = solver.solve(beta, c, &samples);
        CHECK(t.solver.steps <= limit);
        // One sample per step, plus the start and one per root found (at most 4 roots).
        CHECK(samples.size() <= static_cast<std::size_t>(limit) + 5);
        if (!t.ended) CHECK(t.termination == Termination::step_limit);
      }
    }
  }
}

// Found by the CI fuzz run (docs/ROBUSTNESS.md): at beta >~ 1e5 a solver failure is retried
// (plain creeping tolerances, then BDF), and each retry got a fresh max_steps, so one call took
// 4729 steps with a limit of 4000. The retries now share the budget.
TEST_CASE("max_steps bounds a collision whose solver failure is retried") {
  // The fuzz input: identical spheres of radius 1e-29 m, Y = 2e10 Pa, nu = 3e-29,
  // rho = 7.7e-25 kg/m^3, A = 2e-33 s, impact speed 1e-28 m/s, overlap criterion.
  ElasticMaterial m;
  m.youngs_modulus_pa = 2e10;
  m.poisson_ratio = 3e-29;
  m.density_kg_m3 = 7.7e-25;
  m.damping_s = 2e-33;
  const ContactPair pair = make_contact(Body::sphere(m, 1e-29), Body::sphere(m, 1e-29));
  for (const long limit : {100L, 4000L}) {
    CollisionOptions o;
    o.max_steps = limit;
    CollisionSolver solver(o);
    const PhysicalCollision c = collide(pair, 1e-28, EndCriterion::overlap, solver);
    INFO("max_steps " << limit << ", beta " << c.scales.beta << ": " << c.result.message);
    CHECK(c.result.solver.steps <= limit);
    if (!c.result.ended) CHECK(!c.result.message.empty());
  }
  for (const double beta : {1e6, 1e7, 1e8}) {
    for (const long limit : {50L, 500L, 5000L}) {
      CollisionOptions o;
      o.max_steps = limit;
      CollisionSolver solver(o);
      const CollisionResult r = solver.solve(beta, EndCriterion::overlap);
      INFO("max_steps " << limit << ", beta " << beta << ": " << r.message);
      CHECK(r.solver.steps <= limit);
      if (!r.ended) {
        CHECK((r.termination == Termination::step_limit || r.termination == Termination::solver_failure));
      }
    }
  }
}

namespace {

// The overlap end's restitution for beta >~ 10: eps = V* beta^-5 (docs/collision.md, "Large
// beta"); V* from the 30-digit table, whose rows at beta = 100, 1e3, 1e4 give it to 30 digits.
constexpr double kExitSpeed = 10.0749642661478226883;

// The force end's leading-order law eps = C beta^(-5/3), C = (5/4) (3/2)^(2/3): the damped
// compression reaches x_max = (3/(2 beta))^(2/3), and the force vanishes where
// beta x' = -(5/4) x, so eps = (5/4) x_end / beta with x_end -> x_max (docs/collision.md).
double force_end_law(double beta) { return 1.25 * std::pow(1.5 / beta, 2.0 / 3.0) / beta; }

// Its relative deviation, bounded: the corrections are of order beta^(-5/3) ln(beta) (the
// elastic work during compression, and the decay of x during the (5/3) ln(beta) relaxation times
// between the turning point and the force end); the 30-digit table gives
// |delta| beta^(5/3) / ln(beta) = 3.08, 3.27, 3.36 at beta = 100, 1e3, 1e4, rising towards
// ~3.64 (fit a ln(beta) + b, a = 3.64, b = -2.56, to those rows), hence 4. Plus 2e-8 for the
// solver: the force end's location is ill-conditioned (docs/collision.md) and its u, from
// which eps is taken, moves by that much within the window where the force is within rounding
// of zero at beta = 1e5.
double force_end_law_tolerance(double beta) { return 4.0 * std::pow(beta, -5.0 / 3.0) * std::log(beta) + 2e-8; }

// A contact pair with the given beta: beta is proportional to the damping constant A (Eq. 7).
ContactPair pair_with_beta(double beta, bool wall, double speed_m_s) {
  ElasticMaterial m{2.06e11, 0.29, 7700.0, 1.0};
  const Body a = Body::sphere(m, 0.01);
  const ContactPair unit = make_contact(a, wall ? Body::wall(m) : Body::sphere(m, 0.005));
  m.damping_s = beta / collision_scales(unit, speed_m_s).beta;
  return make_contact(Body::sphere(m, 0.01), wall ? Body::wall(m) : Body::sphere(m, 0.005));
}

}  // namespace

TEST_CASE("large beta: every beta from 1e3 to 1e10 ends, sphere pair and wall, on the asymptotic laws") {
  CollisionSolver solver;
  for (const double beta : {1e3, 1e4, 1e5, 1e6, 1e8, 1e10}) {
    for (const bool wall : {false, true}) {
      const ContactPair pair = pair_with_beta(beta, wall, 0.5);
      for (const EndCriterion c : kBoth) {
        const PhysicalCollision p = collide(pair, 0.5, c, solver);
        const CollisionResult& r = p.result;
        INFO("beta = " << beta << " (" << p.scales.beta << "), wall " << wall << ", " << to_string(c) << ": "
                       << r.message);
        REQUIRE(r.ended);
        CHECK(r.termination == Termination::ended);
        CHECK(std::fabs(p.scales.beta / beta - 1.0) <= 1e-12);
        CHECK(std::isfinite(p.duration_s));
        CHECK(p.duration_s > 0.0);
        CHECK(std::isfinite(p.max_overlap_m));
        CHECK(std::isfinite(p.peak_force_n));
        CHECK(r.solver.steps < 2000);
        if (c == EndCriterion::overlap) {
          // 1e-6 is the acceptance bound; the continuation gives V* to ~1e-14 (next test).
          CHECK(std::fabs(r.restitution / (kExitSpeed * std::pow(beta, -5.0)) - 1.0) <= 1e-6);
          CHECK(r.solver.slow_manifold);
        } else {
          CHECK(std::fabs(r.restitution / force_end_law(beta) - 1.0) <= force_end_law_tolerance(beta));
        }
      }
    }
  }
}

TEST_CASE("slow manifold: overlap end at beta = 100, 1e3, 1e4 matches the 30-digit table") {
  CollisionSolver solver;
  for (const double beta : {100.0, 1e3, 1e4}) {
    const RefRow& ref = reference().at({beta, "overlap"});
    const CollisionResult r = solver.solve(beta, EndCriterion::overlap);
    INFO("beta = " << beta);
    REQUIRE(r.ended);
    CHECK(r.solver.slow_manifold);
    // The exit speed comes from one tight Adams solve (rel-tol 1e-14): 3e-15 measured.
    CHECK(std::fabs(r.restitution / ref.restitution - 1.0) <= 1e-13);
    // Duration: the compression and relaxation at default rel-tol plus the manifold's time.
    CHECK(std::fabs(r.duration / ref.duration - 1.0) <= 1e-10);
    CHECK(std::fabs(r.max_overlap / ref.max_overlap - 1.0) <= 1e-9);
    CHECK(std::fabs(r.peak_force / ref.peak_force - 1.0) <= 1e-9);
  }
}

TEST_CASE("slow manifold: the continuation agrees with integrating the creep (beta 8 .. 300)") {
  CollisionOptions integrate;
  integrate.creep_on_slow_manifold = false;
  CollisionSolver with(CollisionOptions{}), without(integrate);
  for (const double beta : {8.0, 10.0, 30.0, 300.0}) {
    const CollisionResult a = with.solve(beta, EndCriterion::overlap);
    const CollisionResult b = without.solve(beta, EndCriterion::overlap);
    INFO("beta = " << beta << ": " << b.message);
    REQUIRE(a.ended);
    REQUIRE(b.ended);
    CHECK(a.solver.slow_manifold);
    CHECK_FALSE(b.solver.slow_manifold);
    // The integrated creep is good to ~4e-8 relative at rel-tol 1e-8 and better at the default.
    CHECK(std::fabs(a.restitution / b.restitution - 1.0) <= 1e-8);
    CHECK(std::fabs(a.duration / b.duration - 1.0) <= 1e-9);
    CHECK(a.solver.steps < b.solver.steps);
  }
}

TEST_CASE("every method ends the moderate cases and agrees with the table (erk, erk_then_bdf, rk_table)") {
  for (const IntegrationMethod m :
       {IntegrationMethod::erk, IntegrationMethod::erk_then_bdf, IntegrationMethod::rk_table}) {
    CollisionOptions o;
    o.method = m;
    CollisionSolver solver(o);
    for (const double beta : {0.0, 1e-3, 0.1, 1.0, 10.0, 30.0}) {
      for (const EndCriterion c : kBoth) {
        const RefRow& ref = reference().at({beta, to_string(c)});
        const CollisionResult r = solver.solve(beta, c);
        INFO(to_string(m) << ", beta = " << beta << ", " << to_string(c) << ": " << r.message);
        REQUIRE(r.ended);
        // The default-tolerance bounds of the reference test above.
        CHECK(std::fabs(r.restitution - ref.restitution) <= 1e-9);
        CHECK(std::fabs(r.duration / ref.duration - 1.0) <= 1e-9);
        CHECK(std::fabs(r.max_overlap / ref.max_overlap - 1.0) <= 1e-9);
        CHECK(std::fabs(r.peak_force / ref.peak_force - 1.0) <= 1e-9);
      }
    }
  }
}

// Issue 13, acceptance 2: at rel-tol 1e-8 the automatic choice (rk_table there) keeps the accuracy
// of the default-tolerance test above on the benchmark's rows (bench/bench_collision.cpp), against
// the independent 30-digit table. With rk_table's error test at the requested tolerance instead
// of a tenth of it, the beta = 10 force end's duration was 5.5e-9 off (docs/collision.md).
TEST_CASE("rel-tol 1e-8: the automatic choice keeps the default-tolerance accuracy (beta 0.01 .. 10)") {
  CollisionOptions o;
  o.rel_tol = 1e-8;
  CollisionSolver solver(o);
  for (const double beta : {0.01, 0.1, 1.0, 10.0}) {
    for (const EndCriterion c : kBoth) {
      const RefRow& ref = reference().at({beta, to_string(c)});
      const CollisionResult r = solver.solve(beta, c);
      INFO("beta = " << beta << ", " << to_string(c) << ": " << r.message);
      REQUIRE(r.ended);
      CHECK(r.solver.method == IntegrationMethod::rk_table);
      CHECK(std::fabs(r.restitution - ref.restitution) <= 1e-9);
      CHECK(std::fabs(r.duration / ref.duration - 1.0) <= 1e-9);
      CHECK(std::fabs(r.max_overlap / ref.max_overlap - 1.0) <= 1e-9);
      CHECK(std::fabs(r.peak_force / ref.peak_force - 1.0) <= 1e-9);
    }
  }
}

// The automatic choice over the whole range (docs/collision.md, "Numerics"): found by a finer
// scan (40 betas per decade, rel-tol 1e-13 .. 1e-4) when ERK was still used up to beta = 1e4:
// at loose tolerances it missed the force-bracket root, and a needless reset made it fail near
// u = 0 at beta = 0.01, rel-tol 1e-11 (then retried with BDF, less accurately).
TEST_CASE("automatic: every beta from 1e-6 to 1e10 ends at every rel-tol, without a retry") {
  for (const double rel_tol : {1e-4, 1e-6, 1e-8, 1e-11}) {
    CollisionOptions o;
    o.rel_tol = rel_tol;
    CollisionSolver solver(o);
    for (double lg = -6.0; lg <= 10.001; lg += 0.2) {
      for (const EndCriterion c : kBoth) {
        const double beta = std::pow(10.0, lg);
        const CollisionResult r = solver.solve(beta, c);
        INFO("rel_tol " << rel_tol << ", beta " << beta << ", " << to_string(c) << ": " << r.message);
        CHECK(r.ended);
        CHECK(r.message.empty());
      }
    }
  }
}

TEST_CASE("a beta whose collision leaves double precision is a reported failure, never ended with inf in it") {
  // beta = 1e300: the overlap end's creep lasts ~ beta (overflow), the force end's restitution
  // ~ beta^(-5/3) underflows (docs/collision.md). Found by the collision fuzz target (beta 6.6e234).
  CollisionSolver solver;
  for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
    const CollisionResult r = solver.solve(1e300, c);
    CHECK_FALSE(r.ended);
    CHECK(r.termination == Termination::solver_failure);
    CHECK(r.message.find("cannot be represented in double precision") != std::string::npos);
  }
  // Up to 1e50 both ends still end with finite values (the slow manifold, docs/collision.md).
  for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
    const CollisionResult r = solver.solve(1e50, c);
    CHECK(r.ended);
    CHECK(std::isfinite(r.duration));
  }
}

TEST_CASE("the maximum overlap is taken at tiny beta too (ERKStep can step over the turning root)") {
  // beta -> 0: the elastic collision, max overlap 1 and peak force 5/4 in the units of Eq. (6)
  // (docs/collision.md); the default tolerance gives them to ~1e-9.
  CollisionSolver solver;
  for (double beta : {1e-15, 1e-13, 1e-12, 1e-11}) {
    for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
      INFO("beta " << beta);
      const CollisionResult r = solver.solve(beta, c);
      REQUIRE(r.ended);
      CHECK(r.max_overlap == Approx(1.0).epsilon(1e-9));
      CHECK(r.peak_force == Approx(1.25).epsilon(1e-9));
    }
  }
}

// The rk_table stepper against exact solutions: y' = lambda y gives exp(lambda h) after one step
// (an order-8 method is exact to h^8, so halving h divides the local error by about 2^9; the
// embedded order-7 difference by about 2^8), and the cubic Hermite interpolant reproduces a cubic
// exactly. Guards the copy of SUNDIALS' table (rows, columns, b and d) into src/rk_table.cpp.
TEST_CASE("rk_table: the Fehlberg 13(7)8 table copied from SUNDIALS has its orders on y' = lambda y") {
  const detail::RkTable& t = detail::fehlberg_13_7_8();
  CHECK(t.stages == 13);
  CHECK(t.order == 8);
  CHECK(t.embedding_order == 7);
  const double lambda[4] = {1.0, -1.0, 0.5, -2.0};
  const auto f = [&](const double* y, double* d) {
    for (int n = 0; n < 4; ++n) d[n] = lambda[n] * y[n];
  };
  auto step = [&](double h, double* local, double* estimate) {
    const detail::RkState y{1.0, 1.0, 1.0, 1.0};
    detail::RkState k0{}, out{}, err{};
    f(y.data(), k0.data());
    detail::rk_table_step(t, f, y, k0, h, out, err);
    for (int n = 0; n < 4; ++n) {
      local[n] = std::fabs(out[n] - std::exp(lambda[n] * h));
      estimate[n] = std::fabs(err[n]);
    }
  };
  double l1[4], e1[4], l2[4], e2[4];
  step(0.4, l1, e1);
  step(0.2, l2, e2);
  for (int n = 0; n < 4; ++n) {
    INFO("lambda = " << lambda[n] << ": local error " << l1[n] << " -> " << l2[n] << ", estimate " << e1[n] << " -> "
                     << e2[n]);
    CHECK(l1[n] / l2[n] > std::pow(2.0, 8.5));
    CHECK(e1[n] / e2[n] > std::pow(2.0, 7.5));
    CHECK(e1[n] / e2[n] < std::pow(2.0, 8.5));
  }
  // y = (t^3, t^2, t, 1) on a step from t = 0.3 of length 0.7: the interpolant is exact.
  const double t0 = 0.3, h = 0.7;
  const detail::RkState y0{t0 * t0 * t0, t0 * t0, t0, 1.0}, f0{3 * t0 * t0, 2 * t0, 1.0, 0.0};
  const double t1 = t0 + h;
  const detail::RkState y1{t1 * t1 * t1, t1 * t1, t1, 1.0}, f1{3 * t1 * t1, 2 * t1, 1.0, 0.0};
  for (const double theta : {0.0, 0.25, 0.6, 1.0}) {
    const double tt = t0 + theta * h;
    const detail::RkState y = detail::hermite(y0, f0, y1, f1, h, theta);
    CHECK(y[0] == Approx(tt * tt * tt).epsilon(1e-14));
    CHECK(y[1] == Approx(tt * tt).epsilon(1e-14));
    CHECK(y[2] == Approx(tt).epsilon(1e-14));
    CHECK(y[3] == Approx(1.0).epsilon(1e-14));
  }
}
