// The LAMMPS layer: head-on collisions run through the exported deck in `lmp` must give
// grainscale's CollisionSolver restitution (acceptance 1 of issue 8).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <sstream>

#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"
#include "grainscale/lammps.hpp"
#include "lammps_collision_support.hpp"

using namespace grainscale;

namespace {

GranularMaterial steel() { return {2.06e11, 0.29, 7700, 2e-5, 0, 0, 0}; }
// The paper's flow material: Y/(1-nu^2) = 8 GPa with nu = 0.3, rho = 2 g/cm^3, A = 2e-5 s.
GranularMaterial paper_grain() { return {8e9 * (1 - 0.09), 0.3, 2000, 2e-5, 0, 0, 0}; }
// A soft, strongly damped polymer (beta ~ 1): tests the large-damping end.
GranularMaterial soft_polymer() { return {5e7, 0.45, 1100, 1e-3, 0, 0, 0}; }

double solver_restitution(const GranularMaterial& m, double radius_m, double speed, EndCriterion c, bool wall,
                          double youngs_wall_factor = 1.0, double damping_factor = 1.0) {
  ElasticMaterial e{m.youngs_modulus_pa, m.poisson_ratio, m.density_kg_m3, m.damping_s};
  ElasticMaterial ew = e;
  ew.youngs_modulus_pa *= youngs_wall_factor;
  const Body a = Body::sphere(e, radius_m);
  const Body b = wall ? Body::wall(ew) : Body::sphere(e, radius_m);
  CollisionSolver solver;
  return collide(make_contact(a, b, m.damping_s * damping_factor), speed, c, solver).result.restitution;
}

}  // namespace

// LAMMPS integrates with velocity Verlet, whose error for the velocity-dependent damping force is
// first order in dt (measured: 10x smaller dt, 10x smaller error; ~1e-4 at 2000 steps per
// collision for beta ~ 1). With 50000 steps per collision the largest difference is ~4e-6.
TEST_CASE("LAMMPS head-on collisions reproduce the CollisionSolver restitution to 1e-5",
          "[lammps][label:lammps][label:slow]") {
  REQUIRE(!find_executable("lmp").empty());
  struct Case {
    const char* name;
    GranularMaterial material;
    double radius_m, speed_m_s;
  };
  const Case cases[] = {
      {"steel_1cm_1ms", steel(), 0.01, 1.0},
      {"steel_10cm_0.1ms", steel(), 0.1, 0.1},
      {"grain_5cm_2ms", paper_grain(), 0.05, 2.0},
      {"polymer_2cm_3ms", soft_polymer(), 0.02, 3.0},
  };
  constexpr double kStepsPerCollision = 50000;
  for (const Case& c : cases) {
    for (EndCriterion crit : {EndCriterion::overlap, EndCriterion::force}) {
      for (bool wall : {false, true}) {
        const std::string name = std::string(c.name) + "_" + to_string(crit) + (wall ? "_wall" : "_pair");
        const auto lmp =
            test::lammps_collision(c.material, c.radius_m, c.speed_m_s, crit, wall, kStepsPerCollision, name);
        const double expected = solver_restitution(c.material, c.radius_m, c.speed_m_s, crit, wall);
        INFO(name << ": LAMMPS " << lmp.restitution << ", solver " << expected << ", dt = " << lmp.timestep_s
                  << " s (collision " << lmp.collision_s << " s)");
        WARN(name << ": |delta eps| = " << std::fabs(lmp.restitution - expected) << " dt = " << lmp.timestep_s << " s");
        CHECK(std::fabs(lmp.restitution - expected) < 1e-5);
      }
    }
  }
}

