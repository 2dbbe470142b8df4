// Golden tests of `grainscale collide` through the real binary.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

#include "cli_runner.hpp"
#include "temp_dir.hpp"

using Catch::Matchers::Contains;
using grainscale::test::run_cli;

namespace {
const std::string kSteel =
    "collide --youngs 20.6e10 --poisson 0.29 --density 7700 --damping 2e-5 --radius 0.1 --speed 1";
}

TEST_CASE("collide --json prints one document with both criteria and SI fields") {
  const auto r = run_cli(kSteel + " --criterion both --json");
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  REQUIRE(doc["results"].size() == 2);
  for (const auto& res : doc["results"]) {
    for (const char* key : {"criterion", "beta", "restitution", "duration_s", "max_overlap_m", "peak_force_n",
                            "dissipated_fraction", "ended", "termination"}) {
      CHECK(res.contains(key));
    }
    CHECK(res["dimensionless"].contains("duration"));
    CHECK(res["dimensionless"].contains("max_overlap"));
    CHECK(res["solver"].contains("steps"));
    CHECK(res["solver"].contains("rhs_evals"));
    CHECK(res["solver"]["rel_tol"].get<double>() == 1e-11);
    CHECK(res["ended"].get<bool>());
    // beta from Eq. 7 by hand: m_eff = (2/3) pi R^3 rho, kappa = (2/3) Y/(1-nu^2) sqrt(R/2).
    const double pi = std::acos(-1.0);
    const double m = 2.0 / 3.0 * pi * 1e-3 * 7700, kappa = 2.0 / 3.0 * 20.6e10 / (1 - 0.0841) * std::sqrt(0.05);
    const double beta = 1.5 * std::pow(1.25, 0.6) * 2e-5 * std::pow(kappa / m, 0.4);
    CHECK(res["beta"].get<double>() == Approx(beta).epsilon(1e-13));
  }
  CHECK(doc["results"][0]["criterion"] == "overlap");
  CHECK(doc["results"][1]["criterion"] == "force");
}

TEST_CASE("collide --beta: dimensionless mode, SI fields null, one criterion flat") {
  const auto r = run_cli("collide --beta 0 --criterion overlap --json");
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  CHECK(doc["criterion"] == "overlap");
  CHECK(doc["restitution"].get<double>() == 1.0);
  CHECK(doc["duration_s"].is_null());
  CHECK(doc["max_overlap_m"].is_null());
  // (4/5) B(2/5, 1/2)
  const double s_end = 0.8 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  CHECK(doc["dimensionless"]["duration"].get<double>() == Approx(s_end).epsilon(1e-9));
}

TEST_CASE("collide prints a readable table without --json") {
  const auto r = run_cli(kSteel);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("restitution") && Contains("duration [s]") && Contains("overlap") && Contains("force"));
}

