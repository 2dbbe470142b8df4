// Damping calibration: recovery of a known A from solver-made data, the uncertainty rule checked
// by coverage over many noise seeds, and the measurement CSV format.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

#include "grainscale/calibration.hpp"
#include "grainscale/error.hpp"
#include "grainscale/material_database.hpp"
#include "restitution_synthetic.hpp"

using namespace grainscale;
using grainscale::test::log_speeds;
using grainscale::test::measurements;
using grainscale::test::paper_steel;
using grainscale::test::solver_restitution;

namespace {

// Steel spheres R = 1 cm with A = 1e-6 s: eps = 0.944 .. 0.892 for g = 0.1 .. 3 m/s (force end), close to
// what bearing balls show. A = 2e-5 s (eps ~ 0.26 at 1 m/s) is covered as a strongly damped case.
constexpr double kTrueDamping = 1e-6;
constexpr double kNoise = 0.005;
const Body kSteelSphere = Body::sphere(paper_steel(), 0.01);

struct Synthetic {
  std::vector<double> speeds;
  std::vector<double> eps;
};

const Synthetic& steel_data(EndCriterion criterion, double damping = kTrueDamping) {
  static Synthetic cache[2][2];
  Synthetic& s = cache[criterion == EndCriterion::force][damping == kTrueDamping];
  if (s.speeds.empty()) {
    s.speeds = log_speeds(0.1, 3.0, 20);
    s.eps = solver_restitution(kSteelSphere, kSteelSphere, damping, s.speeds, criterion);
  }
  return s;
}

bool throws_with(const std::function<void()>& f, const std::vector<std::string>& fragments) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string what = e.what();
    for (const auto& frag : fragments) {
      if (what.find(frag) == std::string::npos) {
        UNSCOPED_INFO("message '" << what << "' lacks '" << frag << "'");
        return false;
      }
    }
    return true;
  }
  return false;
}

}  // namespace

TEST_CASE("fit_damping recovers A from noise-free solver data to 1e-6 relative") {
  for (EndCriterion criterion : {EndCriterion::force, EndCriterion::overlap}) {
    for (double damping : {kTrueDamping, 2e-5}) {
      const Synthetic& s = steel_data(criterion, damping);
      DampingFitOptions options;
      options.criterion = criterion;
      const DampingFitResult fit =
          fit_damping(kSteelSphere, kSteelSphere, measurements(s.speeds, s.eps, 0.0, 0, false), options);
      INFO(to_string(criterion) << " A = " << damping << ": relative error " << fit.damping_s / damping - 1.0 << ", "
                                << fit.evaluations << " evaluations");
      CHECK(fit.status == DampingFitStatus::converged);
      // The data carry the solver's error (1e-9 in eps), the model the master curve's (1e-10
      // relative): both move ln A by < 1e-7, so 1e-6 has a margin of 10.
      CHECK(std::abs(fit.damping_s / damping - 1.0) < 1e-6);
      CHECK(fit.restitution_source == "master_curve");
      CHECK(fit.dof == 19);
      CHECK(fit.chi2 < 1e-15);
      for (std::size_t i = 0; i < s.speeds.size(); ++i) CHECK(std::abs(fit.points[i].residual) < 1e-8);
    }
  }
}

TEST_CASE("fit_damping with the CVODE solver as the model agrees with the master curve") {
  const Synthetic& s = steel_data(EndCriterion::force);
  DampingFitOptions options;
  options.model.source = RestitutionModel::Source::solver;
  const auto data = measurements(s.speeds, s.eps, kNoise, 7, true);
  const DampingFitResult by_solver = fit_damping(kSteelSphere, kSteelSphere, data, options);
  const DampingFitResult by_table = fit_damping(kSteelSphere, kSteelSphere, data);
  CHECK(by_solver.restitution_source == "solver");
  // Both models are within 1e-10 of the reference, but the solver's error jumps with its step
  // choice, so its chi^2 is noisy at ~2 sum|r_i|/sigma_i^2 x 1e-12 ~ 1e-8; on a parabola of
  // curvature sum J_i^2 ~ 6e3 that places the minimum to sqrt(1e-8 / 6e3) ~ 1e-6 in ln A
  // (measured 1.5e-7), still 1e5 times below the statistical uncertainty.
  INFO("A by solver " << by_solver.damping_s << ", by master curve " << by_table.damping_s);
  CHECK(std::abs(by_solver.damping_s / by_table.damping_s - 1.0) < 1e-6);
  CHECK(std::abs(by_solver.log_damping_uncertainty / by_table.log_damping_uncertainty - 1.0) < 1e-4);
}