// Debian's LAMMPS 20220106 gives a sphere on a fix wall/gran hertz/material wall the effective
// modulus E/(2(1-nu)) instead of E/(2(1-nu^2)); the exporter passes E/(1+nu) to compensate where
// wall_modulus_rule() says the version needs it. The version is read from `lmp -h`; if this test
// fails, the installed LAMMPS behaves otherwise than its version's rule (docs/simulate.md).
TEST_CASE("installed LAMMPS: its version's wall rule compensates the defect it measurably has",
          "[lammps][label:lammps]") {
  REQUIRE(!find_executable("lmp").empty());
  const LammpsVersion local = detect_lammps_version(find_executable("lmp"));
  INFO("local LAMMPS: " << local.text << " (release " << local.release << ")");
  CHECK(local.release == 20210929);  // Debian 12's lammps 20220106 = stable 29 Sep 2021 (Update 2)
  REQUIRE(wall_modulus_rule(local).compensate);
  const GranularMaterial m = steel();  // R = 1 cm, 1 m/s, A = 2e-5 s (the measurement of issue 8)
  const double nu = m.poisson_ratio;
  std::ostringstream compensated, raw;
  compensated.precision(17);
  raw.precision(17);
  compensated << "hertz/material " << m.youngs_modulus_pa / (1 + nu) << ' ';
  raw << "hertz/material " << m.youngs_modulus_pa << ' ';
  const std::string wall_line = "wall/gran granular ";
  const auto uncompensated = test::lammps_collision(m, 0.01, 1.0, EndCriterion::overlap, true, 20000, "wall_defect",
                                                    wall_line + compensated.str(), wall_line + raw.str());
  const double correct = solver_restitution(m, 0.01, 1.0, EndCriterion::overlap, true);
  // The defect E_eff = E/(2(1-nu)) is a wall of modulus Y (1+nu)/(1-nu) in the correct law; the
  // deck's eta_n0 still carries the correct E_eff, so the realised A is A E_correct/E_defect = A/(1+nu).
  const double defect =
      solver_restitution(m, 0.01, 1.0, EndCriterion::overlap, true, (1 + nu) / (1 - nu), 1 / (1 + nu));
  INFO("uncompensated LAMMPS " << uncompensated.restitution << ", defect law " << defect << ", correct " << correct);
  CHECK(correct == Approx(0.2097).margin(1e-4));
  CHECK(defect == Approx(0.2648).margin(1e-4));
  // 2e-5: twice the dt error of this step size (measured 1e-5 at 20000 steps per collision).
  CHECK(std::fabs(uncompensated.restitution - defect) < 2e-5);
  CHECK(std::fabs(uncompensated.restitution - correct) > 0.05);
}

