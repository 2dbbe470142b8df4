// The JSON documents of `materials show` and `materials search` (include/grainscale/material_reports.hpp).
#include "grainscale/material_reports.hpp"

#include <nlohmann/json.hpp>

#include "grainscale/material_formats.hpp"

#include "json_values.hpp"

namespace grainscale {
namespace {

using ordered_json = nlohmann::ordered_json;

ordered_json json_of(const Material& m) { return ordered_json::parse(material_to_json(m)); }

nlohmann::json json_or_null(std::optional<double> v) { return detail::number_or_null<nlohmann::json>(v); }

}  // namespace

std::string material_details_json(const Material& material, const std::vector<RestitutionRecord>& measurements) {
  nlohmann::json doc = json_of(material);
  doc["restitution_measurements"] = nlohmann::json::array();
  for (const RestitutionRecord& r : measurements) {
    doc["restitution_measurements"].push_back({{"counterpart_kind", r.counterpart_kind},
                                               {"counterpart", r.counterpart},
                                               {"impact_speed_m_s", json_or_null(r.impact_speed_m_s)},
                                               {"radius_m", json_or_null(r.radius_m)},
                                               {"restitution", r.restitution},
                                               {"restitution_uncertainty", json_or_null(r.restitution_uncertainty)},
                                               {"source", r.source},
                                               {"provenance", r.provenance},
                                               {"notes", r.notes}});
  }
  return doc.dump(2);
}

std::string elastic_search_json(double target_m2_s2, std::optional<double> tolerance,
                                const std::vector<ElasticMatch>& matches, const std::vector<std::string>& skipped) {
  ordered_json doc;
  doc["target_elastic_constant_m2_s2"] = target_m2_s2;
  doc["tolerance"] = tolerance ? ordered_json(*tolerance) : ordered_json(nullptr);
  doc["ranking"] = "abs(log_ratio), log_ratio = ln(K / K_target)";
  doc["matches"] = ordered_json::array();
  for (const auto& m : matches) {
    ordered_json j = json_of(m.material);
    j["log_ratio"] = m.log_ratio;
    j["mismatch_percent"] = m.mismatch_percent;
    doc["matches"].push_back(std::move(j));
  }
  doc["skipped_unknown_poisson_ratio"] = skipped;
  return doc.dump(2);
}

std::vector<std::string> materials_without_poisson_ratio(const MaterialDatabase& db) {
  std::vector<std::string> names;
  for (const auto& m : db.all()) {
    if (!m.poisson_ratio) names.push_back(m.name);
  }
  return names;
}

}  // namespace grainscale
