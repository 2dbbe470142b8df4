// Limits of the physics (docs/limits.md): each formula against a value computed here by hand or
// from an independent form of the same result (a published constant, the collision solver).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"
#include "grainscale/limits.hpp"

using namespace grainscale;
using Catch::Matchers::Contains;

namespace {
const double kPi = std::acos(-1.0);
ElasticMaterial steel(double damping_s = 2e-5) { return {2.06e11, 0.29, 7700.0, damping_s}; }  // the paper's steel

// The paper's steel pair, R = 10 cm: E* = 2.06e11 / (2 (1 - 0.29^2)) = 2.06e11 / 1.8318 = 1.12458e11 Pa,
// R* = 0.05 m, m* = (1/2)(4/3) pi 0.1^3 7700 = 16.1268 kg.
ContactPair paper_steel_pair() { return make_contact(Body::sphere(steel(), 0.1), Body::sphere(steel(), 0.1)); }

PhysicalCollision force_end(const Body& a, const Body& b, double speed) {
  CollisionSolver solver;
  return collide(make_contact(a, b), speed, EndCriterion::force, solver);
}
}  // namespace

TEST_CASE("Hertz impact: overlap, peak force and p0 of the paper's steel at 2 m/s by hand") {
  const ContactPair p = paper_steel_pair();
  const double E = p.effective_modulus_pa, R = p.effective_radius_m, m = p.effective_mass_kg;
  // delta = (15 m v^2 / (16 E sqrt(R)))^(2/5) = (15 * 16.1268 * 4 / (16 * 1.12458e11 * 0.223607))^(2/5)
  //       = (967.61 / 4.02345e11)^(2/5) = (2.40493e-9)^(0.4) = 3.56815e-4 m.
  CHECK(hertz_max_overlap_m(E, R, m, 2.0) == Approx(3.56815e-4).epsilon(1e-5));
  // F = (4/3) E sqrt(R) delta^(3/2) = (4/3) * 1.12458e11 * 0.223607 * 6.74002e-6 = 2.25984e5 N.
  CHECK(hertz_peak_force_n(E, R, m, 2.0) == Approx(2.25984e5).epsilon(1e-5));
  // a^2 = R delta = 1.78408e-5 m^2; p0 = 3 F / (2 pi a^2) = 6.77951e5 / 1.12096e-4 = 6.04791e9 Pa.
  CHECK(hertz_max_pressure_pa(E, R, m, 2.0) == Approx(6.04791e9).epsilon(1e-5));
}

TEST_CASE("the elastic collision solver's peak force is the Hertz F_max") {
  // beta = 0: the dimensionless peak force is 5/4 at x = 1 (energy (1/2) x^(5/2) = 1/2), so the
  // solver and the closed form agree to the solver's tolerance (rel_tol 1e-11; 1e-8 is generous).
  for (double radius : {0.01, 0.1}) {
    for (double speed : {0.01, 2.0, 30.0}) {
      const Body s = Body::sphere(steel(0.0), radius);
      const ContactPair p = make_contact(s, s);
      const PhysicalCollision c = force_end(s, s, speed);
      REQUIRE(c.result.ended);
      CHECK(c.peak_force_n ==
            Approx(hertz_peak_force_n(p.effective_modulus_pa, p.effective_radius_m, p.effective_mass_kg, speed))
                .epsilon(1e-8));
      CHECK(c.max_overlap_m ==
            Approx(hertz_max_overlap_m(p.effective_modulus_pa, p.effective_radius_m, p.effective_mass_kg, speed))
                .epsilon(1e-8));
    }
  }
}

