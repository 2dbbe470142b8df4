#include "grainscale/similarity.hpp"

#include <catch2/catch.hpp>

#include <cmath>

#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"
#include "grainscale/resolver.hpp"

using namespace grainscale;

namespace {

Scene load_example(const std::string& name) {
  return load_scene(std::string(GRAINSCALE_EXAMPLES_DIR) + "/" + name, shipped_material_resolver());
}

const Condition* find_condition(const SimilarityReport& r, Property p, const std::string& subject = "particles") {
  for (const Condition& c : r.conditions) {
    if (c.property == p && c.subject == subject) return &c;
  }
  return nullptr;
}

double length_of(const SimilarityReport& r, const std::string& name) {
  for (const ScaledLength& l : r.lengths) {
    if (l.name == name) return l.scaled_m;
  }
  FAIL("no length " << name);
  return 0.0;
}

bool has_condition_of(const SimilarityReport& r, Effect e) {
  for (const Condition& c : r.conditions) {
    if (c.effect == e) return true;
  }
  return false;
}

SimilarityReport analyse(const Scene& s, ScaleOverrides o = {}) { return analyse_similarity(s, o); }

// 1e-12 relative: the scaled values are a handful of multiplications and pow() calls on exact
// inputs, so they agree with the table to a few ulp.
constexpr double kRel = 1e-12;

}  // namespace

// Acceptance 1 — Pöschel, Saluëña & Schwager, PRE 64, 011308 (2001), Table I. The example gives
// Y/(1-nu^2) = 8 GPa as nu = 0.3 and Y = 8 GPa x (1 - 0.09).
TEST_CASE("Table I comes out of examples/table1_inclined_plane.json") {
  const Scene scene = load_example("table1_inclined_plane.json");
  REQUIRE(scene.particles.youngs_modulus_pa / (1 - 0.09) == Approx(8e9).epsilon(kRel));
  REQUIRE(scene.particles.density_kg_m3 == Approx(2000.0).epsilon(kRel));

  struct Row {
    double alpha, plane_m, diameter_m, plane_strain_modulus_pa, damping_s;
  };
  for (const Row& row : {Row{1.0 / 16, 0.625, 6.25e-3, 0.5e9, 5e-6}, Row{16.0, 160.0, 1.6, 128e9, 8e-5}}) {
    ScaleOverrides o;
    o.alpha = row.alpha;
    const SimilarityReport r = analyse(scene, o);
    INFO("alpha = " << row.alpha);
    CHECK(r.scale.values.time_factor == Approx(std::sqrt(row.alpha)).epsilon(kRel));
    CHECK(length_of(r, "plane") == Approx(row.plane_m).epsilon(kRel));
    CHECK(length_of(r, "particle_diameter") == Approx(row.diameter_m).epsilon(kRel));
    const Condition* k = find_condition(r, Property::elastic_constant);
    REQUIRE(k);
    // Y'/(1-nu^2) at the unchanged density rho = 2 g/cm^3 (as in the table).
    CHECK(k->required_value * scene.particles.density_kg_m3 == Approx(row.plane_strain_modulus_pa).epsilon(kRel));
    CHECK(find_condition(r, Property::damping)->required_value == Approx(row.damping_s).epsilon(kRel));
    CHECK(find_condition(r, Property::friction)->required_value == 0.1);
  }
}

// Acceptance 2 — the paper's worked example: K' ~ 0.29e7 m^2/s^2 at alpha = 0.1; 100 s -> 31.6 s.
TEST_CASE("the paper's steel example") {
  const Scene scene = load_example("steel_spheres.json");
  const SimilarityReport r = analyse(scene);
  const double k_required = find_condition(r, Property::elastic_constant)->required_value;
  // Exact: 0.1 x 2.06e11 / (7700 (1 - 0.29^2)).
  CHECK(k_required == Approx(0.1 * 2.06e11 / (7700.0 * (1.0 - 0.29 * 0.29))).epsilon(kRel));
  char three_digits[32];
  std::snprintf(three_digits, sizeof three_digits, "%.3g", k_required);
  CHECK(std::string(three_digits) == "2.92e+06");
  REQUIRE(r.observation_times.size() == 1);
  CHECK(r.observation_times[0].scaled_s == Approx(100.0 * std::sqrt(0.1)).epsilon(kRel));
  std::snprintf(three_digits, sizeof three_digits, "%.3g", r.observation_times[0].scaled_s);
  CHECK(std::string(three_digits) == "31.6");
  CHECK(length_of(r, "system") == Approx(1.0).epsilon(kRel));

  // Plexiglass, the paper's substitute: K = 3.2e9 / (1200 (1 - 0.35^2)) = 0.304e7, within 4 %.
  const SceneMaterial plexi = *shipped_material_resolver().find("plexiglass");
  const double expected = std::log(3.2e9 / (1200.0 * (1.0 - 0.35 * 0.35)) / k_required);
  CHECK(*mismatch(*find_condition(r, Property::elastic_constant), plexi) == Approx(expected).epsilon(kRel));
  CHECK_FALSE(mismatch(*find_condition(r, Property::damping), plexi));  // A unknown: cannot check
  // The ideal material meets every particle condition exactly.
  const SceneMaterial ideal = ideal_scaled_material(scene.particles, r.conditions, "particles");
  for (const Condition& c : r.conditions) {
    if (c.subject == "particles") CHECK(*mismatch(c, ideal) == Approx(0.0).margin(1e-14));
  }
}

