#include "grainscale/report.hpp"

#include <nlohmann/json.hpp>

#include "json_values.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "grainscale/terminal_text.hpp"

namespace grainscale {
namespace {

using ojson = nlohmann::ordered_json;

std::string num(double v, int digits = 4) { return format_significant(v, digits); }

std::string signed_percent(double p) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%+.2f %%", p);
  return buf;
}

std::string signed_log(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%+.4f", v);
  return buf;
}

using detail::number_or_null;

ojson bool_or_null(std::optional<bool> v) {
  if (!v) return nullptr;
  return *v;
}

// "particles elastic_constant_m2_s2" -> key "elastic_constant_m2_s2"; wall conditions get a
// "wall_" prefix; the environment keeps the property name.
std::string mismatch_key(const Condition& c) {
  const std::string p = to_string(c.property);
  return c.subject == "wall" ? "wall_" + p : p;
}

std::string condition_label(const Condition& c) {
  return (c.subject == "environment" ? std::string("lab") : c.subject) + " " + to_string(c.property);
}

// The provenance string of a scene material ("Y, nu, rho: ...; A: ...") as a list.
std::vector<std::string> split_sources(const std::string& s) {
  std::vector<std::string> out;
  const char* markers[] = {"; A: ", "; mu: ", "; gamma: ", "; yield: ", "; overridden in the scene: "};
  std::size_t start = 0;
  while (start < s.size()) {
    std::size_t next = std::string::npos, skip = 0;
    for (const char* m : markers) {
      const std::size_t at = s.find(m, start);
      if (at != std::string::npos && at < next) {
        next = at;
        skip = 2;  // drop "; ", keep "A: ..."
      }
    }
    out.push_back(s.substr(start, next == std::string::npos ? std::string::npos : next - start));
    if (next == std::string::npos) break;
    start = next + skip;
  }
  return out;
}

ojson variable_json(const ScaleVariable& v, double value) {
  return {{"value", value},
          {"status", to_string(v.status)},
          {"min", number_or_null(v.min)},
          {"max", number_or_null(v.max)}};
}

ojson material_json(const SceneMaterial& m) {
  return {{"youngs_modulus_pa", m.youngs_modulus_pa},
          {"poisson_ratio", m.poisson_ratio},
          {"density_kg_m3", m.density_kg_m3},
          {"elastic_constant_m2_s2", elastic_constant_m2_s2(m.elastic())},
          {"plane_strain_modulus_pa", m.youngs_modulus_pa / (1.0 - m.poisson_ratio * m.poisson_ratio)},
          {"damping_s", number_or_null(m.damping_s)},
          {"friction", number_or_null(m.friction)},
          {"rolling_friction", number_or_null(m.rolling_friction)},
          {"surface_energy_j_m2", number_or_null(m.surface_energy_j_m2)},
          {"damping_uncertainty_s", number_or_null(m.damping_uncertainty_s)},
          {"damping_flag", m.damping_flag.empty() ? ojson(nullptr) : ojson(m.damping_flag)},
          {"yield_strength_pa", number_or_null(m.yield_strength_pa)}};
}

ojson uncertainty_json(const std::optional<CandidateUncertainty>& u) {
  if (!u) return nullptr;
  ojson conditions = ojson::array();
  for (const ConditionProbability& c : u->conditions) {
    conditions.push_back({{"condition", c.condition}, {"probability_met", number_or_null(c.probability)}});
  }
  return {{"objective_mean", u->objective_mean},
          {"objective_sd", u->objective_sd},
          {"probability_best", u->probability_best},
          {"probability_beats_recommended", u->probability_beats_recommended},
          {"indistinguishable_from_best", u->indistinguishable_from_best},
          {"conditions", conditions}};
}

ojson fluid_json(const std::optional<FluidRecord>& f) {
  if (!f) return nullptr;
  return {{"name", f->name},
          {"temperature_c", f->temperature_c},
          {"density_kg_m3", number_or_null(f->density_kg_m3)},
          {"dynamic_viscosity_pa_s", number_or_null(f->dynamic_viscosity_pa_s)},
          {"source", f->source},
          {"provenance", f->provenance}};
}

ojson limits_json(const PlanLimits& l) {
  return {{"original_max_impact_speed_m_s", number_or_null(l.original_max_impact_speed_m_s)},
          {"lab_max_impact_speed_m_s", number_or_null(l.lab_max_impact_speed_m_s)},
          {"original_yield_speed_m_s", number_or_null(l.original_yield_speed_m_s)},
          {"lab_yield_speed_m_s", number_or_null(l.lab_yield_speed_m_s)},
          {"original_settling_speed_m_s", number_or_null(l.original_settling_speed_m_s)},
          {"lab_settling_speed_m_s", number_or_null(l.lab_settling_speed_m_s)},
          {"original_settling_reynolds", number_or_null(l.original_settling_reynolds)},
          {"lab_settling_reynolds", number_or_null(l.lab_settling_reynolds)},
          {"original_stokes_number", number_or_null(l.original_stokes_number)},
          {"lab_stokes_number", number_or_null(l.lab_stokes_number)},
          {"original_sticking_speed_m_s", number_or_null(l.original_sticking_speed_m_s)},
          {"lab_sticking_speed_m_s", number_or_null(l.lab_sticking_speed_m_s)},
          {"original_bond_number", number_or_null(l.original_bond_number)},
          {"lab_bond_number", number_or_null(l.lab_bond_number)},
          {"coriolis_ratio", number_or_null(l.coriolis_ratio)},
          {"gravity_variation", number_or_null(l.gravity_variation)},
          {"particle_mass_kg", number_or_null(l.particle_mass_kg)},
          {"bed_mass_kg", number_or_null(l.bed_mass_kg)},
          {"notes", l.notes}};
}

ojson budget_json(const std::vector<MismatchEntry>& b) {
  ojson out = ojson::array();
  for (const MismatchEntry& e : b) {
    out.push_back({{"group", e.group},
                   {"original", number_or_null(e.original)},
                   {"lab", number_or_null(e.lab)},
                   {"relative_error", number_or_null(e.relative_error)},
                   {"advice", e.advice}});
  }
  return out;
}

ojson ranking_json(EndCriterion criterion, double tolerance, int samples, unsigned long long seed,
                   const std::string& rule, const std::vector<UnknownSpread>& spreads) {
  ojson sp = ojson::array();
  for (const UnknownSpread& u : spreads) {
    sp.push_back({{"property", u.property},
                  {"category", u.category},
                  {"materials", u.materials},
                  {"log_sd", u.log_sd},
                  {"log_mean", number_or_null(u.log_mean)}});
  }
  return {{"criterion", to_string(criterion)}, {"tolerance", tolerance}, {"uncertainty_samples", samples},
          {"uncertainty_seed", seed},          {"rule", rule},           {"unknown_spreads", sp}};
}

ojson candidate_json(const CandidateMatch& c) {
  ojson j;
  j["rank"] = c.rank;
  j["name"] = c.material.name;
  j["category"] = c.category;
  j["is_original"] = c.is_original;
  j["alpha"] = c.scale.alpha;
  j["time_factor"] = c.scale.time_factor;
  j["centrifuge_factor"] = c.scale.centrifuge_factor;
  j["objective"] = c.objective;
  j["known_objective"] = c.known_objective;
  j["assumed_cost"] = c.assumed_cost;
  j["known_conditions"] = c.known_conditions;
  j["unknown_conditions"] = c.unknown_conditions;
  j["checked_conditions"] = c.known_conditions;
  j["assumed_conditions"] = c.unknown_conditions.size();
  j["uncertainty"] = uncertainty_json(c.uncertainty);
  j["lab_fluid"] = fluid_json(c.lab_fluid);
  j["demotion_reasons"] = c.demotion_reasons;
  ojson mm = ojson::object();
  for (const ConditionMismatch& m : c.mismatches) {
    mm[mismatch_key(m.condition)] = {{"effect", to_string(m.condition.effect)},
                                     {"stage", m.stage},
                                     {"required", m.condition.required_value},
                                     {"candidate", number_or_null(m.candidate_value)},
                                     {"log_ratio", number_or_null(m.log_ratio)},
                                     {"percent", number_or_null(m.percent)}};
  }
  j["mismatch"] = mm;
  j["damping_checked"] = bool_or_null(c.damping_checked);
  if (c.restitution) {
    const RestitutionComparison& r = *c.restitution;
    j["restitution_max_abs_diff"] = r.max_abs_diff;
    j["restitution_mean_abs_diff"] = r.mean_abs_diff;
    ojson rj;
    rj["damping_used"] = r.damping_used;
    rj["source"] = r.restitution_source;
    rj["time_unit"] = r.time_unit;
    rj["time_unit_s"] = r.time_unit_s;
    rj["scaled_time_unit_s"] = r.scaled_time_unit_s;
    rj["original_duration_over_time_unit"] = r.original_duration_over_time_unit;
    rj["scaled_duration_over_time_unit"] = r.scaled_duration_over_time_unit;
    rj["samples"] = ojson::array();
    for (const RestitutionSample& s : r.samples) {
      rj["samples"].push_back({{"impact_speed_m_s", s.impact_speed_m_s},
                               {"scaled_impact_speed_m_s", s.scaled_impact_speed_m_s},
                               {"original_beta", s.original_beta},
                               {"scaled_beta", s.scaled_beta},
                               {"original_restitution", s.original_restitution},
                               {"scaled_restitution", s.scaled_restitution},
                               {"original_duration_s", s.original_duration_s},
                               {"scaled_duration_s", s.scaled_duration_s}});
    }
    j["restitution"] = rj;
  } else {
    j["restitution_max_abs_diff"] = nullptr;
    j["restitution_mean_abs_diff"] = nullptr;
    j["restitution"] = nullptr;
  }
  j["near_tie_with"] = c.near_tie_with;
  j["near_tie_count"] = c.near_tie_count;
  j["material"] = material_json(c.material);
  j["sources"] = split_sources(c.material.source);
  j["warnings"] = c.warnings;
  j["optimizer"] = {{"variables", c.optimizer.variables},
                    {"algorithm", c.optimizer.algorithm},
                    {"start", c.optimizer.start},
                    {"termination", c.optimizer.termination},
                    {"evaluations", c.optimizer.evaluations},
                    {"constraint_satisfied", c.optimizer.constraint_satisfied}};
  return j;
}

ojson plan_json(const Plan& p) {
  ojson d;
  d["schema_version"] = kReportSchemaVersion;
  d["generator"] = "grainscale plan";
  d["scene"] = {{"name", p.scene_name}, {"description", p.scene_description}, {"default_scene", p.default_scene}};
  d["effects"] = ojson::array();
  for (Effect e : p.effects) d["effects"].push_back(to_string(e));
  d["alpha"] = p.scale.alpha;
  d["time_factor"] = p.scale.time_factor;
  d["centrifuge_factor"] = p.scale.centrifuge_factor;
  d["scale_variables"] = {{"alpha", variable_json(p.scene_scale.alpha, p.scale.alpha)},
                          {"time_factor", variable_json(p.scene_scale.time_factor, p.scale.time_factor)},
                          {"centrifuge_factor",
                           variable_json(p.scene_scale.centrifuge_factor, p.scale.centrifuge_factor)}};
  d["objective"] = p.objective;
  d["criterion"] = to_string(p.criterion);
  d["ranking"] = ranking_json(p.criterion, p.tolerance, p.uncertainty_samples, p.uncertainty_seed, p.ranking_rule,
                              p.unknown_spreads);
  d["original_elastic_constant_m2_s2"] = number_or_null(p.original_elastic_constant_m2_s2);
  d["target_elastic_constant_m2_s2"] = number_or_null(p.target_elastic_constant_m2_s2);
  d["lengths"] = ojson::array();
  for (const ScaledLength& l : p.lengths) {
    d["lengths"].push_back({{"name", l.name}, {"original_m", l.original_m}, {"scaled_m", l.scaled_m}});
  }
  d["observation_times"] = ojson::array();
  for (const ScaledTime& t : p.observation_times) {
    d["observation_times"].push_back({{"original_s", t.original_s}, {"scaled_s", t.scaled_s}});
  }
  d["recommended"] = p.candidates.front().material.name;
  d["candidates_considered"] = p.candidates_considered;
  d["candidates"] = ojson::array();
  for (const CandidateMatch& c : p.candidates) d["candidates"].push_back(candidate_json(c));
  d["original_material"] = p.original ? candidate_json(*p.original) : ojson(nullptr);
  d["lab_collisions"] = ojson::array();
  for (const LabCollision& c : p.lab_collisions) {
    d["lab_collisions"].push_back({{"impact_speed_m_s", c.impact_speed_m_s},
                                   {"lab_impact_speed_m_s", c.lab_impact_speed_m_s},
                                   {"original_duration_s", c.original_duration_s},
                                   {"lab_duration_s", c.lab_duration_s},
                                   {"original_restitution", c.original_restitution},
                                   {"lab_restitution", c.lab_restitution}});
  }
  d["camera"] = {{"frames_per_collision", p.frames_per_collision},
                 {"min_frame_rate_hz", number_or_null(p.min_frame_rate_hz)},
                 {"rule", "frames_per_collision / shortest lab collision (at the highest lab impact speed)"}};
  ojson naive;
  naive["beta_factor"] = number_or_null(p.naive.naive.beta_factor);
  naive["beta_factor_rule"] = "alpha^(-1) (alpha/lambda)^(1/5); alpha^(-9/10) with gravity and n = 1";
  naive["collisions"] = ojson::array();
  for (const CollisionComparison& c : p.naive.naive.collisions) {
    naive["collisions"].push_back(
        {{"pair", c.pair},
         {"impact_speed_m_s", c.impact_speed_m_s},
         {"scaled_impact_speed_m_s", c.scaled_impact_speed_m_s},
         {"original_beta", c.original.beta},
         {"naive_beta", c.naive.beta},
         {"original_restitution", c.original.ended ? ojson(c.original.restitution) : ojson(nullptr)},
         {"naive_restitution", c.naive.ended ? ojson(c.naive.restitution) : ojson(nullptr)},
         {"ideal_scaled_restitution", c.scaled.ended ? ojson(c.scaled.restitution) : ojson(nullptr)}});
  }
  naive["note"] = p.naive.naive.note;
  d["naive_scaling"] = naive;
  d["damping_checked"] = bool_or_null(p.damping_checked);
  d["damping_note"] = p.damping_note;
  d["limits"] = limits_json(p.limits);
  d["warnings"] = p.warnings;
  d["mismatch_budget"] = budget_json(p.mismatch_budget);
  return d;
}

// ------------------------------------------------------------------------------------------
// Text
// ------------------------------------------------------------------------------------------

std::string pad(const std::string& s, std::size_t w) {
  return s.size() >= w ? s + " " : s + std::string(w - s.size(), ' ');
}

// At most five names in text output (JSON lists all).
std::string tie_list(const CandidateMatch& c) {
  std::string out;
  for (std::size_t i = 0; i < c.near_tie_with.size() && i < 5; ++i) out += (i ? "; " : "") + c.near_tie_with[i];
  if (c.near_tie_with.size() > 5) out += "; and " + std::to_string(c.near_tie_with.size() - 5) + " more (see --json)";
  return out;
}

std::string mismatch_summary(const CandidateMatch& c);

// "2/3" checked conditions out of all non-environment ones.
std::string checked_cell(const CandidateMatch& c) {
  return std::to_string(c.known_conditions) + "/" + std::to_string(c.known_conditions + c.unknown_conditions.size());
}

std::string probability_cell(const CandidateMatch& c) {
  if (!c.uncertainty) return "-";
  return num(c.uncertainty->probability_best, 2) + (c.uncertainty->indistinguishable_from_best ? " ~" : "");
}

std::string sd_cell(const CandidateMatch& c) { return c.uncertainty ? num(c.uncertainty->objective_sd, 2) : "-"; }

std::string criterion_line(EndCriterion c) {
  return std::string("end criterion: ") + to_string(c) +
         (c == EndCriterion::force ? " (a collision ends when the contact force returns to zero)"
                                   : " (a collision ends when the overlap returns to zero)");
}

std::string uncertainty_line(int samples, unsigned long long seed, double tolerance) {
  if (samples == 0) return "uncertainty: not propagated (--samples 0)";
  return "uncertainty: " + std::to_string(samples) + " Monte Carlo samples (seed " + std::to_string(seed) +
         "); a condition is met within " + num(100.0 * tolerance, 3) +
         " %; ~ marks candidates not distinguishable "
         "from rank 1 (they beat it in >= 5 % of the samples)";
}

std::string original_line(const CandidateMatch& c) {
  std::string out = "  the original material itself (" + c.material.name + "), rank " +
                    (c.rank > 0 ? std::to_string(c.rank) : std::string("-")) + ": alpha " + num(c.scale.alpha, 4) +
                    ", lambda " + num(c.scale.time_factor, 4) + ", n " + num(c.scale.centrifuge_factor, 4) +
                    "; log-ratios:";
  for (const ConditionMismatch& m : c.mismatches) {
    if (m.condition.subject == "environment") continue;
    out += " " + std::string(m.condition.subject == "wall" ? "wall " : "") + to_string(m.condition.property) + " " +
           (m.log_ratio ? signed_log(*m.log_ratio) : "unknown");
  }
  return out + "\n";
}

std::string mismatch_summary(const CandidateMatch& c) {
  std::string out;
  for (const ConditionMismatch& m : c.mismatches) {
    if (m.condition.subject == "environment") continue;
    out += (out.empty() ? "" : ", ") + std::string(m.condition.subject == "wall" ? "wall " : "") +
           to_string(m.condition.property) + " " + (m.percent ? signed_percent(*m.percent) : std::string("unknown"));
  }
  return out;
}

std::string plan_text(const Plan& p) {
  std::ostringstream o;
  const CandidateMatch& best = p.candidates.front();
  o << "experiment plan: " << p.scene_name << (p.default_scene ? "  [embedded default scene]" : "") << "\n";
  o << "effects:";
  for (Effect e : p.effects) o << ' ' << to_string(e);
  o << "\n" << criterion_line(p.criterion) << "\n\nscale variables\n";
  o << "  alpha (lengths x' = alpha x)          " << pad(num(p.scale.alpha, 6), 12)
    << to_string(p.scene_scale.alpha.status) << "\n";
  o << "  time factor lambda (t' = lambda t)    " << pad(num(p.scale.time_factor, 6), 12)
    << to_string(p.scene_scale.time_factor.status) << "\n";
  o << "  centrifuge factor n (lab gravity nG)  " << pad(num(p.scale.centrifuge_factor, 6), 12)
    << to_string(p.scene_scale.centrifuge_factor.status) << "\n";
  if (p.target_elastic_constant_m2_s2) {
    o << "\ntarget elastic constant K' = Y/(rho(1-nu^2)) = " << num(*p.target_elastic_constant_m2_s2) << " m^2/s^2"
      << "  (original " << num(*p.original_elastic_constant_m2_s2) << ")\n";
  }
  if (!p.lengths.empty()) {
    o << "\nlengths                  original [m]   lab [m]\n";
    for (const ScaledLength& l : p.lengths)
      o << "  " << pad(l.name, 23) << pad(num(l.original_m), 15) << num(l.scaled_m) << "\n";
  }
  if (!p.observation_times.empty()) {
    o << "\nobservation times        original [s]   lab [s]\n";
    for (const ScaledTime& t : p.observation_times)
      o << "  " << pad("", 23) << pad(num(t.original_s), 15) << num(t.scaled_s, 3) << "\n";
  }
  o << "\nrecommended material: " << best.material.name << (best.is_original ? " (the original material)" : "") << "\n";
  o << "  Y = " << num(best.material.youngs_modulus_pa) << " Pa, nu = " << num(best.material.poisson_ratio)
    << ", rho = " << num(best.material.density_kg_m3)
    << " kg/m^3, K = " << num(elastic_constant_m2_s2(best.material.elastic()))
    << " m^2/s^2\n  sources: " << best.material.source << "\n";
  o << "\ncandidates (" << p.candidates.size() << " of " << p.candidates_considered
    << ", ranked by the sum of squared log-ratios; an unknown condition costs what a typical member of its category "
       "would)\n";
  o << uncertainty_line(p.uncertainty_samples, p.uncertainty_seed, p.tolerance) << "\n";
  o << "  #  " << pad("material", 40) << pad("objective", 10) << pad("+/- sd", 8) << pad("P(best)", 9)
    << pad("checked", 8) << pad("max|d eps|", 11) << pad("damping", 10) << "mismatch\n";
  for (const CandidateMatch& c : p.candidates) {
    std::string name = c.material.name;
    if (name.size() > 38) name = name.substr(0, 35) + "...";
    const std::string damping = !c.damping_checked ? "n/a" : *c.damping_checked ? "checked" : "unchecked";
    o << "  " << pad(std::to_string(c.rank), 3) << pad(name, 40) << pad(num(c.objective, 4), 10) << pad(sd_cell(c), 8)
      << pad(probability_cell(c), 9) << pad(checked_cell(c), 8)
      << pad(c.restitution ? num(c.restitution->max_abs_diff, 3) : "-", 11) << pad(damping, 10) << mismatch_summary(c)
      << "\n";
    if (c.lab_fluid) o << "     lab fluid: " << c.lab_fluid->label() << "\n";
    for (const std::string& d : c.demotion_reasons) o << "     demoted: " << d << "\n";
    if (!c.near_tie_with.empty()) o << "     near tie with: " << tie_list(c) << "\n";
  }
  if (p.original) o << original_line(*p.original);
  o << "\nper-condition mismatch of " << best.material.name << " (ln(candidate / required))\n";
  for (const ConditionMismatch& m : best.mismatches) {
    o << "  " << pad(condition_label(m.condition), 40) << "required " << pad(num(m.condition.required_value), 12)
      << (m.log_ratio ? "log-ratio " + signed_log(*m.log_ratio) + "  " + signed_percent(*m.percent) : "unknown")
      << "\n";
  }
  if (best.restitution) {
    const RestitutionComparison& r = *best.restitution;
    o << "\nrestitution, lab vs original over " << num(r.samples.front().impact_speed_m_s, 3) << "-"
      << num(r.samples.back().impact_speed_m_s, 3) << " m/s (" << r.samples.size() << " speeds, "
      << r.restitution_source << ", damping: " << r.damping_used << "): max |d eps| = " << num(r.max_abs_diff, 3)
      << ", mean " << num(r.mean_abs_diff, 3) << "\n";
    o << "collision duration / time unit (" << r.time_unit << "): original "
      << num(r.original_duration_over_time_unit, 3) << ", lab " << num(r.scaled_duration_over_time_unit, 3) << "\n";
  }
  if (!p.lab_collisions.empty()) {
    o << "\nlab collisions     speed [m/s]  lab speed [m/s]  duration [s]  lab duration [s]  eps      lab eps\n";
    for (const LabCollision& c : p.lab_collisions) {
      o << "  " << pad("", 17) << pad(num(c.impact_speed_m_s, 3), 13) << pad(num(c.lab_impact_speed_m_s, 3), 17)
        << pad(num(c.original_duration_s, 3), 14) << pad(num(c.lab_duration_s, 3), 18)
        << pad(num(c.original_restitution, 4), 9) << num(c.lab_restitution, 4) << "\n";
    }
  }
  if (p.min_frame_rate_hz) {
    o << "camera: >= " << num(*p.min_frame_rate_hz, 3) << " frames/s (" << p.frames_per_collision
      << " frames per shortest lab collision)\n";
  }
  if (p.naive.naive.beta_factor) {
    o << "\nnaive scaling (same material, no substitute): beta x " << num(*p.naive.naive.beta_factor, 4);
    if (!p.naive.naive.collisions.empty()) {
      o << "; restitution";
      for (const CollisionComparison& c : p.naive.naive.collisions) {
        o << "  " << num(c.impact_speed_m_s, 3) << " m/s: " << num(c.original.restitution, 4) << " -> "
          << num(c.naive.restitution, 4);
      }
    }
    o << "\n";
  }
  o << "\ndamping: " << p.damping_note << "\n";
  if (p.limits.particle_mass_kg) {
    o << "lab particle mass " << num(*p.limits.particle_mass_kg, 3) << " kg";
    if (p.limits.bed_mass_kg) o << ", lab bed " << num(*p.limits.bed_mass_kg, 3) << " kg";
    o << "\n";
  }
  if (!p.limits.notes.empty()) {
    o << "\nwhere the model stops\n";
    for (const std::string& n : p.limits.notes) o << "  - " << n << "\n";
  }
  for (const std::string& w : p.warnings) o << "warning: " << w << "\n";
  o << "\nmismatch budget of " << best.material.name << " (groups not held exactly)\n";
  if (p.mismatch_budget.empty()) o << "  none: every group the scene's effects define is held\n";
  for (const MismatchEntry& e : p.mismatch_budget) {
    o << "  " << e.group << ": original " << (e.original ? num(*e.original) : "unknown") << ", lab "
      << (e.lab ? num(*e.lab) : "unknown") << ", "
      << (e.relative_error ? signed_percent(100.0 * *e.relative_error) : std::string("error unknown")) << "\n      "
      << e.advice << "\n";
  }
  return o.str();
}

// ------------------------------------------------------------------------------------------
// Markdown
// ------------------------------------------------------------------------------------------

std::string md_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

std::string plan_markdown(const Plan& p) {
  std::ostringstream o;
  const CandidateMatch& best = p.candidates.front();
  o << "# Experiment plan: " << md_escape(p.scene_name) << "\n\n";
  if (!p.scene_description.empty()) o << md_escape(p.scene_description) << "\n\n";
  o << "Effects: ";
  for (std::size_t i = 0; i < p.effects.size(); ++i) o << (i ? ", " : "") << "`" << to_string(p.effects[i]) << "`";
  o << "\n\n" << md_escape(criterion_line(p.criterion)) << ".\n";
  o << "\n## Scale variables\n\n| variable | value | status |\n|---|---|---|\n";
  o << "| alpha (lengths) | " << num(p.scale.alpha, 6) << " | " << to_string(p.scene_scale.alpha.status) << " |\n";
  o << "| lambda (times) | " << num(p.scale.time_factor, 6) << " | " << to_string(p.scene_scale.time_factor.status)
    << " |\n";
  o << "| n (centrifuge) | " << num(p.scale.centrifuge_factor, 6) << " | "
    << to_string(p.scene_scale.centrifuge_factor.status) << " |\n";
  if (p.target_elastic_constant_m2_s2) {
    o << "\nTarget elastic constant K' = " << num(*p.target_elastic_constant_m2_s2) << " m^2/s^2 (original "
      << num(*p.original_elastic_constant_m2_s2) << " m^2/s^2).\n";
  }
  if (!p.lengths.empty()) {
    o << "\n## Lengths\n\n| length | original [m] | lab [m] |\n|---|---|---|\n";
    for (const ScaledLength& l : p.lengths)
      o << "| " << md_escape(l.name) << " | " << num(l.original_m) << " | " << num(l.scaled_m) << " |\n";
  }
  if (!p.observation_times.empty()) {
    o << "\n## Observation times\n\n| original [s] | lab [s] |\n|---|---|\n";
    for (const ScaledTime& t : p.observation_times)
      o << "| " << num(t.original_s) << " | " << num(t.scaled_s) << " |\n";
  }
  o << "\n## Candidates\n\nRecommended: **" << md_escape(best.material.name) << "**. Ranked by the sum of squared "
    << "log-ratios; an unknown condition costs what a typical material of its category would (docs/ranking.md; "
    << p.candidates_considered << " considered).\n\n";
  o << md_escape(uncertainty_line(p.uncertainty_samples, p.uncertainty_seed, p.tolerance)) << ".\n\n";
  o << "| # | material | alpha | objective | +/- sd | P(best) | checked | K mismatch | max abs d eps | damping |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const CandidateMatch& c : p.candidates) {
    std::string k = "-";
    for (const ConditionMismatch& m : c.mismatches) {
      if (m.condition.property == Property::elastic_constant && m.condition.subject == "particles" && m.percent)
        k = signed_percent(*m.percent);
    }
    std::string name = md_escape(c.material.name) + (c.near_tie_with.empty() ? "" : " (near tie)");
    if (c.lab_fluid) name += " in " + md_escape(c.lab_fluid->label());
    for (const std::string& d : c.demotion_reasons) name += "; demoted: " + md_escape(d);
    o << "| " << c.rank << " | " << name << " | " << num(c.scale.alpha, 4) << " | " << num(c.objective, 4) << " | "
      << sd_cell(c) << " | " << probability_cell(c) << " | " << checked_cell(c) << " | " << k << " | "
      << (c.restitution ? num(c.restitution->max_abs_diff, 3) : "-") << " | "
      << (!c.damping_checked   ? "n/a"
          : *c.damping_checked ? "checked"
                               : "unchecked")
      << " |\n";
  }
  o << "\n## Sources\n\n| material | Y [Pa] | nu | rho [kg/m^3] | A [s] | sources |\n|---|---|---|---|---|---|\n";
  for (const CandidateMatch& c : p.candidates) {
    o << "| " << md_escape(c.material.name) << " | " << num(c.material.youngs_modulus_pa) << " | "
      << num(c.material.poisson_ratio) << " | " << num(c.material.density_kg_m3) << " | "
      << (c.material.damping_s ? num(*c.material.damping_s) : "unknown") << " | " << md_escape(c.material.source)
      << " |\n";
  }
  o << "\n## Mismatch of " << md_escape(best.material.name)
    << "\n\n| condition | required | candidate | log-ratio | percent |\n|---|---|---|---|---|\n";
  for (const ConditionMismatch& m : best.mismatches) {
    o << "| " << condition_label(m.condition) << " | " << num(m.condition.required_value) << " | "
      << (m.candidate_value ? num(*m.candidate_value) : "unknown") << " | "
      << (m.log_ratio ? signed_log(*m.log_ratio) : "-") << " | " << (m.percent ? signed_percent(*m.percent) : "-")
      << " |\n";
  }
  if (!p.lab_collisions.empty()) {
    o << "\n## Lab collisions\n\n| impact speed [m/s] | lab speed [m/s] | duration [s] | lab duration [s] | "
         "restitution | lab restitution |\n"
         "|---|---|---|---|---|---|\n";
    for (const LabCollision& c : p.lab_collisions) {
      o << "| " << num(c.impact_speed_m_s) << " | " << num(c.lab_impact_speed_m_s) << " | "
        << num(c.original_duration_s) << " | " << num(c.lab_duration_s) << " | " << num(c.original_restitution) << " | "
        << num(c.lab_restitution) << " |\n";
    }
  }
  if (p.min_frame_rate_hz) {
    o << "\nCamera: at least " << num(*p.min_frame_rate_hz, 3) << " frames/s (" << p.frames_per_collision
      << " frames per shortest lab collision).\n";
  }
  if (p.naive.naive.beta_factor) {
    o << "\n## Naive scaling (same material)\n\nbeta is multiplied by " << num(*p.naive.naive.beta_factor) << ".\n";
    if (!p.naive.naive.collisions.empty()) {
      o << "\n| impact speed [m/s] | restitution | naive restitution |\n|---|---|---|\n";
      for (const CollisionComparison& c : p.naive.naive.collisions) {
        o << "| " << num(c.impact_speed_m_s) << " | " << num(c.original.restitution) << " | "
          << num(c.naive.restitution) << " |\n";
      }
    }
  }
  o << "\n## Damping\n\n" << md_escape(p.damping_note) << "\n";
  if (!p.limits.notes.empty()) {
    o << "\n## Where the model stops\n\n";
    for (const std::string& n : p.limits.notes) o << "- " << md_escape(n) << "\n";
  }
  if (!p.warnings.empty()) {
    o << "\n## Warnings\n\n";
    for (const std::string& w : p.warnings) o << "- " << md_escape(w) << "\n";
  }
  o << "\n## Mismatch budget\n\n";
  if (p.mismatch_budget.empty()) {
    o << "None: every group the scene's effects define is held.\n";
  } else {
    o << "| group | original | lab | relative error | advice |\n|---|---|---|---|---|\n";
    for (const MismatchEntry& e : p.mismatch_budget) {
      o << "| " << md_escape(e.group) << " | " << (e.original ? num(*e.original) : "unknown") << " | "
        << (e.lab ? num(*e.lab) : "unknown") << " | "
        << (e.relative_error ? signed_percent(100.0 * *e.relative_error) : std::string("unknown")) << " | "
        << md_escape(e.advice) << " |\n";
    }
  }
  return o.str();
}

