#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "collision_reference.hpp"
#include "grainscale/error.hpp"
#include "grainscale/master_curve.hpp"
#include "master_curve_layout.hpp"

using namespace grainscale;
using grainscale::detail::master_curve_layout::table_pieces;

namespace {

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

struct Worst {
  double restitution = 0, dissipated = 0, duration = 0, overlap = 0;
  double beta_restitution = 0, beta_duration = 0;
};

// Off-node points of one piece: the Chebyshev extrema cos(j pi / n), where the interpolation
// error of a resolved function peaks, lie strictly between the nodes cos((k + 1/2) pi / n); j = 0
// and j = n are the piece ends. A subset keeps the test to a few seconds.
std::vector<double> probe_points(bool sqrt_beta, double lo, double hi) {
  using grainscale::detail::master_curve_layout::kNodes;
  std::vector<double> betas;
  for (int j : {0, 1, 3, 6, 9, 12, 15, 18, 21, kNodes - 1, kNodes}) {
    const double y = 0.5 * (lo + hi) + 0.5 * (hi - lo) * std::cos(M_PI * j / kNodes);
    betas.push_back(sqrt_beta ? y * y : std::exp(y));
  }
  return betas;
}

Worst check_criterion(EndCriterion c) {
  Worst w;
  for (const auto& piece : table_pieces(c)) {
    for (double beta : probe_points(piece.in_sqrt_beta, piece.lo, piece.hi)) {
      beta = std::min(beta, master_curve_beta_max());
      const auto ref = detail::reference_collision(beta, c);
      REQUIRE(ref.ended);
      const MasterCurvePoint m = master_curve(beta, c);
      const double e_eps = rel(m.restitution, ref.restitution);
      const double e_dur = rel(m.duration, ref.duration);
      if (e_eps > w.restitution) {
        w.restitution = e_eps;
        w.beta_restitution = beta;
      }
      if (e_dur > w.duration) {
        w.duration = e_dur;
        w.beta_duration = beta;
      }
      w.overlap = std::max(w.overlap, rel(m.max_overlap, ref.max_overlap));
      if (beta > 0) w.dissipated = std::max(w.dissipated, rel(m.dissipated_fraction, ref.dissipated_fraction));
      // The fast path is the same interpolant, summed by Clenshaw instead of doubling formulas.
      REQUIRE(rel(master_curve_restitution(beta, c), m.restitution) < 1e-13);
    }
  }
  std::printf(
      "master curve %s: max relative error restitution %.2e (beta %.4g), dissipated fraction %.2e, "
      "duration %.2e (beta %.4g), max overlap %.2e\n",
      to_string(c), w.restitution, w.beta_restitution, w.dissipated, w.duration, w.beta_duration, w.overlap);
  return w;
}

}  // namespace

TEST_CASE("master curve meets its bound between the nodes, overlap end") {
  // Bound 1e-10 (the header's proven bound); the direct solves are good to ~1e-12.
  const Worst w = check_criterion(EndCriterion::overlap);
  CHECK(w.restitution < kMasterCurveRelativeErrorBound);
  CHECK(w.dissipated < kMasterCurveRelativeErrorBound);
  CHECK(w.duration < kMasterCurveRelativeErrorBound);
  CHECK(w.overlap < kMasterCurveRelativeErrorBound);
}

TEST_CASE("master curve meets its bound between the nodes, force end") {
  const Worst w = check_criterion(EndCriterion::force);
  CHECK(w.restitution < kMasterCurveRelativeErrorBound);
  CHECK(w.dissipated < kMasterCurveRelativeErrorBound);
  CHECK(w.duration < kMasterCurveRelativeErrorBound);
  CHECK(w.overlap < kMasterCurveRelativeErrorBound);
}

TEST_CASE("master curve agrees with the independent CollisionSolver") {
  // A second formulation (src/collision.cpp) checks the node values themselves. Its force-end
  // time is ill-conditioned at large beta (force bracket formed by cancellation), hence 1e-9.
  CollisionOptions o;
  o.rel_tol = 2e-14;
  o.abs_tol = 1e-30;
  o.method = IntegrationMethod::bdf;
  o.max_steps = 10'000'000;
  CollisionSolver solver(o);
  for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
    for (double beta : {0.003, 0.07, 0.6, 2.2, 7.7, 45.0, 333.0}) {
      const CollisionResult r = solver.solve(beta, c);
      REQUIRE(r.ended);
      const MasterCurvePoint m = master_curve(beta, c);
      CHECK(rel(m.restitution, r.restitution) < 1e-10);
      CHECK(rel(m.duration, r.duration) < (c == EndCriterion::force ? 1e-9 : 1e-10));
    }
  }
}

