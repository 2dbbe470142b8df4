// Plans that know where the physics stops (docs/limits.md): plasticity, fluids, adhesion,
// centrifuges, the mismatch budget. Scenes in tests/data/limits/; expected values are computed
// here from the formulas' closed forms with the database's numbers, independently of the plan code.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>

#include "cli_runner.hpp"
#include "grainscale/materials.hpp"
#include "grainscale/plan.hpp"
#include "grainscale/report.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/resolver.hpp"
#include "temp_dir.hpp"

using namespace grainscale;
using grainscale::test::run_cli;
using grainscale::test::run_cli_in;
using grainscale::test::shell_quote;
using grainscale::test::TempDir;
using Run = grainscale::test::CliRun;

namespace {

const std::string kData = GRAINSCALE_TEST_DATA_DIR "/limits/";

Plan plan_of(const std::string& file, PlanOptions o = {}) {
  auto db = std::make_shared<const MaterialDatabase>();
  const Scene scene = load_scene(kData + file, database_material_resolver(db));
  o.top = 100;
  return make_plan(scene, *db, o);
}

bool any_contains(const std::vector<std::string>& lines, const std::string& what) {
  for (const std::string& l : lines) {
    if (l.find(what) != std::string::npos) return true;
  }
  return false;
}

// First yield of two equal spheres (Johnson 1985; docs/limits.md): p0 = 1.60 Y at
// v_y = sqrt(16 E* R*^3 / (15 m*)) (pi p_y / (2 E*))^(5/2), with E* = Y/(2(1-nu^2)), R* = R/2, m* = m/2.
double equal_sphere_yield_speed(const Material& m, double radius) {
  const double e_star = m.youngs_modulus_pa / (2.0 * (1.0 - *m.poisson_ratio * *m.poisson_ratio));
  const double r_star = radius / 2.0, m_star = 4.0 / 3.0 * M_PI * std::pow(radius, 3) * m.density_kg_m3 / 2.0;
  const double p_y = 1.60 * *m.yield_strength_pa;
  return std::sqrt(16.0 * e_star * std::pow(r_star, 3) / (15.0 * m_star)) * std::pow(M_PI * p_y / (2.0 * e_star), 2.5);
}

}  // namespace

TEST_CASE("granite flume: plastic gold is demoted with its reason, the original's own first yield is stated") {
  const Plan p = plan_of("granite_flume.json");
  const MaterialDatabase db;
  const Material granite = *db.find("granite");
  REQUIRE(p.limits.original_yield_speed_m_s);
  CHECK(*p.limits.original_yield_speed_m_s == Approx(equal_sphere_yield_speed(granite, 0.5)).epsilon(1e-12));
  CHECK(any_contains(p.limits.notes, "the original granite"));
  bool gold_seen = false;
  for (const CandidateMatch& c : p.candidates) {
    if (c.material.name.find("gold") == std::string::npos) continue;
    gold_seen = true;
    REQUIRE(!c.demotion_reasons.empty());
    CHECK(c.demotion_reasons.front().find("plastic above") != std::string::npos);
    CHECK(c.demotion_reasons.front().find("more plastic than the original") != std::string::npos);
  }
  CHECK(gold_seen);
  // Demoted candidates come after every plausible one.
  bool demoted = false;
  for (const CandidateMatch& c : p.candidates) {
    if (!c.demotion_reasons.empty()) demoted = true;
    if (demoted) CHECK(!c.demotion_reasons.empty());
  }
  CHECK(p.candidates.front().demotion_reasons.empty());
}

TEST_CASE("the paper's default plan states steel's first-yield speed (bounded by the database's steels)") {
  const Run r = run_cli("plan --format json");
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  bool stated = false;
  for (const auto& n : doc["limits"]["notes"]) {
    const std::string s = n.template get<std::string>();
    if (s.find("the original steel") != std::string::npos && s.find("first yield above") != std::string::npos &&
        s.find("AISI 52100") != std::string::npos) {
      stated = true;
    }
  }
  CHECK(stated);
  // With the strongest steel's yield strength the paper's R = 10 cm spheres yield near 1 m/s.
  const MaterialDatabase db;
  Material steel = *db.find("steel");
  steel.yield_strength_pa = db.find("AISI 52100 chrome steel")->yield_strength_pa;
  CHECK(equal_sphere_yield_speed(steel, 0.1) == Approx(0.996).epsilon(2e-3));
}

