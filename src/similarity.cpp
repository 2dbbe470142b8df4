#include "grainscale/similarity.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>

#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Three significant digits, for warnings.
std::string brief(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Largest scene length: every named length and the particle diameter.
double largest_length_m(const Scene& s) {
  double largest = s.particle_radius_m ? 2.0 * *s.particle_radius_m : 0.0;
  for (const NamedLength& l : s.lengths) largest = std::max(largest, l.value_m);
  return largest;
}

ScaleVariable choose_alpha(const Scene& s, const ScaleOverrides& o, std::vector<std::string>& warnings) {
  double lo = 0.0, hi = kInf;
  std::string why;
  const double largest = largest_length_m(s);
  if (s.lab.max_length_m && largest > 0.0) {
    hi = std::min(hi, *s.lab.max_length_m / largest);
    why +=
        "/lab/max_length: alpha <= " + format_number(*s.lab.max_length_m) + " m / " + format_number(largest) + " m; ";
  }
  if (s.particle_radius_m) {
    const double r = *s.particle_radius_m;
    if (s.lab.min_particle_radius_m) {
      lo = std::max(lo, *s.lab.min_particle_radius_m / r);
      why += "/lab/min_particle_radius: alpha >= " + format_number(*s.lab.min_particle_radius_m) + " m / " +
             format_number(r) + " m; ";
    }
    if (s.lab.max_particle_radius_m) {
      hi = std::min(hi, *s.lab.max_particle_radius_m / r);
      why += "/lab/max_particle_radius: alpha <= " + format_number(*s.lab.max_particle_radius_m) + " m / " +
             format_number(r) + " m; ";
    }
  }
  const bool bounded = !why.empty();
  if (bounded) why.resize(why.size() - 2);

  ScaleVariable a;
  a.name = "alpha";
  if (o.alpha) {
    if (!(std::isfinite(*o.alpha) && *o.alpha > 0.0)) {
      throw InputError("alpha override = " + format_number(*o.alpha) + " is out of range: must be > 0");
    }
    a.value = *o.alpha;
    a.reason = "given on the command line";
    if (bounded && (a.value < lo || a.value > hi)) {
      warnings.push_back("alpha = " + format_number(a.value) + " violates the lab bounds (" + why + ")");
    }
    return a;
  }
  if (s.lab.alpha) {
    a.value = *s.lab.alpha;
    a.reason = "/lab/alpha";
    return a;
  }
  if (!bounded) {
    throw InputError(
        "/lab: no alpha: give /lab/alpha, or bounds (/lab/max_length, "
        "/lab/min_particle_radius, /lab/max_particle_radius), or --alpha");
  }
  if (lo > hi) {
    throw InputError("/lab: the bounds leave no alpha: they need " + format_number(lo) +
                     " <= alpha <= " + format_number(hi) + " (" + why + ")");
  }
  a.status = VariableStatus::bounded;
  a.value = std::clamp(1.0, lo, hi);
  a.reason = "the value closest to 1 (the mildest scaling) inside the lab bounds: " + why;
  if (lo > 0.0) a.min = lo;
  if (std::isfinite(hi)) a.max = hi;
  return a;
}

ScaleVariable choose_centrifuge(const Scene& s, const ScaleOverrides& o) {
  ScaleVariable n;
  n.name = "centrifuge_factor";
  if (!s.has(Effect::gravity)) {
    if (o.centrifuge_factor) {
      throw InputError("centrifuge factor override: the scene has no gravity effect, so it has no effect");
    }
    n.status = VariableStatus::not_applicable;
    n.reason = "no gravity effect";
    return n;
  }
  if (o.centrifuge_factor) {
    if (!(std::isfinite(*o.centrifuge_factor) && *o.centrifuge_factor >= 1.0)) {
      throw InputError("centrifuge factor override = " + format_number(*o.centrifuge_factor) +
                       " is out of range: must be >= 1");
    }
    n.value = *o.centrifuge_factor;
    n.reason = "given on the command line";
    return n;
  }
  n.value = s.lab.centrifuge_min;
  if (s.lab.centrifuge_max > s.lab.centrifuge_min) {
    n.status = VariableStatus::bounded;
    n.min = s.lab.centrifuge_min;
    n.max = s.lab.centrifuge_max;
    n.reason = "/lab/centrifuge_factor range; default: its minimum";
  } else {
    n.reason = s.lab.centrifuge_min == 1.0 ? "no centrifuge (default 1)" : "/lab/centrifuge_factor";
  }
  return n;
}

ScaleVariable choose_time_factor(const Scene& s, const ScaleOverrides& o, const ScaleVariable& alpha,
                                 const ScaleVariable& n) {
  ScaleVariable t;
  t.name = "time_factor";
  if (s.has(Effect::gravity)) {
    if (o.time_factor) {
      throw InputError("time factor override: the gravity effect fixes it (lambda = sqrt(alpha / n))");
    }
    // Lab gravity n G must equal the scaled acceleration G alpha^a lambda^l (gravity rule).
    const EffectRule& g = rule_for(Effect::gravity);
    t.value = std::pow(n.value / std::pow(alpha.value, g.alpha_exponent), 1.0 / g.lambda_exponent);
    t.status = VariableStatus::fixed_by_effect;
    t.reason = std::string("gravity: ") + g.condition;
    return t;
  }
  if (o.time_factor) {
    if (!(std::isfinite(*o.time_factor) && *o.time_factor > 0.0)) {
      throw InputError("time factor override = " + format_number(*o.time_factor) + " is out of range: must be > 0");
    }
    t.value = *o.time_factor;
    t.reason = "given on the command line";
    return t;
  }
  if (s.lab.time_factor) {
    t.value = *s.lab.time_factor;
    t.reason = "/lab/time_factor";
    return t;
  }
  t.status = VariableStatus::free;
  t.value = alpha.value;
  t.reason =
      "free (no gravity); default lambda = alpha keeps every speed, so the elastic "
      "constant stays as it is";
  return t;
}

std::optional<double> fluid_ratio(const std::optional<Fluid>& fluid, std::optional<double> Fluid::*field,
                                  double density) {
  if (!fluid || !((*fluid).*field)) return std::nullopt;
  return *((*fluid).*field) / density;
}

void add_material_condition(std::vector<Condition>& out, const EffectRule& rule, const ScaleVariables& v,
                            const SceneMaterial& m, const std::optional<Fluid>& fluid, const std::string& subject) {
  const std::optional<double> value = property_value(rule.property, m, fluid);
  if (!value) {
    throw InputError("/" + subject + "/material: the effect " + std::string(to_string(rule.effect)) + " needs " +
                     to_string(rule.property) + ", which material \"" + m.name + "\" does not have");
  }
  Condition c;
  c.effect = rule.effect;
  c.property = rule.property;
  c.subject = subject;
  c.material = m.name;
  c.original_value = *value;
  c.required_value = *value * scale_factor(rule, v);
  c.alpha_exponent = rule.alpha_exponent;
  c.lambda_exponent = rule.lambda_exponent;
  c.group = rule.group;
  c.formula = rule.condition;
  out.push_back(c);
}

std::vector<double> speed_samples(const SpeedRange& r, int samples) {
  if (r.max_m_s == r.min_m_s || samples == 1) return {r.min_m_s};
  std::vector<double> out;
  for (int i = 0; i < samples; ++i) {
    const double f = static_cast<double>(i) / (samples - 1);
    out.push_back(i == samples - 1 ? r.max_m_s : r.min_m_s * std::pow(r.max_m_s / r.min_m_s, f));
  }
  return out;
}

ContactPair pair_of(const SceneMaterial& particle, double radius_m, const std::optional<SceneMaterial>& wall) {
  const Body a = Body::sphere(particle.elastic(), radius_m);
  return make_contact(a, wall ? Body::wall(wall->elastic()) : a);
}

}  // namespace

