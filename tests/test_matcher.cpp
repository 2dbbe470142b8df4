// The substitute search: the optimiser against the closed forms it must reproduce (acceptance 2
// and 3 of issue 5), near ties, the candidate filter, and the restitution comparison.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "grainscale/error.hpp"
#include "grainscale/matcher.hpp"
#include "grainscale/materials.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/resolver.hpp"

using namespace grainscale;

namespace {

Scene parse(const std::string& json) { return parse_scene(json, shipped_material_resolver(), "test"); }

const ConditionMismatch& find_condition(const CandidateMatch& c, Property p) {
  for (const ConditionMismatch& m : c.mismatches) {
    if (m.condition.property == p && m.condition.subject != "wall") return m;
  }
  FAIL("no condition " << to_string(p));
  throw 0;
}

}  // namespace

TEST_CASE("alpha free in bounds with hertz and gravity: alpha = K_candidate / K_original, clipped") {
  // K' = alpha K with n = 1, so the exact optimum is alpha = K_c / K_o inside [0.01, 0.1]
  // (min_particle_radius 1 mm / R 10 cm; max_length 1 m / system 10 m) and the nearer bound
  // outside.
  const Scene scene = parse(R"js({"schema_version": 1, "effects": ["gravity", "hertz"],
      "gravity": {"acceleration": 9.81}, "particles": {"material": "steel", "radius": "10 cm"},
      "lengths": {"system": "10 m"}, "lab": {"max_length": "1 m", "min_particle_radius": "1 mm"}})js");
  const MaterialDatabase db;
  const MatchResult r = match_materials(scene, db);
  REQUIRE(r.free_variables == std::vector<std::string>{"alpha"});
  const double k_original = elastic_constant_m2_s2(scene.particles.elastic());
  int inside = 0, at_bound = 0;
  for (const CandidateMatch& c : r.candidates) {
    const double ideal = elastic_constant_m2_s2(c.material.elastic()) / k_original;
    const double expected = std::clamp(ideal, 0.01, 0.1);
    (ideal > 0.01 && ideal < 0.1 ? inside : at_bound) += 1;
    // COBYLA stops at xtol_abs 1e-12 in ln(alpha); 1e-9 relative leaves room for its last step.
    INFO(c.material.name << ": ideal " << ideal);
    CHECK(c.scale.alpha == Approx(expected).epsilon(1e-9));
    CHECK(c.scale.time_factor == Approx(std::sqrt(c.scale.alpha)).epsilon(1e-12));
    if (ideal > 0.01 && ideal < 0.1) CHECK(c.objective < 1e-16);
  }
  CHECK(r.candidates.size() >= 60);  // the whole database with a Poisson ratio
  CHECK(inside >= 10);
  CHECK(at_bound >= 10);
}

TEST_CASE("centrifuge: the original material meets K at n = 1/alpha and then mismatches A by ln(20)") {
  const Scene scene =
      load_scene(std::string(GRAINSCALE_EXAMPLES_DIR) + "/steel_centrifuge.json", shipped_material_resolver());
  const MaterialDatabase db;
  const MatchResult r = match_materials(scene, db);
  REQUIRE(r.free_variables == std::vector<std::string>{"centrifuge_factor"});
  auto it =
      std::find_if(r.candidates.begin(), r.candidates.end(), [](const CandidateMatch& c) { return c.is_original; });
  REQUIRE(it != r.candidates.end());
  // K' = alpha n K; stage 1 meets it exactly at n = 1/alpha = 20 (1e-9: the optimiser's xtol).
  CHECK(it->scale.centrifuge_factor == Approx(20.0).epsilon(1e-9));
  CHECK(it->scale.time_factor == Approx(0.05).epsilon(1e-9));  // sqrt(alpha / n)
  CHECK(std::abs(*find_condition(*it, Property::elastic_constant).log_ratio) < 1e-9);
  // A' = lambda A = A / 20 is required; the same material has A: ln(A / (A/20)) = ln 20.
  const ConditionMismatch& a = find_condition(*it, Property::damping);
  REQUIRE(a.log_ratio);
  CHECK(*a.log_ratio == Approx(std::log(20.0)).epsilon(1e-9));
  CHECK(*a.percent == Approx(1900.0).epsilon(1e-8));
  REQUIRE(it->damping_checked);
  CHECK(*it->damping_checked);
  // Database metals have no A: ranked on K alone (0 at their own n), flagged unchecked.
  for (const CandidateMatch& c : r.candidates) {
    if (c.is_original) continue;
    CHECK(c.category == "metal");
    REQUIRE(c.damping_checked);
    CHECK_FALSE(*c.damping_checked);
  }
}

