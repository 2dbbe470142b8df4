// grainscale/measurements.hpp — measured coefficients of restitution as the materials database
// stores them (table restitution_measurements; shipped rows from materials_db/restitution.csv,
// columns in materials_db/README.md). They are the data the shipped damping constants A are
// fitted to (tools/fit_shipped_damping.cpp, docs/ranking.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace grainscale {

/// One measured normal coefficient of restitution of a sphere of `material`.
struct RestitutionRecord {
  std::string material;                           ///< a database material name
  std::string counterpart_kind;                   ///< "same" (an equal sphere), "sphere" (of `counterpart`) or "wall"
  std::string counterpart;                        ///< the other sphere's or the wall's material ("" for same)
  std::optional<double> impact_speed_m_s;         ///< relative normal impact speed, > 0
  std::optional<double> radius_m;                 ///< sphere radius, > 0
  double restitution = 0.0;                       ///< e in (0, 1]
  std::optional<double> restitution_uncertainty;  ///< as the source states it, > 0
  std::string source;                             ///< citation, with table or figure
  std::string provenance;                         ///< "[V]", "[D]" or "[H]" (materials_db/README.md)
  std::string notes;

  /// True when speed and radius are both known: the record can enter a damping fit.
  bool fittable() const { return impact_speed_m_s && radius_m; }
  /// Throws InputError "<ctx><field> = <value> ..." for the first field that breaks a rule.
  void validate(const std::string& ctx = "") const;
};

/// Rows of a restitution CSV (header: material, counterpart_kind, counterpart, impact_speed_m_s,
/// radius_m, restitution, restitution_uncertainty, source, provenance, notes; any order, only
/// material, counterpart_kind, restitution, source and provenance required). Errors name the
/// file, the row and the field.
std::vector<RestitutionRecord> parse_restitution_records_csv(const std::string& text, const std::string& file_label);

}  // namespace grainscale