TEST_CASE("collide --trajectory writes an SI CSV with units in the header") {
  const grainscale::test::TempDir dir;
  const std::string path = dir.file("trajectory.csv");
  const auto r = run_cli(kSteel + " --criterion force --trajectory " + path);
  REQUIRE(r.exit_code == 0);
  const std::string csv = grainscale::test::slurp(path);
  CHECK(csv.rfind("criterion,time_s,overlap_m,overlap_rate_m_s,force_n\n", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') > 20);
}

TEST_CASE("collide --wall: sphere on a flat wall") {
  const auto r = run_cli(kSteel + " --wall --criterion overlap --json");
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  CHECK(doc["contact"]["effective_radius_m"].get<double>() == 0.1);
}

TEST_CASE("bad input exits 2 and names the flag, the value and the allowed range") {
  struct Case {
    std::string args, must_contain;
  };
  const std::string base = "collide --youngs 2e11 --poisson 0.3 --density 7800 --damping 1e-5 --radius 0.01 --speed 1";
  const Case cases[] = {
      {"collide --youngs 2e11 --poisson 0.3 --density 7800 --damping 1e-5 --radius -0.01 --speed 1",
       "--radius = -0.01 m is out of range: must be a finite number > 0"},
      {"collide --youngs 2e11 --poisson 0.3 --density 7800 --damping 1e-5 --radius 0 --speed 1", "--radius = 0"},
      {"collide --youngs 2e11 --poisson 0.3 --density -1 --damping 1e-5 --radius 0.01 --speed 1", "--density = -1"},
      {"collide --youngs 0 --poisson 0.3 --density 7800 --damping 1e-5 --radius 0.01 --speed 1", "--youngs = 0"},
      {"collide --youngs 2e11 --poisson 0.3 --density 7800 --damping 1e-5 --radius 0.01 --speed 0", "--speed = 0"},
      {"collide --youngs 2e11 --poisson 0.5 --density 7800 --damping 1e-5 --radius 0.01 --speed 1",
       "--poisson = 0.5 is out of range: must lie in (-1, 0.5)"},
      {"collide --youngs 2e11 --poisson -1 --density 7800 --damping 1e-5 --radius 0.01 --speed 1", "--poisson = -1"},
      {"collide --youngs 2e11 --poisson 0.3 --density 7800 --damping -1e-5 --radius 0.01 --speed 1",
       "--damping = -1e-05 s is out of range: must be a finite number >= 0"},
      {"collide --youngs abc --poisson 0.3 --density 7800 --damping 1e-5 --radius 0.01 --speed 1", "abc"},
      {base + " --radius2 -1", "--radius2 = -1"},
      {base + " --poisson2 0.7", "--poisson2 = 0.7"},
      {base + " --rel-tol 1", "--rel-tol = 1 is out of range"},
      {base + " --criterion sideways", "--criterion"},
      {"collide --beta -2", "--beta = -2"},
      {"collide --beta nan", "--beta: 'nan' is not finite"},
      {"collide --radius 0.1 --speed 1", "--youngs is required"},
      {base + " --wall --radius2 0.1", "--radius2 cannot be combined with --wall"},
      {"collide --youngs 2e11 --poisson 0.3 --density 7800 --radius 0.01 --speed 1", "--damping is required"},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(c.args);
    INFO(c.args << "\nstderr: " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(c.must_contain));
  }
}

TEST_CASE("collide --json: an empty warnings list when the collision is inside the model") {
  const auto r = run_cli(kSteel + " --json");
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  REQUIRE(doc["warnings"].is_array());
  CHECK(doc["warnings"].empty());
  const auto beta = nlohmann::json::parse(run_cli("collide --beta 1 --criterion force --json").out);
  CHECK(beta["warnings"].is_array());
  CHECK(beta["warnings"].empty());
}

// The examples (docs/limits.md); the thresholds are computed in tests/test_limits.cpp.
TEST_CASE("collide warns about a 500 m/s steel impact: past the quasi-static limit") {
  // 500 m/s over sqrt(2.06e11 / 7700) = 5172 m/s is 0.097 > 0.01.
  const auto r =
      run_cli("collide --youngs 20.6e10 --poisson 0.29 --density 7700 --damping 0 --radius 0.01 --speed 500 --json");
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  REQUIRE(doc["warnings"].size() == 1);
  CHECK_THAT(doc["warnings"][0].get<std::string>(), Contains("sound speed") && Contains("quasi-static"));
  CHECK(doc["criterion"] == "force");  // one criterion (the default): its fields at the top level
  CHECK(doc["ended"].get<bool>());
}

TEST_CASE("collide warns when A is comparable to the collision duration, for either criterion") {
  const std::string sphere =
      "collide --youngs 20.6e10 --poisson 0.29 --density 7700 --damping 1e-3 --radius 0.01 --speed 1";
  for (const char* criterion : {"both", "overlap", "force"}) {
    INFO(criterion);
    const auto r = run_cli(sphere + " --criterion " + criterion + " --json");
    REQUIRE(r.exit_code == 0);
    const auto doc = nlohmann::json::parse(r.out);
    REQUIRE(doc["warnings"].size() == 1);
    CHECK_THAT(doc["warnings"][0].get<std::string>(), Contains("damping A = 0.001 s") && Contains("duration"));
  }
  const auto text = run_cli(sphere);
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, Contains("warning: damping A = 0.001 s"));
}

TEST_CASE("collide --yield-strength: the paper's steel at 2 m/s is past first yield below 3.78 GPa") {
  const std::string paper =
      "collide --youngs 20.6e10 --poisson 0.29 --density 7700 --damping 2e-5 --radius 0.1 --speed 2";
  const auto warnings = [&](const std::string& extra) {
    const auto r = run_cli(paper + extra + " --json");
    REQUIRE(r.exit_code == 0);
    return nlohmann::json::parse(r.out)["warnings"];
  };
  CHECK(warnings("").empty());
  const auto soft = warnings(" --yield-strength 1e9");
  REQUIRE(soft.size() == 1);
  CHECK_THAT(soft[0].get<std::string>(), Contains("first-yield speed 0.072 m/s"));
  // The issue expected 3 GPa to be safe; von Mises first yield (p0 = 1.60 Y, p0 = 6.05 GPa here)
  // needs Y > 3.78 GPa, so 3 GPa still warns (its "about 2 GPa" is the fully plastic p0 = 3 Y).
  CHECK(warnings(" --yield-strength 3e9").size() == 1);
  CHECK(warnings(" --yield-strength 5e9").empty());
  CHECK(warnings(" --yield-strength 5e9 --yield-strength2 1e9").size() == 1);  // the weaker body yields
  const auto bad = run_cli(paper + " --yield-strength 0");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Contains("--yield-strength = 0 Pa is out of range"));
}

