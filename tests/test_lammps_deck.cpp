// The deck contains the LAMMPS lines of exactly the listed effects (acceptance 4 of issue 8), and
// the scaling and binning bookkeeping. No LAMMPS run here.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>

#include "grainscale/density_profile.hpp"
#include "grainscale/error.hpp"
#include "grainscale/lammps.hpp"
#include "grainscale/resolver.hpp"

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
  s.fluid = {1e-3, 1000};  // water; used only with stokes_drag / buoyancy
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
    {Effect::stokes_drag, " viscous "},
};

// The magnitude written to `fix gravity` (0 when there is none).
double deck_gravity(const std::string& deck) {
  const std::string key = "fix gravity flow gravity ";
  const auto at = deck.find(key);
  return at == std::string::npos ? 0.0 : std::stod(deck.substr(at + key.size()));
}

}  // namespace

TEST_CASE("each effect's LAMMPS lines appear only when the effect is listed", "[lammps][deck]") {
  const Effect optional[] = {Effect::gravity,          Effect::viscoelastic, Effect::coulomb_friction,
                             Effect::rolling_friction, Effect::cohesion_jkr, Effect::stokes_drag,
                             Effect::buoyancy};
  // Every subset of the 7 optional effects, on top of the required hertz: all 8 effects.
  for (unsigned mask = 0; mask < 128; ++mask) {
    EffectSet effects{Effect::hertz};
    for (unsigned k = 0; k < 7; ++k) {
      if (mask & (1u << k)) effects.insert(optional[k]);
    }
    for (BaseKind base : {BaseKind::rough, BaseKind::flat_wall}) {
      GranularSystem s = incline(effects);
      s.base = base;
      INFO("effects mask " << mask);
      if (effects.count(Effect::buoyancy) && !effects.count(Effect::gravity)) {
        // Buoyancy is the reduced gravity: without gravity it is an input error, not a silent no-op.
        CHECK_THROWS_WITH(make_deck(s, short_run()), Catch::Contains("\"buoyancy\" needs \"gravity\""));
        continue;
      }
      const std::string deck = make_deck(s, short_run()).input;
      for (const EffectMarker& m : kMarkers) {
        INFO("marker '" << m.marker << "'");
        CHECK(contains(deck, m.marker) == (effects.count(m.effect) != 0));
      }
      // gravity: g = 9.81; with buoyancy (1 - rho_f/rho_p) g = (1 - 1000/2000) 9.81 (the formula).
      const double g = effects.count(Effect::gravity) ? (effects.count(Effect::buoyancy) ? 0.5 * 9.81 : 9.81) : 0.0;
      CHECK(deck_gravity(deck) == Approx(g).epsilon(1e-14));
      CHECK(contains(deck, "# buoyancy") == (effects.count(Effect::buoyancy) != 0));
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
  CHECK(lammps_effect_from_string("stokes_drag", "/effects/0") == Effect::stokes_drag);
  CHECK(lammps_effect_from_string("buoyancy", "/effects/0") == Effect::buoyancy);
  CHECK_THROWS_WITH(lammps_effect_from_string("gravty", "/effects/1"),
                    Catch::Contains("/effects/1") && Catch::Contains("stokes_drag, buoyancy"));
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
  o.radius_binning = RadiusBinning::continuous;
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

TEST_CASE("snapped radii make every class pair's damping exact", "[lammps][deck]") {
  // The measurement of issue 8: +-10 % radii in 4 classes shift the restitution by ~0.012 when
  // the radii stay as drawn; snapped to the class centres the shift must vanish (computed, not set).
  const GranularSystem s = incline({Effect::hertz, Effect::viscoelastic});
  RunOptions o = short_run();
  o.size_classes = 4;
  o.radius_binning = RadiusBinning::continuous;
  const LammpsDeck continuous = make_deck(s, o);
  CHECK(continuous.max_binning_shift > 5e-3);
  CHECK(continuous.max_radius_snap == 0.0);
  o.radius_binning = RadiusBinning::snap;
  const LammpsDeck snapped = make_deck(s, o);
  REQUIRE(snapped.radius_binning == RadiusBinning::snap);
  CHECK(snapped.max_binning_shift < 1e-12);
  // Class width 2 * 0.1 R / 4: a radius moves by at most half of it, 2.5 % of R (<= 2.8 % of itself).
  CHECK(snapped.max_radius_snap > 0.0);
  CHECK(snapped.max_radius_snap <= 0.025 / 0.9 + 1e-12);
  for (std::size_t c = 0; c < snapped.classes.size(); ++c) {
    const SizeClass& k = snapped.classes[c];
    CHECK(k.radius_min_m == k.radius_max_m);
    CHECK(k.radius_min_m == Approx(0.05 * (0.9 + 0.2 * (c + 0.5) / 4)).epsilon(1e-14));
    CHECK(k.count == continuous.classes[c].count);  // same draws, same classes
  }
  // The data file holds only the class radii (diameters) and the base spheres.
  std::istringstream data(snapped.data.substr(snapped.data.find("Atoms # sphere")));
  std::string line;
  std::getline(data, line);
  int atoms = 0;
  while (std::getline(data, line) && line.rfind("Velocities", 0) != 0) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    long id = 0;
    int type = 0;
    double diameter = 0;
    ls >> id >> type >> diameter;
    if (type > 4) continue;  // the base
    CHECK(diameter == 2.0 * snapped.classes[static_cast<std::size_t>(type - 1)].radius_min_m);
    ++atoms;
  }
  CHECK(atoms == s.fill_count);
  // Explicit spheres are never snapped.
  GranularSystem placed = s;
  placed.spheres = {PlacedSphere{0.2, 0.5, 0.045, 0, 0}, PlacedSphere{0.6, 0.5, 0.055, 0, 0}};
  CHECK(make_deck(placed, o).radius_binning == RadiusBinning::continuous);
}

TEST_CASE("scale_system takes its exponents from the similarity engine", "[lammps][deck]") {
  const GranularSystem s = incline({Effect::gravity, Effect::hertz, Effect::viscoelastic, Effect::coulomb_friction,
                                    Effect::rolling_friction, Effect::cohesion_jkr});
  for (double alpha : {1.0 / 16, 16.0}) {
    const ScaleVariables v = simulation_scale_variables(s, alpha);
    // Gravity fixes lambda = sqrt(alpha / n), n = 1 (docs/model.md §3.3).
    CHECK(v.time_factor == Approx(std::sqrt(alpha)).epsilon(1e-15));
    CHECK(v.centrifuge_factor == 1.0);
    const GranularSystem c = scale_system(s, v, Scaling::correct);
    // Table II: Y' = alpha Y (nu, rho kept), A' = sqrt(alpha) A, mu and mu_r kept,
    // gamma'/rho' = (alpha^3 / lambda^2) gamma/rho = alpha^2 gamma/rho.
    CHECK(c.material.youngs_modulus_pa == Approx(alpha * s.material.youngs_modulus_pa).epsilon(1e-14));
    CHECK(c.material.poisson_ratio == s.material.poisson_ratio);
    CHECK(c.material.density_kg_m3 == s.material.density_kg_m3);
    CHECK(c.material.damping_s == Approx(std::sqrt(alpha) * s.material.damping_s).epsilon(1e-14));
    CHECK(c.material.friction_coefficient == s.material.friction_coefficient);
    CHECK(c.material.rolling_friction_coefficient == s.material.rolling_friction_coefficient);
    CHECK(c.material.surface_energy_j_m2 == Approx(alpha * alpha * s.material.surface_energy_j_m2).epsilon(1e-14));
    CHECK(c.gravity_m_s2 == s.gravity_m_s2);
    CHECK(c.mean_radius_m == Approx(alpha * s.mean_radius_m).epsilon(1e-15));
    CHECK(c.length_m == Approx(alpha * s.length_m).epsilon(1e-15));
    // Every condition of the engine holds for the scaled material: the same numbers, both ways.
    const GranularSystem n = scale_system(s, v, Scaling::naive);
    CHECK(n.material.youngs_modulus_pa == s.material.youngs_modulus_pa);
    CHECK(n.material.damping_s == s.material.damping_s);
    CHECK(n.mean_radius_m == c.mean_radius_m);
  }
  // Without gravity lambda is free; the engine's default lambda = alpha keeps speeds and K.
  GranularSystem free = incline({Effect::hertz, Effect::viscoelastic});
  free.spheres = {PlacedSphere{0.1, 0.2, 0.05, 1.0, -2.0}};
  const ScaleVariables v = simulation_scale_variables(free, 4.0);
  CHECK(v.time_factor == 4.0);
  const GranularSystem c = scale_system(free, v, Scaling::correct);
  CHECK(c.material.youngs_modulus_pa == Approx(free.material.youngs_modulus_pa).epsilon(1e-14));
  CHECK(c.material.damping_s == Approx(4.0 * free.material.damping_s).epsilon(1e-14));
  CHECK(c.spheres[0].vx_m_s == 1.0);
  CHECK(c.spheres[0].radius_m == 0.2);
  // Scale variables that break the gravity condition are refused.
  ScaleVariables wrong = simulation_scale_variables(s, 16.0);
  wrong.time_factor = 16.0;
  CHECK_THROWS_WITH(scale_system(s, wrong, Scaling::correct), Catch::Contains("gravity condition"));
  // Run options follow lambda: times x lambda, lengths x alpha, speeds x alpha / lambda.
  RunOptions o = short_run();
  o.binning_check_speeds_m_s = {0.1, 2.0};
  const RunOptions t = scaled_run_options(o, simulation_scale_variables(s, 16.0));
  CHECK(t.duration_s == Approx(4.0 * o.duration_s).epsilon(1e-15));
  CHECK(t.profile_bin_m == Approx(16.0 * o.profile_bin_m).epsilon(1e-15));
  CHECK(t.reference_impact_speed_m_s == Approx(4.0 * o.reference_impact_speed_m_s).epsilon(1e-15));
  CHECK(t.binning_check_speeds_m_s[1] == Approx(8.0).epsilon(1e-15));
}

TEST_CASE("correct scaling keeps the collision timescale ratio, naive does not", "[lammps][deck]") {
  const GranularSystem s = incline({Effect::hertz, Effect::viscoelastic, Effect::gravity});
  const RunOptions o = short_run();
  const LammpsDeck d0 = make_deck(s, o);
  for (double alpha : {1.0 / 16, 16.0}) {
    const ScaleVariables v = simulation_scale_variables(s, alpha);
    const LammpsDeck dc = make_deck(scale_system(s, v, Scaling::correct), scaled_run_options(o, v));
    CHECK(dc.timestep_s == Approx(d0.timestep_s * std::sqrt(alpha)).epsilon(1e-9));
    CHECK(dc.steps == d0.steps);
    CHECK(dc.block_steps == d0.block_steps);
    CHECK(dc.max_binning_shift == Approx(d0.max_binning_shift).margin(1e-12));  // beta is invariant
    const LammpsDeck dn = make_deck(scale_system(s, v, Scaling::naive), scaled_run_options(o, v));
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

// Expected values by hand: the mean of the runs, and the standard error of that mean from their
// scatter (s / sqrt(N), s the sample standard deviation), or the runs' own errors
// sqrt(sum e_k^2) / N where that is larger.
TEST_CASE("realisations combine into their mean with the error from their scatter", "[lammps][profile]") {
  auto run = [](double phi0, double phi1, double err, std::vector<double> speeds) {
    DensityProfile p;
    p.height_m = {0.05, 0.15};
    p.packing_fraction = {phi0, phi1};
    p.error = {err, err};
    p.blocks = static_cast<int>(speeds.size());
    p.block_flow_speed_m_s = speeds;
    p.block_mean_height_m = std::vector<double>(speeds.size(), 0.3);
    p.flow_speed_drift_m_s = speeds.back() - speeds.front();
    return p;
  };
  // Bin 0 scatters (0.70, 0.80, 0.90: s = 0.1); bin 1 does not (0.5 three times).
  const std::vector<DensityProfile> runs = {run(0.70, 0.5, 0.003, {1.0, 1.2}), run(0.80, 0.5, 0.003, {1.1, 1.1}),
                                            run(0.90, 0.5, 0.003, {0.9, 1.3})};
  const DensityProfile c = combine_realisations(runs);
  CHECK(c.realisations == 3);
  CHECK(c.blocks == 6);
  REQUIRE(c.packing_fraction.size() == 2);
  CHECK(c.packing_fraction[0] == Approx(0.8));
  CHECK(c.error[0] == Approx(0.1 / std::sqrt(3.0)));
  CHECK(c.packing_fraction[1] == Approx(0.5));
  CHECK(c.error[1] == Approx(std::sqrt(3.0) * 0.003 / 3.0));  // no scatter: the runs' own errors
  CHECK(c.block_flow_speed_m_s == std::vector<double>{1.0, 1.2, 1.1, 1.1, 0.9, 1.3});
  // Drifts 0.2, 0, 0.4: mean 0.2, standard error 0.2 / sqrt(3).
  CHECK(c.flow_speed_drift_m_s == Approx(0.2));
  CHECK(c.flow_speed_drift_error_m_s == Approx(0.2 / std::sqrt(3.0)));
  CHECK_THROWS_AS(combine_realisations({runs[0]}), InputError);
  DensityProfile other = runs[1];
  other.height_m.push_back(0.25);
  other.packing_fraction.push_back(0.1);
  other.error.push_back(0.01);
  CHECK_THROWS_AS(combine_realisations({runs[0], other}), InputError);
}

namespace {

const char* kSimulationScene = R"({"schema_version": 1, "name": "plane",
  "effects": ["gravity", "hertz", "viscoelastic", "coulomb_friction"],
  "gravity": {"acceleration": "9.81 m/s^2"},
  "particles": {"material": {"name": "grain", "youngs_modulus": "7.28 GPa", "poisson_ratio": 0.3,
                             "density": "2 g/cm^3", "damping": "20 us", "friction": 0.1},
                "radius": "5 cm"},
  "lengths": {"system": "2 m"},
  "impact_speeds": {"min": "0.5 m/s", "max": "2 m/s"},
  "lab": {"alpha": 16},
  "simulation": {"geometry": "inclined_plane", "slope": "30 deg", "particle_count": 40,
                 "radius_spread": 0.1, "box_height": "1 m", "duration": "2 s",
                 "averaging": {"from": "1 s"}}})";

Scene scene_with(const std::string& text) { return parse_scene(text, shipped_material_resolver(), "t.json"); }

}  // namespace

TEST_CASE("lammps_setup maps a scene's /simulation block onto the LAMMPS layer", "[lammps][deck][scene]") {
  const LammpsSetup setup = lammps_setup(scene_with(kSimulationScene));
  const GranularSystem& s = setup.system;
  CHECK(s.effects == EffectSet{Effect::gravity, Effect::hertz, Effect::viscoelastic, Effect::coulomb_friction});
  CHECK(s.material.youngs_modulus_pa == Approx(7.28e9).epsilon(1e-15));
  CHECK(s.material.density_kg_m3 == Approx(2000).epsilon(1e-15));
  CHECK(s.material.damping_s == Approx(2e-5).epsilon(1e-15));
  CHECK(s.material.friction_coefficient == 0.1);
  // x down the slope: G (sin 30 deg, -cos 30 deg).
  CHECK(s.gravity_m_s2[0] == Approx(9.81 * 0.5).epsilon(1e-14));
  CHECK(s.gravity_m_s2[1] == Approx(-9.81 * std::sqrt(3.0) / 2).epsilon(1e-14));
  CHECK(s.length_m == 2.0);  // /lengths/system
  CHECK(s.periodic_x);
  CHECK(s.height_m == 1.0);
  CHECK(s.base == BaseKind::rough);
  CHECK(s.base_radius_m == Approx(0.05).epsilon(1e-15));  // default: the particle radius
  CHECK(s.fill_count == 40);
  CHECK(s.mean_radius_m == Approx(0.05).epsilon(1e-15));
  CHECK(s.radius_spread == 0.1);
  const RunOptions& o = setup.run;
  CHECK(o.duration_s == 2.0);
  CHECK(o.steady_from_s == 1.0);
  CHECK(o.block_s == Approx(1.0 / 40).epsilon(1e-15));     // default: the window / 40
  CHECK(o.sample_s == Approx(1.0 / 1000).epsilon(1e-15));  // default: block / 25
  CHECK(o.profile_bin_m == Approx(0.1).epsilon(1e-15));    // default: the diameter
  CHECK(o.profile_top_m == 1.0);                           // default: box_height
  CHECK(o.size_classes == 16);
  CHECK(o.radius_binning == RadiusBinning::snap);
  CHECK(o.criterion == EndCriterion::force);
  CHECK(o.reference_impact_speed_m_s == 2.0);  // default: /impact_speeds/max
  REQUIRE(o.binning_check_speeds_m_s.size() == 3);
  CHECK(o.binning_check_speeds_m_s[1] == Approx(1.0).epsilon(1e-15));
  const LammpsDeck d = make_deck(s, o);
  CHECK(d.classes.size() == 16);
  CHECK(d.max_binning_shift < 1e-12);
}

TEST_CASE("lammps_setup refuses what the simulator cannot express, naming the JSON pointer", "[lammps][deck][scene]") {
  std::string text = kSimulationScene;
  auto message = [](const std::string& t) {
    try {
      lammps_setup(scene_with(t));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  std::string no_sim = text.substr(0, text.find(",\n  \"simulation\"")) + "}";
  CHECK_THAT(message(no_sim), Catch::Contains("/simulation: missing"));
  // A fluid denser than the particles: they would float out of the open box.
  std::string floating = text;
  floating.replace(floating.find("\"coulomb_friction\"]"), 19, "\"coulomb_friction\", \"buoyancy\"]");
  floating.replace(floating.find("\"lab\""), 5, "\"fluid\": {\"density\": \"2500 kg/m^3\"}, \"lab\"");
  CHECK_THAT(message(floating), Catch::StartsWith("/fluid/density = 2500 kg/m^3 is out of range") &&
                                    Catch::Contains("below the particle density"));
  std::string wall = text;
  wall.replace(wall.find("\"lengths\""), 9,
               "\"wall\": {\"material\": {\"name\": \"w\", \"youngs_modulus\": \"200 GPa\", \"poisson_ratio\": 0.3, "
               "\"density\": \"8 g/cm^3\", \"damping\": \"20 us\", \"friction\": 0.1}}, \"lengths\"");
  CHECK_THAT(message(wall), Catch::StartsWith("/wall: ") && Catch::Contains("rough base"));
  std::string flat_wall = wall;
  flat_wall.replace(flat_wall.find("\"particle_count\""), 16, "\"base\": \"flat\", \"particle_count\"");
  CHECK_THAT(message(flat_wall), Catch::StartsWith("/wall/material: ") && Catch::Contains("particle material"));
}

// --- stokes_drag and buoyancy (issue 16 item 1) ---------------------------------------------------

namespace {

// The numbers after `key` on the deck line that starts with it.
std::vector<std::string> words_after(const std::string& deck, const std::string& key) {
  const auto at = deck.find(key);
  if (at == std::string::npos) return {};
  std::istringstream line(deck.substr(at + key.size(), deck.find('\n', at) - at - key.size()));
  std::vector<std::string> out;
  for (std::string w; line >> w;) out.push_back(w);
  return out;
}

constexpr double kPiTest = 3.14159265358979323846;

}  // namespace

TEST_CASE("stokes_drag is fix viscous with gamma = 6 pi mu R per size class", "[lammps][deck][fluid]") {
  GranularSystem s = incline({Effect::gravity, Effect::hertz, Effect::viscoelastic, Effect::stokes_drag});
  RunOptions o = short_run();
  o.size_classes = 4;  // snapped: four radii 0.05 (0.9 + 0.2 (c + 1/2) / 4)
  const LammpsDeck d = make_deck(s, o);
  REQUIRE(d.classes.size() == 4);
  const std::vector<std::string> w = words_after(d.input, "fix drag flow viscous ");
  // gamma_one, then "scale TYPE RATIO" per class (LAMMPS fix_viscous.cpp: gamma[type] = gamma_one * ratio).
  REQUIRE(w.size() == 1 + 3 * 4);
  const double gamma_one = std::stod(w[0]);
  CHECK(gamma_one == Approx(6 * kPiTest * 1e-3).epsilon(1e-15));
  for (int c = 0; c < 4; ++c) {
    CHECK(w[1 + 3 * c] == "scale");
    CHECK(std::stoi(w[2 + 3 * c]) == c + 1);
    const double radius = 0.05 * (0.9 + 0.2 * (c + 0.5) / 4);  // the snapped class radius, by hand
    // gamma of the class, as LAMMPS forms it, against Stokes 6 pi mu R.
    CHECK(gamma_one * std::stod(w[3 + 3 * c]) == Approx(6 * kPiTest * 1e-3 * radius).epsilon(1e-14));
  }
  // The rough base is frozen and not in the group: the fix acts on `flow` only.
  CHECK(contains(d.input, "group flow type 1:4\n"));
  // Snapped radii: no drag note (the drag is exact for every sphere).
  for (const std::string& n : d.notes) CHECK(!contains(n, "drag error"));
  // Radii as drawn: one gamma per class, its error reported.
  o.radius_binning = RadiusBinning::continuous;
  const LammpsDeck drawn = make_deck(s, o);
  bool noted = false;
  for (const std::string& n : drawn.notes) noted = noted || contains(n, "largest drag error");
  CHECK(noted);
}

TEST_CASE("buoyancy is the reduced gravity (1 - rho_f/rho_p) g along the same direction", "[lammps][deck][fluid]") {
  GranularSystem s = incline({Effect::gravity, Effect::hertz, Effect::buoyancy});
  s.fluid.density_kg_m3 = 1260;  // glycerol on rho_p = 2000
  const std::string deck = make_deck(s, short_run()).input;
  CHECK(deck_gravity(deck) == Approx((1 - 1260.0 / 2000.0) * 9.81).epsilon(1e-14));
  const std::vector<std::string> w = words_after(deck, "fix gravity flow gravity ");
  REQUIRE(w.size() == 5);
  CHECK(std::stod(w[2]) == Approx(std::sin(0.2618)).epsilon(1e-14));  // the slope's direction, unchanged
  CHECK(std::stod(w[3]) == Approx(-std::cos(0.2618)).epsilon(1e-14));
  // Out of range: named field, value and range.
  s.fluid.density_kg_m3 = 2500;
  CHECK_THROWS_WITH(make_deck(s, short_run()),
                    Catch::Contains("fluid.density = 2500") && Catch::Contains("(0, particle density = 2000 kg/m^3)"));
  GranularSystem drag = incline({Effect::hertz, Effect::stokes_drag});
  drag.fluid.viscosity_pa_s = 0.0;
  CHECK_THROWS_WITH(make_deck(drag, short_run()),
                    Catch::Contains("fluid.viscosity = 0") && Catch::Contains("> 0 Pa s"));
}

TEST_CASE("the timestep resolves the drag relaxation time m/gamma when it is shorter than a collision",
          "[lammps][deck][fluid]") {
  GranularSystem s = incline({Effect::gravity, Effect::hertz, Effect::stokes_drag});
  s.radius_spread = 0.0;
  const RunOptions o = short_run();
  const LammpsDeck water = make_deck(s, o);
  CHECK(water.timestep_s == water.shortest_collision_s / o.steps_per_collision);  // tau = 1.1e3 s: no limit
  s.fluid.viscosity_pa_s = 1e6;  // tau = 2 rho R^2 / (9 mu) = 2 2000 0.05^2 / 9e6 = 1.11e-6 s
  const LammpsDeck tar = make_deck(s, o);
  const double tau = 2 * 2000 * 0.05 * 0.05 / (9 * 1e6);
  CHECK(tau < tar.shortest_collision_s);
  CHECK(tar.timestep_s == Approx(tau / o.steps_per_collision).epsilon(1e-14));
  CHECK(contains(tar.input, "drag relaxation time"));
}

TEST_CASE("scaled runs take mu and rho_f from the similarity engine", "[lammps][deck][fluid]") {
  const GranularSystem s =
      incline({Effect::gravity, Effect::hertz, Effect::viscoelastic, Effect::stokes_drag, Effect::buoyancy});
  for (double alpha : {1.0 / 16, 16.0}) {
    const ScaleVariables v = simulation_scale_variables(s, alpha);
    const GranularSystem c = scale_system(s, v, Scaling::correct);
    // Table of docs/scene.md: eta_f'/rho' = (alpha^2 / lambda) eta_f/rho with lambda = sqrt(alpha) and
    // rho' = rho, so mu' = alpha^(3/2) mu; rho_f'/rho' = rho_f/rho, so rho_f' = rho_f.
    CHECK(c.fluid.viscosity_pa_s == Approx(std::pow(alpha, 1.5) * 1e-3).epsilon(1e-14));
    CHECK(c.fluid.density_kg_m3 == Approx(1000).epsilon(1e-14));
    // The invariants themselves: terminal speed / (alpha / lambda) and tau / lambda, by hand.
    auto terminal = [](const GranularSystem& x) {
      return 2 * (x.material.density_kg_m3 - x.fluid.density_kg_m3) * 9.81 * x.mean_radius_m * x.mean_radius_m /
             (9 * x.fluid.viscosity_pa_s);
    };
    CHECK(terminal(c) / terminal(s) == Approx(alpha / std::sqrt(alpha)).epsilon(1e-13));
    const GranularSystem n = scale_system(s, v, Scaling::naive);
    CHECK(n.fluid.viscosity_pa_s == s.fluid.viscosity_pa_s);
    CHECK(n.fluid.density_kg_m3 == s.fluid.density_kg_m3);
    CHECK(terminal(n) / terminal(s) == Approx(alpha * alpha).epsilon(1e-13));  // v_t ~ R^2: not alpha^(1/2)
  }
}

TEST_CASE("lammps_setup maps /fluid and warns what the LAMMPS fluid model leaves out", "[lammps][deck][scene][fluid]") {
  std::string text = kSimulationScene;
  text.replace(text.find("\"coulomb_friction\"]"), 19, "\"coulomb_friction\", \"stokes_drag\", \"buoyancy\"]");
  text.replace(text.find("\"lab\""), 5, "\"fluid\": {\"viscosity\": \"1 mPa s\", \"density\": \"1 g/cm^3\"}, \"lab\"");
  const LammpsSetup setup = lammps_setup(scene_with(text));
  CHECK(setup.system.fluid.viscosity_pa_s == Approx(1e-3).epsilon(1e-15));
  CHECK(setup.system.fluid.density_kg_m3 == Approx(1000).epsilon(1e-15));
  REQUIRE(!setup.warnings.empty());
  for (const char* left_out : {"rotational drag", "hindered settling", "added mass", "lubrication", "Basset"}) {
    CHECK_THAT(setup.warnings[0], Catch::Contains(left_out));
  }
  // 5.5 cm glass-like spheres in water settle at Re >> 1: Stokes' law is far off, and it says so.
  bool reynolds = false;
  for (const std::string& w : setup.warnings) reynolds = reynolds || contains(w, "particle Reynolds number");
  CHECK(reynolds);
  // Without a fluid effect, no such warning.
  CHECK(lammps_setup(scene_with(kSimulationScene)).warnings.empty());
}

// ---- issue 16 items 3 and 4: LAMMPS versions, the wall rule, the self-check deck -------------

TEST_CASE("LAMMPS versions parse from lmp -h banners, release names and dates, bad ones name the flag",
          "[lammps][deck][version]") {
  CHECK(parse_lammps_version("29 Sep 2021 - Update 2", "v").release == 20210929);
  CHECK(parse_lammps_version("29Sep2021", "v").release == 20210929);
  CHECK(parse_lammps_version("stable_2Aug2023_update1", "v").release == 20230802);
  CHECK(parse_lammps_version("28 Mar 2023", "v").release == 20230328);
  CHECK(parse_lammps_version("20220106", "v").release == 20220106);  // Debian's package version
  CHECK(parse_lammps_version("7Feb2024", "v").text == "7Feb2024");
  for (const char* bad : {"", "2023", "Sept 2021", "29 Sep 21", "32Sep2021", "20221306", "latest"}) {
    INFO(bad);
    CHECK_THROWS_WITH(parse_lammps_version(bad, "--lammps-version"),
                      Catch::Contains("--lammps-version = \"" + std::string(bad) + "\"") &&
                          Catch::Contains("29Sep2021"));
  }
}

TEST_CASE("the wall modulus rule: compensate before the 2023 GRANULAR refactor, not from it on",
          "[lammps][deck][version]") {
  CHECK(wall_modulus_rule({20210929, "29 Sep 2021"}).compensate);  // Debian 12's LAMMPS (measured, test_lammps)
  CHECK(wall_modulus_rule({20220106, "20220106"}).compensate);
  CHECK(wall_modulus_rule({20230327, "27 Mar 2023"}).compensate);
  CHECK_FALSE(wall_modulus_rule({kLammpsGranularRefactor, "28 Mar 2023"}).compensate);
  CHECK_FALSE(wall_modulus_rule({20230802, "2Aug2023"}).compensate);
  // Unknown: the newest known rule, and it says the self-check tests it.
  const WallModulusRule unknown = wall_modulus_rule({0, "future"});
  CHECK_FALSE(unknown.compensate);
  CHECK_THAT(unknown.description, Catch::Contains("self-check"));
}

TEST_CASE("the target LAMMPS version changes exactly the wall modulus of the deck", "[lammps][deck][version]") {
  GranularSystem s = incline({Effect::hertz, Effect::viscoelastic, Effect::coulomb_friction});
  s.base = BaseKind::flat_wall;
  RunOptions old_lammps = short_run(), new_lammps = short_run();
  old_lammps.lammps_version = {20210929, "29 Sep 2021"};
  new_lammps.lammps_version = {20230802, "2Aug2023"};
  const std::string a = make_deck(s, old_lammps).input, b = make_deck(s, new_lammps).input;
  const double Y = s.material.youngs_modulus_pa, nu = s.material.poisson_ratio;
  std::ostringstream compensated, plain;
  compensated.precision(17);
  plain.precision(17);
  compensated << "wall/gran granular hertz/material " << Y / (1 + nu) << ' ';  // E/(1+nu): E_eff = E/(2(1-nu)) undone
  plain << "wall/gran granular hertz/material " << Y << ' ';
  CHECK(contains(a, compensated.str()));
  CHECK_FALSE(contains(a, plain.str()));
  CHECK(contains(b, plain.str()));
  CHECK_FALSE(contains(b, compensated.str()));
  // Every line but the wall fixes and their comments is the same.
  auto without_wall = [](const std::string& deck) {
    std::istringstream in(deck);
    std::string line, out;
    while (std::getline(in, line)) {
      if (line.find("wall/gran") != std::string::npos || line.rfind("# ", 0) == 0) continue;
      out += line + "\n";
    }
    return out;
  };
  CHECK(without_wall(a) == without_wall(b));
}

TEST_CASE("the self-check deck copies the production deck's contact lines and checks the pairs that matter",
          "[lammps][deck][selfcheck]") {
  for (BaseKind base : {BaseKind::rough, BaseKind::flat_wall}) {
    for (int classes : {1, 16}) {
      GranularSystem s = incline({Effect::gravity, Effect::hertz, Effect::viscoelastic, Effect::coulomb_friction});
      s.base = base;
      RunOptions o = short_run();
      o.size_classes = classes;
      const LammpsDeck production = make_deck(s, o);
      const SelfCheckDeck check = make_self_check_deck(s, o, production);
      INFO((base == BaseKind::rough ? "rough" : "flat") << ", " << classes << " classes");
      // Pairs: {1,K} x {1,K} without repetition, and each of 1, K against the wall or base.
      CHECK(check.collisions.size() == (classes == 1 ? 2u : 5u));
      // Every contact line of the production deck is in the self-check verbatim, and nothing else
      // of the production run (no gravity, no profile, no production timestep).
      std::istringstream lines(production.input);
      std::string line;
      int copied = 0;
      while (std::getline(lines, line)) {
        if (line.rfind("pair_coeff ", 0) == 0 || line.rfind("fix wall", 0) == 0 || line.rfind("pair_style ", 0) == 0 ||
            line.rfind("fix freeze ", 0) == 0) {
          CHECK(contains(check.input, line + "\n"));
          ++copied;
        }
      }
      CHECK(copied > 0);
      CHECK_FALSE(contains(check.input, "fix gravity"));
      CHECK_FALSE(contains(check.input, "ave/chunk"));
      // Timestep: shortest check collision / 2000, so every tolerance is 0.5 dt/t_c <= 2.5e-4.
      for (const SelfCheckCollision& c : check.collisions) {
        CHECK(c.tolerance == Approx(kSelfCheckErrorPerStep * check.timestep_s / c.collision_s).epsilon(1e-15));
        CHECK(c.tolerance <= 0.5 / 2000 * (1 + 1e-12));
        CHECK(c.expected_restitution > 0.0);
        CHECK(c.expected_restitution < 1.0);
      }
      // A few seconds at most: a few thousand steps of at most 10 atoms.
      CHECK(check.steps < 20000);
    }
  }
}

TEST_CASE("with cohesion_jkr the self-check turns jkr into hertz/material, the rest verbatim",
          "[lammps][deck][selfcheck]") {
  GranularSystem s = incline({Effect::hertz, Effect::viscoelastic, Effect::cohesion_jkr});
  s.base = BaseKind::flat_wall;
  s.radius_spread = 0.0;
  const LammpsDeck production = make_deck(s, short_run());
  const SelfCheckDeck check = make_self_check_deck(s, short_run(), production);
  CHECK(contains(production.input, " jkr "));
  CHECK_FALSE(contains(check.input, " jkr "));
  std::ostringstream line;
  line.precision(17);
  line << "pair_coeff 1 1 hertz/material " << s.material.youngs_modulus_pa << ' ';
  CHECK(contains(check.input, line.str()));
}
