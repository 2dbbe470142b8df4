#include "grainscale/limits.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require_positive_finite(const char* field, double value, const char* unit) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw InputError(std::string(field) + " = " + format_number(value) + unit +
                     " is out of range: must be a finite number > 0");
  }
}

void require_non_negative_finite(const char* field, double value, const char* unit) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw InputError(std::string(field) + " = " + format_number(value) + unit +
                     " is out of range: must be a finite number >= 0");
  }
}

void require_finite(const char* field, double value, const char* unit) {
  if (!std::isfinite(value)) {
    throw InputError(std::string(field) + " = " + format_number(value) + unit +
                     " is out of range: must be a finite number");
  }
}

void require_pair_constants(double e, double r, double m) {
  require_positive_finite("effective_modulus", e, " Pa");
  require_positive_finite("effective_radius", r, " m");
  require_positive_finite("effective_mass", m, " kg");
}

// Three significant digits for messages.
std::string brief(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

// ---- Plasticity -----------------------------------------------------------------------------------

double hertz_max_overlap_m(double e, double r, double m, double v) {
  require_pair_constants(e, r, m);
  require_positive_finite("impact_speed", v, " m/s");
  // (1/2) m v^2 = (8/15) E* sqrt(R*) delta^(5/2)  (Johnson 1985 §11.1).
  return std::pow(15.0 * m / (16.0 * e * std::sqrt(r)), 0.4) * std::pow(v, 0.8);
}

double hertz_peak_force_n(double e, double r, double m, double v) {
  const double delta = hertz_max_overlap_m(e, r, m, v);
  return 4.0 / 3.0 * e * std::sqrt(r) * delta * std::sqrt(delta);  // Johnson 1985 Eq. 4.22-4.23
}

double hertz_max_pressure_pa(double e, double r, double m, double v) {
  const double delta = hertz_max_overlap_m(e, r, m, v);
  // p0 = 3F/(2 pi a^2) with a^2 = R* delta and F = (4/3) E* sqrt(R*) delta^(3/2), which is
  // (2 E*/pi) sqrt(delta/R*)  (Johnson 1985 Eq. 4.23-4.24).
  return 2.0 * e / kPi * std::sqrt(delta / r);
}

double yield_onset_speed_m_s(double e, double r, double m, double yield_strength_pa, double pressure_ratio) {
  require_pair_constants(e, r, m);
  require_positive_finite("yield_strength", yield_strength_pa, " Pa");
  if (!(std::isfinite(pressure_ratio) && pressure_ratio >= 1.0 && pressure_ratio <= 3.0)) {
    throw InputError("pressure_ratio = " + format_number(pressure_ratio) + " is out of range: must lie in [1, 3]");
  }
  // Invert p0(v): delta_y = R* (pi p_y / (2 E*))^2, then (1/2) m* v_y^2 = (8/15) E* sqrt(R*) delta_y^(5/2).
  const double p_y = pressure_ratio * yield_strength_pa;
  const double x = kPi * p_y / (2.0 * e);
  return std::sqrt(16.0 * e * r * r * r / (15.0 * m)) * x * x * std::sqrt(x);
}

// ---- Adhesion -------------------------------------------------------------------------------------

double work_of_adhesion_same_material_j_m2(double gamma) {
  require_positive_finite("surface_energy", gamma, " J/m^2");
  return 2.0 * gamma;
}

double work_of_adhesion_geometric_mean_j_m2(double gamma1, double gamma2) {
  require_positive_finite("surface_energy1", gamma1, " J/m^2");
  require_positive_finite("surface_energy2", gamma2, " J/m^2");
  return 2.0 * std::sqrt(gamma1 * gamma2);
}

double jkr_pull_off_force_n(double w, double r) {
  require_positive_finite("work_of_adhesion", w, " J/m^2");
  require_positive_finite("effective_radius", r, " m");
  return 1.5 * kPi * w * r;  // Johnson, Kendall & Roberts 1971
}

double jkr_sticking_speed_m_s(double w, double e, double r, double m) {
  require_positive_finite("work_of_adhesion", w, " J/m^2");
  require_pair_constants(e, r, m);
  // Along the JKR curve F(a) = 4 E* a^3/(3 R*) - sqrt(8 pi w E* a^3),
  // delta(a) = a^2/R* - sqrt(2 pi w a / E*), the work of the tensile force from first contact
  // (delta = 0, a0^3 = 2 pi w R*^2 / E*) to separation (d delta/da = 0, as^3 = pi w R*^2/(8 E*))
  // is U = G(a0) - G(as) with the antiderivative G of -F delta'(a) below; U = 0.9355 F_c delta_c.
  const auto G = [&](double a) {
    return -8.0 * e * std::pow(a, 5) / (15.0 * r * r) +
           4.0 / (3.0 * r) * std::sqrt(2.0 * kPi * w * e) * std::pow(a, 3.5) - kPi * w * a * a;
  };
  const double a0 = std::cbrt(2.0 * kPi * w * r * r / e);
  const double as = std::cbrt(kPi * w * r * r / (8.0 * e));
  const double work_j = G(a0) - G(as);
  return std::sqrt(2.0 * work_j / m);  // (1/2) m* v_s^2 = U (Thornton & Ning 1998)
}

double bond_number(double cohesive_force_n, double particle_weight_n) {
  require_non_negative_finite("cohesive_force", cohesive_force_n, " N");
  require_positive_finite("particle_weight", particle_weight_n, " N");
  return cohesive_force_n / particle_weight_n;
}

// ---- Fluids ---------------------------------------------------------------------------------------

namespace {
void require_fluid(double rho_f, double mu) {
  require_non_negative_finite("fluid_density", rho_f, " kg/m^3");
  require_positive_finite("fluid_viscosity", mu, " Pa s");
}
}  // namespace

double stokes_terminal_speed_m_s(double rho_p, double rho_f, double mu, double radius, double g) {
  require_positive_finite("particle_density", rho_p, " kg/m^3");
  require_fluid(rho_f, mu);
  require_positive_finite("particle_radius", radius, " m");
  require_positive_finite("gravity", g, " m/s^2");
  return 2.0 * (rho_p - rho_f) * g * radius * radius / (9.0 * mu);  // Stokes 1851
}

double particle_reynolds_number(double rho_f, double speed, double diameter, double mu) {
  require_fluid(rho_f, mu);
  require_finite("speed", speed, " m/s");
  require_positive_finite("particle_diameter", diameter, " m");
  return rho_f * std::abs(speed) * diameter / mu;
}

double schiller_naumann_drag_factor(double reynolds) {
  require_non_negative_finite("reynolds", reynolds, "");
  return 1.0 + 0.15 * std::pow(reynolds, 0.687);  // Schiller & Naumann 1933
}

double stokes_drag_relative_error(double reynolds) { return 1.0 - 1.0 / schiller_naumann_drag_factor(reynolds); }

TerminalSettling settling_terminal_speed_with_correction(double rho_p, double rho_f, double mu, double radius,
                                                         double g) {
  TerminalSettling t;
  t.stokes_speed_m_s = stokes_terminal_speed_m_s(rho_p, rho_f, mu, radius, g);
  if (rho_p == rho_f) {
    throw InputError("particle_density = fluid_density = " + format_number(rho_p) +
                     " kg/m^3: a neutrally buoyant particle has no terminal speed");
  }
  // Force balance |v| f(Re(|v|)) = |v_Stokes| with Re = c |v|: h(u) = u + 0.15 c^0.687 u^1.687 - |v_St|.
  const double c = 2.0 * radius * rho_f / mu;
  const double target = std::abs(t.stokes_speed_m_s);
  const double k = 0.15 * std::pow(c, 0.687);
  double u = target;  // h(target) >= 0 and h is convex and increasing: Newton decreases monotonically
  for (t.iterations = 1; t.iterations <= 100; ++t.iterations) {
    const double h = u + k * std::pow(u, 1.687) - target;
    const double dh = 1.0 + 1.687 * k * std::pow(u, 0.687);
    const double next = u - h / dh;
    const bool converged = !(next < u) || u - next <= 1e-15 * u;
    u = std::max(next, 0.0);
    if (converged) break;
  }
  t.speed_m_s = std::copysign(u, t.stokes_speed_m_s);
  t.reynolds = c * u;
  t.drag_factor = schiller_naumann_drag_factor(t.reynolds);
  t.within_correlation_range = t.reynolds < kSchillerNaumannMaxReynolds;
  return t;
}

double collision_stokes_number(double rho_p, double speed, double diameter, double mu) {
  require_positive_finite("particle_density", rho_p, " kg/m^3");
  require_finite("impact_speed", speed, " m/s");
  require_positive_finite("particle_diameter", diameter, " m");
  require_positive_finite("fluid_viscosity", mu, " Pa s");
  return rho_p * std::abs(speed) * diameter / (9.0 * mu);  // Gondret et al. 2002
}

// ---- Centrifuges ----------------------------------------------------------------------------------

double centrifuge_angular_speed_rad_s(double n, double g, double r) {
  require_positive_finite("gravity_factor", n, "");
  require_positive_finite("gravity", g, " m/s^2");
  require_positive_finite("arm_radius", r, " m");
  return std::sqrt(n * g / r);  // Omega^2 r = n G
}

double coriolis_ratio(double omega, double speed, double n, double g) {
  require_positive_finite("angular_speed", omega, " rad/s");
  require_finite("lab_speed", speed, " m/s");
  require_positive_finite("gravity_factor", n, "");
  require_positive_finite("gravity", g, " m/s^2");
  return 2.0 * omega * std::abs(speed) / (n * g);  // Taylor 1995 §2
}

double gravity_variation_over_height(double h, double r) {
  require_positive_finite("model_height", h, " m");
  require_positive_finite("arm_radius", r, " m");
  return h / r;
}

// ---- Friction and elasticity ----------------------------------------------------------------------

double tangential_normal_stiffness_ratio(double nu) {
  if (!(std::isfinite(nu) && nu > -1.0 && nu < 0.5)) {
    throw InputError("poisson_ratio = " + format_number(nu) + " is out of range: must lie in (-1, 0.5)");
  }
  return 2.0 * (1.0 - nu) / (2.0 - nu);  // Mindlin 1949; Johnson 1985 §7.2
}

double bar_sound_speed_m_s(double youngs_modulus_pa, double density_kg_m3) {
  require_positive_finite("youngs_modulus", youngs_modulus_pa, " Pa");
  require_positive_finite("density", density_kg_m3, " kg/m^3");
  return std::sqrt(youngs_modulus_pa / density_kg_m3);
}

// ---- Warnings -------------------------------------------------------------------------------------

namespace {

std::optional<std::string> sound_speed_warning(const Body& a, const Body& b, double speed) {
  const double c = std::min(bar_sound_speed_m_s(a.material.youngs_modulus_pa, a.material.density_kg_m3),
                            bar_sound_speed_m_s(b.material.youngs_modulus_pa, b.material.density_kg_m3));
  if (speed <= kQuasiStaticMaxSpeedOverSoundSpeed * c) return std::nullopt;
  return "impact speed " + brief(speed) + " m/s is " + brief(speed / c) +
         " of the sound speed sqrt(Y/rho) = " + brief(c) + " m/s (above " + brief(kQuasiStaticMaxSpeedOverSoundSpeed) +
         "): outside the quasi-static Hertz model (docs/limits.md)";
}

std::optional<std::string> damping_warning(const ContactPair& pair, const PhysicalCollision& force_end) {
  if (!pair.damping_s || !force_end.result.ended) return std::nullopt;
  const double damping_s = *pair.damping_s;
  if (damping_s <= kViscoelasticMaxDampingOverDuration * force_end.duration_s) return std::nullopt;
  return "damping A = " + brief(damping_s) + " s is above " + brief(kViscoelasticMaxDampingOverDuration) +
         " x the collision duration " + brief(force_end.duration_s) +
         " s (force end): outside the viscoelastic model (docs/limits.md)";
}

std::optional<std::string> yield_warning(const ContactPair& pair, double speed, const CollisionLimitInputs& in) {
  std::optional<double> weakest;
  for (const auto& [field, y] :
       {std::pair{"yield_strength1", in.yield_strength1_pa}, std::pair{"yield_strength2", in.yield_strength2_pa}}) {
    if (!y) continue;
    require_positive_finite(field, *y, " Pa");
    weakest = weakest ? std::min(*weakest, *y) : *y;
  }
  if (!weakest) return std::nullopt;
  const double v_y =
      yield_onset_speed_m_s(pair.effective_modulus_pa, pair.effective_radius_m, pair.effective_mass_kg, *weakest);
  if (speed <= v_y) return std::nullopt;
  const double p0 =
      hertz_max_pressure_pa(pair.effective_modulus_pa, pair.effective_radius_m, pair.effective_mass_kg, speed);
  return "impact speed " + brief(speed) + " m/s is above the first-yield speed " + brief(v_y) +
         " m/s (yield strength " + brief(*weakest) + " Pa; Hertz pressure p0 = " + brief(p0) + " Pa > " +
         brief(kVonMisesFirstYieldPressureRatio) +
         " Y): the contact deforms plastically, outside the elastic "
         "Hertz model (docs/limits.md)";
}

}  // namespace

std::vector<std::string> collision_warnings(const Body& a, const Body& b, double impact_speed_m_s,
                                            const PhysicalCollision& force_end, const CollisionLimitInputs& inputs) {
  require_positive_finite("impact_speed", impact_speed_m_s, " m/s");
  const ContactPair pair = make_contact(a, b);
  std::vector<std::string> out;
  for (auto w : {sound_speed_warning(a, b, impact_speed_m_s), damping_warning(pair, force_end),
                 yield_warning(pair, impact_speed_m_s, inputs)}) {
    if (w) out.push_back(std::move(*w));
  }
  return out;
}

}  // namespace grainscale