// Issue 16 item 2: spheres released from rest in a fluid reach the Stokes terminal speed
// v_t = 2 (rho_p - rho_f) g R^2 / (9 mu) in LAMMPS (fix viscous + the reduced gravity of fix gravity).
//
// Tolerance from the timestep. With a = dt/tau (tau = m/gamma = 2 rho_p R^2 / (9 mu)) LAMMPS'
// velocity Verlet evaluates F = m g' - gamma v at the half-step velocity u_k = v(k + 1/2), so
// u_{k+1} = u_k + dt (g' - u_k/tau): explicit Euler, whose fixed point is exactly v_t = g' tau
// (no steady-state error; stable for a < 2). From rest, u_0 = dt g'/2, and the full-step velocity
// after N steps is v_N - v_t = -v_t (1 - a/2)^2 (1 - a)^(N-1) <= v_t exp(-N a) (1 + a^2 / (4 (1 - a))):
// the exact run's exp(-t/tau) approach to v_t times a factor 1 + O(a^2). The test runs t = 25 tau of
// the slowest-relaxing sphere (exp(-25) = 1.4e-11) and allows that bound plus 4 eps / a for
// round-off (each step's rounding, eps = 2^-52 relative, is contracted by 1 - a per step, so it
// accumulates to about eps / a). It also checks the deficit against the discrete prediction itself.
// Two spheres of radii 1 and 2 mm, far apart, in two size classes: each its own gamma = 6 pi mu R.
// Measured 2026-12-18: deficits 1.391e-11 (R = 2 mm, prediction 1.389e-11) and 3.6e-13 (R = 1 mm,
// t = 100 tau: round-off only), 2.6 s for both runs.
TEST_CASE("LAMMPS: spheres in a fluid reach the Stokes terminal speed", "[lammps][fluid]") {
  REQUIRE(!find_executable("lmp").empty());
  for (bool buoyancy : {true, false}) {
    GranularSystem s;
    s.label = buoyancy ? "settling_buoyant" : "settling_drag_only";
    s.effects = {Effect::gravity, Effect::hertz, Effect::stokes_drag};
    if (buoyancy) s.effects.insert(Effect::buoyancy);
    s.material = {6.3e10, 0.23, 2500, 0, 0, 0, 0};  // glass
    s.fluid = {0.1, 1260};                          // a glycerol-water mixture: mu = 0.1 Pa s
    s.gravity_m_s2 = {0.0, -9.81};
    s.periodic_x = false;
    s.base = BaseKind::none;  // nothing below: free settling
    const double r1 = 1e-3, r2 = 2e-3;
    s.spheres = {PlacedSphere{0.0, 0.0, r1, 0, 0}, PlacedSphere{0.2, 0.0, r2, 0, 0}};  // 100 R2 apart
    s.length_m = 0.2;
    s.height_m = 0.01;
    const double rho_f = buoyancy ? 1260.0 : 0.0, mu = 0.1, g = 9.81;
    const double tau2 = 2 * 2500 * r2 * r2 / (9 * mu);  // 0.0444 s
    RunOptions o;
    o.size_classes = 2;  // classes [1, 1.5] and [1.5, 2] mm: one sphere each
    o.steps_per_collision = 5;
    o.reference_impact_speed_m_s = 0.1;
    o.duration_s = 25 * tau2;
    o.steady_from_s = 0.0;
    o.block_s = o.sample_s = o.duration_s;
    o.profile_bin_m = r2;
    o.profile_top_m = 0.01;
    const LammpsDeck deck = make_deck(s, o);
    REQUIRE(deck.classes.size() == 2);
    const std::string dir = test::fresh_directory(s.label);
    write_deck(deck, dir);
    run_lammps(dir, deck, LammpsRunner{});
    const auto atoms = read_final_dump(dir + "/" + kDeckFinalDump);
    REQUIRE(atoms.size() == 2);
    const double t = deck.steps * deck.timestep_s;
    for (std::size_t i = 0; i < 2; ++i) {
      const double R = s.spheres[i].radius_m;
      const double v_t = 2 * (2500 - rho_f) * g * R * R / (9 * mu);  // Stokes, by hand
      const double tau = 2 * 2500 * R * R / (9 * mu);
      const double a = deck.timestep_s / tau;
      const double roundoff = 4 * std::numeric_limits<double>::epsilon() / a;
      const double bound = std::exp(-t / tau) * (1 + a * a / (4 * (1 - a))) + roundoff;
      const double predicted = (1 - a / 2) * (1 - a / 2) * std::pow(1 - a, static_cast<double>(deck.steps - 1));
      const double got = -atoms[i].vy_m_s;
      INFO(s.label << " R = " << R << ": v_t = " << v_t << " m/s, LAMMPS " << got << ", dt/tau = " << a
                   << ", t/tau = " << t / tau << ", relative deficit " << (v_t - got) / v_t << ", bound " << bound);
      WARN(s.label << " R = " << R << " m: |v - v_t|/v_t = " << std::fabs(got - v_t) / v_t << " (bound " << bound
                   << ", dt/tau = " << a << ", t/tau = " << t / tau << ")");
      CHECK(atoms[i].mass_kg == Approx(4.0 / 3.0 * 3.14159265358979323846 * R * R * R * 2500).epsilon(1e-14));
      CHECK(std::fabs(got - v_t) <= bound * v_t);
      CHECK(std::fabs((v_t - got) / v_t - predicted) <= roundoff);
      CHECK(std::fabs(atoms[i].vx_m_s) <= 1e-12 * v_t);
    }
    std::system(("rm -rf '" + dir + "'").c_str());
  }
}
