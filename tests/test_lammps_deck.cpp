// The deck contains the LAMMPS lines of exactly the listed effects (acceptance 4 of issue 8), and
// the scaling and binning bookkeeping. No LAMMPS run here.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>

#include "grainscale/density_profile.hpp"
#include "grainscale/error.hpp"
#include "grainscale/lammps.hpp"

using namespace grainscale;

namespace {

GranularSystem incline(EffectSet effects) {
  GranularSystem s;
  s.effects = std::move(effects);
  s.material = {8e9 * 0.91, 0.3, 2000, 2e-5, 0.1, 0.05, 0.01};
  s.gravity_m_s2 = {9.81 * std::sin(0.2618), -9.81 * std::cos(0.2618)};
  s.length_m = 2.0;
  s.height_m = 2.0;
  s.base = BaseKind::rough;
  s.base_radius_m = 0.05;
  s.fill_count = 40;
  s.mean_radius_m = 0.05;
  s.radius_spread = 0.1;
  return s;
}

RunOptions short_run() {
  RunOptions o;
  o.duration_s = 0.1;
  o.steady_from_s = 0.05;
  o.block_s = 0.01;
  o.sample_s = 0.001;
  return o;
}

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// The lines (or keywords) each effect adds.
struct EffectMarker {
  Effect effect;
  std::string marker;
};
const EffectMarker kMarkers[] = {
    {Effect::gravity, "fix gravity"},
    {Effect::viscoelastic, "damping viscoelastic"},
    {Effect::coulomb_friction, "tangential mindlin"},
    {Effect::rolling_friction, "rolling sds"},
    {Effect::cohesion_jkr, " jkr "},
};

}  // namespace

TEST_CASE("each effect's LAMMPS lines appear only when the effect is listed", "[lammps][deck]") {
  const Effect optional[] = {Effect::gravity, Effect::viscoelastic, Effect::coulomb_friction,
                             Effect::rolling_friction, Effect::cohesion_jkr};
  // Every subset of the optional effects, on top of the required hertz.
  for (unsigned mask = 0; mask < 32; ++mask) {
    EffectSet effects{Effect::hertz};
    for (unsigned k = 0; k < 5; ++k) {
      if (mask & (1u << k)) effects.insert(optional[k]);
    }
    for (BaseKind base : {BaseKind::rough, BaseKind::flat_wall}) {
      GranularSystem s = incline(effects);
      s.base = base;
      const std::string deck = make_deck(s, short_run()).input;
      for (const EffectMarker& m : kMarkers) {
        INFO("effects mask " << mask << ", marker '" << m.marker << "'");
        CHECK(contains(deck, m.marker) == (effects.count(m.effect) != 0));
      }
      // Without friction the tangential model is LAMMPS' mandatory no-friction form.
      if (!effects.count(Effect::coulomb_friction)) {
        CHECK(contains(deck, "tangential linear_nohistory 0.0 0.0"));
      }
      CHECK(contains(deck, "pair_coeff 1 1 hertz/material") == (effects.count(Effect::cohesion_jkr) == 0));
      CHECK(contains(deck, "fix wall") == (base == BaseKind::flat_wall));
    }
  }
}

TEST_CASE("the end criterion maps to limit_damping", "[lammps][deck]") {
  RunOptions o = short_run();
  o.criterion = EndCriterion::force;
  const GranularSystem s = incline({Effect::hertz, Effect::viscoelastic});
  CHECK(contains(make_deck(s, o).input, " limit_damping"));
  o.criterion = EndCriterion::overlap;
  CHECK(!contains(make_deck(s, o).input, "limit_damping"));
}

TEST_CASE("hertz is required and unsupported effects are input errors", "[lammps][deck]") {
  CHECK_THROWS_AS(make_deck(incline({Effect::gravity}), short_run()), InputError);
  CHECK_THROWS_AS(lammps_effect_from_string("stokes_drag", "/effects/0"), InputError);
  CHECK_THROWS_WITH(lammps_effect_from_string("gravty", "/effects/1"), Catch::Contains("/effects/1"));
}

