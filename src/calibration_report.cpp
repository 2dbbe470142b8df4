// The JSON document of `grainscale fit-damping` (include/grainscale/calibration_report.hpp).
#include "grainscale/calibration_report.hpp"

#include <nlohmann/json.hpp>

#include "json_values.hpp"

#include <cmath>

namespace grainscale {
namespace {

using ojson = nlohmann::ordered_json;

using detail::number_or_null;

}  // namespace

std::string damping_fit_json(const DampingFitResult& fit, const ContactPair& pair, const DampingFitContext& context) {
  ojson doc;
  doc["damping_s"] = fit.damping_s;
  doc["damping_uncertainty_s"] = number_or_null(fit.damping_uncertainty_s);
  doc["log_damping_uncertainty"] = number_or_null(fit.log_damping_uncertainty);
  doc["damping_interval_s"] = {number_or_null(fit.damping_s * std::exp(-fit.log_damping_uncertainty)),
                               number_or_null(fit.damping_s * std::exp(fit.log_damping_uncertainty))};
  doc["criterion"] = to_string(fit.criterion);
  doc["status"] = to_string(fit.status);
  doc["message"] = fit.message;
  doc["chi2"] = fit.chi2;
  doc["dof"] = fit.dof;
  doc["reduced_chi2"] = fit.reduced_chi2;
  doc["weighted"] = fit.weighted;
  doc["uncertainty_rule"] = fit.uncertainty_rule;
  doc["restitution_source"] = fit.restitution_source;
  doc["search_bounds_s"] = {fit.min_damping_s, fit.max_damping_s};
  doc["evaluations"] = fit.evaluations;
  doc["collision_evaluations"] = fit.collision_evaluations;
  doc["data_file"] = context.data_file ? ojson(*context.data_file) : ojson(nullptr);
  doc["material"] = context.material ? ojson(*context.material) : ojson(nullptr);
  doc["contact"] = {{"partner", context.partner_is_wall ? "wall" : "sphere"},
                    {"effective_radius_m", pair.effective_radius_m},
                    {"effective_mass_kg", pair.effective_mass_kg},
                    {"effective_modulus_pa", pair.effective_modulus_pa},
                    {"kappa_n_m1_5", pair.kappa_n_m1_5}};
  doc["points"] = ojson::array();
  for (const auto& p : fit.points) {
    doc["points"].push_back(
        {{"impact_speed_m_s", p.measurement.impact_speed_m_s},
         {"restitution", p.measurement.restitution},
         {"uncertainty", p.measurement.uncertainty ? ojson(*p.measurement.uncertainty) : ojson(nullptr)},
         {"fitted_restitution", p.fitted_restitution},
         {"residual", p.residual},
         {"normalized_residual", p.normalized_residual},
         {"beta", p.beta},
         {"duration_s", p.duration_s},
         {"row", p.measurement.label}});
  }
  doc["warnings"] = fit.warnings;
  return doc.dump(2);
}

}  // namespace grainscale
