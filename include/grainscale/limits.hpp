// grainscale/limits.hpp — where the physics of a plan stops: closed-form estimates of first
// yield, adhesion, fluid drag, centrifuge artefacts and the quasi-static contact limit, the named
// thresholds at which a result should carry a warning, and the warnings of one collision.
//
// Every formula, its source and its equation is listed in docs/limits.md. All functions are pure;
// SI units everywhere (the unit is in the name). Out-of-range input throws InputError naming the
// argument, its value and the allowed range.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"

namespace grainscale {

// ---- Thresholds (docs/limits.md, "Thresholds") --------------------------------------------------

/// Quasi-static Hertz contact: impact speed over the bar sound speed sqrt(Y/rho) at most this
/// (docs/model.md §2.9). The matcher's hard limit (MatchOptions::max_speed_over_sound_speed) uses it.
inline constexpr double kQuasiStaticMaxSpeedOverSoundSpeed = 0.01;
/// Viscoelastic model (Brilliantov et al. 1996): the dissipative constant A at most this fraction
/// of the collision duration (the matcher's restitution comparison uses it too).
inline constexpr double kViscoelasticMaxDampingOverDuration = 0.1;
/// First yield under a Hertzian contact, von Mises, nu = 0.3: p0 = 1.60 Y (Johnson 1985 §6.2).
inline constexpr double kVonMisesFirstYieldPressureRatio = 1.60;
/// Collision Stokes number below which a sphere does not rebound from a wall in a fluid
/// (Gondret, Lance & Petit 2002; Joseph et al. 2001): St_c ~ 10.
inline constexpr double kCollisionStokesReboundThreshold = 10.0;
/// Upper Reynolds number of the Schiller-Naumann correlation.
inline constexpr double kSchillerNaumannMaxReynolds = 1000.0;
/// Centrifuge: Coriolis over centrifugal acceleration at most this (Taylor 1995: v < 0.05 V).
inline constexpr double kCentrifugeMaxCoriolisRatio = 0.1;
/// Centrifuge: model height over arm radius at most this (Taylor 1995: stress error <~ 3%).
inline constexpr double kCentrifugeMaxHeightOverRadius = 0.2;

// ---- Plasticity: Hertzian impact and first yield ------------------------------------------------
// E* is grainscale's effective modulus (ContactPair::effective_modulus_pa, 1/E* = sum of
// (1 - nu^2)/Y), R* and m* the effective radius and mass; the Hertz force is
// F = (4/3) E* sqrt(R*) xi^(3/2) = kappa xi^(3/2) (docs/collision.md).

/// Maximum overlap of an elastic Hertzian impact at relative speed v, from energy conservation:
/// delta = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) (= xi0 of docs/collision.md).
double hertz_max_overlap_m(double effective_modulus_pa, double effective_radius_m, double effective_mass_kg,
                           double impact_speed_m_s);
/// Peak force of that impact, F = (4/3) E* sqrt(R*) delta^(3/2).
double hertz_peak_force_n(double effective_modulus_pa, double effective_radius_m, double effective_mass_kg,
                          double impact_speed_m_s);
/// Maximum contact pressure p0 = 3 F / (2 pi a^2), a^2 = R* delta, at maximum compression.
double hertz_max_pressure_pa(double effective_modulus_pa, double effective_radius_m, double effective_mass_kg,
                             double impact_speed_m_s);
/// Impact speed at which p0 reaches `pressure_ratio` x yield_strength (first yield), in closed
/// form v_y = sqrt(16 E* R*^3 / (15 m*)) (pi p_y / (2 E*))^(5/2), p_y = pressure_ratio Y_s.
/// pressure_ratio must lie in [1, 3] (1.60: von Mises first yield; ~3: fully plastic).
double yield_onset_speed_m_s(double effective_modulus_pa, double effective_radius_m, double effective_mass_kg,
                             double yield_strength_pa, double pressure_ratio = kVonMisesFirstYieldPressureRatio);

// ---- Adhesion (JKR) -----------------------------------------------------------------------------
// w is the work of adhesion [J/m^2] (Dupre: w = gamma1 + gamma2 - gamma12); for two identical
// surfaces w = 2 gamma, gamma the surface energy of one surface.

/// w = 2 gamma for two surfaces of the same material.
double work_of_adhesion_same_material_j_m2(double surface_energy_j_m2);
/// w ~ 2 sqrt(gamma1 gamma2): the geometric-mean estimate of Dupre's w (Girifalco & Good 1957,
/// interaction parameter 1), for two materials whose interface energy is unknown.
double work_of_adhesion_geometric_mean_j_m2(double surface_energy1_j_m2, double surface_energy2_j_m2);
/// JKR pull-off force (3/2) pi w R*.
double jkr_pull_off_force_n(double work_of_adhesion_j_m2, double effective_radius_m);
/// Impact speed below which JKR spheres stick (Thornton & Ning 1998): (1/2) m* v_s^2 equals the
/// work of separation along the JKR curve from first contact to pull-off, 0.9355 F_c delta_c.
/// For a sphere on a wall of its own density this is v_s = 1.84 (w^5 / (rho^3 E*^2 R*^5))^(1/6).
double jkr_sticking_speed_m_s(double work_of_adhesion_j_m2, double effective_modulus_pa, double effective_radius_m,
                              double effective_mass_kg);
/// Bond number: cohesive force over particle weight.
double bond_number(double cohesive_force_n, double particle_weight_n);

// ---- Fluids -------------------------------------------------------------------------------------

/// Stokes terminal speed 2 (rho_p - rho_f) g R^2 / (9 mu); negative when the particle rises.
double stokes_terminal_speed_m_s(double particle_density_kg_m3, double fluid_density_kg_m3, double fluid_viscosity_pa_s,
                                 double particle_radius_m, double gravity_m_s2);
/// Particle Reynolds number rho_f |v| d / mu (d the diameter).
double particle_reynolds_number(double fluid_density_kg_m3, double speed_m_s, double particle_diameter_m,
                                double fluid_viscosity_pa_s);
/// Schiller-Naumann drag over Stokes drag, 1 + 0.15 Re^0.687 (C_D = 24/Re times this). Re >= 0;
/// the correlation holds below kSchillerNaumannMaxReynolds (not enforced here).
double schiller_naumann_drag_factor(double reynolds);
/// Relative error of Stokes' law at Re against the Schiller-Naumann drag: (F - F_St)/F = 1 - 1/f
/// (Stokes' law underestimates the drag by this fraction).
double stokes_drag_relative_error(double reynolds);

struct TerminalSettling {
  double stokes_speed_m_s = 0.0;         ///< Stokes' law, signed (negative: rises)
  double speed_m_s = 0.0;                ///< with the Schiller-Naumann drag, same sign
  double reynolds = 0.0;                 ///< at speed_m_s
  double drag_factor = 1.0;              ///< schiller_naumann_drag_factor(reynolds)
  int iterations = 0;                    ///< Newton iterations taken
  bool within_correlation_range = true;  ///< reynolds < kSchillerNaumannMaxReynolds
};

/// Terminal speed with the Schiller-Naumann drag: solves v f(Re(v)) = v_Stokes (Newton from
/// v_Stokes; the left side is convex and increasing in |v|, so it converges monotonically).
/// A result with Re above the correlation's range is reported (within_correlation_range = false),
/// not thrown. rho_p must differ from rho_f.
TerminalSettling settling_terminal_speed_with_correction(double particle_density_kg_m3, double fluid_density_kg_m3,
                                                         double fluid_viscosity_pa_s, double particle_radius_m,
                                                         double gravity_m_s2);
/// Collision Stokes number rho_p v d / (9 mu) (Gondret et al. 2002; d the diameter).
double collision_stokes_number(double particle_density_kg_m3, double impact_speed_m_s, double particle_diameter_m,
                               double fluid_viscosity_pa_s);

// ---- Centrifuges --------------------------------------------------------------------------------

/// Angular speed Omega = sqrt(n G / r) that gives n G at arm radius r.
double centrifuge_angular_speed_rad_s(double gravity_factor, double gravity_m_s2, double arm_radius_m);
/// Coriolis over centrifugal acceleration 2 Omega v / (n G) for a speed v in the rotating frame.
double coriolis_ratio(double angular_speed_rad_s, double lab_speed_m_s, double gravity_factor, double gravity_m_s2);
/// Relative variation of the centrifugal acceleration over the model height, h / r.
double gravity_variation_over_height(double model_height_m, double arm_radius_m);

// ---- Friction and elasticity --------------------------------------------------------------------

/// Mindlin's tangential over normal contact stiffness for equal materials, 2 (1 - nu) / (2 - nu).
double tangential_normal_stiffness_ratio(double poisson_ratio);
/// Bar (thin-rod longitudinal) wave speed sqrt(Y / rho): the sound speed of the quasi-static limit.
double bar_sound_speed_m_s(double youngs_modulus_pa, double density_kg_m3);

// ---- Warnings of one collision ------------------------------------------------------------------

/// What collision_warnings() needs besides the bodies: yield strengths where known.
struct CollisionLimitInputs {
  std::optional<double> yield_strength1_pa;  ///< body 1; empty: no yield check for it
  std::optional<double> yield_strength2_pa;  ///< body 2
};

/// Warnings (empty when none applies) for a collision of bodies a and b at impact_speed_m_s:
///  - the speed above kQuasiStaticMaxSpeedOverSoundSpeed x the smaller bar sound speed;
///  - the pair's A above kViscoelasticMaxDampingOverDuration x the force-end duration
///    (`force_end`: the SI collision with EndCriterion::force; skipped if it did not end);
///  - the speed above the first-yield speed of the weaker body (the smaller yield strength;
///    p0 is the same on both surfaces).
/// Throws InputError for invalid bodies or yield strengths.
std::vector<std::string> collision_warnings(const Body& a, const Body& b, double impact_speed_m_s,
                                            const PhysicalCollision& force_end,
                                            const CollisionLimitInputs& inputs = {});

}  // namespace grainscale
