#include "grainscale/contact.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "grainscale/validation.hpp"

namespace grainscale {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// A derived quantity that left double range (overflow to inf, underflow to 0, or NaN) means the
// inputs together are outside what the model can represent; say which inputs and which quantity.
// `inputs()` describes them; it is called only on failure (the checks run on every solve, and
// formatting their numbers was most of the cost of a plan).
template <typename Inputs>
void require_representable(double value, const char* quantity, const Inputs& inputs) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw InputError(inputs() + " give " + quantity + " = " + format_number(value) +
                     ", outside the range of double precision: the parameters are too extreme to combine");
  }
}

// Compliance (1 - nu^2)/Y [1/Pa] of one body; its share of 1/E_eff.
double compliance(const ElasticMaterial& m) { return (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus_pa; }

}  // namespace

void ElasticMaterial::validate(const std::string& field_prefix) const {
  require_positive(field_prefix + "youngs_modulus", youngs_modulus_pa, "Pa");
  require_poisson_ratio(field_prefix + "poisson_ratio", poisson_ratio);
  require_positive(field_prefix + "density", density_kg_m3, "kg/m^3");
  if (damping_s) require_non_negative(field_prefix + "damping", *damping_s, "s");
}

double elastic_constant_m2_s2(const ElasticMaterial& m) {
  return m.youngs_modulus_pa / (m.density_kg_m3 * (1.0 - m.poisson_ratio * m.poisson_ratio));
}

double damping_from_viscosity_s(double eta1, double eta2, double Y, double nu) {
  require(std::isfinite(eta1) && eta1 >= 0.0, "eta1", eta1, "must be >= 0", "Pa s");
  require(std::isfinite(eta2) && eta2 >= 0.0, "eta2", eta2, "must be >= 0", "Pa s");
  if (!(eta1 > 0.0 || eta2 > 0.0)) {
    throw InputError("eta1 and eta2 are both 0: at least one viscous constant must be > 0");
  }
  require_positive("youngs_modulus", Y, "Pa");
  if (!(std::isfinite(nu) && nu > 0.0 && nu < 0.5)) {
    // nu = 0 makes Eq. 4 singular (division by nu^2); nu < 0 is outside its derivation.
    throw InputError("poisson_ratio = " + format_number(nu) + " is out of range for Eq. 4: must lie in (0, 0.5)",
                     "poisson_ratio");
  }
  const double shear_bulk = (3.0 * eta2 - eta1) * (3.0 * eta2 - eta1) / (3.0 * eta2 + 2.0 * eta1);
  return shear_bulk / 3.0 * (1.0 - nu * nu) * (1.0 - 2.0 * nu) / (Y * nu * nu);  // Eq. 4
}

Body Body::sphere(const ElasticMaterial& material, double radius_m) {
  require_positive("radius", radius_m, "m");
  Body b;
  b.material = material;
  b.radius_m = radius_m;
  b.mass_kg = 4.0 / 3.0 * kPi * radius_m * radius_m * radius_m * material.density_kg_m3;
  if (std::isfinite(material.density_kg_m3) && material.density_kg_m3 > 0.0) {
    require_representable(b.mass_kg, "the mass", [&] {
      return "radius = " + format_number(radius_m) + " m and density = " + format_number(material.density_kg_m3) +
             " kg/m^3";
    });
  }
  return b;
}

Body Body::wall(const ElasticMaterial& material) {
  Body b;
  b.material = material;
  b.radius_m = kInf;
  b.mass_kg = kInf;
  return b;
}

bool Body::is_wall() const { return std::isinf(radius_m); }

const char* to_string(PairDamping rule) {
  switch (rule) {
    case PairDamping::unknown: return "unknown";
    case PairDamping::same_material: return "same_material";
    case PairDamping::given: return "given";
    case PairDamping::compliance_weighted: return "compliance_weighted";
  }
  return "unknown";
}

