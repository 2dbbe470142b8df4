// Contact mechanics: expected values from the closed forms of docs/model.md §2 (Pöschel et al. 2001,
// Eqs. 2, 6, 7), re-derived here independently of src/contact.cpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"

using namespace grainscale;
using Catch::Matchers::Contains;

namespace {
const double kPi = std::acos(-1.0);
ElasticMaterial steel() { return {2.06e11, 0.29, 7700.0, 2e-5}; }  // the paper's steel
ElasticMaterial plexiglass() { return {3.2e9, 0.35, 1200.0, 1e-5}; }
}  // namespace

TEST_CASE("same material: kappa is the paper's 2Y/(3(1-nu^2)) sqrt(R_eff) (Eq. 2)") {
  const auto a = Body::sphere(steel(), 0.1), b = Body::sphere(steel(), 0.1);
  const ContactPair p = make_contact(a, b);
  CHECK(p.effective_radius_m == Approx(0.05).epsilon(1e-15));
  const double m = 4.0 / 3.0 * kPi * 0.001 * 7700.0;
  CHECK(p.effective_mass_kg == Approx(m / 2).epsilon(1e-14));
  const double kappa = 2.0 * 2.06e11 / (3.0 * (1 - 0.29 * 0.29)) * std::sqrt(0.05);
  CHECK(p.kappa_n_m1_5 == Approx(kappa).epsilon(1e-14));
  CHECK(p.damping_s.value() == 2e-5);
  CHECK(p.damping_rule == PairDamping::same_material);
}

TEST_CASE("a wall has R_eff = R and m_eff = m") {
  const auto s = Body::sphere(steel(), 0.02);
  const ContactPair p = make_contact(s, Body::wall(plexiglass()));
  CHECK(p.effective_radius_m == 0.02);
  CHECK(p.effective_mass_kg == Approx(4.0 / 3.0 * kPi * 8e-6 * 7700.0).epsilon(1e-14));
  const double e_eff = 1.0 / ((1 - 0.29 * 0.29) / 2.06e11 + (1 - 0.35 * 0.35) / 3.2e9);
  CHECK(p.effective_modulus_pa == Approx(e_eff).epsilon(1e-14));
  // Order of the bodies does not matter.
  const ContactPair q = make_contact(Body::wall(plexiglass()), s);
  CHECK(q.effective_radius_m == p.effective_radius_m);
  CHECK(q.kappa_n_m1_5 == Approx(p.kappa_n_m1_5).epsilon(1e-15));
  CHECK_THROWS_AS(make_contact(Body::wall(steel()), Body::wall(steel())), InputError);
}

TEST_CASE("dissimilar damping: compliance-weighted mean, flagged as an approximation") {
  const ContactPair p = make_contact(Body::sphere(steel(), 0.01), Body::sphere(plexiglass(), 0.01));
  const double cs = (1 - 0.29 * 0.29) / 2.06e11, cp = (1 - 0.35 * 0.35) / 3.2e9;
  CHECK(p.damping_s.value() == Approx((2e-5 * cs + 1e-5 * cp) / (cs + cp)).epsilon(1e-14));
  CHECK(p.damping_rule == PairDamping::compliance_weighted);
  const ContactPair g = make_contact(Body::sphere(steel(), 0.01), Body::sphere(plexiglass(), 0.01), 3e-6);
  CHECK(g.damping_s.value() == 3e-6);
  CHECK(g.damping_rule == PairDamping::given);
  ElasticMaterial unknown = plexiglass();
  unknown.damping_s.reset();
  CHECK_FALSE(make_contact(Body::sphere(steel(), 0.01), Body::sphere(unknown, 0.01)).damping_s);
}

TEST_CASE("dimensionless scales satisfy their defining relations (Eqs. 6-7)") {
  const ContactPair p = make_contact(Body::sphere(steel(), 0.1), Body::sphere(steel(), 0.1));
  for (double g : {1e-6, 0.3, 1.0, 50.0}) {
    const CollisionScales s = collision_scales(p, g);
    const double k_m = p.kappa_n_m1_5 / p.effective_mass_kg;
    // xi0 is where elastic deceleration balances (5/4) g^2: (kappa/m) xi0^(5/2) = (5/4) g^2.
    CHECK(k_m * std::pow(s.xi0_m, 2.5) == Approx(1.25 * g * g).epsilon(1e-13));
    CHECK(s.tau0_s == Approx(s.xi0_m / g).epsilon(1e-15));
    // beta is (5/4) * (3/2) A / tau0, from substituting x = xi/xi0, s = t/tau0 into Eq. 5.
    CHECK(s.beta == Approx(1.875 * 2e-5 / s.tau0_s).epsilon(1e-13));
  }
}