TEST_CASE("sand in water: the lab fluid is chosen or its mismatch stated, Reynolds and Stokes numbers warn") {
  const Plan p = plan_of("sand_in_water.json");
  const CandidateMatch& best = p.candidates.front();
  REQUIRE(best.lab_fluid);  // chosen among the shipped fluids
  CHECK(any_contains(p.warnings, "no lab fluid meets the fluid conditions"));
  CHECK(any_contains(p.warnings, "settling Reynolds number"));
  CHECK(any_contains(p.warnings, "collision Stokes number"));
  // St = rho_p v d / (9 mu) at the highest speed (Gondret et al. 2002), the scene's water.
  const MaterialDatabase db;
  const double rho = db.find("alpha quartz (isotropic aggregate; quartz sand grains)")->density_kg_m3;
  REQUIRE(p.limits.original_stokes_number);
  CHECK(*p.limits.original_stokes_number == Approx(rho * 0.02 * 1e-3 / (9.0 * 1.0016e-3)).epsilon(1e-12));
  REQUIRE(p.limits.original_settling_reynolds);
  CHECK(*p.limits.original_settling_reynolds > 1.0);
  const auto budget = [&](const std::string& g) {
    for (const MismatchEntry& e : p.mismatch_budget) {
      if (e.group.find(g) != std::string::npos) return true;
    }
    return false;
  };
  CHECK(budget("fluid_viscosity_over_density"));
  CHECK(budget("collision Stokes number"));
}

TEST_CASE("JKR powder: sticking speed and Bond number of original and lab") {
  const Plan p = plan_of("jkr_powder.json");
  const MaterialDatabase db;
  const Material pmma = *db.find("PMMA (acrylic)");
  REQUIRE(pmma.surface_energy_j_m2);
  // Bond = (3/2) pi w R* / (m g), w = 2 gamma, R* = R/2 for equal spheres (docs/limits.md).
  const double r = 50e-6, w = 2.0 * *pmma.surface_energy_j_m2;
  const double weight = 4.0 / 3.0 * M_PI * std::pow(r, 3) * pmma.density_kg_m3 * 9.81;
  REQUIRE(p.limits.original_bond_number);
  CHECK(*p.limits.original_bond_number == Approx(1.5 * M_PI * w * r / 2.0 / weight).epsilon(1e-12));
  REQUIRE(p.limits.original_sticking_speed_m_s);
  CHECK(*p.limits.original_sticking_speed_m_s > 1e-3);  // the scene's slowest impacts stick
  CHECK(any_contains(p.warnings, "JKR sticking speed"));
}

TEST_CASE("centrifuge: Coriolis and gravity variation with /lab/centrifuge_radius, a note without") {
  TempDir dir;
  const std::string base = test::slurp(GRAINSCALE_EXAMPLES_DIR "/steel_centrifuge.json");
  auto db = std::make_shared<const MaterialDatabase>();
  const MaterialResolver resolver = database_material_resolver(db);
  {
    const Plan p = make_plan(parse_scene(base, resolver, "no radius"), *db);
    REQUIRE(p.scale.centrifuge_factor > 1.0);
    CHECK(!p.limits.coriolis_ratio);
    CHECK(any_contains(p.limits.notes, "were not checked (give /lab/centrifuge_radius)"));
  }
  std::string with_radius = base;
  const std::string key = "\"centrifuge_factor\": {\"min\": 1, \"max\": 100}";
  REQUIRE(with_radius.find(key) != std::string::npos);
  with_radius.replace(with_radius.find(key), key.size(), key + ", \"centrifuge_radius\": \"1.5 m\"");
  const Plan p = make_plan(parse_scene(with_radius, resolver, "radius"), *db);
  const double n = p.scale.centrifuge_factor, g = 9.81, arm = 1.5;
  const double omega = std::sqrt(n * g / arm);                 // n G = Omega^2 r
  const double v = 2.0 * p.scale.alpha / p.scale.time_factor;  // highest lab speed
  REQUIRE(p.limits.coriolis_ratio);
  CHECK(*p.limits.coriolis_ratio == Approx(2.0 * omega * v / (n * g)).epsilon(1e-12));
  REQUIRE(p.limits.gravity_variation);
  CHECK(*p.limits.gravity_variation == Approx(p.scale.alpha * 10.0 / arm).epsilon(1e-12));  // h = alpha x 10 m
  // A radius without a centrifuge is a typo, named by its pointer.
  std::string no_centrifuge = base;
  no_centrifuge.replace(no_centrifuge.find(key), key.size(), "\"centrifuge_radius\": \"1.5 m\"");
  CHECK_THROWS_WITH(parse_scene(no_centrifuge, resolver, "x"), Catch::Contains("/lab/centrifuge_radius"));
}

