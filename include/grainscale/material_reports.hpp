// grainscale/material_reports.hpp — the JSON documents of `grainscale materials show` and
// `materials search` (keys in docs/materials.md): one material with its restitution
// measurements, and an elastic-constant search. The CLI and the Python module both render
// through here; `materials list` is materials_to_json() (material_formats.hpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grainscale/material_database.hpp"
#include "grainscale/measurements.hpp"

namespace grainscale {

/// material_to_json() plus "restitution_measurements": [...] (indented by 2).
std::string material_details_json(const Material& material, const std::vector<RestitutionRecord>& measurements);

/// The documents of MaterialDatabase::search_by_elastic_constant(): the target, the tolerance
/// (null when none), the ranking rule, the matches (each a material with log_ratio and
/// mismatch_percent) and the names skipped for an unknown Poisson ratio (indented by 2).
std::string elastic_search_json(double target_m2_s2, std::optional<double> tolerance,
                                const std::vector<ElasticMatch>& matches, const std::vector<std::string>& skipped);

/// The names of the materials of `db` without a Poisson ratio (which a K search cannot rank).
std::vector<std::string> materials_without_poisson_ratio(const MaterialDatabase& db);

}  // namespace grainscale
