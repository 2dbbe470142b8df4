// grainscale/contact.hpp — two-body contact mechanics: effective radius, mass and modulus, the
// Hertz constant kappa, the viscoelastic dissipative constant A, and the dimensionless collision
// scales (beta, xi0, tau0) of docs/model.md §2.5. SI units everywhere.
#pragma once

#include <optional>
#include <string>

namespace grainscale {

/// Bulk material constants of one body.
struct ElasticMaterial {
  double youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.0;
  double density_kg_m3 = 0.0;
  /// Viscoelastic dissipative constant A [s]; empty when unknown.
  std::optional<double> damping_s;

  /// Throws InputError naming `field_prefix` + the field, the value and the allowed range.
  void validate(const std::string& field_prefix = "") const;
};

/// Elastic constant K = Y / (rho (1 - nu^2)) [m^2/s^2], the quantity that similarity scales by alpha.
double elastic_constant_m2_s2(const ElasticMaterial& material);

/// Dissipative constant A [s] from the viscous constants eta_1, eta_2 [Pa s]
/// (Brilliantov, Spahn, Hertzsch & Pöschel, PRE 53, 5382 (1996); Eq. 4, docs/model.md §2.3):
///   A = (1/3) (3 eta_2 - eta_1)^2 / (3 eta_2 + 2 eta_1) * (1 - nu^2)(1 - 2 nu) / (Y nu^2).
double damping_from_viscosity_s(double eta1_pa_s, double eta2_pa_s, double youngs_modulus_pa, double poisson_ratio);

/// One colliding body: a sphere of given radius, or a flat wall (infinite radius and mass).
struct Body {
  ElasticMaterial material;
  double radius_m = 0.0;  ///< +infinity for a wall
  double mass_kg = 0.0;   ///< +infinity for a wall

  static Body sphere(const ElasticMaterial& material, double radius_m);
  static Body wall(const ElasticMaterial& material);
  bool is_wall() const;
};

/// How the pair's dissipative constant was obtained.
enum class PairDamping {
  unknown,             ///< at least one body has no A: the damping cannot be computed
  same_material,       ///< both bodies have the same A: exact
  given,               ///< a pair value was supplied
  compliance_weighted  ///< A = (A_i c_i + A_j c_j)/(c_i + c_j), c = (1-nu^2)/Y: an approximation
};

const char* to_string(PairDamping rule);

/// Derived quantities of one contact pair.
struct ContactPair {
  double effective_radius_m = 0.0;
  double effective_mass_kg = 0.0;
  double effective_modulus_pa = 0.0;  ///< E_eff, 1/E_eff = (1-nu_i^2)/Y_i + (1-nu_j^2)/Y_j
  double kappa_n_m1_5 = 0.0;          ///< Hertz constant [N/m^(3/2)], F_el = kappa xi^(3/2)
  std::optional<double> damping_s;    ///< pair A [s]
  PairDamping damping_rule = PairDamping::unknown;
};

/// Builds the pair; `pair_damping_s` overrides the mixing rule when given. At most one body may
/// be a wall. Throws InputError on invalid bodies.
ContactPair make_contact(const Body& a, const Body& b, std::optional<double> pair_damping_s = std::nullopt);

/// Scales of the dimensionless collision (Eqs. 6-7, docs/model.md §2.5).
struct CollisionScales {
  double beta = 0.0;      ///< the single parameter of the dimensionless equation
  double xi0_m = 0.0;     ///< length unit ((5/4) m_eff/kappa)^(2/5) g^(4/5)
  double tau0_s = 0.0;    ///< time unit xi0 / g
  double force0_n = 0.0;  ///< force unit m_eff g^2 / xi0
  double impact_speed_m_s = 0.0;
};

/// Requires a known damping (use a pair with damping_s, or pass 0 for elastic explicitly).
CollisionScales collision_scales(const ContactPair& pair, double impact_speed_m_s);

/// beta from the pair constants alone (Eq. 7): (3/2)(5/4)^(3/5) A (kappa/m_eff)^(2/5) g^(1/5).
double beta_of(double damping_s, double kappa_over_mass, double impact_speed_m_s);

}  // namespace grainscale
