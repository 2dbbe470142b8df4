#include "grainscale/plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "matcher_detail.hpp"
#include "plan_limits.hpp"

namespace grainscale {

void PlanOptions::validate() const {
  match.validate();
  if (top < 1 || top > 1000) {
    throw InputError("top = " + std::to_string(top) + " is out of range: must lie in [1, 1000]");
  }
  if (frames_per_collision < 1 || frames_per_collision > 1000) {
    throw InputError("frames_per_collision = " + std::to_string(frames_per_collision) +
                     " is out of range: must lie in [1, 1000]");
  }
  if (lab_speed_samples < 1 || lab_speed_samples > 100) {
    throw InputError("lab_speed_samples = " + std::to_string(lab_speed_samples) +
                     " is out of range: must lie in [1, 100]");
  }
  if (!(adhesion_warning_speed_m_s > 0.0 && std::isfinite(adhesion_warning_speed_m_s))) {
    throw InputError("adhesion_warning_speed_m_s = " + format_number(adhesion_warning_speed_m_s) +
                     " is out of range: must be a finite number > 0");
  }
}

namespace {

bool is_fluid_property(Property p) {
  return p == Property::fluid_viscosity_over_density || p == Property::fluid_density_ratio;
}

bool has_fluid_effect_mismatch(const CandidateMatch& best, double tolerance) {
  for (const ConditionMismatch& m : best.mismatches) {
    if (is_fluid_property(m.condition.property) && m.log_ratio && std::abs(*m.log_ratio) > std::log1p(tolerance)) {
      return true;
    }
  }
  return false;
}

// "no listed lab fluid meets ...": the fluid conditions of the best candidate and by how much.
std::string fluid_mismatch_warning(const Scene& scene, const CandidateMatch& best, double tolerance) {
  std::string list;
  for (const ConditionMismatch& m : best.mismatches) {
    if (!is_fluid_property(m.condition.property) || !m.percent) continue;
    char buf[64];
    std::snprintf(buf, sizeof buf, " %+.1f %%", *m.percent);
    list += (list.empty() ? "" : ",") + std::string(" ") + to_string(m.condition.property) + buf;
  }
  const std::string fluid = best.lab_fluid ? "the best listed lab fluid, " + best.lab_fluid->label() + ","
                            : scene.fluid  ? std::string("the scene's own fluid (no lab fluids to choose from)")
                                           : std::string("no fluid");
  return "no lab fluid meets the fluid conditions within " + format_number(100.0 * tolerance) + " % with " +
         best.material.name + ": " + fluid + " leaves" + list;
}

}  // namespace

Plan make_plan(const Scene& scene, const MaterialDatabase& db, const PlanOptions& options, bool default_scene) {
  options.validate();
  Plan p;
  // The database is read once: its summary and the rows the limits need are kept, and the rows
  // go to the matcher (which releases them once its candidates are made).
  std::vector<Material> rows = db.all();
  for (const Material& row : rows) {
    if (!row.poisson_ratio) continue;
    p.database.push_back({row.name, row.category, row.density_kg_m3,
                          row.youngs_modulus_pa / (1.0 - *row.poisson_ratio * *row.poisson_ratio)});
  }
  const std::vector<Material> limit_rows = detail::rows_for_limits(scene, rows);
  MatchResult match = detail::match_materials_in(scene, std::move(rows), db, options.match);
  p.scene_name = scene.name;
  p.scene_description = scene.description;
  p.default_scene = default_scene;
  p.effects = scene.effects;
  p.scene_scale = match.scale;
  p.objective = match.objective;
  p.ranking_rule = match.ranking_rule;
  p.criterion = match.criterion;
  p.tolerance = match.tolerance;
  p.uncertainty_samples = match.uncertainty_samples;
  p.uncertainty_seed = match.uncertainty_seed;
  p.unknown_spreads = match.unknown_spreads;
  p.frames_per_collision = options.frames_per_collision;
  p.candidates_considered = match.candidates.size();
  for (const CandidateMatch& c : match.candidates) {
    if (c.is_original) p.original = c;
  }
  if (!p.original) p.original = match.original;
  const std::size_t n = std::min(options.top, match.candidates.size());
  p.candidates.assign(match.candidates.begin(), match.candidates.begin() + static_cast<long>(n));
  // The rest is not needed: released before the database is read again (large user databases).
  std::vector<CandidateMatch>().swap(match.candidates);
  const CandidateMatch& best = p.candidates.front();
  p.scale = best.scale;

  // The naive-scaling prediction and the scaled lengths and times, at the recommended variables.
  ScaleOverrides at_best;
  at_best.alpha = best.scale.alpha;
  if (scene.has(Effect::gravity)) {
    at_best.centrifuge_factor = best.scale.centrifuge_factor;
  } else {
    at_best.time_factor = best.scale.time_factor;
  }
  SimilarityOptions similarity;
  similarity.criterion = options.match.criterion;
  p.naive = analyse_similarity(scene, at_best, similarity);
  p.lengths = p.naive.lengths;
  p.observation_times = p.naive.observation_times;
  for (const Condition& c : p.naive.conditions) {
    if (c.property == Property::elastic_constant && c.subject == "particles") {
      p.target_elastic_constant_m2_s2 = c.required_value;
      p.original_elastic_constant_m2_s2 = c.original_value;
    }
  }

  if (best.restitution && !best.restitution->samples.empty()) {
    const std::vector<RestitutionSample>& s = best.restitution->samples;
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(options.lab_speed_samples), s.size());
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t j = k == 1 ? s.size() - 1 : i * (s.size() - 1) / (k - 1);
      p.lab_collisions.push_back({s[j].impact_speed_m_s, s[j].scaled_impact_speed_m_s, s[j].original_duration_s,
                                  s[j].scaled_duration_s, s[j].original_restitution, s[j].scaled_restitution});
    }
    double shortest = std::numeric_limits<double>::infinity();
    for (const RestitutionSample& x : s) shortest = std::min(shortest, x.scaled_physical_duration_s);
    if (std::isfinite(shortest) && shortest > 0.0) p.min_frame_rate_hz = options.frames_per_collision / shortest;
  }

  for (const std::string& w : p.naive.warnings) p.warnings.push_back("original system: " + w);
  for (const std::string& w : best.warnings) p.warnings.push_back("recommended (" + best.material.name + "): " + w);
  if (!best.near_tie_with.empty()) {
    std::string list;
    for (std::size_t i = 0; i < best.near_tie_with.size() && i < 5; ++i)
      list += (i ? "; " : "") + best.near_tie_with[i];
    if (best.near_tie_with.size() > 5) {
      list += "; and " + std::to_string(best.near_tie_with.size() - 5) + " more (candidates[0].near_tie_with)";
    }
    p.warnings.push_back("the recommendation is a near tie (objective within " +
                         format_number(options.match.near_tie_relative) + " relative) with: " + list);
  }
  if (!scene.has(Effect::cohesion_jkr) && !p.lab_collisions.empty() &&
      p.lab_collisions.front().lab_impact_speed_m_s < options.adhesion_warning_speed_m_s) {
    p.warnings.push_back("lab impact speeds down to " + format_number(p.lab_collisions.front().lab_impact_speed_m_s) +
                         " m/s are below " + format_number(options.adhesion_warning_speed_m_s) +
                         " m/s and cohesion_jkr is not listed: slow impacts may be dominated by adhesion, which the "
                         "model lacks (heuristic threshold)");
  }
  for (const std::string& d : best.demotion_reasons) {
    p.warnings.push_back("every candidate is demoted; the recommended one too (" + best.material.name + "): " + d);
  }
  if (has_fluid_effect_mismatch(best, options.match.tolerance)) {
    p.warnings.push_back(fluid_mismatch_warning(scene, best, options.match.tolerance));
  }
  p.limits = detail::assess_limits(scene, best, options.match.tolerance, limit_rows, p.warnings);
  p.mismatch_budget = detail::mismatch_budget(scene, best, p.limits);
  p.damping_checked = best.damping_checked;
  if (!scene.has(Effect::viscoelastic)) {
    p.damping_note = "the scene lists no viscoelastic effect: damping is not a condition";
  } else if (*best.damping_checked) {
    p.damping_note = "checked: the recommended material's damping constant A is known";
    if (best.material.damping_flag == "single_point") {
      p.damping_note += " (fitted to a single restitution measurement: the viscoelastic law itself was not tested)";
    } else if (best.material.damping_flag == "inconsistent") {
      p.damping_note +=
          " (but its fit is flagged inconsistent: the measurements do not follow the viscoelastic law, "
          "e.g. a plastic or adhesive regime)";
      p.warnings.push_back("the damping constant of " + best.material.name +
                           " comes from a fit flagged inconsistent with the viscoelastic law");
    }
  } else {
    p.damping_note = "could not be checked: the database has no damping constant A for " + best.material.name +
                     "; it is ranked on the other conditions, and its restitution curve assumes the required "
                     "A' = lambda A (measure A, e.g. from a restitution measurement, before relying on it)";
    p.warnings.push_back("damping unchecked for the recommended material (" + best.material.name + ")");
  }
  return p;
}

}  // namespace grainscale