// ------------------------------------------------------------------------------------------
// SVG and HTML
// ------------------------------------------------------------------------------------------

// Control characters and bidirectional overrides made visible first (terminal_text.hpp): XML 1.0
// forbids most C0 characters, and an override would reorder the displayed text.
std::string xml(const std::string& raw) {
  const std::string s = escape_control_characters(raw);
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

const char* category_colour(const std::string& category) {
  static const std::map<std::string, const char*> colours = {{"metal", "#4c72b0"},   {"ceramic", "#dd8452"},
                                                             {"glass", "#55a868"},   {"mineral", "#8c8c8c"},
                                                             {"polymer", "#c44e52"}, {"elastomer", "#8172b3"},
                                                             {"ice", "#64b5cd"},     {"wood", "#937860"},
                                                             {"other", "#da8bc3"}};
  auto it = colours.find(category);
  return it == colours.end() ? "#333333" : it->second;
}

const char* kCurveColours[] = {"#c44e52", "#4c72b0", "#55a868", "#dd8452", "#8172b3", "#937860"};

struct Axis {
  double lo, hi;  // data range (log10 for log axes)
  double p0, p1;  // pixel range
  bool log;
  double to_px(double v) const {
    const double t = log ? std::log10(v) : v;
    return p0 + (t - lo) / (hi - lo) * (p1 - p0);
  }
};

std::string svg_open(int w, int h, const std::string& title) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(w) + "\" height=\"" + std::to_string(h) +
         "\" viewBox=\"0 0 " + std::to_string(w) + " " + std::to_string(h) +
         "\" font-family=\"sans-serif\" font-size=\"12\">\n"
         "<title>" +
         xml(title) + "</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

std::string f1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string log_ticks(const Axis& a, bool horizontal, double other0, double other1) {
  std::string s;
  for (int e = static_cast<int>(std::ceil(a.lo)); e <= static_cast<int>(std::floor(a.hi)); ++e) {
    const double px = a.to_px(std::pow(10.0, e));
    const std::string label = "1e" + std::to_string(e);
    if (horizontal) {
      s += "<line x1=\"" + f1(px) + "\" y1=\"" + f1(other0) + "\" x2=\"" + f1(px) + "\" y2=\"" + f1(other1) +
           "\" stroke=\"#e0e0e0\"/>\n";
      s += "<text x=\"" + f1(px) + "\" y=\"" + f1(other0 + 16) + "\" text-anchor=\"middle\">" + label + "</text>\n";
    } else {
      s += "<line x1=\"" + f1(other0) + "\" y1=\"" + f1(px) + "\" x2=\"" + f1(other1) + "\" y2=\"" + f1(px) +
           "\" stroke=\"#e0e0e0\"/>\n";
      s += "<text x=\"" + f1(other0 - 6) + "\" y=\"" + f1(px + 4) + "\" text-anchor=\"end\">" + label + "</text>\n";
    }
  }
  return s;
}

}  // namespace

