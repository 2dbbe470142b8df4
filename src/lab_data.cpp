// Restitution records and fluids: validation and CSV parsing (measurements.hpp, fluids.hpp).
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include "csv.hpp"
#include "grainscale/error.hpp"
#include "grainscale/fluids.hpp"
#include "grainscale/measurements.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

// A number in the one strict grammar of numeric_format.hpp; empty is unknown.
std::optional<double> number(const std::string& text, const std::string& ctx, const char* field) {
  if (text.empty()) return std::nullopt;
  std::string problem;
  const std::optional<double> v = parse_decimal(text, problem);
  if (!v) throw InputError(ctx + field + " = '" + text + "' " + problem);
  return v;
}

void require_positive(const std::string& ctx, const char* field, const std::optional<double>& v) {
  if (v && !(std::isfinite(*v) && *v > 0.0)) {
    throw InputError(ctx + field + " = " + format_number(*v) + " is out of range: must be a finite number > 0");
  }
}

void require_text(const std::string& ctx, const char* field, const std::string& v) {
  if (v.find_first_not_of(" \t") == std::string::npos) throw InputError(ctx + field + " is empty: it is required");
}

void require_provenance(const std::string& ctx, const std::string& v) {
  if (v != "[V]" && v != "[D]" && v != "[H]") {
    throw InputError(ctx + "provenance = '" + v + "' is not allowed: must be [V], [D] or [H] (materials_db/README.md)");
  }
}

}  // namespace

void RestitutionRecord::validate(const std::string& ctx) const {
  require_text(ctx, "material", material);
  if (counterpart_kind != "same" && counterpart_kind != "sphere" && counterpart_kind != "wall") {
    throw InputError(ctx + "counterpart_kind = '" + counterpart_kind +
                     "' is not allowed: must be same, sphere or wall");
  }
  if (counterpart_kind == "same" && !counterpart.empty()) {
    throw InputError(ctx + "counterpart = '" + counterpart + "' is set but counterpart_kind is same");
  }
  if (counterpart_kind != "same") require_text(ctx, "counterpart", counterpart);
  require_positive(ctx, "impact_speed_m_s", impact_speed_m_s);
  require_positive(ctx, "radius_m", radius_m);
  if (!(std::isfinite(restitution) && restitution > 0.0 && restitution <= 1.0)) {
    throw InputError(ctx + "restitution = " + format_number(restitution) + " is out of range: must lie in (0, 1]");
  }
  require_positive(ctx, "restitution_uncertainty", restitution_uncertainty);
  require_text(ctx, "source", source);
  require_provenance(ctx, provenance);
}

std::vector<RestitutionRecord> parse_restitution_records_csv(const std::string& text, const std::string& file_label) {
  const detail::CsvTable t =
      detail::read_csv_table(text, file_label,
                             {"material", "counterpart_kind", "counterpart", "impact_speed_m_s", "radius_m",
                              "restitution", "restitution_uncertainty", "source", "provenance", "notes"},
                             {"material", "counterpart_kind", "restitution", "source", "provenance"});
  std::vector<RestitutionRecord> out;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::string ctx = t.labels[i] + ": ";
    RestitutionRecord r;
    r.material = t.get(i, "material");
    r.counterpart_kind = t.get(i, "counterpart_kind");
    r.counterpart = t.get(i, "counterpart");
    r.impact_speed_m_s = number(t.get(i, "impact_speed_m_s"), ctx, "impact_speed_m_s");
    r.radius_m = number(t.get(i, "radius_m"), ctx, "radius_m");
    const auto e = number(t.get(i, "restitution"), ctx, "restitution");
    if (!e) throw InputError(ctx + "restitution is empty: it is required");
    r.restitution = *e;
    r.restitution_uncertainty = number(t.get(i, "restitution_uncertainty"), ctx, "restitution_uncertainty");
    r.source = t.get(i, "source");
    r.provenance = t.get(i, "provenance");
    r.notes = t.get(i, "notes");
    r.validate(ctx);
    out.push_back(std::move(r));
  }
  return out;
}

std::string FluidRecord::label() const { return name + " at " + format_number(temperature_c) + " C"; }

void FluidRecord::validate(const std::string& ctx) const {
  require_text(ctx, "name", name);
  if (!(std::isfinite(temperature_c) && temperature_c > -273.15 && temperature_c < 1000.0)) {
    throw InputError(ctx + "temperature_c = " + format_number(temperature_c) +
                     " is out of range: must lie in (-273.15, 1000)");
  }
  require_positive(ctx, "density_kg_m3", density_kg_m3);
  require_positive(ctx, "dynamic_viscosity_pa_s", dynamic_viscosity_pa_s);
  require_positive(ctx, "density_uncertainty_kg_m3", density_uncertainty_kg_m3);
  require_positive(ctx, "viscosity_uncertainty_pa_s", viscosity_uncertainty_pa_s);
  if (!density_kg_m3 && !dynamic_viscosity_pa_s) {
    throw InputError(ctx + "density_kg_m3 and dynamic_viscosity_pa_s are both empty: a fluid needs at least one");
  }
  require_text(ctx, "source", source);
  require_provenance(ctx, provenance);
}

std::vector<FluidRecord> parse_fluids_csv(const std::string& text, const std::string& file_label) {
  const detail::CsvTable t = detail::read_csv_table(text, file_label,
                                                    {"name", "temperature_c", "density_kg_m3", "dynamic_viscosity_pa_s",
                                                     "density_uncertainty_kg_m3", "viscosity_uncertainty_pa_s",
                                                     "source", "provenance", "notes"},
                                                    {"name", "temperature_c", "source", "provenance"});
  std::vector<FluidRecord> out;
  std::set<std::pair<std::string, double>> seen;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::string ctx = t.labels[i] + ": ";
    FluidRecord f;
    f.name = t.get(i, "name");
    const auto temperature = number(t.get(i, "temperature_c"), ctx, "temperature_c");
    if (!temperature) throw InputError(ctx + "temperature_c is empty: it is required");
    f.temperature_c = *temperature;
    f.density_kg_m3 = number(t.get(i, "density_kg_m3"), ctx, "density_kg_m3");
    f.dynamic_viscosity_pa_s = number(t.get(i, "dynamic_viscosity_pa_s"), ctx, "dynamic_viscosity_pa_s");
    f.density_uncertainty_kg_m3 = number(t.get(i, "density_uncertainty_kg_m3"), ctx, "density_uncertainty_kg_m3");
    f.viscosity_uncertainty_pa_s = number(t.get(i, "viscosity_uncertainty_pa_s"), ctx, "viscosity_uncertainty_pa_s");
    f.source = t.get(i, "source");
    f.provenance = t.get(i, "provenance");
    f.notes = t.get(i, "notes");
    f.validate(ctx);
    if (!seen.insert({f.name, f.temperature_c}).second) {
      throw InputError(ctx + "name = '" + f.name + "' at temperature_c = " + format_number(f.temperature_c) +
                       " is listed twice");
    }
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace grainscale
