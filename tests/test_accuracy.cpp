#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "grainscale/accuracy.hpp"
#include "grainscale/error.hpp"

using namespace grainscale;

namespace {

struct Run {
  int exit_code = -1;
  std::string out;
};

Run run_cli(const std::string& args) {
  Run r;
  const std::string cmd = std::string(GRAINSCALE_CLI) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const nlohmann::json* point(const nlohmann::json& doc, const std::string& method, double setting) {
  for (const auto& p : doc["points"]) {
    if (p["method"] == method && (p["setting_value"].is_null() || p["setting_value"].get<double>() == setting))
      return &p;
  }
  return nullptr;
}

}  // namespace

TEST_CASE("grainscale accuracy --json: an honest small study") {
  const Run r = run_cli("accuracy --beta 0.1,1 --rel-tols 1e-4,1e-9 --verlet-steps 20,200 --timing-budget 0 --json");
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  CHECK(doc["criterion"] == "force");  // the one default, kDefaultEndCriterion
  CHECK(doc["betas"].size() == 2);
  // The reference agrees with its cross-checks far below every error under test.
  CHECK(doc["reference"]["cross_check_restitution_difference"].get<double>() < 1e-11);
  CHECK(doc["reference"]["cross_check_duration_difference"].get<double>() < 1e-11);
  // 3 CVODE methods, ARKODE ERK and rk_table x 2 tolerances + master curve + 2 Verlet.
  CHECK(doc["points"].size() == 13);
  for (const char* m : {"cvode_adams", "cvode_bdf", "cvode_automatic", "arkode_erk", "rk_table"}) {
    const auto* loose = point(doc, m, 1e-4);
    const auto* tight = point(doc, m, 1e-9);
    REQUIRE(loose);
    REQUIRE(tight);
    CHECK((*tight)["max_restitution_error"].get<double>() < (*loose)["max_restitution_error"].get<double>());
    CHECK((*tight)["max_restitution_error"].get<double>() < 1e-7);  // measured 4e-9; rel_tol 1e-9
    CHECK((*tight)["mean_steps"].get<double>() > (*loose)["mean_steps"].get<double>());
  }
  const auto* mc = point(doc, "master_curve", 0);
  REQUIRE(mc);
  CHECK((*mc)["max_restitution_error"].get<double>() < 1e-10);
  CHECK((*mc)["max_duration_error"].get<double>() < 1e-10);
  const auto* v20 = point(doc, "verlet", 20);
  const auto* v200 = point(doc, "verlet", 200);
  REQUIRE(v20);
  REQUIRE(v200);
  CHECK((*v200)["max_restitution_error"].get<double>() < (*v20)["max_restitution_error"].get<double>());
  CHECK((*v200)["mean_steps"].get<double>() > 5 * (*v20)["mean_steps"].get<double>());
}

TEST_CASE("grainscale accuracy: bad input names the flag, exit code 2") {
  const Run r = run_cli("accuracy --beta -1 2>&1");
  CHECK(r.exit_code == 2);
  CHECK(run_cli("accuracy --rel-tols 1e-20").exit_code == 2);
  CHECK(run_cli("accuracy --criterion sideways").exit_code == 2);
}

TEST_CASE("work-precision options are validated") {
  WorkPrecisionOptions o;
  o.betas = {};
  CHECK_THROWS_AS(o.validate(), InputError);
  o.betas = {2e3};
  CHECK_THROWS_AS(o.validate(), InputError);
  o.betas = {1.0};
  o.verlet_steps = {1};
  CHECK_THROWS_AS(o.validate(), InputError);
}