const char* to_string(VariableStatus s) {
  switch (s) {
    case VariableStatus::fixed: return "fixed";
    case VariableStatus::fixed_by_effect: return "fixed_by_effect";
    case VariableStatus::bounded: return "bounded";
    case VariableStatus::free: return "free";
    case VariableStatus::not_applicable: return "not_applicable";
  }
  return "?";
}

std::vector<std::string> ScaleChoice::free_variables() const {
  std::vector<std::string> out;
  for (const ScaleVariable* v : {&alpha, &time_factor, &centrifuge_factor}) {
    if (v->status == VariableStatus::bounded || v->status == VariableStatus::free) out.push_back(v->name);
  }
  return out;
}

ScaleChoice choose_scale_variables(const Scene& scene, const ScaleOverrides& overrides) {
  ScaleChoice c;
  c.alpha = choose_alpha(scene, overrides, c.warnings);
  c.centrifuge_factor = choose_centrifuge(scene, overrides);
  c.time_factor = choose_time_factor(scene, overrides, c.alpha, c.centrifuge_factor);
  c.values = {c.alpha.value, c.time_factor.value, c.centrifuge_factor.value};
  return c;
}

double scale_factor(const EffectRule& rule, const ScaleVariables& v) {
  return std::pow(v.alpha, rule.alpha_exponent) * std::pow(v.time_factor, rule.lambda_exponent);
}