TEST_CASE("viscoelastic eta_n0 = 2 A E_eff / m_eff and the wall modulus compensation", "[lammps][deck]") {
  GranularSystem s = incline({Effect::hertz, Effect::viscoelastic});
  s.radius_spread = 0.0;  // one class: the reference mass is the true mass
  s.base = BaseKind::flat_wall;
  const LammpsDeck d = make_deck(s, short_run());
  REQUIRE(d.classes.size() == 1);
  const double Y = s.material.youngs_modulus_pa, nu = s.material.poisson_ratio;
  const double E_eff = Y / (2 * (1 - nu * nu));
  const double m = 4.0 / 3.0 * 3.14159265358979323846 * std::pow(0.05, 3) * 2000;
  CHECK(d.classes[0].reference_mass_kg == Approx(m).epsilon(1e-14));
  std::ostringstream pair, wall;
  pair.precision(17);
  wall.precision(17);
  pair << "pair_coeff 1 1 hertz/material " << Y << ' ' << 2 * 2e-5 * E_eff / (m / 2) << ' ' << nu;
  wall << "wall/gran granular hertz/material " << Y / (1 + nu) << ' ' << 2 * 2e-5 * E_eff / m << ' ' << nu;
  CHECK(contains(d.input, pair.str()));
  CHECK(contains(d.input, wall.str()));
  CHECK(d.max_binning_shift == 0.0);
}

TEST_CASE("binning into size classes shifts the restitution by a small, reported amount", "[lammps][deck]") {
  GranularSystem s = incline({Effect::hertz, Effect::viscoelastic});
  RunOptions o = short_run();
  double previous = 1.0;
  for (int classes : {1, 2, 4, 8}) {
    o.size_classes = classes;
    const LammpsDeck d = make_deck(s, o);
    CHECK(static_cast<int>(d.classes.size()) == classes);
    int counted = 0;
    for (const auto& c : d.classes) counted += c.count;
    CHECK(counted == s.fill_count);
    WARN(classes << " size classes: max restitution shift " << d.max_binning_shift);
    CHECK(d.max_binning_shift < previous);
    previous = d.max_binning_shift;
  }
  CHECK(previous < 1e-2);
}

TEST_CASE("correct scaling keeps the collision timescale ratio; naive does not", "[lammps][deck]") {
  const GranularSystem s = incline({Effect::hertz, Effect::viscoelastic, Effect::gravity});
  const RunOptions o = short_run();
  const LammpsDeck d0 = make_deck(s, o);
  for (double alpha : {1.0 / 16, 16.0}) {
    const LammpsDeck dc = make_deck(scale_system(s, alpha, Scaling::correct), scaled_run_options(o, alpha));
    CHECK(dc.timestep_s == Approx(d0.timestep_s * std::sqrt(alpha)).epsilon(1e-9));
    CHECK(dc.steps == d0.steps);
    CHECK(dc.block_steps == d0.block_steps);
    const LammpsDeck dn = make_deck(scale_system(s, alpha, Scaling::naive), scaled_run_options(o, alpha));
    // Naive: tau0 ~ R g^(-1/5) scales by alpha^0.9 (and beta by alpha^-0.9), not by alpha^0.5.
    const double ratio = dn.shortest_collision_s / d0.shortest_collision_s;
    CHECK(std::fabs(std::log(ratio / std::sqrt(alpha))) > 0.3 * std::fabs(std::log(std::sqrt(alpha))));
  }
}

TEST_CASE("profile comparison: identical profiles agree, shifted ones do not", "[lammps][profile]") {
  DensityProfile a;
  for (int k = 0; k < 10; ++k) {
    a.height_m.push_back(0.1 * k + 0.05);
    a.packing_fraction.push_back(0.5);
    a.error.push_back(0.01);
  }
  DensityProfile b = a;
  CHECK(compare_profiles(a, b).agree);
  for (double& v : b.packing_fraction) v += 0.1;
  const ProfileComparison c = compare_profiles(a, b);
  CHECK(!c.agree);
  CHECK(c.rms_difference == Approx(0.1));
  CHECK(c.rms_error == Approx(0.01 * std::sqrt(2.0)));
  CHECK(c.chi2_per_bin == Approx(50.0));
}
