#include "grainscale/effects.hpp"

#include <stdexcept>

namespace grainscale {

const std::vector<EffectRule>& effect_rules() {
  // P' = P alpha^a lambda^l. Derivation: lengths ~ alpha, times ~ lambda, so an acceleration
  // ~ alpha/lambda^2 and a kinematic quantity with units m^p s^q ~ alpha^p lambda^q. Each
  // property below is written in such units (K in m^2/s^2, A in s, gamma/rho in m^3/s^2,
  // eta_f/rho in m^2/s), which is why its exponents are its units' exponents (docs/model.md §3.1).
  static const std::vector<EffectRule> rules = {
      {Effect::gravity, Property::gravity_acceleration, 1.0, -2.0, Subject::environment, "G T^2 / L",
       "n G = (alpha / lambda^2) G, so lambda = sqrt(alpha / n)", std::nullopt},
      {Effect::hertz, Property::elastic_constant, 2.0, -2.0, Subject::particles_and_wall, "K T^2 / L^2",
       "K' = (alpha^2 / lambda^2) K, K = Y / (rho (1 - nu^2))", std::nullopt},
      {Effect::viscoelastic, Property::damping, 0.0, 1.0, Subject::particles_and_wall, "A / T", "A' = lambda A",
       Effect::hertz},
      {Effect::coulomb_friction, Property::friction, 0.0, 0.0, Subject::particles_and_wall, "mu", "mu' = mu",
       Effect::hertz},
      {Effect::rolling_friction, Property::rolling_friction, 0.0, 0.0, Subject::particles_and_wall, "mu_r",
       "mu_r' = mu_r", Effect::hertz},
      {Effect::cohesion_jkr, Property::surface_energy_over_density, 3.0, -2.0, Subject::particles,
       "gamma T^2 / (rho L^3)", "gamma'/rho' = (alpha^3 / lambda^2) gamma/rho", Effect::hertz},
      {Effect::stokes_drag, Property::fluid_viscosity_over_density, 2.0, -1.0, Subject::particles,
       "eta_f T / (rho L^2)", "eta_f'/rho' = (alpha^2 / lambda) eta_f/rho", std::nullopt},
      {Effect::buoyancy, Property::fluid_density_ratio, 0.0, 0.0, Subject::particles, "rho_f / rho",
       "rho_f'/rho' = rho_f/rho", Effect::gravity},
  };
  return rules;
}

const EffectRule& rule_for(Effect effect) {
  for (const EffectRule& r : effect_rules()) {
    if (r.effect == effect) return r;
  }
  throw std::logic_error("effect without a rule in effect_rules()");
}

const char* to_string(Effect e) {
  switch (e) {
    case Effect::gravity: return "gravity";
    case Effect::hertz: return "hertz";
    case Effect::viscoelastic: return "viscoelastic";
    case Effect::coulomb_friction: return "coulomb_friction";
    case Effect::rolling_friction: return "rolling_friction";
    case Effect::cohesion_jkr: return "cohesion_jkr";
    case Effect::stokes_drag: return "stokes_drag";
    case Effect::buoyancy: return "buoyancy";
  }
  return "?";
}

const std::vector<Effect>& all_effects() {
  static const std::vector<Effect> effects = {Effect::gravity,          Effect::hertz,
                                              Effect::viscoelastic,     Effect::coulomb_friction,
                                              Effect::rolling_friction, Effect::cohesion_jkr,
                                              Effect::stokes_drag,      Effect::buoyancy};
  return effects;
}

std::optional<Effect> effect_from_string(const std::string& name) {
  for (Effect e : all_effects()) {
    if (name == to_string(e)) return e;
  }
  return std::nullopt;
}

std::string effect_names() {
  std::string out;
  for (Effect e : all_effects()) {
    if (!out.empty()) out += ", ";
    out += to_string(e);
  }
  return out;
}

const char* to_string(Property p) {
  switch (p) {
    case Property::gravity_acceleration: return "gravity_acceleration_m_s2";
    case Property::elastic_constant: return "elastic_constant_m2_s2";
    case Property::damping: return "damping_s";
    case Property::friction: return "friction";
    case Property::rolling_friction: return "rolling_friction";
    case Property::surface_energy_over_density: return "surface_energy_over_density_m3_s2";
    case Property::fluid_viscosity_over_density: return "fluid_viscosity_over_density_m2_s";
    case Property::fluid_density_ratio: return "fluid_density_ratio";
  }
  return "?";
}

const char* to_string(Subject s) {
  switch (s) {
    case Subject::environment: return "environment";
    case Subject::particles: return "particles";
    case Subject::particles_and_wall: return "particles_and_wall";
  }
  return "?";
}

}  // namespace grainscale