std::optional<double> property_value(Property p, const SceneMaterial& m, const std::optional<Fluid>& fluid) {
  switch (p) {
    case Property::gravity_acceleration: return std::nullopt;
    case Property::elastic_constant: return elastic_constant_m2_s2(m.elastic());
    case Property::damping: return m.damping_s;
    case Property::friction: return m.friction;
    case Property::rolling_friction: return m.rolling_friction;
    case Property::surface_energy_over_density:
      if (!m.surface_energy_j_m2) return std::nullopt;
      return *m.surface_energy_j_m2 / m.density_kg_m3;
    case Property::fluid_viscosity_over_density: return fluid_ratio(fluid, &Fluid::viscosity_pa_s, m.density_kg_m3);
    case Property::fluid_density_ratio: return fluid_ratio(fluid, &Fluid::density_kg_m3, m.density_kg_m3);
  }
  return std::nullopt;
}

std::vector<Condition> similarity_conditions(const Scene& scene, const ScaleVariables& v) {
  std::vector<Condition> out;
  for (const EffectRule& rule : effect_rules()) {
    if (!scene.has(rule.effect)) continue;
    switch (rule.subject) {
      case Subject::environment: {
        if (!scene.gravity_m_s2) throw InputError("/gravity: is required by the effect gravity");
        Condition c;
        c.effect = rule.effect;
        c.property = rule.property;
        c.subject = "environment";
        c.original_value = *scene.gravity_m_s2;
        c.required_value = *scene.gravity_m_s2 * scale_factor(rule, v);
        c.provided_value = v.centrifuge_factor * *scene.gravity_m_s2;
        c.alpha_exponent = rule.alpha_exponent;
        c.lambda_exponent = rule.lambda_exponent;
        c.group = rule.group;
        c.formula = rule.condition;
        out.push_back(c);
        break;
      }
      case Subject::particles: add_material_condition(out, rule, v, scene.particles, scene.fluid, "particles"); break;
      case Subject::particles_and_wall:
        add_material_condition(out, rule, v, scene.particles, scene.fluid, "particles");
        if (scene.wall) add_material_condition(out, rule, v, *scene.wall, scene.fluid, "wall");
        break;
    }
  }
  return out;
}

std::optional<double> mismatch(const Condition& c, const SceneMaterial& candidate,
                               const std::optional<Fluid>& lab_fluid) {
  if (c.subject == "environment") {
    if (!c.provided_value) return std::nullopt;
    return std::log(*c.provided_value / c.required_value);
  }
  const std::optional<double> value = property_value(c.property, candidate, lab_fluid);
  if (!value) return std::nullopt;
  return std::log(*value / c.required_value);
}

