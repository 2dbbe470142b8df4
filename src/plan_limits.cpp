// The physical limits of a plan and its mismatch budget (plan_limits.hpp). Formulas: limits.hpp,
// cited in docs/limits.md; thresholds are its named constants.
#include "plan_limits.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "grainscale/contact.hpp"
#include "grainscale/limits.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale::detail {
namespace {

std::string brief(double v) { return format_significant(v, 3); }

ContactPair equal_spheres(const SceneMaterial& m, double radius_m) {
  const Body b = Body::sphere(m.elastic(), radius_m);
  return make_contact(b, b, 0.0);
}

double sphere_mass_kg(const SceneMaterial& m, double radius_m) {
  return 4.0 / 3.0 * M_PI * std::pow(radius_m, 3) * m.density_kg_m3;
}

double largest_length_m(const Scene& s) {
  double largest = s.particle_radius_m ? 2.0 * *s.particle_radius_m : 0.0;
  for (const NamedLength& l : s.lengths) largest = std::max(largest, l.value_m);
  return largest;
}

// The lab fluid: the one the search chose, else (no fluids to choose from) the scene's own.
std::optional<Fluid> lab_fluid_of(const Scene& scene, const CandidateMatch& best) {
  if (best.lab_fluid) return Fluid{best.lab_fluid->dynamic_viscosity_pa_s, best.lab_fluid->density_kg_m3};
  return scene.fluid;
}

struct System {
  const SceneMaterial* material;
  double radius_m, gravity_m_s2, min_speed_m_s, max_speed_m_s;
  std::optional<Fluid> fluid;
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Without its own yield strength, the original's first-yield speed is bounded by the database
// rows that share its name ("steel" -> every steel), else its category: the weakest and the
// strongest of them, with the original's elastic constants, radius and density.
std::string yield_bound_note(const System& o, const std::string& category, const std::vector<Material>& rows) {
  const std::string key = lower(o.material->name);
  std::vector<const Material*> named, same_category;
  for (const Material& m : rows) {
    if (!m.yield_strength_pa) continue;
    if (lower(m.name).find(key) != std::string::npos) named.push_back(&m);
    if (!category.empty() && m.category == category) same_category.push_back(&m);
  }
  const std::vector<const Material*>& set = named.empty() ? same_category : named;
  if (set.empty()) return "";
  const auto [lo, hi] = std::minmax_element(set.begin(), set.end(), [](const Material* a, const Material* b) {
    return *a->yield_strength_pa < *b->yield_strength_pa;
  });
  SceneMaterial weak = *o.material, strong = *o.material;
  weak.yield_strength_pa = (*lo)->yield_strength_pa;
  strong.yield_strength_pa = (*hi)->yield_strength_pa;
  const double v_lo = *first_yield_speed_m_s(weak, o.radius_m), v_hi = *first_yield_speed_m_s(strong, o.radius_m);
  return "; with the yield strengths of the database's " +
         (named.empty() ? category + " rows" : "rows named '" + o.material->name + "'") + " (" +
         brief(*weak.yield_strength_pa) + " Pa, " + (*lo)->name + ", to " + brief(*strong.yield_strength_pa) + " Pa, " +
         (*hi)->name + ") it would first yield above " + brief(v_lo) + " to " + brief(v_hi) +
         " m/s (the scene's impact speeds reach " + brief(o.max_speed_m_s) + " m/s)";
}

// The rows yield_bound_note can pick for the original material: the same test as there.
bool bounds_yield_of(const SceneMaterial& original, const std::string& key, const Material& m) {
  return m.yield_strength_pa && (lower(m.name).find(key) != std::string::npos ||
                                 (!original.category.empty() && m.category == original.category));
}

void assess_yield(const Scene& scene, const System& o, const System& l, const CandidateMatch& best,
                  const std::vector<Material>& rows, PlanLimits& p, std::vector<std::string>& warnings) {
  p.original_yield_speed_m_s = first_yield_speed_m_s(*o.material, o.radius_m);
  p.lab_yield_speed_m_s = best.lab_yield_speed_m_s;
  const std::string& name = o.material->name;
  if (p.original_yield_speed_m_s) {
    const bool plastic = o.max_speed_m_s > *p.original_yield_speed_m_s;
    p.notes.push_back("the original " + name + " (yield strength " + brief(*o.material->yield_strength_pa) +
                      " Pa) first yields above " + brief(*p.original_yield_speed_m_s) + " m/s" +
                      (plastic ? ": its collisions up to " + brief(o.max_speed_m_s) +
                                     " m/s are partly plastic, so the viscoelastic model is an idealisation there"
                               : ", above the scene's impact speeds"));
    if (plastic) warnings.push_back("original system: " + p.notes.back());
  } else {
    p.notes.push_back("the original " + name +
                      " has no yield strength in the database, so its first-yield speed is "
                      "not known" +
                      yield_bound_note(o, o.material->category, rows));
  }
  if (p.lab_yield_speed_m_s) {
    p.notes.push_back("the recommended " + best.material.name + " first yields above " + brief(*p.lab_yield_speed_m_s) +
                      " m/s (lab impact speeds up to " + brief(l.max_speed_m_s) + " m/s)");
  } else if (scene.has(Effect::hertz)) {
    p.notes.push_back("the recommended " + best.material.name +
                      " has no yield strength: plasticity of the lab "
                      "collisions was not checked");
  }
}

void assess_fluid(const Scene& scene, const System& s, bool lab, PlanLimits& p, std::vector<std::string>& warnings) {
  if (!scene.has(Effect::stokes_drag) && !scene.has(Effect::buoyancy)) return;
  const std::string who = lab ? "lab" : "original";
  if (!s.fluid || !s.fluid->viscosity_pa_s) {
    p.notes.push_back(who + " fluid viscosity unknown: Reynolds and Stokes numbers not computed");
    return;
  }
  const double mu = *s.fluid->viscosity_pa_s, rho_p = s.material->density_kg_m3;
  const double st = collision_stokes_number(rho_p, s.max_speed_m_s, 2.0 * s.radius_m, mu);
  (lab ? p.lab_stokes_number : p.original_stokes_number) = st;
  if (st < kCollisionStokesReboundThreshold) {
    warnings.push_back(who + " system: collision Stokes number rho_p v d / (9 mu) = " + brief(st) +
                       " at the highest impact speed is below " + brief(kCollisionStokesReboundThreshold) +
                       ": collisions are lubricated and barely rebound, so the dry restitutions do not apply");
  }
  if (!s.fluid->density_kg_m3 || *s.fluid->density_kg_m3 == rho_p) {
    p.notes.push_back(who +
                      " fluid density unknown (or equal to the particles'): settling Reynolds number not computed");
    return;
  }
  const TerminalSettling t =
      settling_terminal_speed_with_correction(rho_p, *s.fluid->density_kg_m3, mu, s.radius_m, s.gravity_m_s2);
  (lab ? p.lab_settling_speed_m_s : p.original_settling_speed_m_s) = t.speed_m_s;
  (lab ? p.lab_settling_reynolds : p.original_settling_reynolds) = t.reynolds;
  if (t.reynolds > 1.0) {
    warnings.push_back(who + " system: settling Reynolds number " + brief(t.reynolds) +
                       " > 1: the Stokes drag law is off by " + brief(100.0 * stokes_drag_relative_error(t.reynolds)) +
                       " % there (Schiller-Naumann" + (t.within_correlation_range ? "" : ", beyond its range") + ")");
  }
}

void assess_adhesion(const Scene& scene, const System& s, bool lab, double tolerance, PlanLimits& p,
                     std::vector<std::string>& warnings) {
  if (!scene.has(Effect::cohesion_jkr)) return;
  const std::string who = lab ? "lab" : "original";
  if (!s.material->surface_energy_j_m2) {
    p.notes.push_back(who + " " + s.material->name +
                      ": surface energy unknown, sticking speed and Bond number not computed");
    return;
  }
  const double w = work_of_adhesion_same_material_j_m2(*s.material->surface_energy_j_m2);
  const ContactPair pair = equal_spheres(*s.material, s.radius_m);
  const double vs =
      jkr_sticking_speed_m_s(w, pair.effective_modulus_pa, pair.effective_radius_m, pair.effective_mass_kg);
  const double bond = bond_number(jkr_pull_off_force_n(w, pair.effective_radius_m),
                                  sphere_mass_kg(*s.material, s.radius_m) * s.gravity_m_s2);
  (lab ? p.lab_sticking_speed_m_s : p.original_sticking_speed_m_s) = vs;
  (lab ? p.lab_bond_number : p.original_bond_number) = bond;
  if (s.min_speed_m_s < vs) {
    warnings.push_back(who + " system: impact speeds below the JKR sticking speed " + brief(vs) + " m/s (speeds from " +
                       brief(s.min_speed_m_s) +
                       " m/s) end stuck: the printed restitutions, "
                       "which ignore adhesion, do not hold there");
  }
  if (lab && p.original_bond_number && std::abs(bond / *p.original_bond_number - 1.0) > tolerance) {
    warnings.push_back("Bond number (JKR pull-off / weight): original " + brief(*p.original_bond_number) + ", lab " +
                       brief(bond) + ": cohesion relative to weight is not kept");
  }
}

void assess_centrifuge(const Scene& scene, const System& l, const CandidateMatch& best, PlanLimits& p,
                       std::vector<std::string>& warnings) {
  const double n = best.scale.centrifuge_factor;
  if (n <= 1.0 || !scene.gravity_m_s2) return;
  if (!scene.lab.centrifuge_radius_m) {
    p.notes.push_back("centrifuge at n = " + brief(n) +
                      ": Coriolis accelerations and the gravity variation over the "
                      "model height were not checked (give /lab/centrifuge_radius)");
    return;
  }
  const double r = *scene.lab.centrifuge_radius_m;
  const double omega = centrifuge_angular_speed_rad_s(n, *scene.gravity_m_s2, r);
  p.coriolis_ratio = coriolis_ratio(omega, l.max_speed_m_s, n, *scene.gravity_m_s2);
  const double height = best.scale.alpha * largest_length_m(scene);
  p.gravity_variation = gravity_variation_over_height(height, r);
  p.notes.push_back("centrifuge at n = " + brief(n) + ", arm radius " + brief(r) + " m: Omega = " + brief(omega) +
                    " rad/s, Coriolis ratio 2 Omega v / (n G) = " + brief(*p.coriolis_ratio) +
                    " at the highest lab speed, gravity variation h / r = " + brief(*p.gravity_variation) +
                    " over the model height " + brief(height) + " m");
  if (*p.coriolis_ratio > kCentrifugeMaxCoriolisRatio) {
    warnings.push_back("centrifuge: Coriolis ratio " + brief(*p.coriolis_ratio) + " > " +
                       brief(kCentrifugeMaxCoriolisRatio) +
                       " (docs/limits.md): Coriolis accelerations distort the "
                       "lab motion at the highest speeds");
  }
  if (*p.gravity_variation > kCentrifugeMaxHeightOverRadius) {
    warnings.push_back("centrifuge: gravity varies by h / r = " + brief(*p.gravity_variation) + " > " +
                       brief(kCentrifugeMaxHeightOverRadius) + " over the model height");
  }
}

std::string advice_for(Property p) {
  switch (p) {
    case Property::elastic_constant:
      return "choose a material closer in K = Y/(rho(1-nu^2)), or free alpha or the centrifuge factor to absorb it";
    case Property::damping:
      return "measure A (restitution against impact speed, grainscale fit-damping) or choose a material whose A is "
             "known";
    case Property::friction:
    case Property::rolling_friction: return "measure the pair's coefficient; adjust it by surface finish or coating";
    case Property::surface_energy_over_density:
      return "adjust adhesion by surface treatment, humidity or coating, or choose another material";
    case Property::fluid_viscosity_over_density:
    case Property::fluid_density_ratio:
      return "choose another lab fluid (glycerol-water mixtures and silicone oils span decades of viscosity)";
    case Property::gravity_acceleration: return "change the centrifuge factor";
  }
  return "";
}

}  // namespace

std::vector<Material> rows_for_limits(const Scene& scene, const std::vector<Material>& rows) {
  const std::string key = lower(scene.particles.name);
  std::vector<Material> out;
  for (const Material& m : rows) {
    if (bounds_yield_of(scene.particles, key, m)) out.push_back(m);
  }
  return out;
}

PlanLimits assess_limits(const Scene& scene, const CandidateMatch& best, double tolerance,
                         const std::vector<Material>& rows, std::vector<std::string>& warnings) {
  PlanLimits p;
  if (!scene.particle_radius_m) return p;
  const double g0 = scene.gravity_m_s2.value_or(0.0);
  const double speed_factor = best.scale.alpha / best.scale.time_factor;
  const double vmin = scene.impact_speeds ? scene.impact_speeds->min_m_s : 0.0;
  const double vmax = scene.impact_speeds ? scene.impact_speeds->max_m_s : 0.0;
  const System original{&scene.particles, *scene.particle_radius_m, g0, vmin, vmax, scene.fluid};
  const System lab{&best.material,
                   best.scale.alpha * *scene.particle_radius_m,
                   best.scale.centrifuge_factor * g0,
                   vmin * speed_factor,
                   vmax * speed_factor,
                   lab_fluid_of(scene, best)};
  p.particle_mass_kg = sphere_mass_kg(best.material, lab.radius_m);
  const std::optional<long long> count =
      scene.lab.particle_count
          ? scene.lab.particle_count
          : (scene.simulation ? std::optional<long long>(scene.simulation->particle_count) : std::nullopt);
  if (count) p.bed_mass_kg = static_cast<double>(*count) * *p.particle_mass_kg;
  if (scene.impact_speeds) {
    p.original_max_impact_speed_m_s = vmax;
    p.lab_max_impact_speed_m_s = lab.max_speed_m_s;
    if (scene.has(Effect::hertz)) assess_yield(scene, original, lab, best, rows, p, warnings);
    assess_fluid(scene, original, false, p, warnings);
    assess_fluid(scene, lab, true, p, warnings);
    if (g0 > 0.0) {
      assess_adhesion(scene, original, false, tolerance, p, warnings);
      assess_adhesion(scene, lab, true, tolerance, p, warnings);
    }
  }
  assess_centrifuge(scene, lab, best, p, warnings);
  return p;
}

std::vector<MismatchEntry> mismatch_budget(const Scene& scene, const CandidateMatch& best, const PlanLimits& limits) {
  std::vector<MismatchEntry> out;
  for (const ConditionMismatch& m : best.mismatches) {
    if (m.condition.subject == "environment") continue;
    const std::string group = m.condition.group + " (" + (m.condition.subject == "wall" ? "wall " : "") +
                              to_string(m.condition.property) + ")";
    if (!m.log_ratio) {
      out.push_back({group, m.condition.required_value, std::nullopt, std::nullopt,
                     "unknown for " + best.material.name + ": " + advice_for(m.condition.property)});
    } else if (std::abs(std::expm1(*m.log_ratio)) > 1e-9) {
      out.push_back({group, m.condition.required_value, m.candidate_value, std::expm1(*m.log_ratio),
                     advice_for(m.condition.property)});
    }
  }
  auto add = [&](const std::string& group, std::optional<double> o, std::optional<double> l,
                 const std::string& advice) {
    if (!o && !l) return;
    std::optional<double> err;
    if (o && l && *o != 0.0) err = *l / *o - 1.0;
    if (err && std::abs(*err) <= 1e-9) return;
    out.push_back({group, o, l, err, advice});
  };
  if (scene.has(Effect::coulomb_friction)) {
    add("tangential / normal contact stiffness 2(1-nu)/(2-nu) (Mindlin)",
        tangential_normal_stiffness_ratio(scene.particles.poisson_ratio),
        tangential_normal_stiffness_ratio(best.material.poisson_ratio),
        "a Poisson-ratio mismatch changes the sticking phase of frictional contacts; choose a closer nu if it matters");
  }
  if (limits.original_yield_speed_m_s || limits.lab_yield_speed_m_s) {
    auto ratio = [](std::optional<double> v, std::optional<double> vy) -> std::optional<double> {
      if (v && vy && *vy > 0.0) return *v / *vy;
      return std::nullopt;
    };
    add("highest impact speed / first-yield speed",
        ratio(limits.original_max_impact_speed_m_s, limits.original_yield_speed_m_s),
        ratio(limits.lab_max_impact_speed_m_s, limits.lab_yield_speed_m_s),
        "above 1 the collisions are partly plastic: lower the speeds or choose a harder material");
  }
  add("Bond number (JKR pull-off / weight)", limits.original_bond_number, limits.lab_bond_number,
      "match the surface energy over density condition, or treat the surfaces");
  add("collision Stokes number rho_p v d / (9 mu)", limits.original_stokes_number, limits.lab_stokes_number,
      "below about 10 collisions are lubricated; choose a fluid that keeps the original's regime");
  add("settling Reynolds number", limits.original_settling_reynolds, limits.lab_settling_reynolds,
      "above 1 Stokes drag underestimates the drag; keep Re on the same side of 1");
  return out;
}

}  // namespace grainscale::detail
