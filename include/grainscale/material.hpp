// grainscale/material.hpp — one material as the materials database stores it: the record, the
// rules of its fields (validate()) and its contact-mechanics view (to_elastic()).
//
//   grainscale::Material steel = db.get("steel");        // grainscale/material_database.hpp
//   grainscale::ElasticMaterial e = steel.to_elastic();  // InputError if nu is unknown
//
// Columns, units and sourcing conventions: materials_db/README.md and docs/materials.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grainscale/contact.hpp"

namespace grainscale {

/// Where a row comes from.
enum class MaterialOrigin { shipped, user };
const char* to_string(MaterialOrigin origin);

/// The categories the schema allows: metal, ceramic, glass, mineral, polymer, elastomer, ice,
/// wood, other.
const std::vector<std::string>& material_categories();

/// A measured normal coefficient of restitution and the conditions of that measurement.
struct MeasuredRestitution {
  double value = 0.0;               ///< e, in (0, 1]
  std::optional<double> speed_m_s;  ///< impact (relative) speed, > 0; empty if not stated
  std::optional<double> radius_m;   ///< sphere radius, > 0; empty if not stated
};

/// One row of the database. Empty optionals are unknown values (SQL NULL); empty source strings
/// mean "no source". A value never comes without its source (validate() enforces it).
struct Material {
  std::string name;
  std::vector<std::string> aliases;           ///< other names; none may contain ';'
  std::string category;                       ///< one of material_categories()
  double youngs_modulus_pa = 0.0;             ///< Y > 0
  std::optional<double> poisson_ratio;        ///< nu in (-1, 0.5); empty e.g. for orthotropic woods
  double density_kg_m3 = 0.0;                 ///< rho > 0
  std::optional<double> damping_s;            ///< viscoelastic dissipative constant A >= 0 [s]
  std::optional<double> friction;             ///< Coulomb coefficient mu >= 0
  std::optional<double> surface_energy_j_m2;  ///< JKR surface energy gamma >= 0 [J/m^2]
  std::optional<MeasuredRestitution> restitution;
  /// One-sigma uncertainty of A [s] (> 0), e.g. from the fit that produced it.
  std::optional<double> damping_uncertainty_s;
  /// Quality flag of a fitted A: empty, "single_point" (one measurement: A follows from it, the law
  /// is not tested) or "inconsistent" (chi2/dof of the fit > 4: the data do not follow the
  /// viscoelastic law, e.g. a plastic or adhesive regime). docs/ranking.md.
  std::string damping_flag;
  /// Yield strength [Pa] (> 0): the stress at which the material first yields (tensile or
  /// compressive yield for ductile materials; compressive strength or H/3 for brittle ones; the
  /// source says which). Used for the onset of plastic collisions (docs/limits.md).
  std::optional<double> yield_strength_pa;
  std::optional<double> yield_strength_uncertainty_pa;    ///< one sigma or half the source's range
  std::optional<double> surface_energy_uncertainty_j_m2;  ///< one sigma or half the source's range
  std::string source;                                     ///< source of Y, nu and rho; required
  std::string damping_source;
  std::string friction_source;
  std::string surface_energy_source;
  std::string restitution_source;
  std::string yield_strength_source;
  std::string notes;
  MaterialOrigin origin = MaterialOrigin::user;

  /// K = Y / (rho (1 - nu^2)) [m^2/s^2]; empty when nu is unknown.
  std::optional<double> elastic_constant_m2_s2() const;

  /// The contact-mechanics view. Throws InputError naming the material if nu is unknown.
  ElasticMaterial to_elastic() const;

  /// Throws InputError "<context><field> = <value> is out of range: ..." for the first field that
  /// breaks a rule of the schema (ranges, required fields, a value without its source, ...).
  void validate(const std::string& context = "") const;
};

}  // namespace grainscale
