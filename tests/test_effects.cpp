#include "grainscale/effects.hpp"

#include <catch2/catch.hpp>

using namespace grainscale;

// The exponents are the table of docs/model.md §3.2; with lambda = sqrt(alpha) (gravity, n = 1) they must
// reduce to the paper's Table II: K ~ alpha, A ~ sqrt(alpha), mu ~ 1.
TEST_CASE("every effect has exactly one rule, and names round-trip") {
  REQUIRE(effect_rules().size() == all_effects().size());
  for (Effect e : all_effects()) {
    CHECK(rule_for(e).effect == e);
    CHECK(effect_from_string(to_string(e)) == e);
  }
  CHECK_FALSE(effect_from_string("gravitation"));
}

TEST_CASE("with lambda = sqrt(alpha) the rules reduce to Table II") {
  auto exponent_of_alpha = [](Effect e) {
    const EffectRule& r = rule_for(e);
    return r.alpha_exponent + 0.5 * r.lambda_exponent;
  };
  CHECK(exponent_of_alpha(Effect::gravity) == 0.0);  // n G = G
  CHECK(exponent_of_alpha(Effect::hertz) == 1.0);
  CHECK(exponent_of_alpha(Effect::viscoelastic) == 0.5);
  CHECK(exponent_of_alpha(Effect::coulomb_friction) == 0.0);
  CHECK(exponent_of_alpha(Effect::rolling_friction) == 0.0);
  CHECK(exponent_of_alpha(Effect::cohesion_jkr) == 2.0);
  CHECK(exponent_of_alpha(Effect::stokes_drag) == 1.5);
  CHECK(exponent_of_alpha(Effect::buoyancy) == 0.0);
}