TEST_CASE("every plan format ends with the mismatch budget, JSON keys as in docs/report.md") {
  const Run text = run_cli("plan");
  const Run json = run_cli("plan --format json");
  const Run md = run_cli("plan --format markdown");
  TempDir dir;
  const Run html = run_cli("plan --format html --output " + shell_quote(dir.file("p.html")));
  REQUIRE(text.exit_code == 0);
  REQUIRE(html.exit_code == 0);
  CHECK(text.out.find("mismatch budget of") != std::string::npos);
  CHECK(md.out.find("## Mismatch budget") != std::string::npos);
  CHECK(test::slurp(dir.file("p.html")).find("Mismatch budget") != std::string::npos);
  const auto doc = nlohmann::json::parse(json.out);
  REQUIRE(doc["mismatch_budget"].is_array());
  REQUIRE(!doc["mismatch_budget"].empty());
  for (const auto& e : doc["mismatch_budget"]) {
    for (const char* k : {"group", "original", "lab", "relative_error", "advice"}) CHECK(e.contains(k));
  }
  CHECK(doc["criterion"] == "force");
  CHECK(text.out.find("end criterion: force") != std::string::npos);
}

TEST_CASE("A comparable to the physical collision warns whatever the end criterion") {
  // 50 um limestone, A = 1e-6 s, 1 m/s: the force end at 1.57e-7 s, the overlap end at 1.08e-5 s.
  for (const char* c : {"overlap", "force"}) {
    const Run r = run_cli("plan " + shell_quote(kData + "limestone_damping.json") + " --criterion " + c);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("A = 1e-06 s > 0.1 x collision time 1.57e-07 s (force end)") != std::string::npos);
  }
}

TEST_CASE("bad fluid or yield data on import is refused with the field named (exit 2)") {
  TempDir dir;
  const std::string db = shell_quote(dir.file("user.db"));
  dir.write("fluids.csv",
            "name,temperature_c,density_kg_m3,dynamic_viscosity_pa_s,source,provenance\n"
            "honey,20,1400,-3,a test,[V]\n");
  const auto fluid = run_cli_in(dir, "materials import fluids.csv --db " + db);
  CHECK(fluid.exit_code == 2);
  CHECK(fluid.err.find("dynamic_viscosity_pa_s") != std::string::npos);
  dir.write("yield.csv",
            "name,category,youngs_modulus_pa,density_kg_m3,source,yield_strength_pa,yield_strength_source\n"
            "soft,polymer,1e9,1000,a test,-5e6,a test\n");
  const auto yield = run_cli_in(dir, "materials import yield.csv --db " + db);
  CHECK(yield.exit_code == 2);
  CHECK(yield.err.find("yield_strength_pa") != std::string::npos);
  dir.write("ok.csv",
            "name,temperature_c,density_kg_m3,dynamic_viscosity_pa_s,source,provenance\n"
            "honey,20,1400,10,a test,[V]\n");
  const auto ok = run_cli_in(dir, "materials import ok.csv --db " + db);
  CHECK(ok.exit_code == 0);
}