SceneMaterial ideal_scaled_material(const SceneMaterial& original, const std::vector<Condition>& conditions,
                                    const std::string& subject) {
  SceneMaterial m = original;
  m.name = original.name + " (ideal scaled)";
  m.source = "computed: meets every condition with the original Poisson ratio and density";
  for (const Condition& c : conditions) {
    if (c.subject != subject) continue;
    switch (c.property) {
      case Property::elastic_constant:
        m.youngs_modulus_pa = original.youngs_modulus_pa * (c.required_value / c.original_value);
        break;
      case Property::damping: m.damping_s = c.required_value; break;
      case Property::friction: m.friction = c.required_value; break;
      case Property::rolling_friction: m.rolling_friction = c.required_value; break;
      case Property::surface_energy_over_density: m.surface_energy_j_m2 = c.required_value * m.density_kg_m3; break;
      case Property::gravity_acceleration:
      case Property::fluid_viscosity_over_density:
      case Property::fluid_density_ratio: break;  // met by the lab (gravity) or the lab fluid, not by the material
    }
  }
  return m;
}

Fluid ideal_scaled_fluid(const Fluid& original, const std::vector<Condition>& conditions,
                         double scaled_particle_density_kg_m3) {
  Fluid f = original;
  for (const Condition& c : conditions) {
    if (c.subject != "particles") continue;
    if (c.property == Property::fluid_viscosity_over_density) {
      f.viscosity_pa_s = c.required_value * scaled_particle_density_kg_m3;
    } else if (c.property == Property::fluid_density_ratio) {
      f.density_kg_m3 = c.required_value * scaled_particle_density_kg_m3;
    }
  }
  return f;
}

void SimilarityOptions::validate() const {
  collision.validate();
  if (speed_samples < 1) {
    throw InputError("speed_samples = " + std::to_string(speed_samples) + " is out of range: must be >= 1");
  }
}