TEST_CASE("an unknown verb is named, with the list of verbs (exit 2)") {
  const auto r = run_cli("frobnicate --json");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("unknown verb 'frobnicate'") && Contains("collide"));
  const auto none = run_cli("");
  CHECK(none.exit_code == 2);
  CHECK_THAT(none.err, Contains("subcommand is required"));
}

TEST_CASE("collide --material takes the yield strength from the database for the first-yield warning") {
  // AISI 52100 (yield 2.86e9 Pa, materials_db/yield_strength.csv), R = 10 cm: first yield near
  // 1 m/s (the closed form is checked in tests/test_plan_limits.cpp).
  const std::string base = "collide --material 'AISI 52100 chrome steel' --damping 0 --radius 0.1 --json --speed ";
  const auto fast = run_cli(base + "2");
  REQUIRE(fast.exit_code == 0);
  const auto f = nlohmann::json::parse(fast.out);
  REQUIRE(f["warnings"].size() == 1);
  CHECK_THAT(f["warnings"][0].get<std::string>(), Contains("first-yield speed"));
  const auto slow = run_cli(base + "0.5");
  REQUIRE(slow.exit_code == 0);
  CHECK(nlohmann::json::parse(slow.out)["warnings"].empty());
}

TEST_CASE("collide --beta 1e8 and 1e10: both ends end, exit 0, on the slow manifold for the overlap end") {
  for (const char* beta : {"1e8", "1e10"}) {
    const auto r = run_cli(std::string("collide --beta ") + beta + " --criterion both --json");
    INFO(beta << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    const auto doc = nlohmann::json::parse(r.out);
    for (const auto& one : doc["results"]) {
      CHECK(one["termination"] == "ended");
      CHECK(one["restitution"].get<double>() > 0.0);
    }
    CHECK(doc["results"][0]["solver"]["slow_manifold"] == true);
    // eps = V* beta^-5, V* = 10.0749642661478 (docs/collision.md)
    const double b = std::stod(beta);
    CHECK(doc["results"][0]["restitution"].get<double>() ==
          Approx(10.0749642661478 * std::pow(b, -5.0)).epsilon(1e-12));
  }
}

TEST_CASE("a step limit is a reported result (exit 0), not a failure") {
  // ERK held to stability-limited steps by the exponential approach to the turning point at
  // beta = 1e6 (docs/collision.md: the automatic choice uses Adams there).
  const auto r = run_cli("collide --beta 1e6 --criterion force --method erk --max-steps 2000 --json");
  CHECK(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  CHECK(doc["termination"] == "step_limit");
  CHECK_THAT(doc["message"].get<std::string>(), Contains("max_steps = 2000"));
}
