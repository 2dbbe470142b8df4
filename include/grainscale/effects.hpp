// grainscale/effects.hpp — the effects a scene can list and, for each, the one similarity
// condition it imposes (docs/model.md §3.2). This table is the single place where the scaling exponents
// live: the scene parser reads it to know which parameters an effect needs, the similarity engine
// to compute required values, the matcher to compute mismatches.
//
// Scale variables: lengths x' = alpha x, times t' = lambda t (lambda = "time factor"), centrifuge
// factor n (lab gravity n G). A property P scales as P' = P alpha^a lambda^l; (a, l) are below.
// Adding an effect = one enum value, one name, one row in effect_rules(), one property formula
// (similarity.cpp property_value) and its parameter in the scene parser.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace grainscale {

enum class Effect {
  gravity,
  hertz,
  viscoelastic,
  coulomb_friction,
  rolling_friction,
  cohesion_jkr,
  stokes_drag,
  buoyancy,
};

/// The scaled property an effect constrains. Each name (to_string) carries its SI unit.
enum class Property {
  gravity_acceleration,          ///< G [m/s^2]; provided by the lab as n G
  elastic_constant,              ///< K = Y / (rho (1 - nu^2)) [m^2/s^2]
  damping,                       ///< viscoelastic constant A [s]
  friction,                      ///< Coulomb friction coefficient mu
  rolling_friction,              ///< rolling-friction coefficient mu_r (dimensionless)
  surface_energy_over_density,   ///< gamma / rho [m^3/s^2]
  fluid_viscosity_over_density,  ///< eta_f / rho (fluid viscosity over particle density) [m^2/s]
  fluid_density_ratio,           ///< rho_f / rho
};

/// Whose property it is.
enum class Subject {
  environment,         ///< the lab (gravity): met by the choice of scale variables
  particles,           ///< the particle material (with the fluid, for fluid effects)
  particles_and_wall,  ///< every material in contact: particles and, when present, the wall
};

struct EffectRule {
  Effect effect;
  Property property;
  double alpha_exponent;   ///< a in P' = P alpha^a lambda^l
  double lambda_exponent;  ///< l in P' = P alpha^a lambda^l
  Subject subject;
  const char* group;            ///< the dimensionless group kept invariant (L = length, T = time unit)
  const char* condition;        ///< the condition as a formula, for reports
  std::optional<Effect> needs;  ///< an effect that must also be listed (the contact model)
};

/// One row per effect, in the order of the Effect enum (docs/model.md §3.2).
const std::vector<EffectRule>& effect_rules();
const EffectRule& rule_for(Effect effect);

/// Scene names: "gravity", "hertz", "viscoelastic", "coulomb_friction", "rolling_friction",
/// "cohesion_jkr", "stokes_drag", "buoyancy".
const char* to_string(Effect effect);
std::optional<Effect> effect_from_string(const std::string& name);
/// All effects in enum order.
const std::vector<Effect>& all_effects();
/// "gravity, hertz, ..." for messages.
std::string effect_names();

/// Report keys with units: "gravity_acceleration_m_s2", "elastic_constant_m2_s2", "damping_s",
/// "friction", "rolling_friction", "surface_energy_over_density_m3_s2",
/// "fluid_viscosity_over_density_m2_s", "fluid_density_ratio".
const char* to_string(Property property);
const char* to_string(Subject subject);

}  // namespace grainscale
