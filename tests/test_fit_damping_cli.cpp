// Golden tests of `grainscale fit-damping`: the real binary on solver-made data files, its JSON,
// its exit-2 messages, and --save into a scratch user database (the user's own databases are kept
// out of reach: GRAINSCALE_DB unset, XDG_DATA_HOME inside the scratch directory).
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "restitution_synthetic.hpp"
#include "cli_runner.hpp"
#include "temp_dir.hpp"

using grainscale::EndCriterion;
using grainscale::test::TempDir;
using nlohmann::json;

namespace {

using Run = grainscale::test::CliRun;
using grainscale::test::slurp;
std::string q(const std::string& s) { return grainscale::test::shell_quote(s); }

Run run(const TempDir& dir, const std::string& args) { return grainscale::test::run_cli_in(dir, args); }

constexpr double kTrueDamping = 1e-6;
const char* kSteelFlags = " --youngs 2.06e11 --poisson 0.29 --density 7700 --radius 0.01";

// 20 points, 0.1 .. 3 m/s, steel spheres R = 1 cm, force criterion, made by CollisionSolver.
std::string steel_csv(double noise, std::uint64_t seed, bool with_uncertainty) {
  using namespace grainscale;
  const Body sphere = Body::sphere(test::paper_steel(), 0.01);
  const auto speeds = test::log_speeds(0.1, 3.0, 20);
  static const auto eps = test::solver_restitution(sphere, sphere, kTrueDamping, speeds, EndCriterion::force);
  return test::restitution_csv(test::measurements(speeds, eps, noise, seed, with_uncertainty));
}

bool mentions(const Run& r, const std::vector<std::string>& fragments) {
  for (const auto& f : fragments) {
    if (r.err.find(f) == std::string::npos) {
      UNSCOPED_INFO("stderr '" << r.err << "' lacks '" << f << "'");
      return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("fit-damping --json recovers A from noise-free data to 1e-6 and lists every point") {
  TempDir dir;
  const std::string data = dir.write("clean.csv", steel_csv(0.0, 0, false));
  const Run r = run(dir, "fit-damping --data clean.csv" + std::string(kSteelFlags) + " --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json doc = json::parse(r.out);
  CHECK(std::abs(doc.at("damping_s").get<double>() / kTrueDamping - 1.0) < 1e-6);
  CHECK(doc.at("criterion") == "force");
  CHECK(doc.at("status") == "converged");
  CHECK(doc.at("dof") == 19);
  CHECK(doc.at("weighted") == false);
  CHECK(doc.at("restitution_source") == "master_curve");
  REQUIRE(doc.at("points").size() == 20);
  for (const auto& p : doc.at("points")) {
    for (const char* key : {"impact_speed_m_s", "restitution", "fitted_restitution", "residual", "beta"}) {
      CHECK(p.at(key).is_number());
    }
    CHECK(std::abs(p.at("residual").get<double>()) < 1e-8);
  }
  CHECK(doc.at("saved").is_null());
}

TEST_CASE("fit-damping: noisy data (sigma 0.005, seed 1) give A within 2 sigma, and --material steel the same") {
  TempDir dir;
  dir.write("noisy.csv", steel_csv(0.005, 1, true));
  const Run by_flags = run(dir, "fit-damping --data noisy.csv" + std::string(kSteelFlags) + " --json");
  const Run by_name = run(dir, "fit-damping --data noisy.csv --material steel --radius 0.01 --json");
  REQUIRE(by_flags.exit_code == 0);
  REQUIRE(by_name.exit_code == 0);
  const json a = json::parse(by_flags.out), b = json::parse(by_name.out);
  const double damping = a.at("damping_s"), sigma = a.at("damping_uncertainty_s");
  INFO("A = " << damping << " +- " << sigma);
  CHECK(std::abs(damping - kTrueDamping) < 2.0 * sigma);
  CHECK(a.at("weighted") == true);
  CHECK(b.at("damping_s").get<double>() == damping);
  CHECK(b.at("material") == "steel");
  const Run table = run(dir, "fit-damping --data noisy.csv --material steel --radius 0.01 --criterion overlap");
  REQUIRE(table.exit_code == 0);
  CHECK(table.out.find("Damping fit (overlap criterion, 20 points") != std::string::npos);
  CHECK(table.out.find("  A = ") != std::string::npos);
  CHECK(table.out.find("residual") != std::string::npos);
}

TEST_CASE("fit-damping rejects bad data files with exit 2, naming row, column and value") {
  TempDir dir;
  struct Case {
    const char* file;
    std::string text;
    std::vector<std::string> fragments;
  };
  const std::string header = "impact_speed_m_s,restitution,uncertainty\n";
  const std::vector<Case> cases = {
      {"high.csv", header + "1,0.9,0.01\n2,1.2,0.01\n", {"high.csv row 2 (line 3)", "restitution = 1.2", "(0, 1]"}},
      {"zero.csv", header + "1,0,0.01\n2,0.9,0.01\n", {"row 1 (line 2)", "restitution = 0 ", "(0, 1]"}},
      {"speed.csv", header + "1,0.9,0.01\n-2,0.9,0.01\n", {"row 2", "impact_speed_m_s = -2", "> 0"}},
      {"nan.csv", header + "1,nan,0.01\n2,0.9,0.01\n", {"row 1", "restitution = 'nan'", "not finite"}},
      {"inf.csv", header + "inf,0.9,0.01\n2,0.9,0.01\n", {"impact_speed_m_s = 'inf'", "not finite"}},
      {"sigma.csv", header + "1,0.9,-0.01\n2,0.9,0.01\n", {"row 1", "uncertainty = -0.01", "> 0"}},
      {"fields.csv", header + "1,0.9\n2,0.9,0.01\n", {"row 1 (line 2)", "2 fields", "header has 3"}},
      {"quote.csv", header + "1,\"0.9,0.01\n", {"line 2", "never closed"}},
      {"text.csv", header + "1,high,0.01\n2,0.9,0.01\n", {"restitution = 'high'", "not a number"}},
      {"column.csv", "impact_speed_m_s,uncertainty\n1,0.01\n2,0.01\n", {"missing column 'restitution'"}},
      {"typo.csv", "impact_speed_m_s,restitution,sigma\n1,0.9,0.01\n", {"unknown column 'sigma'"}},
      {"noheader.csv", "1,0.9\n2,0.8\n", {"needs a header"}},
      {"one.csv", header + "# one drop only\n1,0.9,0.01\n", {"one.csv", "1 data row", "at least 2"}},
      {"empty.csv", "", {"empty.csv", "no header"}},
  };
  for (const Case& c : cases) {
    dir.write(c.file, c.text);
    const Run r = run(dir, std::string("fit-damping --data ") + c.file + kSteelFlags);
    INFO(c.file << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(mentions(r, c.fragments));
    CHECK(r.out.empty());
  }
  const Run missing = run(dir, std::string("fit-damping --data nowhere.csv") + kSteelFlags);
  CHECK(missing.exit_code == 2);
  CHECK(mentions(missing, {"nowhere.csv"}));
}

TEST_CASE("fit-damping rejects bad flags with exit 2, naming flag, value and range") {
  TempDir dir;
  dir.write("d.csv", steel_csv(0.0, 0, false));
  struct Case {
    std::string args;
    std::vector<std::string> fragments;
  };
  const std::string m = " --youngs 2.06e11 --poisson 0.29 --density 7700";
  const std::vector<Case> cases = {
      {m + " --radius -1", {"--radius = -1 m", "> 0"}},
      {m + " --radius 0.01 --radius2 0", {"--radius2 = 0 m", "> 0"}},
      {m + " --radius 0.01 --radius2 0.02 --wall", {"--radius2 cannot be combined with --wall"}},
      {" --youngs 2.06e11 --poisson 0.7 --density 7700 --radius 0.01", {"--poisson = 0.7", "(-1, 0.5)"}},
      {" --youngs -5 --poisson 0.3 --density 7700 --radius 0.01", {"--youngs = -5 Pa", "> 0"}},
      {" --youngs 2e11 --poisson 0.3 --density nan --radius 0.01", {"--density: 'nan' is not finite"}},
      {" --poisson 0.3 --density 7700 --radius 0.01", {"--youngs is required"}},
      {m + " --radius 0.01 --criterion both", {"--criterion", "both"}},
      {m + " --radius 0.01 --model fast", {"--model", "fast"}},
      {m + " --radius 0.01 --min-damping 0", {"--min-damping = 0 s", "> 0"}},
      {m + " --radius 0.01 --min-damping 1e-5 --max-damping 1e-6", {"--min-damping = 1e-05 s", "below --max-damping"}},
      {" --material unobtainium --radius 0.01", {"unknown material 'unobtainium'"}},
      {m, {"--radius is required"}},
  };
  for (const Case& c : cases) {
    const Run r = run(dir, "fit-damping --data d.csv" + c.args);
    INFO(c.args << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(mentions(r, c.fragments));
  }
}

TEST_CASE("fit-damping --save: a user copy of a shipped row, then an in-place update, shipped data unchanged") {
  TempDir dir;
  const std::string db = dir.file("user.db");
  dir.write("noisy.csv", steel_csv(0.005, 3, true));
  dir.write("clean.csv", steel_csv(0.0, 0, false));
  const std::string base = "fit-damping --db " + q(db) + " --radius 0.01 ";

  // A shipped row is read-only: --save alone is refused before any work, and nothing is written.
  const Run refused = run(dir, base + "--data noisy.csv --material steel --save");
  CHECK(refused.exit_code == 2);
  CHECK(mentions(refused, {"'steel' is a shipped material", "--save-as"}));
  const Run no_material = run(dir, base + "--data noisy.csv --youngs 2.06e11 --poisson 0.29 --density 7700 --save");
  CHECK(no_material.exit_code == 2);
  CHECK(mentions(no_material, {"--save needs --material"}));
  const Run overridden = run(dir, base + "--data noisy.csv --material steel --density 7800 --save-as x");
  CHECK(overridden.exit_code == 2);
  CHECK(mentions(overridden, {"--save cannot be combined with --density"}));

  const Run created = run(dir, base + "--data noisy.csv --material steel --save-as 'my steel' --json");
  INFO(created.err);
  REQUIRE(created.exit_code == 0);
  const json fit = json::parse(created.out);
  CHECK(fit.at("saved").at("created") == true);
  CHECK(fit.at("saved").at("material") == "my steel");

  const Run shown = run(dir, "materials --db " + q(db) + " show 'my steel' --json");
  REQUIRE(shown.exit_code == 0);
  const json row = json::parse(shown.out);
  CHECK(row.at("damping_s").get<double>() == fit.at("damping_s").get<double>());
  const std::string source = row.at("damping_source");
  CHECK(source.rfind("fit-damping of ", 0) == 0);
  CHECK(source.find("noisy.csv (20 points, criterion force, ") != std::string::npos);
  CHECK(row.at("origin") == "user");
  CHECK(row.at("youngs_modulus_pa") == 2.06e11);

  const Run shipped = run(dir, "materials --db " + q(db) + " show steel --json");
  REQUIRE(shipped.exit_code == 0);
  CHECK(json::parse(shipped.out).at("damping_s").is_null());
  CHECK(json::parse(shipped.out).at("origin") == "shipped");

  const Run taken = run(dir, base + "--data noisy.csv --material steel --save-as 'MY STEEL'");
  CHECK(taken.exit_code == 2);
  CHECK(mentions(taken, {"--save-as = 'MY STEEL' is already taken by the user material 'my steel'"}));

  // A user row is updated in place.
  const Run updated = run(dir, base + "--data clean.csv --material 'my steel' --save --json");
  INFO(updated.err);
  REQUIRE(updated.exit_code == 0);
  const json refit = json::parse(updated.out);
  CHECK(refit.at("saved").at("created") == false);
  CHECK(refit.at("saved").at("previous_damping_s").get<double>() == fit.at("damping_s").get<double>());
  const json row2 = json::parse(run(dir, "materials --db " + q(db) + " show 'my steel' --json").out);
  CHECK(std::abs(row2.at("damping_s").get<double>() / kTrueDamping - 1.0) < 1e-6);
  CHECK(row2.at("damping_source").get<std::string>().find("clean.csv (20 points") != std::string::npos);
  const Run users = run(dir, "materials --db " + q(db) + " list --origin user --json");
  CHECK(json::parse(users.out).at("count") == 1);
}

TEST_CASE("fit-damping --save refuses to store a fit stuck at a search bound (exit 1)") {
  TempDir dir;
  const std::string db = dir.file("user.db");
  dir.write("elastic.csv", "impact_speed_m_s,restitution\n0.5,1\n1.0,1\n");
  const Run r = run(dir, "fit-damping --db " + q(db) +
                             " --radius 0.01 --data elastic.csv --material steel "
                             "--save-as 'elastic steel' --json");
  CHECK(r.exit_code == 1);
  CHECK(mentions(r, {"not saved", "at_lower_bound"}));
  CHECK(json::parse(r.out).at("status") == "at_lower_bound");
  CHECK(run(dir, "materials --db " + q(db) + " show 'elastic steel'").exit_code == 2);
}

TEST_CASE("the example of docs/calibration.md: examples/calibration/steel_drops.csv") {
  TempDir dir;
  const std::string data = std::string(GRAINSCALE_EXAMPLES_DIR) + "/calibration/steel_drops.csv";
  const Run r = run(dir, "fit-damping --data " + q(data) + " --material steel --radius 0.01 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json doc = json::parse(r.out);
  // The figures quoted in docs/calibration.md (to their printed digits).
  CHECK(doc.at("damping_s").get<double>() == Approx(1.0178307e-06).epsilon(1e-7));
  CHECK(doc.at("damping_uncertainty_s").get<double>() == Approx(1.86e-08).epsilon(5e-3));
  CHECK(doc.at("chi2").get<double>() == Approx(16.1893).epsilon(1e-5));
  CHECK(doc.at("dof") == 11);
  CHECK(doc.at("points").size() == 12);
  // The data were made with A = 1e-6 s.
  CHECK(std::abs(doc.at("damping_s").get<double>() - kTrueDamping) <
        2.0 * doc.at("damping_uncertainty_s").get<double>());
  const Run table = run(dir, "fit-damping --data " + q(data) + " --material steel --radius 0.01");
  REQUIRE(table.exit_code == 0);
  CHECK(table.out.find("A = 1.0178307e-06 s +- 1.86e-08 s") != std::string::npos);
}