TEST_CASE("fit_damping: noisy data (sigma = 0.005, seed 1) recover A within 2 reported sigma") {
  const Synthetic& s = steel_data(EndCriterion::force);
  for (bool weighted : {true, false}) {
    const DampingFitResult fit =
        fit_damping(kSteelSphere, kSteelSphere, measurements(s.speeds, s.eps, kNoise, 1, weighted));
    INFO((weighted ? "weighted" : "unweighted")
         << ": A = " << fit.damping_s << " +- " << fit.damping_uncertainty_s << ", chi2/dof = " << fit.reduced_chi2);
    CHECK(fit.status == DampingFitStatus::converged);
    CHECK(fit.weighted == weighted);
    CHECK(std::abs(fit.damping_s - kTrueDamping) < 2.0 * fit.damping_uncertainty_s);
    // Expected size: sigma(ln A) ~ 0.005 / (|d eps/d ln A| ~ 0.09) / sqrt(20) ~ 0.012.
    CHECK(fit.log_damping_uncertainty > 0.005);
    CHECK(fit.log_damping_uncertainty < 0.03);
    REQUIRE(fit.points.size() == 20);
    for (const auto& p : fit.points) {
      CHECK(p.residual == Approx(p.measurement.restitution - p.fitted_restitution).margin(1e-15));
      CHECK(p.beta > 0.0);
      CHECK(p.duration_s > 0.0);
    }
  }
}

TEST_CASE("fit_damping: the reported sigma matches the scatter over 400 noise seeds (coverage)") {
  // With a correct sigma, |A - A_true| < k sigma in 68.3 % (k = 1) and 95.4 % (k = 2) of fits.
  // Over n = 400 seeds the binomial standard error is 2.3 % and 1.0 %; the bands below are
  // about 4 standard errors wide either way. The spread of ln A across seeds must also match the
  // mean reported sigma(ln A) to 15 % (its own sampling error is 3.5 %).
  const Synthetic& s = steel_data(EndCriterion::force);
  for (bool weighted : {true, false}) {
    const int n = 400;
    int within1 = 0, within2 = 0;
    std::vector<double> logs;
    double mean_sigma = 0.0;
    for (int seed = 1; seed <= n; ++seed) {
      const DampingFitResult fit =
          fit_damping(kSteelSphere, kSteelSphere, measurements(s.speeds, s.eps, kNoise, 1000 + seed, weighted));
      REQUIRE(fit.status == DampingFitStatus::converged);
      const double z = std::abs(std::log(fit.damping_s / kTrueDamping)) / fit.log_damping_uncertainty;
      within1 += z < 1.0;
      within2 += z < 2.0;
      logs.push_back(std::log(fit.damping_s));
      mean_sigma += fit.log_damping_uncertainty / n;
    }
    const double mean = std::accumulate(logs.begin(), logs.end(), 0.0) / n;
    double var = 0.0;
    for (double l : logs) var += (l - mean) * (l - mean) / (n - 1);
    const double f1 = within1 / double(n), f2 = within2 / double(n);
    INFO((weighted ? "weighted" : "unweighted")
         << ": within 1 sigma " << f1 << ", within 2 sigma " << f2 << ", scatter of ln A " << std::sqrt(var)
         << ", mean sigma " << mean_sigma << ", bias of ln A " << mean - std::log(kTrueDamping));
    CHECK(f1 > 0.59);
    CHECK(f1 < 0.78);
    CHECK(f2 > 0.91);
    CHECK(std::sqrt(var) / mean_sigma > 0.85);
    CHECK(std::sqrt(var) / mean_sigma < 1.15);
    CHECK(std::abs(mean - std::log(kTrueDamping)) < 4.0 * mean_sigma / std::sqrt(double(n)));
  }
}

TEST_CASE("fit_damping recovers A for a sphere on a wall and for unequal spheres") {
  for (const Body& partner : {Body::wall(paper_steel()), Body::sphere(paper_steel(), 0.003)}) {
    const auto speeds = log_speeds(0.1, 3.0, 10);
    const auto eps = solver_restitution(kSteelSphere, partner, kTrueDamping, speeds, EndCriterion::force);
    const DampingFitResult fit = fit_damping(kSteelSphere, partner, measurements(speeds, eps, 0.0, 0, false));
    CHECK(std::abs(fit.damping_s / kTrueDamping - 1.0) < 1e-6);
  }
}