std::string ashby_chart_svg(const Plan& p) {
  const int w = 820, h = 560;
  const double left = 80, right = 800, top = 40, bottom = 500;
  double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
  for (const DatabasePoint& d : p.database) {
    xmin = std::min(xmin, d.density_kg_m3);
    xmax = std::max(xmax, d.density_kg_m3);
    ymin = std::min(ymin, d.plane_strain_modulus_pa);
    ymax = std::max(ymax, d.plane_strain_modulus_pa);
  }
  for (const CandidateMatch& c : p.candidates) {
    const double y = c.material.youngs_modulus_pa / (1 - c.material.poisson_ratio * c.material.poisson_ratio);
    xmin = std::min(xmin, c.material.density_kg_m3);
    xmax = std::max(xmax, c.material.density_kg_m3);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  if (p.database.empty() && p.candidates.empty()) xmin = 1, xmax = 10, ymin = 1, ymax = 10;
  const Axis ax{std::floor(std::log10(xmin)), std::ceil(std::log10(xmax)), left, right, true};
  const Axis ay{std::floor(std::log10(ymin)), std::ceil(std::log10(ymax)), bottom, top, true};
  std::string s = svg_open(w, h, "Ashby chart: Y/(1-nu^2) against density");
  s += "<text x=\"" + f1((left + right) / 2) +
       "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">"
       "Y/(1-&#957;&#178;) against density, target line; bars: one sigma, ~: not distinguishable from rank 1</text>\n";
  s += log_ticks(ax, true, bottom, top) + log_ticks(ay, false, left, right);
  s += "<rect x=\"" + f1(left) + "\" y=\"" + f1(top) + "\" width=\"" + f1(right - left) + "\" height=\"" +
       f1(bottom - top) + "\" fill=\"none\" stroke=\"black\"/>\n";
  s += "<text x=\"" + f1((left + right) / 2) + "\" y=\"" + f1(bottom + 40) +
       "\" text-anchor=\"middle\">density &#961; [kg/m&#179;]</text>\n";
  s += "<text transform=\"translate(22," + f1((top + bottom) / 2) +
       ") rotate(-90)\" text-anchor=\"middle\">Y/(1-&#957;&#178;) [Pa]</text>\n";
  s += "<clipPath id=\"plotarea\"><rect x=\"" + f1(left) + "\" y=\"" + f1(top) + "\" width=\"" + f1(right - left) +
       "\" height=\"" + f1(bottom - top) + "\"/></clipPath>\n";
  if (p.target_elastic_constant_m2_s2) {
    // Y/(1-nu^2) = K' rho: slope 1 in log-log.
    const double k = *p.target_elastic_constant_m2_s2;
    const double r0 = std::pow(10.0, ax.lo), r1 = std::pow(10.0, ax.hi);
    s += "<line clip-path=\"url(#plotarea)\" id=\"target-line\" x1=\"" + f1(ax.to_px(r0)) + "\" y1=\"" +
         f1(ay.to_px(k * r0)) + "\" x2=\"" + f1(ax.to_px(r1)) + "\" y2=\"" + f1(ay.to_px(k * r1)) +
         "\" stroke=\"#c44e52\" stroke-width=\"2\" stroke-dasharray=\"8 4\"/>\n";
    const double lr = std::pow(10.0, ax.lo + 0.62 * (ax.hi - ax.lo));
    s += "<text x=\"" + f1(ax.to_px(lr)) + "\" y=\"" + f1(ay.to_px(k * lr) + 16) +
         "\" fill=\"#c44e52\">target K' = " + xml(num(k, 3)) + " m&#178;/s&#178;</text>\n";
  }
  s += "<g id=\"database\" clip-path=\"url(#plotarea)\">\n";
  for (const DatabasePoint& d : p.database) {
    s += "<circle cx=\"" + f1(ax.to_px(d.density_kg_m3)) + "\" cy=\"" + f1(ay.to_px(d.plane_strain_modulus_pa)) +
         "\" r=\"3.5\" fill=\"" + category_colour(d.category) + "\" fill-opacity=\"0.75\"><title>" + xml(d.name) +
         "</title></circle>\n";
  }
  s += "</g>\n<g id=\"candidates\">\n";
  // Labels in a column at the upper left (where no material lies: light and stiff), each with a
  // leader line to its point, so clustered candidates stay readable.
  double label_y = top + 18;
  for (const CandidateMatch& c : p.candidates) {
    const double y = c.material.youngs_modulus_pa / (1 - c.material.poisson_ratio * c.material.poisson_ratio);
    const double cx = ax.to_px(c.material.density_kg_m3), cy = ay.to_px(y);
    std::string label = std::to_string(c.rank) + ". " + c.material.name + (c.is_original ? " (original)" : "");
    if (label.size() > 34) label = label.substr(0, 31) + "...";
    const double lx = left + 10, text_end = lx + 6.2 * static_cast<double>(label.size());
    s += "<line x1=\"" + f1(text_end + 4) + "\" y1=\"" + f1(label_y - 4) + "\" x2=\"" + f1(cx) + "\" y2=\"" + f1(cy) +
         "\" stroke=\"#555\" stroke-width=\"0.7\"/>\n";
    // One-sigma error bars of Y/(1-nu^2) and of the density (docs/ranking.md: the defaults by
    // provenance tag), so an indistinguishable candidate (~) can be seen to be one.
    const double sy = relative_uncertainty(Property::elastic_constant, c.material);
    const double sx = 0.02;
    s += "<g class=\"error-bars\" stroke=\"black\" stroke-width=\"1\">"
         "<line x1=\"" +
         f1(cx) + "\" y1=\"" + f1(ay.to_px(y * std::exp(sy))) + "\" x2=\"" + f1(cx) + "\" y2=\"" +
         f1(ay.to_px(y * std::exp(-sy))) + "\"/><line x1=\"" + f1(ax.to_px(c.material.density_kg_m3 * std::exp(-sx))) +
         "\" y1=\"" + f1(cy) + "\" x2=\"" + f1(ax.to_px(c.material.density_kg_m3 * std::exp(sx))) + "\" y2=\"" +
         f1(cy) + "\"/></g>\n";
    s += "<circle cx=\"" + f1(cx) + "\" cy=\"" + f1(cy) +
         "\" r=\"6\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/>\n";
    const bool tied = c.uncertainty && c.uncertainty->indistinguishable_from_best;
    s += "<text x=\"" + f1(lx) + "\" y=\"" + f1(label_y) + "\" font-size=\"11\">" + xml(label) + (tied ? " ~" : "") +
         "</text>\n";
    label_y += 15;
  }
  s += "</g>\n";
  // Legend of the categories.
  double ly = bottom - 14.0 * 9 - 8;
  for (const char* cat : {"metal", "ceramic", "glass", "mineral", "polymer", "elastomer", "ice", "wood", "other"}) {
    s += "<circle cx=\"" + f1(right - 90) + "\" cy=\"" + f1(ly) + "\" r=\"4\" fill=\"" + category_colour(cat) + "\"/>";
    s += "<text x=\"" + f1(right - 80) + "\" y=\"" + f1(ly + 4) + "\" font-size=\"11\">" + cat + "</text>\n";
    ly += 14;
  }
  s += "</svg>\n";
  return s;
}

std::string restitution_chart_svg(const Plan& p) {
  const int w = 820, h = 500;
  const double left = 80, right = 600, top = 40, bottom = 440;
  std::string s = svg_open(w, h, "Restitution against impact speed");
  s += "<text x=\"" + f1((left + right) / 2 + 60) +
       "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">"
       "Restitution: original at g, lab candidates at g' = (&#945;/&#955;) g</text>\n";
  std::vector<const CandidateMatch*> curves;
  for (const CandidateMatch& c : p.candidates) {
    if (c.restitution && !c.restitution->samples.empty() && curves.size() < 5) curves.push_back(&c);
  }
  if (curves.empty()) {
    s += "<text x=\"" + f1((left + right) / 2) + "\" y=\"" + f1((top + bottom) / 2) +
         "\" text-anchor=\"middle\">no collisions in this scene (needs hertz, a particle radius and impact "
         "speeds)</text>\n</svg>\n";
    return s;
  }
  const std::vector<RestitutionSample>& ref = curves.front()->restitution->samples;
  double gmin = ref.front().impact_speed_m_s, gmax = ref.back().impact_speed_m_s;
  if (gmax <= gmin) gmin /= 2, gmax *= 2;
  double emin = 1.0, emax = 0.0;
  for (const CandidateMatch* c : curves) {
    for (const RestitutionSample& x : c->restitution->samples) {
      emin = std::min({emin, x.original_restitution, x.scaled_restitution});
      emax = std::max({emax, x.original_restitution, x.scaled_restitution});
    }
  }
  double span = std::max(emax - emin, 1e-3);
  emin = std::max(0.0, emin - 0.1 * span);
  emax = std::min(1.0, emax + 0.1 * span);
  if (emax <= emin) emin = emax - 1e-3;
  const Axis ax{std::log10(gmin), std::log10(gmax), left, right, true};
  const Axis ay{emin, emax, bottom, top, false};
  s += "<rect x=\"" + f1(left) + "\" y=\"" + f1(top) + "\" width=\"" + f1(right - left) + "\" height=\"" +
       f1(bottom - top) + "\" fill=\"none\" stroke=\"black\"/>\n";
  for (int i = 0; i <= 4; ++i) {
    const double g = std::pow(10.0, ax.lo + i * (ax.hi - ax.lo) / 4), e = ay.lo + i * (ay.hi - ay.lo) / 4;
    s += "<line x1=\"" + f1(ax.to_px(g)) + "\" y1=\"" + f1(bottom) + "\" x2=\"" + f1(ax.to_px(g)) + "\" y2=\"" +
         f1(top) + "\" stroke=\"#e0e0e0\"/>";
    s += "<text x=\"" + f1(ax.to_px(g)) + "\" y=\"" + f1(bottom + 16) + "\" text-anchor=\"middle\">" + xml(num(g, 3)) +
         "</text>\n";
    s += "<line x1=\"" + f1(left) + "\" y1=\"" + f1(ay.to_px(e)) + "\" x2=\"" + f1(right) + "\" y2=\"" +
         f1(ay.to_px(e)) + "\" stroke=\"#e0e0e0\"/>";
    s += "<text x=\"" + f1(left - 6) + "\" y=\"" + f1(ay.to_px(e) + 4) + "\" text-anchor=\"end\">" + xml(num(e, 4)) +
         "</text>\n";
  }
  s += "<text x=\"" + f1((left + right) / 2) + "\" y=\"" + f1(bottom + 40) +
       "\" text-anchor=\"middle\">original impact speed g [m/s] (log scale)</text>\n";
  s += "<text transform=\"translate(22," + f1((top + bottom) / 2) +
       ") rotate(-90)\" text-anchor=\"middle\">coefficient of restitution</text>\n";
  auto polyline = [&](const std::vector<RestitutionSample>& v, bool scaled, const char* colour, bool dashed,
                      const std::string& id) {
    std::string pts;
    for (const RestitutionSample& x : v) {
      pts += f1(ax.to_px(x.impact_speed_m_s)) + "," +
             f1(ay.to_px(scaled ? x.scaled_restitution : x.original_restitution)) + " ";
    }
    return "<polyline id=\"" + id + "\" points=\"" + pts + "\" fill=\"none\" stroke=\"" + colour +
           "\" stroke-width=\"" + (scaled ? "2" : "3") + "\"" + (dashed ? " stroke-dasharray=\"6 4\"" : "") + "/>\n";
  };
  s += polyline(ref, false, "black", false, "original");
  double ly = top + 10;
  s += "<line x1=\"" + f1(right + 15) + "\" y1=\"" + f1(ly) + "\" x2=\"" + f1(right + 45) + "\" y2=\"" + f1(ly) +
       "\" stroke=\"black\" stroke-width=\"3\"/><text x=\"" + f1(right + 50) + "\" y=\"" + f1(ly + 4) +
       "\" font-size=\"11\">original (" + xml(p.scene_name.substr(0, 20)) + (p.scene_name.size() > 20 ? "..." : "") +
       ")</text>\n";
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const CandidateMatch& c = *curves[i];
    const bool assumed = c.restitution->damping_used == "required";
    const char* colour = kCurveColours[i % 6];
    s += polyline(c.restitution->samples, true, colour, assumed, "candidate-" + std::to_string(c.rank));
    ly += 18;
    std::string label = std::to_string(c.rank) + ". " + c.material.name;
    if (label.size() > 26) label = label.substr(0, 23) + "...";
    s += "<line x1=\"" + f1(right + 15) + "\" y1=\"" + f1(ly) + "\" x2=\"" + f1(right + 45) + "\" y2=\"" + f1(ly) +
         "\" stroke=\"" + colour + "\" stroke-width=\"2\"" + (assumed ? " stroke-dasharray=\"6 4\"" : "") +
         "/><text x=\"" + f1(right + 50) + "\" y=\"" + f1(ly + 4) + "\" font-size=\"11\">" + xml(label) + "</text>\n";
  }
  s += "<text x=\"" + f1(right + 15) + "\" y=\"" + f1(ly + 30) + "\" font-size=\"10\">dashed: A unknown, the</text>\n";
  s += "<text x=\"" + f1(right + 15) + "\" y=\"" + f1(ly + 43) +
       "\" font-size=\"10\">required A' = &#955;A assumed</text>\n";
  s += "</svg>\n";
  return s;
}

