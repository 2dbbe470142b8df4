// The LAMMPS layer: head-on collisions run through the exported deck in `lmp` must give
// grainscale's CollisionSolver restitution (acceptance 1 of issue 8).
#include <catch2/catch.hpp>

#include <cmath>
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
        const auto lmp = test::lammps_collision(c.material, c.radius_m, c.speed_m_s, crit, wall,
                                                kStepsPerCollision, name);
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
// modulus E/(2(1-nu)) instead of E/(2(1-nu^2)); the exporter passes E/(1+nu) to compensate
// (kCompensateWallModulus). If this test fails, the installed LAMMPS behaves otherwise and the
// compensation in src/lammps.cpp must follow it.
TEST_CASE("installed LAMMPS still has the wall modulus defect the exporter compensates", "[lammps][label:lammps]") {
  REQUIRE(!find_executable("lmp").empty());
  REQUIRE(kCompensateWallModulus);
  const GranularMaterial m = steel();  // R = 1 cm, 1 m/s, A = 2e-5 s (the measurement of issue 8)
  const double nu = m.poisson_ratio;
  std::ostringstream compensated, raw;
  compensated.precision(17);
  raw.precision(17);
  compensated << "hertz/material " << m.youngs_modulus_pa / (1 + nu) << ' ';
  raw << "hertz/material " << m.youngs_modulus_pa << ' ';
  const std::string wall_line = "wall/gran granular ";
  const auto uncompensated = test::lammps_collision(m, 0.01, 1.0, EndCriterion::overlap, true, 20000,
                                                    "wall_defect", wall_line + compensated.str(), wall_line + raw.str());
  const double correct = solver_restitution(m, 0.01, 1.0, EndCriterion::overlap, true);
  // The defect E_eff = E/(2(1-nu)) is a wall of modulus Y (1+nu)/(1-nu) in the correct law; the
  // deck's eta_n0 still carries the correct E_eff, so the realised A is A E_correct/E_defect = A/(1+nu).
  const double defect =
      solver_restitution(m, 0.01, 1.0, EndCriterion::overlap, true, (1 + nu) / (1 - nu), 1 / (1 + nu));
  INFO("uncompensated LAMMPS " << uncompensated.restitution << ", defect law " << defect << ", correct "
                               << correct);
  CHECK(correct == Approx(0.2097).margin(1e-4));
  CHECK(defect == Approx(0.2648).margin(1e-4));
  // 2e-5: twice the dt error of this step size (measured 1e-5 at 20000 steps per collision).
  CHECK(std::fabs(uncompensated.restitution - defect) < 2e-5);
  CHECK(std::fabs(uncompensated.restitution - correct) > 0.05);
}