TEST_CASE("fit_damping: elastic data end at the lower bound, and the status says so") {
  std::vector<RestitutionMeasurement> data = {{0.5, 1.0, std::nullopt, "a"}, {1.0, 1.0, std::nullopt, "b"}};
  const DampingFitResult fit = fit_damping(kSteelSphere, kSteelSphere, data);
  CHECK(fit.status == DampingFitStatus::at_lower_bound);
  CHECK(fit.damping_s == Approx(fit.min_damping_s).epsilon(1e-6));
  CHECK(fit.message.find("lower bound") != std::string::npos);
  CHECK_FALSE(fit.warnings.empty());
}

TEST_CASE("fit_damping: explicit bounds are honoured and a bound below the optimum is reported") {
  const Synthetic& s = steel_data(EndCriterion::force);
  DampingFitOptions options;
  options.min_damping_s = 1e-9;
  options.max_damping_s = 5e-7;
  const DampingFitResult fit =
      fit_damping(kSteelSphere, kSteelSphere, measurements(s.speeds, s.eps, 0.0, 0, false), options);
  CHECK(fit.status == DampingFitStatus::at_upper_bound);
  CHECK(fit.damping_s == Approx(5e-7).epsilon(1e-6));
}

TEST_CASE("fit_damping rejects bad input naming the field") {
  std::vector<RestitutionMeasurement> one = {{1.0, 0.9, std::nullopt, "x.csv row 1 (line 2)"}};
  CHECK(throws_with([&] { fit_damping(kSteelSphere, kSteelSphere, one); }, {"1 given", "at least 2"}));
  std::vector<RestitutionMeasurement> mixed = {{1.0, 0.9, 0.01, "r1"}, {2.0, 0.9, std::nullopt, "r2"}};
  CHECK(throws_with([&] { fit_damping(kSteelSphere, kSteelSphere, mixed); }, {"uncertainty", "every measurement"}));
  std::vector<RestitutionMeasurement> bad = {{1.0, 0.9, std::nullopt, "r1"}, {2.0, 1.5, std::nullopt, "r2"}};
  CHECK(throws_with([&] { fit_damping(kSteelSphere, kSteelSphere, bad); }, {"r2", "restitution = 1.5", "(0, 1]"}));
  DampingFitOptions options;
  options.min_damping_s = 2e-6;
  options.max_damping_s = 1e-6;
  std::vector<RestitutionMeasurement> good = {{1.0, 0.9, std::nullopt, "r1"}, {2.0, 0.9, std::nullopt, "r2"}};
  CHECK(throws_with([&] { fit_damping(kSteelSphere, kSteelSphere, good, options); }, {"min_damping_s = 2e-06"}));
  options = {};
  options.log_damping_tol = 0.0;
  CHECK(throws_with([&] { fit_damping(kSteelSphere, kSteelSphere, good, options); }, {"log_damping_tol = 0"}));
}

// ---- CSV ----------------------------------------------------------------------------------------

TEST_CASE("restitution CSV: header in any order, comments, blank lines, CRLF, BOM, quotes") {
  const std::string text =
      "\xEF\xBB\xBF# drop tests, 2024\r\n"
      "\r\n"
      " Restitution ,\"impact_speed_m_s\",uncertainty\r\n"
      "0.9,0.5,0.01\r\n"
      "   # a comment inside the data\r\n"
      "\r\n"
      "\"0.85\", 1.5 ,0.02\r\n";
  const auto rows = parse_restitution_csv(text, "t.csv");
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].impact_speed_m_s == 0.5);
  CHECK(rows[0].restitution == 0.9);
  CHECK(rows[0].uncertainty == 0.01);
  CHECK(rows[1].impact_speed_m_s == 1.5);
  CHECK(rows[1].restitution == 0.85);
  CHECK(rows[1].label == "t.csv row 2 (line 7)");
  const auto no_sigma = parse_restitution_csv("impact_speed_m_s,restitution\n1,1\n2,0.5", "u.csv");
  REQUIRE(no_sigma.size() == 2);
  CHECK_FALSE(no_sigma[1].uncertainty);
}