TEST_CASE("first-yield speed: p0(v_y) = 1.60 Y, and the closed forms for equal spheres and a wall") {
  const ContactPair p = paper_steel_pair();
  const double E = p.effective_modulus_pa, R = p.effective_radius_m, m = p.effective_mass_kg;
  const double v_y = yield_onset_speed_m_s(E, R, m, 1e9);
  CHECK(hertz_max_pressure_pa(E, R, m, v_y) == Approx(1.60e9).epsilon(1e-12));
  // Equal spheres (R* = R/2, m* = (2/3) pi R^3 rho): v_y^2 = pi^4 p_y^5 / (160 rho E*^4), no R.
  // Y = 1e9: p_y = 1.6e9, v_y = (pi^2 / sqrt(160)) sqrt(1.6e9^5 / (7700 * 1.12458e11^4))
  //        = 0.780261 * sqrt(1.04858e46 / 1.23154e48) = 0.780261 * 0.0922733 = 0.0719973 m/s.
  CHECK(v_y == Approx(0.0719973).epsilon(1e-5));
  // Sphere on a wall (R* = R, m* = (4/3) pi R^3 rho): v_y^2 = pi^4 p_y^5 / (40 rho E*^4), i.e.
  // Johnson 1985 §11.4: rho V_y^2 / Y = 26 (Y / E*)^4 (pi^4 1.6^5 / 40 = 25.5, his "26": 2%).
  const Body ball = Body::sphere(steel(), 0.02);
  const ContactPair w = make_contact(ball, Body::wall(steel()));
  const double Y = 1e9;
  const double v_wall = yield_onset_speed_m_s(w.effective_modulus_pa, w.effective_radius_m, w.effective_mass_kg, Y);
  CHECK(v_wall ==
        Approx(std::sqrt(std::pow(kPi, 4) * std::pow(1.6 * Y, 5) / (40 * 7700 * std::pow(w.effective_modulus_pa, 4))))
            .epsilon(1e-12));
  CHECK(7700 * v_wall * v_wall / Y == Approx(26.0 * std::pow(Y / w.effective_modulus_pa, 4)).epsilon(0.02));
  // v_y scales as Y^(5/2).
  CHECK(yield_onset_speed_m_s(E, R, m, 4e9) / v_y == Approx(32.0).epsilon(1e-12));
}

TEST_CASE("the paper's steel at 2 m/s: first yield unless Y > 3.78 GPa (2.0 GPa at the fully plastic 3 Y)") {
  // p0 at 2 m/s is 6.048 GPa (above), so von Mises first yield (p0 = 1.60 Y) needs Y > 3.78 GPa.
  // The "about 2 GPa" is p0 / 3 = 2.02 GPa: the fully plastic limit (mean pressure ~ 3 Y,
  // pressure_ratio = 3), not first yield; this module uses first yield (docs/limits.md).
  const ContactPair p = paper_steel_pair();
  const double E = p.effective_modulus_pa, R = p.effective_radius_m, m = p.effective_mass_kg;
  CHECK(yield_onset_speed_m_s(E, R, m, 3.779946e9) == Approx(2.0).epsilon(1e-5));
  CHECK(yield_onset_speed_m_s(E, R, m, 2.015971e9, 3.0) == Approx(2.0).epsilon(1e-5));
  CHECK(yield_onset_speed_m_s(E, R, m, 3e9) < 2.0);  // 1.12 m/s
  CHECK(yield_onset_speed_m_s(E, R, m, 5e9) > 2.0);  // 4.02 m/s
}

TEST_CASE("JKR pull-off force and work of adhesion") {
  // w = 2 gamma = 0.1 J/m^2; F_c = (3/2) pi w R* = 1.5 * 3.14159 * 0.1 * 5e-6 = 2.35619e-6 N.
  CHECK(work_of_adhesion_same_material_j_m2(0.05) == 0.1);
  CHECK(jkr_pull_off_force_n(0.1, 5e-6) == Approx(2.35619e-6).epsilon(1e-5));
  // 2 sqrt(0.04 * 0.09) = 2 * 0.06 = 0.12; equal gammas give the same-material value.
  CHECK(work_of_adhesion_geometric_mean_j_m2(0.04, 0.09) == Approx(0.12).epsilon(1e-15));
  CHECK(work_of_adhesion_geometric_mean_j_m2(0.05, 0.05) == Approx(0.1).epsilon(1e-15));
}