SimilarityReport analyse_similarity(const Scene& scene, const ScaleOverrides& overrides,
                                    const SimilarityOptions& options) {
  options.validate();
  scene.validate();
  SimilarityReport r;
  r.criterion = options.criterion;
  r.effects = scene.effects;
  r.scale = choose_scale_variables(scene, overrides);
  r.warnings = r.scale.warnings;
  const ScaleVariables v = r.scale.values;
  r.conditions = similarity_conditions(scene, v);
  for (const EffectRule& rule : effect_rules()) {
    if (scene.has(rule.effect)) r.dimensionless_groups.push_back(rule.group);
  }
  if (scene.has(Effect::hertz) && scene.has(Effect::viscoelastic)) {
    r.dimensionless_groups.push_back("beta (the collision's damping, Eq. 7)");
  }

  if (scene.particle_radius_m) {
    const double radius = *scene.particle_radius_m;
    r.lengths.push_back({"particle_radius", radius, v.alpha * radius});
    r.lengths.push_back({"particle_diameter", 2.0 * radius, v.alpha * 2.0 * radius});
  }
  for (const NamedLength& l : scene.lengths) r.lengths.push_back({l.name, l.value_m, v.alpha * l.value_m});
  for (double t : scene.observation_times_s) r.observation_times.push_back({t, v.time_factor * t});

  if (!scene.has(Effect::hertz)) {
    r.naive.note = "no contact effect (hertz) is listed: no collisions";
    return r;
  }
  // Speeds scale like lengths over times: g' = g alpha / lambda.
  const double speed_factor = v.alpha / v.time_factor;
  {
    // The factor does not depend on A, R or g (Eq. 7); evaluate it with the scene's particles.
    const double radius = scene.particle_radius_m.value_or(1.0);
    const double g = scene.impact_speeds ? scene.impact_speeds->min_m_s : 1.0;
    const ContactPair original = pair_of(scene.particles, radius, std::nullopt);
    const ContactPair naive = pair_of(scene.particles, v.alpha * radius, std::nullopt);
    r.naive.beta_factor = beta_of(1.0, naive.kappa_n_m1_5 / naive.effective_mass_kg, g * speed_factor) /
                          beta_of(1.0, original.kappa_n_m1_5 / original.effective_mass_kg, g);
    r.naive.beta_factor_formula = std::pow(v.alpha, -1.0) * std::pow(speed_factor, 0.2);
  }
  if (scene.impact_speeds) {
    // Model validity (docs/model.md §2.9): quasi-static Hertz needs g << c = sqrt(Y/rho). The ratio is
    // the same in the correctly scaled system (g and c both scale by alpha/lambda).
    double sound_speed = std::sqrt(scene.particles.youngs_modulus_pa / scene.particles.density_kg_m3);
    if (scene.wall) {
      sound_speed = std::min(sound_speed, std::sqrt(scene.wall->youngs_modulus_pa / scene.wall->density_kg_m3));
    }
    const double g = scene.impact_speeds->max_m_s;
    if (g / sound_speed > 0.01) {
      r.warnings.push_back("impact speed " + brief(g) + " m/s / sound speed " + brief(sound_speed) +
                           " m/s = " + brief(g / sound_speed) + " > 0.01: outside the quasi-static Hertz model");
    }
  }
  if (!scene.has(Effect::viscoelastic)) {
    r.naive.note = "viscoelastic is not listed: the collisions are elastic, no collision solved";
    return r;
  }
  if (!scene.particle_radius_m || !scene.impact_speeds) {
    r.naive.note = "no particle radius or impact speeds: no collision solved";
    return r;
  }

  CollisionSolver solver(options.collision);
  const double radius = *scene.particle_radius_m;
  const SceneMaterial ideal = ideal_scaled_material(scene.particles, r.conditions, "particles");
  std::optional<SceneMaterial> ideal_wall;
  if (scene.wall) ideal_wall = ideal_scaled_material(*scene.wall, r.conditions, "wall");

  struct PairCase {
    const char* name;
    std::optional<SceneMaterial> wall, scaled_wall;
  };
  std::vector<PairCase> cases = {{"particle-particle", std::nullopt, std::nullopt}};
  if (scene.wall) cases.push_back({"particle-wall", scene.wall, ideal_wall});

  for (const PairCase& pc : cases) {
    const ContactPair original = pair_of(scene.particles, radius, pc.wall);
    const ContactPair scaled = pair_of(ideal, v.alpha * radius, pc.scaled_wall);
    const ContactPair naive = pair_of(scene.particles, v.alpha * radius, pc.wall);
    for (double g : speed_samples(*scene.impact_speeds, options.speed_samples)) {
      const double g_scaled = g * speed_factor;
      const CollisionScales so = collision_scales(original, g);
      const CollisionScales ss = collision_scales(scaled, g_scaled);
      const CollisionScales sn = collision_scales(naive, g_scaled);
      CollisionComparison cmp;
      cmp.pair = pc.name;
      cmp.impact_speed_m_s = g;
      cmp.scaled_impact_speed_m_s = g_scaled;
      cmp.original = solver.solve(so.beta, options.criterion);
      cmp.scaled = solver.solve(ss.beta, options.criterion);
      cmp.naive = solver.solve(sn.beta, options.criterion);
      r.collision_solves += 3;
      cmp.original_duration_s = cmp.original.duration * so.tau0_s;
      cmp.scaled_duration_s = cmp.scaled.duration * ss.tau0_s;
      // Model validity (docs/model.md §2.9).
      // Validity uses the physical (force-end) duration whatever the criterion (docs/collision.md, "End of the
      // collision").
      double physical_duration_s = cmp.original_duration_s;
      if (options.criterion != EndCriterion::force) {
        const CollisionResult f = solver.solve(so.beta, EndCriterion::force);
        ++r.collision_solves;
        if (f.ended) physical_duration_s = f.duration * so.tau0_s;
      }
      if (cmp.original.ended && *original.damping_s > 0.1 * physical_duration_s) {
        r.warnings.push_back(std::string(pc.name) + " at " + brief(g) + " m/s: A = " + brief(*original.damping_s) +
                             " s > 0.1 x collision time " + brief(physical_duration_s) +
                             " s (force end), outside the viscoelastic model");
      }
      for (const CollisionResult* res : {&cmp.original, &cmp.scaled, &cmp.naive}) {
        if (!res->ended) {
          r.warnings.push_back(std::string(pc.name) + " at " + brief(g) +
                               " m/s: collision (beta = " + brief(res->beta) + ") did not end: " + res->message);
        }
      }
      r.naive.collisions.push_back(cmp);
    }
  }
  return r;
}

}  // namespace grainscale