TEST_CASE("master curve agrees with the independent high-precision table") {
  // tests/data/collision_reference.csv: an independent high-precision computation (30 digits),
  // committed with the tests. It is the strongest check of the node values, so a missing or
  // unreadable file is a failure, not a skip.
  const std::string path = std::string(GRAINSCALE_TEST_DATA_DIR) + "/collision_reference.csv";
  std::ifstream in(path);
  INFO("reference table " << path);
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);
  int rows = 0;
  double worst_eps = 0, worst_diss = 0, worst_dur = 0, worst_overlap = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f[6];
    for (auto& x : f) std::getline(ss, x, ',');
    const double beta = std::stod(f[0]);
    const EndCriterion c = f[1] == "force" ? EndCriterion::force : EndCriterion::overlap;
    if (!master_curve_covers(beta)) continue;
    const MasterCurvePoint m = master_curve(beta, c);
    worst_eps = std::max(worst_eps, rel(m.restitution, std::stod(f[2])));
    if (beta > 0) worst_diss = std::max(worst_diss, rel(m.dissipated_fraction, std::stod(f[3])));
    worst_dur = std::max(worst_dur, rel(m.duration, std::stod(f[4])));
    worst_overlap = std::max(worst_overlap, rel(m.max_overlap, std::stod(f[5])));
    ++rows;
  }
  std::printf(
      "master curve vs high-precision table (%d rows): max relative error restitution %.2e, dissipated "
      "fraction %.2e, duration %.2e, max overlap %.2e\n",
      rows, worst_eps, worst_diss, worst_dur, worst_overlap);
  CHECK(rows > 10);
  CHECK(worst_eps < kMasterCurveRelativeErrorBound);
  CHECK(worst_diss < kMasterCurveRelativeErrorBound);
  CHECK(worst_dur < kMasterCurveRelativeErrorBound);
  CHECK(worst_overlap < kMasterCurveRelativeErrorBound);
}

TEST_CASE("master curve exact anchors") {
  // beta = 0: eps = 1, s_end = (4/5) B(2/5, 1/2), x_max = 1 (docs/model.md §2.6).
  const double s_elastic = 0.8 * std::beta(0.4, 0.5);
  for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
    const MasterCurvePoint m = master_curve(0.0, c);
    CHECK(m.restitution == 1.0);
    CHECK(m.dissipated_fraction == 0.0);
    CHECK(rel(m.duration, s_elastic) < 1e-11);
    CHECK(std::fabs(m.max_overlap - 1.0) < 1e-11);
    // Small damping: 1 - eps = (4/5) B(3/5, 3/2) beta + O(beta^2), kept in relative terms.
    const double beta = 1e-9;
    const MasterCurvePoint s = master_curve(beta, c);
    CHECK(rel((1.0 - s.restitution) / beta, 0.8 * std::beta(0.6, 1.5)) < 1e-6);
    CHECK(rel(s.dissipated_fraction / beta, 2 * 0.8 * std::beta(0.6, 1.5)) < 1e-6);
  }
}

TEST_CASE("overlap restitution beyond the table follows C beta^-5") {
  // Checked against a direct solve: the law holds to the table's bound.
  for (double beta : {2e4, 1e5}) {
    const auto ref = detail::reference_collision(beta, EndCriterion::overlap);
    REQUIRE(ref.ended);
    CHECK(rel(master_curve_restitution(beta, EndCriterion::overlap), ref.restitution) < 1e-10);
  }
  CHECK_THROWS_AS(master_curve_restitution(2e4, EndCriterion::force), InputError);
  CHECK_THROWS_AS(master_curve(2e4, EndCriterion::overlap), InputError);
  CHECK_THROWS_AS(master_curve(-1.0, EndCriterion::overlap), InputError);
  CHECK_THROWS_AS(master_curve(std::nan(""), EndCriterion::overlap), InputError);
}

TEST_CASE("RestitutionModel picks the table or the solver") {
  using Source = RestitutionModel::Source;
  CollisionEvaluator automatic;  // required accuracy 1e-6
  CHECK(automatic.evaluate(3.0, EndCriterion::overlap).source == Source::master_curve);
  const CollisionEstimate beyond = automatic.evaluate(2e4, EndCriterion::force);
  CHECK(beyond.source == Source::solver);
  CHECK(beyond.ended);

  CollisionEvaluator solver(RestitutionModel{Source::solver, 1e-8});
  const CollisionEstimate e = solver.evaluate(0.5, EndCriterion::overlap);
  CHECK(e.source == Source::solver);
  CHECK(e.rel_tol == CollisionEvaluator::solver_rel_tol(1e-8));
  CHECK(rel(e.values.restitution, master_curve(0.5, EndCriterion::overlap).restitution) < 1e-8);

  CollisionEvaluator table_only(RestitutionModel{Source::master_curve, 1e-6});
  CHECK_THROWS_AS(table_only.evaluate(2e4, EndCriterion::overlap), InputError);
  CHECK_THROWS_AS(CollisionEvaluator(RestitutionModel{Source::automatic, 1e-12}), InputError);
}