TEST_CASE("naive scaling multiplies beta by alpha^(-9/10) (docs/model.md §2.8)") {
  // Same material, all radii times alpha, impact speeds times sqrt(alpha).
  const double R = 0.05, g = 0.8;
  const auto beta_at = [&](double alpha) {
    const ContactPair p = make_contact(Body::sphere(steel(), alpha * R), Body::sphere(steel(), alpha * R));
    return collision_scales(p, std::sqrt(alpha) * g).beta;
  };
  for (double alpha : {1.0 / 16, 0.1, 16.0, 49.0}) {
    CHECK(beta_at(alpha) / beta_at(1.0) == Approx(std::pow(alpha, -0.9)).epsilon(1e-12));
  }
}

TEST_CASE("elastic constant K = Y/(rho (1-nu^2))") {
  // The paper's numbers: steel K = 2.92e7 m^2/s^2, plexiglass 0.304e7.
  CHECK(elastic_constant_m2_s2(steel()) == Approx(2.06e11 / (7700 * (1 - 0.0841))).epsilon(1e-15));
  CHECK(elastic_constant_m2_s2(steel()) == Approx(2.92e7).epsilon(2e-3));
  CHECK(elastic_constant_m2_s2(plexiglass()) == Approx(0.304e7).epsilon(1e-3));
}

TEST_CASE("A from the viscous constants (Brilliantov et al. 1996, Eq. 4, docs/model.md §2.3)") {
  // eta1 = 0, eta2 = 1 Pa s, Y = 1 Pa, nu = 0.25: (1/3)(9/3)(0.9375)(0.5)/0.0625 = 7.5.
  CHECK(damping_from_viscosity_s(0.0, 1.0, 1.0, 0.25) == Approx(7.5).epsilon(1e-15));
  // 3 eta2 = eta1 cancels the dissipation.
  CHECK(damping_from_viscosity_s(3.0, 1.0, 1e9, 0.3) == 0.0);
  CHECK_THROWS_WITH(damping_from_viscosity_s(-1.0, 1.0, 1e9, 0.3), Contains("eta1"));
  CHECK_THROWS_WITH(damping_from_viscosity_s(1.0, 1.0, 1e9, 0.0), Contains("poisson_ratio"));
}

TEST_CASE("invalid bodies are rejected with the field, the value and the range") {
  ElasticMaterial m = steel();
  m.poisson_ratio = 0.5;
  CHECK_THROWS_WITH(m.validate(), Contains("poisson_ratio = 0.5") && Contains("(-1, 0.5)"));
  m = steel();
  m.density_kg_m3 = -3;
  CHECK_THROWS_WITH(m.validate(), Contains("density = -3"));
  m = steel();
  m.damping_s = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(m.validate(), Contains("damping = nan"));
  CHECK_THROWS_WITH(Body::sphere(steel(), 0.0), Contains("radius = 0"));
  CHECK_THROWS_AS(Body::sphere(steel(), std::numeric_limits<double>::infinity()), InputError);
}

// Found by fuzzing (tests/fuzz/fuzz_collision.cpp; docs/ROBUSTNESS.md): inputs that are each
// valid but together leave double range gave inf/NaN scales instead of an error.
TEST_CASE("inputs whose derived scales leave double range are InputErrors naming them") {
  ElasticMaterial dense = steel();
  dense.density_kg_m3 = 1e300;
  CHECK_THROWS_WITH(Body::sphere(dense, 1e10), Contains("radius = 1e+10 m") && Contains("mass = inf"));
  // The fuzzer's case: rho 2.5e307, radii 1e-41 and 1e36, speed 1.16e308.
  ElasticMaterial m{2e4, 0.38, 2.5218417744605279e307, 4e-135};
  CHECK_THROWS_AS(collision_scales(make_contact(Body::sphere(m, 1e-41), Body::sphere(m, 1e36)), 1.1632977336969804e308),
                  InputError);
  const ContactPair pair = make_contact(Body::sphere(steel(), 0.1), Body::sphere(steel(), 0.1));
  CHECK_THROWS_WITH(collision_scales(pair, 1e300), Contains("speed = 1e+300 m/s") && Contains("force scale"));
  ElasticMaterial soft = steel();
  soft.youngs_modulus_pa = std::numeric_limits<double>::denorm_min();
  CHECK_THROWS_WITH(make_contact(Body::sphere(soft, 0.1), Body::sphere(soft, 0.1)), Contains("effective modulus"));
  // The design range (radii 1 um to 10 m, speeds 1e-6 to 1e3 m/s) is untouched.
  CHECK(std::isfinite(collision_scales(make_contact(Body::sphere(steel(), 1e-6), Body::wall(steel())), 1e3).beta));
}