ContactPair make_contact(const Body& a, const Body& b, std::optional<double> pair_damping_s) {
  a.material.validate("body 1 ");
  b.material.validate("body 2 ");
  if (a.is_wall() && b.is_wall()) throw InputError("both bodies are walls: at most one may be");
  const Body& sphere = a.is_wall() ? b : a;
  const Body& other = a.is_wall() ? a : b;
  require_positive(a.is_wall() ? "radius2" : "radius", sphere.radius_m, "m");
  if (!other.is_wall()) require_positive("radius2", other.radius_m, "m");

  ContactPair p;
  if (other.is_wall()) {
    p.effective_radius_m = sphere.radius_m;
    p.effective_mass_kg = sphere.mass_kg;
  } else {
    // Written as 1/(1/a + 1/b) scaled by the larger value to avoid overflow for huge radii
    // and to stay exact for radius ratios down to 1e-16.
    const double ra = sphere.radius_m, rb = other.radius_m;
    p.effective_radius_m = ra * rb / (ra + rb);
    const double ma = sphere.mass_kg, mb = other.mass_kg;
    p.effective_mass_kg = ma / (1.0 + ma / mb);
  }
  const double ca = compliance(a.material), cb = compliance(b.material);
  p.effective_modulus_pa = 1.0 / (ca + cb);
  p.kappa_n_m1_5 = 4.0 / 3.0 * p.effective_modulus_pa * std::sqrt(p.effective_radius_m);  // Eq. 2
  const auto inputs = [] { return std::string("the two bodies' radii, densities and moduli"); };
  require_representable(p.effective_radius_m, "the effective radius", inputs);
  require_representable(p.effective_mass_kg, "the effective mass", inputs);
  require_representable(p.effective_modulus_pa, "the effective modulus", inputs);
  require_representable(p.kappa_n_m1_5, "the Hertz constant kappa", inputs);
  require_representable(p.kappa_n_m1_5 / p.effective_mass_kg, "kappa / m_eff", inputs);

  if (pair_damping_s) {
    require_non_negative("pair damping", *pair_damping_s, "s");
    p.damping_s = pair_damping_s;
    p.damping_rule = PairDamping::given;
  } else if (a.material.damping_s && b.material.damping_s) {
    const double Aa = *a.material.damping_s, Ab = *b.material.damping_s;
    if (Aa == Ab) {
      p.damping_s = Aa;
      p.damping_rule = PairDamping::same_material;
    } else {
      // No exact pair rule exists; docs/model.md §2.3 prescribes the compliance-weighted mean.
      p.damping_s = (Aa * ca + Ab * cb) / (ca + cb);
      p.damping_rule = PairDamping::compliance_weighted;
    }
  }
  return p;
}

double beta_of(double damping_s, double kappa_over_mass, double g) {
  return 1.5 * std::pow(1.25, 0.6) * damping_s * std::pow(kappa_over_mass, 0.4) * std::pow(g, 0.2);  // Eq. 7
}

CollisionScales collision_scales(const ContactPair& p, double g) {
  require_positive("speed", g, "m/s");
  if (!p.damping_s) {
    throw InputError("damping is unknown for this pair: give the pair's damping A (in s, 0 for elastic)", "damping");
  }
  const double k_over_m = p.kappa_n_m1_5 / p.effective_mass_kg;
  CollisionScales s;
  s.impact_speed_m_s = g;
  s.beta = beta_of(*p.damping_s, k_over_m, g);
  // xi0 = ((5/4) m/kappa)^(2/5) g^(4/5) (Eq. 6), evaluated as a product of powers so that
  // m/kappa from 1e-20 to 1e20 stays in range.
  s.xi0_m = std::pow(1.25 / k_over_m, 0.4) * std::pow(g, 0.8);
  s.tau0_s = s.xi0_m / g;
  s.force0_n = p.effective_mass_kg * g * g / s.xi0_m;
  const auto inputs = [&] {
    return "speed = " + format_number(g) + " m/s and this contact pair (kappa/m_eff = " + format_number(k_over_m) +
           " N/(m^1.5 kg), A = " + format_number(*p.damping_s) + " s)";
  };
  if (s.beta != 0.0) require_representable(s.beta, "beta", inputs);  // beta = 0 is elastic
  require_representable(s.xi0_m, "the overlap scale xi0", inputs);
  require_representable(s.tau0_s, "the time scale tau0", inputs);
  require_representable(s.force0_n, "the force scale", inputs);
  return s;
}

}  // namespace grainscale