// Acceptance 3 — each effect's condition appears only when the effect is listed. Each pair of
// scenes differs only in that effect (and its parameter).
TEST_CASE("effects decide the conditions") {
  struct Case {
    Effect effect;
    const char* with;
    const char* without;
  };
  const std::string head = R"({"schema_version": 1, "lab": {"alpha": 0.5}, )";
  const Case cases[] = {
      {Effect::gravity,
       R"("effects": ["gravity", "hertz"], "gravity": {"acceleration": 9.81}, "particles": {"material": "steel", "radius": "1 cm"}})",
       R"("effects": ["hertz"], "particles": {"material": "steel", "radius": "1 cm"}})"},
      {Effect::hertz,
       R"("effects": ["gravity", "hertz"], "gravity": {"acceleration": 9.81}, "particles": {"material": "steel", "radius": "1 cm"}})",
       R"("effects": ["gravity"], "gravity": {"acceleration": 9.81}, "particles": {"material": "steel", "radius": "1 cm"}})"},
      {Effect::viscoelastic,
       R"("effects": ["hertz", "viscoelastic"], "impact_speeds": {"min": 1, "max": 1}, "particles": {"material": {"name": "steel", "damping": 2e-5}, "radius": "1 cm"}})",
       R"("effects": ["hertz"], "impact_speeds": {"min": 1, "max": 1}, "particles": {"material": "steel", "radius": "1 cm"}})"},
      {Effect::coulomb_friction,
       R"("effects": ["hertz", "coulomb_friction"], "particles": {"material": {"name": "steel", "friction": 0.1}, "radius": "1 cm"}})",
       R"("effects": ["hertz"], "particles": {"material": "steel", "radius": "1 cm"}})"},
      {Effect::rolling_friction,
       R"("effects": ["hertz", "rolling_friction"], "particles": {"material": {"name": "steel", "rolling_friction": 0.01}, "radius": "1 cm"}})",
       R"("effects": ["hertz"], "particles": {"material": "steel", "radius": "1 cm"}})"},
      {Effect::cohesion_jkr,
       R"("effects": ["hertz", "cohesion_jkr"], "particles": {"material": {"name": "steel", "surface_energy": "1 J/m^2"}, "radius": "1 cm"}})",
       R"("effects": ["hertz"], "particles": {"material": "steel", "radius": "1 cm"}})"},
      {Effect::stokes_drag,
       R"("effects": ["hertz", "stokes_drag"], "fluid": {"viscosity": "1 mPa s"}, "particles": {"material": "steel", "radius": "1 cm"}})",
       R"("effects": ["hertz"], "particles": {"material": "steel", "radius": "1 cm"}})"},
      {Effect::buoyancy,
       R"("effects": ["gravity", "buoyancy"], "gravity": {"acceleration": 9.81}, "fluid": {"density": "1 g/cm^3"}, "particles": {"material": "steel", "radius": "1 cm"}})",
       R"("effects": ["gravity"], "gravity": {"acceleration": 9.81}, "particles": {"material": "steel", "radius": "1 cm"}})"},
  };
  for (const Case& c : cases) {
    INFO(to_string(c.effect));
    const SimilarityReport with = analyse(parse_scene(head + c.with, shipped_material_resolver()));
    const SimilarityReport without = analyse(parse_scene(head + c.without, shipped_material_resolver()));
    CHECK(has_condition_of(with, c.effect));
    CHECK_FALSE(has_condition_of(without, c.effect));
    // The required value follows the rule's exponents: alpha^a lambda^l.
    const EffectRule& rule = rule_for(c.effect);
    for (const Condition& k : with.conditions) {
      if (k.effect != c.effect) continue;
      CHECK(k.required_value / k.original_value ==
            Approx(std::pow(0.5, rule.alpha_exponent) * std::pow(with.scale.values.time_factor, rule.lambda_exponent))
                .epsilon(kRel));
    }
  }
}

