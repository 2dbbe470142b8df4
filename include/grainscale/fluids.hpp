// grainscale/fluids.hpp — lab fluids as the materials database stores them (table fluids; shipped
// rows from materials_db/fluids.csv): density and dynamic viscosity at a temperature, with
// sources. The substitute search chooses the lab fluid among them when a scene lists stokes_drag
// or buoyancy (docs/scene.md, docs/ranking.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace grainscale {

struct FluidRecord {
  std::string name;                              ///< e.g. "water", "glycerol-water 60 wt%"
  double temperature_c = 20.0;                   ///< of the values, in (-273.15, 1000)
  std::optional<double> density_kg_m3;           ///< > 0
  std::optional<double> dynamic_viscosity_pa_s;  ///< > 0
  std::optional<double> density_uncertainty_kg_m3;
  std::optional<double> viscosity_uncertainty_pa_s;
  std::string source;      ///< citation, with table
  std::string provenance;  ///< "[V]", "[D]" or "[H]"
  std::string notes;

  /// "water at 20 C".
  std::string label() const;
  /// Throws InputError "<ctx><field> = <value> ..." for the first field that breaks a rule.
  void validate(const std::string& ctx = "") const;
};

/// Rows of a fluids CSV (header: name, temperature_c, density_kg_m3, dynamic_viscosity_pa_s,
/// density_uncertainty_kg_m3, viscosity_uncertainty_pa_s, source, provenance, notes; name,
/// temperature_c, source and provenance required). Errors name the file, the row and the field.
std::vector<FluidRecord> parse_fluids_csv(const std::string& text, const std::string& file_label);

}  // namespace grainscale