TEST_CASE("JKR sticking speed reproduces Thornton & Ning's 1.84 for a sphere on a wall") {
  // w = 0.1 J/m^2, E* = 1e9 Pa, R* = 1e-5 m, rho = 1000 kg/m^3, m* = (4/3) pi R^3 rho = 4.18879e-12 kg:
  // 1.84 (w^5 / (rho^3 E*^2 R*^5))^(1/6) = 1.84 (1e-5 / (1e9 * 1e18 * 1e-25))^(1/6) = 1.84 * 10^(-7/6)
  //   = 1.84 * 0.0681292 = 0.125358 m/s. Their constant has 3 digits: tolerance 3e-3.
  const double w = 0.1, E = 1e9, R = 1e-5, m = 4.0 / 3.0 * kPi * R * R * R * 1000.0;
  const double v_s = jkr_sticking_speed_m_s(w, E, R, m);
  CHECK(v_s == Approx(0.125358).epsilon(3e-3));
  // The energy it stands for, 0.9355 F_c delta_c: F_c = 4.71239e-6 N,
  // delta_c = (3/4)(pi^2 w^2 R / E^2)^(1/3) = 0.75 * (9.8696e-25)^(1/3) = 7.46715e-9 m.
  CHECK(0.5 * m * v_s * v_s == Approx(0.93550 * 4.71239e-6 * 7.46715e-9).epsilon(1e-4));
  // Bond number: pull-off over weight; a 10 um sphere of 1000 kg/m^3 weighs 4.10920e-11 N.
  CHECK(bond_number(jkr_pull_off_force_n(w, R), m * 9.81) == Approx(4.71239e-6 / 4.10920e-11).epsilon(1e-5));
}

TEST_CASE("Stokes settling, Reynolds number and the Schiller-Naumann correction") {
  // Glass bead R = 50 um in water: 2 * 1500 * 9.81 * 2.5e-9 / (9 * 1e-3) = 7.3575e-5 / 9e-3 = 8.175e-3 m/s.
  CHECK(stokes_terminal_speed_m_s(2500, 1000, 1e-3, 50e-6, 9.81) == Approx(8.175e-3).epsilon(1e-13));
  CHECK(stokes_terminal_speed_m_s(500, 1000, 1e-3, 50e-6, 9.81) == Approx(-2.725e-3).epsilon(1e-13));  // rises
  // Re = 1000 * 8.175e-3 * 1e-4 / 1e-3 = 0.8175.
  CHECK(particle_reynolds_number(1000, 8.175e-3, 1e-4, 1e-3) == Approx(0.8175).epsilon(1e-13));
  // f(1) = 1.15; f(100) = 1 + 0.15 * 10^(2 * 0.687) = 1 + 0.15 * 23.6592 = 4.54888.
  CHECK(schiller_naumann_drag_factor(1.0) == Approx(1.15).epsilon(1e-15));
  CHECK(schiller_naumann_drag_factor(100.0) == Approx(4.54888).epsilon(1e-5));
  CHECK(schiller_naumann_drag_factor(0.0) == 1.0);
  // At Re = 1 Stokes' law is low by 1 - 1/1.15 = 0.130435.
  CHECK(stokes_drag_relative_error(1.0) == Approx(0.130435).epsilon(1e-5));
}

TEST_CASE("corrected terminal speed solves the force balance v f(Re(v)) = v_Stokes") {
  // Build a case whose answer is known: a 1 mm glass bead in water (R = 5e-4 m) settling at
  // exactly v = 0.1 m/s has Re = 1000 * 0.1 * 1e-3 / 1e-3 = 100 and f = 4.54888, so its Stokes speed
  // must be 0.454888 m/s: choose g to give that, g = 0.454888 * 9 * 1e-3 / (2 * 1500 * 2.5e-7).
  const double v_st = 0.1 * schiller_naumann_drag_factor(100.0);
  const double g = v_st * 9 * 1e-3 / (2 * 1500 * 2.5e-7);
  const TerminalSettling t = settling_terminal_speed_with_correction(2500, 1000, 1e-3, 5e-4, g);
  CHECK(t.stokes_speed_m_s == Approx(v_st).epsilon(1e-13));
  CHECK(t.speed_m_s == Approx(0.1).epsilon(1e-12));
  CHECK(t.reynolds == Approx(100.0).epsilon(1e-12));
  CHECK(t.drag_factor == Approx(4.54888).epsilon(1e-5));
  CHECK(t.within_correlation_range);
  CHECK(t.iterations < 20);
  // Rising particles keep their sign; far outside the correlation's range it says so.
  CHECK(settling_terminal_speed_with_correction(500, 1000, 1e-3, 5e-4, g).speed_m_s < 0.0);
  CHECK_FALSE(settling_terminal_speed_with_correction(7800, 1.2, 1.8e-5, 0.05, 9.81).within_correlation_range);
  CHECK_THROWS_WITH(settling_terminal_speed_with_correction(1000, 1000, 1e-3, 5e-4, 9.81),
                    Contains("neutrally buoyant"));
}