TEST_CASE("without gravity lambda is free, with it lambda = sqrt(alpha / n)") {
  const Scene gas = load_example("granular_gas_no_gravity.json");
  const SimilarityReport r = analyse(gas);
  CHECK(r.scale.time_factor.status == VariableStatus::free);
  CHECK(r.scale.free_variables() == std::vector<std::string>{"alpha", "time_factor"});
  CHECK(r.scale.centrifuge_factor.status == VariableStatus::not_applicable);
  // Default lambda = alpha: speeds unchanged, so K' = K exactly.
  const Condition* k = find_condition(r, Property::elastic_constant);
  CHECK(k->required_value == Approx(k->original_value).epsilon(kRel));
  // alpha is the mildest value inside the bounds: max_length 10 cm / container 30 cm.
  CHECK(r.scale.values.alpha == Approx(1.0 / 3.0).epsilon(kRel));

  ScaleOverrides o;
  o.time_factor = 0.1;
  const SimilarityReport fixed = analyse(gas, o);
  CHECK(fixed.scale.time_factor.status == VariableStatus::fixed);
  CHECK(find_condition(fixed, Property::damping)->required_value == Approx(0.1 * 1e-6).epsilon(kRel));

  Scene steel = load_example("steel_spheres.json");
  o = {};
  o.centrifuge_factor = 10.0;  // alpha = 1/n = 0.1: the original material serves for hertz
  const SimilarityReport spun = analyse(steel, o);
  CHECK(spun.scale.values.time_factor == Approx(std::sqrt(0.1 / 10.0)).epsilon(kRel));
  k = find_condition(spun, Property::elastic_constant);
  CHECK(k->required_value == Approx(k->original_value).epsilon(kRel));
  CHECK_THROWS_AS(analyse(gas,
                          [] {
                            ScaleOverrides x;
                            x.centrifuge_factor = 2;
                            return x;
                          }()),
                  InputError);
}

TEST_CASE("without viscoelastic nothing is imposed on A and no collision is solved") {
  const Scene s = parse_scene(R"({"schema_version": 1, "effects": ["gravity", "hertz", "coulomb_friction"],
    "gravity": {"acceleration": "9.81 m/s^2"}, "impact_speeds": {"min": 1, "max": 2},
    "particles": {"material": {"name": "steel", "friction": 0.2}, "radius": "10 cm"}, "lab": {"alpha": 0.1}})",
                              shipped_material_resolver());
  const SimilarityReport r = analyse(s);
  CHECK_FALSE(find_condition(r, Property::damping));
  CHECK(r.collision_solves == 0);
  CHECK(r.naive.collisions.empty());
  CHECK(find_condition(r, Property::friction));
}

// Acceptance 4 — the dimensionless collision is invariant under correct scaling; naive scaling
// multiplies beta by alpha^(-9/10) (docs/model.md §2.8, from Eq. 7 with R ~ alpha, g ~ sqrt(alpha)).
TEST_CASE("Table I systems: beta and restitution invariant, naive factor alpha^(-9/10)") {
  const Scene scene = load_example("table1_inclined_plane.json");
  for (double alpha : {1.0 / 16, 16.0}) {
    INFO("alpha = " << alpha);
    ScaleOverrides o;
    o.alpha = alpha;
    const SimilarityReport r = analyse(scene, o);
    REQUIRE(r.naive.collisions.size() == 3);
    CHECK(r.collision_solves == 9);
    CHECK(*r.naive.beta_factor == Approx(std::pow(alpha, -0.9)).epsilon(kRel));
    CHECK(*r.naive.beta_factor_formula == Approx(std::pow(alpha, -0.9)).epsilon(kRel));
    for (const CollisionComparison& c : r.naive.collisions) {
      REQUIRE(c.original.ended);
      REQUIRE(c.scaled.ended);
      REQUIRE(c.naive.ended);
      CHECK(c.scaled_impact_speed_m_s == Approx(c.impact_speed_m_s * std::sqrt(alpha)).epsilon(kRel));
      CHECK(c.scaled.beta == Approx(c.original.beta).epsilon(kRel));
      CHECK(c.scaled.restitution == Approx(c.original.restitution).epsilon(kRel));
      // The collision duration scales like every time: tau_c' = lambda tau_c.
      CHECK(c.scaled_duration_s == Approx(std::sqrt(alpha) * c.original_duration_s).epsilon(1e-9));
      // beta as the solver saw it (CollisionResult::beta) for the naive system.
      CHECK(c.naive.beta / c.original.beta == Approx(std::pow(alpha, -0.9)).epsilon(kRel));
      // More damped when shrunk, more elastic when enlarged (docs/model.md §2.8).
      if (alpha < 1) CHECK(c.naive.restitution < c.original.restitution);
      else CHECK(c.naive.restitution > c.original.restitution);
    }
  }
}

TEST_CASE("lab bounds choose alpha, and empty bounds are an input error") {
  Scene s = load_example("steel_spheres.json");
  s.lab = {};
  s.lab.max_length_m = 2.0;  // the 10 m system must fit into 2 m
  CHECK(choose_scale_variables(s).values.alpha == Approx(0.2).epsilon(kRel));
  s.lab.min_particle_radius_m = 0.05;  // R' >= 5 cm needs alpha >= 0.5: no room
  CHECK_THROWS_AS(choose_scale_variables(s), InputError);
  s.lab = {};
  CHECK_THROWS_AS(choose_scale_variables(s), InputError);  // no alpha at all
}