TEST_CASE("restitution comparison: the ideal material gives no difference, a stiffer one a known beta shift") {
  // Two candidates: the original's ideal scaled material (Y scaled by alpha, A by sqrt(alpha))
  // and one with 2x that stiffness. beta ~ A K^(2/5) R^-1 g^(1/5) (Eq. 7), so the second has
  // beta x 2^(2/5) at every speed.
  const Scene scene = parse(R"js({"schema_version": 1, "effects": ["gravity", "hertz", "viscoelastic"],
      "gravity": {"acceleration": 9.81},
      "particles": {"material": {"name": "steel", "damping": "2e-5 s"}, "radius": "10 cm"},
      "lengths": {"system": "10 m"}, "impact_speeds": {"min": 0.05, "max": 2}, "lab": {"alpha": 0.1}})js");
  SceneMaterial ideal = scene.particles;
  ideal.name = "ideal";
  ideal.youngs_modulus_pa *= 0.1;
  ideal.damping_s = *scene.particles.damping_s * std::sqrt(0.1);
  const CandidateMatch exact = match_candidate(scene, ideal);
  REQUIRE(exact.restitution);
  CHECK(exact.restitution->max_abs_diff < 1e-9);  // master curve: 1e-10 relative per value
  CHECK(exact.objective < 1e-28);
  CHECK(exact.restitution->scaled_duration_over_time_unit ==
        Approx(exact.restitution->original_duration_over_time_unit).epsilon(1e-9));
  SceneMaterial stiff = ideal;
  stiff.youngs_modulus_pa *= 2.0;
  const CandidateMatch c = match_candidate(scene, stiff);
  REQUIRE(c.restitution);
  for (const RestitutionSample& s : c.restitution->samples) {
    CHECK(s.scaled_beta == Approx(s.original_beta * std::pow(2.0, 0.4)).epsilon(1e-12));
  }
  CHECK(c.restitution->max_abs_diff > 1e-4);
  CHECK(*find_condition(c, Property::elastic_constant).log_ratio == Approx(std::log(2.0)).epsilon(1e-12));
}

TEST_CASE("without gravity every material can meet K with lambda: all candidates tie and say so") {
  const Scene scene = parse(R"js({"schema_version": 1, "effects": ["hertz"],
      "particles": {"material": "plexiglass", "radius": "2 mm"}, "lab": {"alpha": 0.5},
      "candidates": {"names": ["steel", "PMMA (acrylic)", "granite"]}})js");
  const MaterialDatabase db;
  const MatchResult r = match_materials(scene, db);
  REQUIRE(r.candidates.size() == 3);  // the names; the original is not among them
  for (const CandidateMatch& c : r.candidates) {
    CHECK(c.objective < 1e-18);
    CHECK(c.near_tie_with.size() == 2);
    CHECK_FALSE(c.damping_checked.has_value());  // no viscoelastic effect
  }
}

TEST_CASE("candidate filter and options are checked") {
  const Scene scene = parse(R"js({"schema_version": 1, "effects": ["gravity", "hertz"],
      "gravity": {"acceleration": 9.81}, "particles": {"material": "steel", "radius": "10 cm"},
      "lab": {"alpha": 0.1}})js");
  const MaterialDatabase db;
  MatchOptions o;
  o.category = "polymer";
  const MatchResult r = match_materials(scene, db, o);
  for (const CandidateMatch& c : r.candidates) CHECK(c.category == "polymer");
  o.category = "metals";
  CHECK_THROWS_WITH(match_materials(scene, db, o), Catch::Contains("category = \"metals\""));
  MatchOptions bad;
  bad.speed_samples = 1;
  CHECK_THROWS_AS(match_materials(scene, db, bad), InputError);
}