TEST_CASE("collision Stokes number and its rebound threshold") {
  // Steel d = 3 mm at 0.1 m/s in water: 7800 * 0.1 * 0.003 / (9 * 1e-3) = 2.34 / 9e-3 = 260.
  CHECK(collision_stokes_number(7800, 0.1, 0.003, 1e-3) == Approx(260.0).epsilon(1e-13));
  CHECK(collision_stokes_number(7800, 0.1, 0.003, 1e-3) > kCollisionStokesReboundThreshold);
  // In glycerol (mu = 1.4 Pa s) the same sphere has St = 0.186: no rebound.
  CHECK(collision_stokes_number(7800, 0.1, 0.003, 1.4) < kCollisionStokesReboundThreshold);
}

TEST_CASE("centrifuge: angular speed, Coriolis ratio, gravity variation") {
  // 50 g at r = 2 m: Omega = sqrt(50 * 9.81 / 2) = sqrt(245.25) = 15.6605 rad/s.
  const double omega = centrifuge_angular_speed_rad_s(50, 9.81, 2.0);
  CHECK(omega == Approx(15.6605).epsilon(1e-5));
  // A grain at 0.1 m/s: 2 * 15.6605 * 0.1 / 490.5 = 6.38551e-3 (the same as 2 v / (Omega r)).
  CHECK(coriolis_ratio(omega, 0.1, 50, 9.81) == Approx(6.38551e-3).epsilon(1e-5));
  CHECK(coriolis_ratio(omega, 0.1, 50, 9.81) == Approx(2 * 0.1 / (omega * 2.0)).epsilon(1e-14));
  // A 0.3 m model on a 2 m arm: 0.15 (below the 0.2 threshold).
  CHECK(gravity_variation_over_height(0.3, 2.0) == Approx(0.15).epsilon(1e-15));
  CHECK(gravity_variation_over_height(0.3, 2.0) < kCentrifugeMaxHeightOverRadius);
}

TEST_CASE("Mindlin stiffness ratio and the bar sound speed") {
  // From the moduli (Johnson 1985 §7.2): k_t / k_n = 8 G* a / (2 E* a) with, for equal materials,
  // G* = G / (2 (2 - nu)), E* = Y / (2 (1 - nu^2)), G = Y / (2 (1 + nu)). nu = 0.3:
  // G* = Y / (4 * 1.3 * 1.7) = Y / 8.84, E* = Y / 1.82, ratio = 4 * 1.82 / 8.84 = 0.823529 = 2 * 0.7 / 1.7.
  const double Y = 1.0, nu = 0.3;
  const double G = Y / (2 * (1 + nu)), G_star = G / (2 * (2 - nu)), E_star = Y / (2 * (1 - nu * nu));
  CHECK(tangential_normal_stiffness_ratio(nu) == Approx(4 * G_star / E_star).epsilon(1e-14));
  CHECK(tangential_normal_stiffness_ratio(nu) == Approx(0.823529).epsilon(1e-6));
  CHECK(tangential_normal_stiffness_ratio(0.0) == 1.0);
  // Steel: sqrt(2.06e11 / 7700) = sqrt(2.67532e7) = 5172.35 m/s.
  CHECK(bar_sound_speed_m_s(2.06e11, 7700) == Approx(5172.35).epsilon(1e-6));
}