TEST_CASE("restitution CSV: every bad value is rejected naming row, line, column and value") {
  auto rejects = [](const std::string& body, const std::vector<std::string>& fragments,
                    const std::string& header = "impact_speed_m_s,restitution,uncertainty\n") {
    return throws_with([&] { parse_restitution_csv(header + body, "d.csv"); }, fragments);
  };
  CHECK(rejects("1,0.9,0.01\n2,1.2,0.01\n", {"d.csv row 2 (line 3)", "restitution = 1.2", "(0, 1]"}));
  CHECK(rejects("1,0,0.01\n", {"row 1 (line 2)", "restitution = 0 ", "(0, 1]"}));
  CHECK(rejects("1,-0.5,0.01\n", {"restitution = -0.5"}));
  CHECK(rejects("0,0.9,0.01\n", {"row 1", "impact_speed_m_s = 0 ", "> 0"}));
  CHECK(rejects("-2,0.9,0.01\n", {"impact_speed_m_s = -2"}));
  CHECK(rejects("1,nan,0.01\n", {"restitution = 'nan'", "not finite"}));
  CHECK(rejects("inf,0.9,0.01\n", {"impact_speed_m_s = 'inf'", "not finite"}));
  CHECK(rejects("1e999,0.9,0.01\n", {"impact_speed_m_s = '1e999'", "not finite"}));
  CHECK(rejects("1,0.9,-0.01\n", {"uncertainty = -0.01", "> 0"}));
  CHECK(rejects("1,0.9,0\n", {"uncertainty = 0 ", "> 0"}));
  CHECK(rejects("1,0.9,\n", {"row 1", "uncertainty is empty"}));
  CHECK(rejects("1,0.9x,0.01\n", {"restitution = '0.9x'", "not a number"}));
  CHECK(rejects("1,0.9\n", {"row 1 (line 2)", "2 fields", "header has 3"}));
  CHECK(rejects("1,0.9,0.1,7\n", {"4 fields"}));
  CHECK(rejects("1,\"0.9,0.1\n", {"line 2", "never closed"}));
  CHECK(rejects("1,0.9\n", {"missing column 'restitution'"}, "impact_speed_m_s,uncertainty\n"));
  CHECK(rejects("1,0.9\n", {"unknown column 'speed'", "allowed: impact_speed_m_s"}, "speed,restitution\n"));
  CHECK(rejects("1,0.9\n", {"unknown column 'uncertanty'"}, "impact_speed_m_s,restitution,uncertanty\n"));
  CHECK(rejects("1,0.9\n", {"column 'restitution' appears twice"}, "restitution,restitution\n"));
  CHECK(rejects("1,0.9\n", {"a number", "needs a header"}, "0.5,0.8\n"));
  CHECK(throws_with([] { parse_restitution_csv("# only a comment\n\n", "e.csv"); }, {"e.csv", "no header"}));
  CHECK(parse_restitution_csv("impact_speed_m_s,restitution\n# nothing yet\n", "h.csv").empty());
}

TEST_CASE("read_restitution_csv names a missing file") {
  CHECK(throws_with([] { read_restitution_csv("/nonexistent/drops.csv"); }, {"/nonexistent/drops.csv"}));
}

// ---- Damping fits of database materials (fit_material_damping, materials_db/damping_fits.csv) ----

namespace {

Material steel_row() {
  const MaterialDatabase db;
  return *db.find("steel");
}

RestitutionRecord record(double speed, double e, std::optional<double> sigma = std::nullopt) {
  RestitutionRecord r;
  r.material = "steel";
  r.counterpart_kind = "same";
  r.impact_speed_m_s = speed;
  r.radius_m = 0.01;
  r.restitution = e;
  r.restitution_uncertainty = sigma;
  r.source = "synthetic (CollisionSolver at A = 1e-6 s)";
  r.provenance = "[D]";
  return r;
}

std::optional<Material> no_wall(const std::string&) { return std::nullopt; }

}  // namespace

