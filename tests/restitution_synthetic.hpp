// Test helper: synthetic restitution measurements made by the CVODE collision solver (an
// independent path from the master curve the fit uses), with reproducible Gaussian noise.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "grainscale/calibration.hpp"
#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"

namespace grainscale::test {

/// The paper's steel (Pöschel et al. 2001: Y = 2.06e11 Pa, nu = 0.29, rho = 7700 kg/m^3).
inline ElasticMaterial paper_steel() {
  ElasticMaterial m;
  m.youngs_modulus_pa = 2.06e11;
  m.poisson_ratio = 0.29;
  m.density_kg_m3 = 7700.0;
  return m;
}

/// n speeds spaced evenly in log between lo and hi (m/s).
inline std::vector<double> log_speeds(double lo, double hi, int n) {
  std::vector<double> g;
  for (int i = 0; i < n; ++i) g.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
  return g;
}

/// eps(beta(A, g)) from CollisionSolver at its default tolerance (restitution within 1e-9).
inline std::vector<double> solver_restitution(const Body& a, const Body& b, double damping_s,
                                              const std::vector<double>& speeds, EndCriterion criterion) {
  const ContactPair pair = make_contact(a, b, damping_s);
  CollisionSolver solver;
  std::vector<double> eps;
  for (double g : speeds) eps.push_back(solver.solve(collision_scales(pair, g).beta, criterion).restitution);
  return eps;
}

/// Standard normal deviates from mt19937_64 by Box-Muller: the same numbers with every standard
/// library (std::normal_distribution's algorithm is unspecified).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    auto uniform = [&] { return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1p-53; };  // (0, 1)
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::mt19937_64 rng_;
};

inline std::vector<RestitutionMeasurement> measurements(const std::vector<double>& speeds,
                                                        const std::vector<double>& eps, double noise_sigma,
                                                        std::uint64_t seed, bool with_uncertainty) {
  Gaussian normal(seed);
  std::vector<RestitutionMeasurement> out;
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    RestitutionMeasurement m;
    m.impact_speed_m_s = speeds[i];
    m.restitution = noise_sigma > 0.0 ? eps[i] + noise_sigma * normal() : eps[i];
    if (with_uncertainty) m.uncertainty = noise_sigma;
    m.label = "point " + std::to_string(i + 1);
    out.push_back(m);
  }
  return out;
}

/// The CSV text of `data` (17 significant digits).
inline std::string restitution_csv(const std::vector<RestitutionMeasurement>& data) {
  std::ostringstream s;
  s.precision(17);
  const bool with_uncertainty = !data.empty() && data.front().uncertainty;
  s << "impact_speed_m_s,restitution" << (with_uncertainty ? ",uncertainty" : "") << "\n";
  for (const auto& m : data) {
    s << m.impact_speed_m_s << ',' << m.restitution;
    if (with_uncertainty) s << ',' << *m.uncertainty;
    s << '\n';
  }
  return s.str();
}

}  // namespace grainscale::test
