// grainscale/similarity.hpp — the similarity engine (docs/model.md §3): for a scene and the scale
// variables (alpha: lengths, lambda: times, n: centrifuge factor) it lists every condition the
// scene's effects impose, with the required value of each scaled property per material, fixes
// or frees the scale variables, and predicts what naive scaling (same materials) does to the
// collisions. The exponents come from effect_rules() (effects.hpp) and nowhere else.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"
#include "grainscale/effects.hpp"
#include "grainscale/scene.hpp"

namespace grainscale {

struct ScaleVariables {
  double alpha = 1.0;              ///< x' = alpha x
  double time_factor = 1.0;        ///< lambda: t' = lambda t
  double centrifuge_factor = 1.0;  ///< n: lab gravity n G
};

/// Values the caller imposes (command-line flags); they win over the scene's lab block.
struct ScaleOverrides {
  std::optional<double> alpha;
  std::optional<double> time_factor;        ///< only without gravity
  std::optional<double> centrifuge_factor;  ///< only with gravity, >= 1
};

enum class VariableStatus {
  fixed,            ///< given (scene or flag)
  fixed_by_effect,  ///< determined by an effect (gravity fixes lambda = sqrt(alpha/n))
  bounded,          ///< a design variable within [min, max]; `value` is the default choice
  free,             ///< a design variable without bounds; `value` is the default choice
  not_applicable,   ///< no listed effect uses it (n without gravity)
};
const char* to_string(VariableStatus status);

struct ScaleVariable {
  std::string name;  ///< "alpha", "time_factor", "centrifuge_factor"
  double value = 1.0;
  VariableStatus status = VariableStatus::fixed;
  std::string reason;  ///< where the value comes from, or how the default was chosen
  std::optional<double> min, max;
};

struct ScaleChoice {
  ScaleVariables values;
  ScaleVariable alpha, time_factor, centrifuge_factor;
  std::vector<std::string> warnings;
  /// The names of the variables that are bounded or free (design variables for the matcher).
  std::vector<std::string> free_variables() const;
};

/// Chooses the scale variables: alpha from the override, /lab/alpha, or the bounds (the value
/// closest to 1 inside them: the mildest scaling the lab allows); n from the override or
/// /lab/centrifuge_factor (the minimum of a range); lambda = sqrt(alpha / n) with gravity
/// (derived from the gravity rule's exponents), otherwise the override, /lab/time_factor, or the
/// default lambda = alpha (speeds unchanged, so the elastic constant stays unchanged too).
/// Throws InputError (naming /lab or the override) when there is no alpha or the bounds are empty.
ScaleChoice choose_scale_variables(const Scene& scene, const ScaleOverrides& overrides = {});

/// alpha^a lambda^l of a rule.
double scale_factor(const EffectRule& rule, const ScaleVariables& variables);

/// One condition for identical dynamics: scaled property = original * alpha^a * lambda^l.
struct Condition {
  Effect effect = Effect::hertz;
  Property property = Property::elastic_constant;
  std::string subject;   ///< "particles", "wall" or "environment"
  std::string material;  ///< the original material's name ("" for the environment)
  double original_value = 0.0;
  double required_value = 0.0;  ///< for the scaled system
  double alpha_exponent = 0.0;
  double lambda_exponent = 0.0;
  /// Environment conditions only: what the lab provides (gravity: n G).
  std::optional<double> provided_value;
  std::string group;    ///< dimensionless group kept
  std::string formula;  ///< the condition, for reports
};

/// Every condition the scene's effects impose at these scale variables, in effect_rules() order
/// (particles before wall). An effect that is not listed contributes nothing.
std::vector<Condition> similarity_conditions(const Scene& scene, const ScaleVariables& variables);

/// The value of `property` for a material (and the fluid around it, for fluid properties);
/// empty when the material (or fluid) does not know it. Not for gravity_acceleration.
std::optional<double> property_value(Property property, const SceneMaterial& material,
                                     const std::optional<Fluid>& fluid = std::nullopt);

/// log(candidate / required) for a candidate lab material (and lab fluid, for fluid effects);
/// 0 means the condition holds. Environment conditions ignore the candidate: log(provided /
/// required). Empty when the candidate does not know the property (e.g. unknown damping).
std::optional<double> mismatch(const Condition& condition, const SceneMaterial& candidate,
                               const std::optional<Fluid>& lab_fluid = std::nullopt);

/// The material that meets every particle (or wall) condition exactly with the original's
/// Poisson ratio and density: Y' = Y K'/K, A' = lambda A, the other properties as required.
SceneMaterial ideal_scaled_material(const SceneMaterial& original, const std::vector<Condition>& conditions,
                                    const std::string& subject);
/// The fluid that meets the particles' fluid conditions exactly around particles of density
/// `scaled_particle_density_kg_m3` (stokes_drag: eta_f' = (required eta_f/rho) rho'; buoyancy:
/// rho_f' = (required rho_f/rho) rho'); the other fields are those of `original`.
Fluid ideal_scaled_fluid(const Fluid& original, const std::vector<Condition>& conditions,
                         double scaled_particle_density_kg_m3);

struct ScaledLength {
  std::string name;  ///< "particle_radius", "particle_diameter", or the scene's name
  double original_m = 0.0;
  double scaled_m = 0.0;
};

struct ScaledTime {
  double original_s = 0.0;
  double scaled_s = 0.0;
};

/// One collision at one impact speed: the original system, the correctly scaled one (ideal
/// material, radius alpha R, speed g alpha/lambda) and the naively scaled one (same material).
struct CollisionComparison {
  std::string pair;  ///< "particle-particle" or "particle-wall"
  double impact_speed_m_s = 0.0;
  double scaled_impact_speed_m_s = 0.0;     ///< g alpha / lambda
  CollisionResult original, scaled, naive;  ///< each carries its beta and restitution
  double original_duration_s = 0.0;
  double scaled_duration_s = 0.0;
};

struct NaiveScaling {
  /// beta(naive) / beta(original), computed through contact.hpp (make_contact, collision_scales)
  /// for the scene's particles with radius alpha R and speed g alpha/lambda. Empty without hertz.
  std::optional<double> beta_factor;
  /// The same from the exponents: beta ~ A (kappa/m)^(2/5) g^(1/5), kappa/m ~ R^(-5/2) (Eq. 7),
  /// so the factor is alpha^(-1) (alpha/lambda)^(1/5): alpha^(-9/10) with gravity and n = 1.
  std::optional<double> beta_factor_formula;
  std::vector<CollisionComparison> collisions;  ///< empty unless viscoelastic is listed
  std::string note;                             ///< why no collisions were solved, when none were
};

struct SimilarityOptions {
  EndCriterion criterion = kDefaultEndCriterion;
  /// Options of the collision solves. rel_tol is tighter than the solver's default: with 1e-11
  /// the solver's answer jumps by ~1e-11 between betas one ulp apart (a different step sequence),
  /// which would hide the invariance of the correctly scaled collision. 1e-12 is the tightest the
  /// automatic method solves with the explicit rk_table pair (docs/collision.md): the restitutions
  /// move by at most 2.6e-13 against the CVODE solves at 5e-14 used before, the invariance of the
  /// shipped examples is 1e-16, and a default plan takes 35 % fewer instructions
  /// (docs/PERFORMANCE.md, "Plan").
  CollisionOptions collision = [] {
    CollisionOptions o;
    o.rel_tol = 1e-12;
    return o;
  }();
  /// Impact speeds sampled in [min, max] (geometrically spaced), >= 1; one when min == max.
  int speed_samples = 3;
  void validate() const;
};

struct SimilarityReport {
  EndCriterion criterion = kDefaultEndCriterion;  ///< of the collisions solved (SimilarityOptions)
  ScaleChoice scale;
  std::vector<Effect> effects;
  std::vector<Condition> conditions;
  std::vector<std::string> dimensionless_groups;
  std::vector<ScaledLength> lengths;
  std::vector<ScaledTime> observation_times;
  NaiveScaling naive;
  long collision_solves = 0;
  std::vector<std::string> warnings;  ///< scale-choice and model-validity warnings
};

/// Everything `grainscale scale` reports. Solves collisions (with options.collision) only when
/// viscoelastic is listed.
SimilarityReport analyse_similarity(const Scene& scene, const ScaleOverrides& overrides = {},
                                    const SimilarityOptions& options = {});

}  // namespace grainscale