namespace {

// Markdown tables -> HTML tables (the Markdown renderer is ours, so its subset is known: headings,
// paragraphs, pipe tables, list items, **bold** and `code`).
std::string inline_md(const std::string& s) {
  std::string out, text = xml(s);
  bool bold = false, code = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else if (text[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else if (text.compare(i, 2, "\\|") == 0) {
      out += "|";
      ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}

std::vector<std::string> table_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
      cur += "\\|";
      ++i;
    } else if (line[i] == '|') {
      std::size_t a = cur.find_first_not_of(' '), b = cur.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? "" : cur.substr(a, b - a + 1));
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  return cells;
}

std::string markdown_to_html(const std::string& md) {
  std::istringstream in(md);
  std::string line, out;
  bool in_table = false, in_list = false, header_row = false;
  while (std::getline(in, line)) {
    const bool is_table = !line.empty() && line[0] == '|';
    if (!is_table && in_table) out += "</table>\n", in_table = false;
    if (line.rfind("- ", 0) != 0 && in_list) out += "</ul>\n", in_list = false;
    if (is_table) {
      if (!in_table) out += "<table>\n", in_table = true, header_row = true;
      if (line.rfind("|---", 0) == 0) continue;
      out += "<tr>";
      for (const std::string& c : table_cells(line))
        out += (header_row ? "<th>" : "<td>") + inline_md(c) + (header_row ? "</th>" : "</td>");
      out += "</tr>\n";
      header_row = false;
    } else if (line.rfind("# ", 0) == 0) {
      out += "<h1>" + inline_md(line.substr(2)) + "</h1>\n";
    } else if (line.rfind("## ", 0) == 0) {
      out += "<h2>" + inline_md(line.substr(3)) + "</h2>\n";
    } else if (line.rfind("- ", 0) == 0) {
      if (!in_list) out += "<ul>\n", in_list = true;
      out += "<li>" + inline_md(line.substr(2)) + "</li>\n";
    } else if (!line.empty()) {
      out += "<p>" + inline_md(line) + "</p>\n";
    }
  }
  if (in_table) out += "</table>\n";
  if (in_list) out += "</ul>\n";
  return out;
}

std::string plan_html(const Plan& p) {
  std::string md = plan_markdown(p);
  std::string body = markdown_to_html(md);
  // The charts go after the candidates table.
  const std::string charts =
      "<h2>Charts</h2>\n<div class=\"charts\">\n<figure id=\"ashby-chart\">\n" + ashby_chart_svg(p) +
      "<figcaption>Every database material with a Poisson ratio (colour: category); the dashed "
      "line is Y/(1-&#957;&#178;) = K' &#961;, on which a material meets the elastic condition "
      "exactly; circles: the listed candidates.</figcaption>\n</figure>\n"
      "<figure id=\"restitution-chart\">\n" +
      restitution_chart_svg(p) +
      "<figcaption>Coefficient of restitution of the original collision at impact speed g "
      "and of the lab collision at g' = (&#945;/&#955;) g, particle-particle.</figcaption>\n</figure>\n</div>\n";
  const std::string marker = "<h2>Sources";
  const std::size_t at = body.find(marker);
  body.insert(at == std::string::npos ? body.size() : at, charts);
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>grainscale plan: " +
         xml(p.scene_name) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\n"
         "table{border-collapse:collapse;margin:1em 0;font-size:0.9em}\n"
         "th,td{border:1px solid #bbb;padding:0.3em 0.6em;text-align:left;vertical-align:top}\n"
         "th{background:#eee}\nfigure{margin:1.5em 0}\nfigcaption{font-size:0.9em;color:#555;max-width:820px}\n"
         "code{background:#f3f3f3;padding:0 0.2em}\n"
         ".charts{display:flex;flex-wrap:wrap;gap:1em}\n.charts figure{flex:1 1 500px;margin:0}\n"
         ".charts svg{width:100%;height:auto}\n</style>\n</head>\n<body>\n" +
         body + "<p><small>Generated by grainscale plan (report schema " + std::to_string(kReportSchemaVersion) +
         "); no external assets.</small></p>\n</body>\n</html>\n";
}

}  // namespace

const char* to_string(ReportFormat f) {
  switch (f) {
    case ReportFormat::text: return "text";
    case ReportFormat::json: return "json";
    case ReportFormat::markdown: return "markdown";
    case ReportFormat::html: return "html";
  }
  return "?";
}

std::optional<ReportFormat> report_format_from_string(const std::string& name) {
  for (ReportFormat f : {ReportFormat::text, ReportFormat::json, ReportFormat::markdown, ReportFormat::html}) {
    if (name == to_string(f)) return f;
  }
  return std::nullopt;
}

std::string render_plan(const Plan& p, ReportFormat format) {
  if (p.candidates.empty()) throw InputError("the plan has no candidate material");
  switch (format) {
    // Names, sources, notes and the scene's texts come from users: escaped for the terminal
    // (JSON escapes them itself).
    case ReportFormat::text: return escape_control_characters(plan_text(p));
    case ReportFormat::json: return plan_json(p).dump(2) + "\n";
    case ReportFormat::markdown: return escape_control_characters(plan_markdown(p));
    case ReportFormat::html: return plan_html(p);
  }
  return "";
}

std::string render_match(const Scene& scene, const MatchResult& r, std::size_t top, bool json) {
  const std::size_t n = std::min(top, r.candidates.size());
  if (json) {
    ojson d;
    d["schema_version"] = kReportSchemaVersion;
    d["generator"] = "grainscale match";
    d["scene"] = scene.name;
    d["free_variables"] = r.free_variables;
    d["scale_variables"] = {{"alpha", variable_json(r.scale.alpha, r.scale.alpha.value)},
                            {"time_factor", variable_json(r.scale.time_factor, r.scale.time_factor.value)},
                            {"centrifuge_factor",
                             variable_json(r.scale.centrifuge_factor, r.scale.centrifuge_factor.value)}};
    d["objective"] = r.objective;
    d["criterion"] = to_string(r.criterion);
    d["ranking"] = ranking_json(r.criterion, r.tolerance, r.uncertainty_samples, r.uncertainty_seed, r.ranking_rule,
                                r.unknown_spreads);
    d["candidates_considered"] = r.candidates.size();
    d["skipped_without_poisson_ratio"] = r.skipped_without_poisson_ratio;
    d["candidates"] = ojson::array();
    for (std::size_t i = 0; i < n; ++i) d["candidates"].push_back(candidate_json(r.candidates[i]));
    d["original_material"] = r.original ? candidate_json(*r.original) : ojson(nullptr);
    return d.dump(2) + "\n";
  }
  std::ostringstream o;
  o << "substitutes for " << scene.particles.name << " in: " << scene.name << "\nfree scale variables:";
  if (r.free_variables.empty()) o << " none";
  for (const std::string& v : r.free_variables) o << ' ' << v;
  o << "\n" << r.candidates.size() << " candidates; objective: " << r.objective << "\n";
  o << criterion_line(r.criterion) << "\n"
    << uncertainty_line(r.uncertainty_samples, r.uncertainty_seed, r.tolerance) << "\n\n";
  o << "  #  " << pad("material", 40) << pad("alpha", 10) << pad("lambda", 10) << pad("n", 9) << pad("objective", 10)
    << pad("+/- sd", 8) << pad("P(best)", 9) << pad("checked", 8) << pad("max|d eps|", 11) << pad("damping", 10)
    << "mismatch\n";
  for (std::size_t i = 0; i < n; ++i) {
    const CandidateMatch& c = r.candidates[i];
    std::string name = c.material.name + (c.is_original ? " (original)" : "");
    if (name.size() > 38) name = name.substr(0, 35) + "...";
    o << "  " << pad(std::to_string(c.rank), 3) << pad(name, 40) << pad(num(c.scale.alpha, 4), 10)
      << pad(num(c.scale.time_factor, 4), 10) << pad(num(c.scale.centrifuge_factor, 4), 9)
      << pad(num(c.objective, 4), 10) << pad(sd_cell(c), 8) << pad(probability_cell(c), 9) << pad(checked_cell(c), 8)
      << pad(c.restitution ? num(c.restitution->max_abs_diff, 3) : "-", 11)
      << pad(!c.damping_checked   ? "n/a"
             : *c.damping_checked ? "checked"
                                  : "unchecked",
             10)
      << mismatch_summary(c) << "\n";
    if (c.lab_fluid) o << "     lab fluid: " << c.lab_fluid->label() << "\n";
    for (const std::string& d : c.demotion_reasons) o << "     demoted: " << d << "\n";
    if (!c.near_tie_with.empty()) o << "     near tie with: " << tie_list(c) << "\n";
    for (const std::string& w : c.warnings) o << "     warning: " << w << "\n";
  }
  if (r.original) {
    o << "\n"
      << (r.original->rank == 0 ? std::string("  (outside the candidate filter)\n") : std::string())
      << original_line(*r.original);
  }
  return escape_control_characters(o.str());
}

}  // namespace grainscale
