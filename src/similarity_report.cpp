// The JSON document of `grainscale scale` (include/grainscale/similarity_report.hpp).
#include "grainscale/similarity_report.hpp"

#include <nlohmann/json.hpp>

#include "json_values.hpp"

#include <cmath>
#include <optional>

namespace grainscale {
namespace {

using ojson = nlohmann::ordered_json;

using detail::number_or_null;

ojson variable_json(const ScaleVariable& v) {
  ojson j;
  j["value"] = v.value;
  j["status"] = to_string(v.status);
  j["reason"] = v.reason;
  j["min"] = number_or_null(v.min);
  j["max"] = number_or_null(v.max);
  return j;
}

ojson material_json(const SceneMaterial& m, const std::vector<Condition>& conditions, const std::string& subject) {
  ojson j;
  j["name"] = m.name;
  j["source"] = m.source;
  for (const Condition& c : conditions) {
    if (c.subject != subject) continue;
    j[to_string(c.property)] = {{"original", c.original_value}, {"required", c.required_value}};
    if (c.property == Property::elastic_constant) {
      // Y/(1-nu^2) = K rho: the required value at the original density (Table I lists it so).
      j["plane_strain_modulus_pa"] = {{"original", c.original_value * m.density_kg_m3},
                                      {"required_at_original_density", c.required_value * m.density_kg_m3}};
    }
  }
  return j;
}

ojson collision_json(const CollisionResult& r, std::optional<double> duration_s) {
  ojson j;
  j["beta"] = r.beta;
  j["restitution"] = r.ended ? ojson(r.restitution) : ojson(nullptr);
  if (duration_s) j["duration_s"] = r.ended ? ojson(*duration_s) : ojson(nullptr);
  j["termination"] = to_string(r.termination);
  return j;
}

}  // namespace

std::string similarity_report_json(const Scene& scene, const SimilarityReport& r) {
  ojson doc;
  doc["scene"] = scene.name;
  doc["criterion"] = to_string(r.criterion);
  doc["effects"] = ojson::array();
  for (Effect e : r.effects) doc["effects"].push_back(to_string(e));
  doc["alpha"] = r.scale.values.alpha;
  doc["time_factor"] = r.scale.values.time_factor;
  doc["centrifuge_factor"] = r.scale.values.centrifuge_factor;
  doc["scale_variables"] = {{"alpha", variable_json(r.scale.alpha)},
                            {"time_factor", variable_json(r.scale.time_factor)},
                            {"centrifuge_factor", variable_json(r.scale.centrifuge_factor)}};
  doc["free_scale_variables"] = r.scale.free_variables();
  doc["materials"] = ojson::object();
  doc["materials"]["particles"] = material_json(scene.particles, r.conditions, "particles");
  if (scene.wall) doc["materials"]["wall"] = material_json(*scene.wall, r.conditions, "wall");
  doc["conditions"] = ojson::array();
  for (const Condition& c : r.conditions) {
    ojson j;
    j["effect"] = to_string(c.effect);
    j["property"] = to_string(c.property);
    j["subject"] = c.subject;
    j["material"] = c.material;
    j["original"] = c.original_value;
    j["required"] = c.required_value;
    if (c.provided_value) j["provided"] = *c.provided_value;
    j["alpha_exponent"] = c.alpha_exponent;
    j["lambda_exponent"] = c.lambda_exponent;
    j["condition"] = c.formula;
    j["group"] = c.group;
    doc["conditions"].push_back(j);
  }
  doc["dimensionless_groups"] = r.dimensionless_groups;
  doc["lengths"] = ojson::object();
  for (const ScaledLength& l : r.lengths)
    doc["lengths"][l.name] = {{"original_m", l.original_m}, {"scaled_m", l.scaled_m}};
  doc["observation_times"] = ojson::array();
  for (const ScaledTime& t : r.observation_times) {
    doc["observation_times"].push_back({{"original_s", t.original_s}, {"scaled_s", t.scaled_s}});
  }
  ojson naive;
  naive["beta_factor"] = number_or_null(r.naive.beta_factor);
  naive["beta_factor_formula"] = number_or_null(r.naive.beta_factor_formula);
  naive["beta_factor_rule"] = "alpha^(-1) (alpha/lambda)^(1/5); alpha^(-9/10) with gravity and n = 1";
  naive["collisions"] = ojson::array();
  for (const CollisionComparison& c : r.naive.collisions) {
    ojson j;
    j["pair"] = c.pair;
    j["impact_speed_m_s"] = c.impact_speed_m_s;
    j["scaled_impact_speed_m_s"] = c.scaled_impact_speed_m_s;
    j["original"] = collision_json(c.original, c.original_duration_s);
    j["scaled"] = collision_json(c.scaled, c.scaled_duration_s);
    j["naive"] = collision_json(c.naive, std::nullopt);
    naive["collisions"].push_back(j);
  }
  naive["note"] = r.naive.note;
  doc["naive_scaling"] = naive;
  doc["collision_solves"] = r.collision_solves;
  doc["warnings"] = r.warnings;
  return doc.dump(2);
}

}  // namespace grainscale