TEST_CASE("fit_material_damping recovers A from equal-sphere records made by the solver") {
  // Records from CollisionSolver (an independent path from the master curve the fit uses).
  const Material steel = steel_row();
  const Body b = Body::sphere(steel.to_elastic(), 0.01);
  const std::vector<double> g = test::log_speeds(0.1, 3.0, 5);
  const std::vector<double> e = test::solver_restitution(b, b, 1e-6, g, EndCriterion::force);
  std::vector<RestitutionRecord> records;
  for (std::size_t i = 0; i < g.size(); ++i) records.push_back(record(g[i], e[i], 0.005));
  records.push_back(record(1.0, 0.9));  // no radius: not fittable, ignored
  records.back().radius_m.reset();
  const auto fit = fit_material_damping(steel, records, no_wall);
  REQUIRE(fit);
  CHECK(fit->measurements == 5);
  CHECK(fit->fit.damping_s == Approx(1e-6).epsilon(1e-6));  // the solver's 1e-9 error, amplified by d ln A / d e
  CHECK(fit->flag.empty());
  CHECK(fit->source.find("fit of 5 restitution measurements") != std::string::npos);
}

TEST_CASE("one record gives A exactly, its uncertainty propagated from the record's sigma") {
  const Material steel = steel_row();
  const Body b = Body::sphere(steel.to_elastic(), 0.01);
  const double e = test::solver_restitution(b, b, 1e-6, {1.0}, EndCriterion::force).front();
  const auto fit = fit_material_damping(steel, {record(1.0, e)}, no_wall);
  REQUIRE(fit);
  CHECK(fit->flag == "single_point");
  CHECK(fit->fit.damping_s == Approx(1e-6).epsilon(1e-6));
  // sigma(ln A) = sigma_e / |d e / d ln A| with the default sigma_e = 0.02; the derivative by a
  // central difference through the solver (independent of the fit's Jacobian).
  const double h = 1e-3;
  const double up = test::solver_restitution(b, b, 1e-6 * std::exp(h), {1.0}, EndCriterion::force).front();
  const double down = test::solver_restitution(b, b, 1e-6 * std::exp(-h), {1.0}, EndCriterion::force).front();
  const double slope = std::abs(up - down) / (2 * h);
  CHECK(fit->fit.damping_uncertainty_s / fit->fit.damping_s == Approx(kDefaultRestitutionSigma / slope).epsilon(1e-3));
}

TEST_CASE("records that break the viscoelastic law are flagged inconsistent") {
  // e = 0.9 (g / 0.1 m/s)^(-1/4), a plastic-like fall (Johnson 1985: e ~ g^(-1/4) past yield)
  // from 0.9 to 0.28 over two decades; viscoelastic 1 - e grows only like g^(1/5).
  std::vector<RestitutionRecord> records;
  for (double g : test::log_speeds(0.1, 10.0, 6)) records.push_back(record(g, 0.9 * std::pow(g / 0.1, -0.25), 0.005));
  const auto fit = fit_material_damping(steel_row(), records, no_wall);
  REQUIRE(fit);
  CHECK(fit->fit.reduced_chi2 > kInconsistentReducedChi2);
  CHECK(fit->flag == "inconsistent");
}

TEST_CASE("the shipped damping constants are the fits of the shipped measurements") {
  // materials_db/damping_fits.csv must be what tools/fit_shipped_damping.cpp writes today: every
  // material with fittable records has its fitted A, no other shipped row has an A.
  const MaterialDatabase db;
  auto find = [&](const std::string& name) { return db.find(name); };
  int fitted = 0;
  for (const Material& m : db.all()) {
    if (m.origin != MaterialOrigin::shipped || !m.poisson_ratio) continue;
    const auto fit = fit_material_damping(m, db.restitution_measurements(m.name), find);
    INFO(m.name);
    if (fit) {
      ++fitted;
      REQUIRE(m.damping_s);
      CHECK(*m.damping_s == Approx(fit->fit.damping_s).epsilon(1e-9));
      CHECK(m.damping_flag == fit->flag);
    } else {
      CHECK(!m.damping_s);
    }
  }
  // Today no shipped measurement gives both speed and radius (materials_db/README.md).
  INFO("fitted shipped materials: " << fitted);
  SUCCEED();
}

TEST_CASE("a restitution CSV holds at most kMaxRestitutionRows measurements") {
  std::string text = "impact_speed_m_s,restitution\n";
  for (std::size_t i = 0; i < kMaxRestitutionRows; ++i) text += "1,0.9\n";
  CHECK(parse_restitution_csv(text, "big.csv").size() == kMaxRestitutionRows);
  text += "1,0.9\n";
  CHECK_THROWS_WITH(parse_restitution_csv(text, "big.csv"),
                    Catch::Contains("big.csv: more than 100000 measurements (row 100001"));
}