TEST_CASE("out-of-range arguments are InputErrors naming the argument, the value and the range") {
  CHECK_THROWS_WITH(hertz_max_pressure_pa(-1, 0.05, 16, 2), Contains("effective_modulus = -1 Pa") && Contains("> 0"));
  CHECK_THROWS_WITH(hertz_max_pressure_pa(1e11, 0.05, 16, 0), Contains("impact_speed = 0 m/s"));
  CHECK_THROWS_WITH(yield_onset_speed_m_s(1e11, 0.05, 16, 1e9, 0.5),
                    Contains("pressure_ratio = 0.5") && Contains("[1, 3]"));
  CHECK_THROWS_WITH(yield_onset_speed_m_s(1e11, 0.05, 16, std::nan("")), Contains("yield_strength = nan"));
  CHECK_THROWS_WITH(jkr_pull_off_force_n(0, 1e-5), Contains("work_of_adhesion = 0"));
  CHECK_THROWS_WITH(stokes_terminal_speed_m_s(2500, 1000, 0, 1e-4, 9.81), Contains("fluid_viscosity = 0 Pa s"));
  CHECK_THROWS_WITH(schiller_naumann_drag_factor(-1), Contains("reynolds = -1"));
  CHECK_THROWS_WITH(centrifuge_angular_speed_rad_s(50, 9.81, -2), Contains("arm_radius = -2 m"));
  CHECK_THROWS_WITH(tangential_normal_stiffness_ratio(0.5), Contains("poisson_ratio = 0.5") && Contains("(-1, 0.5)"));
  CHECK_THROWS_WITH(bar_sound_speed_m_s(2e11, std::numeric_limits<double>::infinity()), Contains("density = inf"));
}

TEST_CASE("collision warnings: the issue's examples") {
  SECTION("a 500 m/s steel impact (R = 1 cm) is past the quasi-static limit") {
    // 500 / 5172 = 0.097 > 0.01. Elastic, so no damping warning.
    const Body s = Body::sphere(steel(0.0), 0.01);
    const auto w = collision_warnings(s, s, 500.0, force_end(s, s, 500.0));
    REQUIRE(w.size() == 1);
    CHECK_THAT(w[0], Contains("sound speed") && Contains("5.17e+03 m/s") && Contains("quasi-static"));
  }
  SECTION("a 1 cm sphere with A = 1e-3 s: A is not small against the collision duration") {
    const Body s = Body::sphere(steel(1e-3), 0.01);
    const PhysicalCollision c = force_end(s, s, 1.0);
    REQUIRE(c.result.ended);
    REQUIRE(1e-3 > kViscoelasticMaxDampingOverDuration * c.duration_s);
    const auto w = collision_warnings(s, s, 1.0, c);
    REQUIRE(w.size() == 1);
    CHECK_THAT(w[0], Contains("damping A = 0.001 s") && Contains("collision duration"));
  }
  SECTION("the paper's steel at 2 m/s: past first yield with Y = 1 GPa and 3 GPa, not with 5 GPa") {
    const Body s = Body::sphere(steel(), 0.1);
    const PhysicalCollision c = force_end(s, s, 2.0);
    CHECK(collision_warnings(s, s, 2.0, c).empty());  // no yield strength: nothing to check
    const auto w = collision_warnings(s, s, 2.0, c, {1e9, std::nullopt});
    REQUIRE(w.size() == 1);
    CHECK_THAT(w[0], Contains("first-yield speed 0.072 m/s") && Contains("p0 = 6.05e+09 Pa"));
    // 3 GPa still yields (v_y = 1.12 m/s; the threshold is 3.78 GPa, see above); the weaker body counts.
    CHECK(collision_warnings(s, s, 2.0, c, {5e9, 3e9}).size() == 1);
    CHECK(collision_warnings(s, s, 2.0, c, {5e9, 5e9}).empty());
    CHECK_THROWS_WITH(collision_warnings(s, s, 2.0, c, {-1.0, std::nullopt}), Contains("yield_strength1 = -1 Pa"));
  }
}
