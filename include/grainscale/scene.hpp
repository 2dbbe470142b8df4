// grainscale/scene.hpp — a granular system as the user describes it (scene file, JSON version 1;
// schema in docs/scene.md): its effects, materials, lengths, impact speeds, observation times and
// lab limits. All values SI. Material names are resolved through a MaterialResolver, the seam to
// the materials database (grainscale/resolver.hpp: database_material_resolver;
// shipped_material_resolver for the shipped rows). The scene knows no database.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"
#include "grainscale/effects.hpp"

namespace grainscale {

/// A material as a scene uses it (resolved name + inline overrides).
struct SceneMaterial {
  std::string name;
  double youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.0;
  double density_kg_m3 = 0.0;
  std::optional<double> damping_s;                        ///< viscoelastic constant A [s]
  std::optional<double> friction;                         ///< Coulomb friction coefficient mu
  std::optional<double> rolling_friction;                 ///< rolling-friction coefficient mu_r
  std::optional<double> surface_energy_j_m2;              ///< surface energy gamma [J/m^2]
  std::string source;                                     ///< provenance of the numbers
  std::string category;                                   ///< database category ("" for a material given inline only)
  std::optional<double> damping_uncertainty_s;            ///< one sigma of A [s]
  std::string damping_flag;                               ///< of a fitted A (material.hpp)
  std::optional<double> yield_strength_pa;                ///< first yield [Pa] (docs/limits.md)
  std::optional<double> surface_energy_uncertainty_j_m2;  ///< one sigma of gamma [J/m^2]

  ElasticMaterial elastic() const;
};

/// Looks a material name up. `find` returns nullopt when the name is unknown; `description`
/// says what was searched, for messages ("built-in table (steel, plexiglass)").
/// The materials database plugs in through grainscale/resolver.hpp.
struct MaterialResolver {
  std::function<std::optional<SceneMaterial>(const std::string& name)> find;
  std::string description;
};

struct Fluid {
  std::optional<double> viscosity_pa_s;  ///< for stokes_drag
  std::optional<double> density_kg_m3;   ///< for buoyancy
};

struct SpeedRange {
  double min_m_s = 0.0;
  double max_m_s = 0.0;
};

struct NamedLength {
  std::string name;
  double value_m = 0.0;
};

/// Lab limits. Either `alpha` is fixed, or it is chosen inside the bounds the others give.
struct LabLimits {
  std::optional<double> alpha;
  std::optional<double> max_length_m;           ///< the largest scaled length must fit
  std::optional<double> min_particle_radius_m;  ///< smallest scaled particle radius allowed
  std::optional<double> max_particle_radius_m;  ///< largest scaled particle radius allowed
  double centrifuge_min = 1.0;                  ///< centrifuge factor n range (n = 1: none)
  double centrifuge_max = 1.0;
  std::optional<double> time_factor;  ///< lambda, only when it is free (no gravity)
  /// Arm radius of the centrifuge (to the model) [m]: the plan checks Coriolis accelerations and
  /// the gravity variation over the model height (docs/limits.md).
  std::optional<double> centrifuge_radius_m;
  /// Particles in the lab bed, for its mass in the plan.
  std::optional<long long> particle_count;
};

/// Which database materials the substitute search (grainscale match / plan) considers. Empty
/// lists mean "no restriction on that part"; a material passes when its category is listed or
/// its name is listed (either suffices when both are given).
struct CandidateFilter {
  std::vector<std::string> categories;  ///< each one of material_categories()
  std::vector<std::string> names;       ///< database names or aliases (checked when parsed)
};

/// What the particles of a simulated inclined plane rest on.
enum class SimulationBase {
  rough,  ///< a row of touching, frozen spheres of the particle material (the paper's rough base)
  flat,   ///< a flat wall of the particle material
};
const char* to_string(SimulationBase base);

/// How polydisperse radii become LAMMPS atom types (one per size class; lammps.hpp).
enum class RadiusBinning {
  snap,        ///< every radius is moved to its class centre: each class pair's damping is exact
  continuous,  ///< radii stay as drawn; the class pair's damping is right only at its reference mass
};
const char* to_string(RadiusBinning binning);

/// The /simulation block: what only `grainscale simulate` needs (docs/scene.md). Defaults are
/// filled in by the parser, so every field holds the value the simulation uses.
struct SimulationSpec {
  std::string geometry = "inclined_plane";  ///< the only kind so far
  double slope_rad = 0.0;                   ///< inclination of the plane, in [0, pi/2)
  int particle_count = 0;
  double radius_spread = 0.0;  ///< radii uniform in R (1 +- spread), spread in [0, 0.5]
  SimulationBase base = SimulationBase::rough;
  double base_radius_m = 0.0;      ///< rough base sphere radius (default: the particle radius)
  double periodic_length_m = 0.0;  ///< plane length, periodic (default: /lengths/system)
  double box_height_m = 0.0;       ///< initial box extent normal to the plane
  double duration_s = 0.0;
  double averaging_from_s = 0.0;  ///< profiles averaged over [from, duration)
  double block_s = 0.0;           ///< one block average per block (default (duration - from) / 40)
  double sample_s = 0.0;          ///< one sample per sample inside a block (default block / 25)
  double profile_bin_m = 0.0;     ///< density-profile bin width (default: the particle diameter)
  double profile_top_m = 0.0;     ///< bins cover [0, top) above the base (default: box_height)
  int size_classes = 16;
  RadiusBinning radius_binning = RadiusBinning::snap;
  double steps_per_collision = 40.0;
  double reference_impact_speed_m_s = 0.0;  ///< sets the timestep (default: /impact_speeds/max)
  EndCriterion end_criterion = EndCriterion::force;
  unsigned long long seed = 1;
};

struct Scene {
  int schema_version = 1;
  std::string name;
  std::string description;
  std::vector<Effect> effects;
  std::optional<double> gravity_m_s2;  ///< required with the gravity effect
  SceneMaterial particles;
  /// Required in scene files; a scene built in code (grainscale scale without a scene) may omit
  /// it, and then no collision is solved.
  std::optional<double> particle_radius_m;
  bool radius_given_as_diameter = false;  ///< report the diameter as the user gave it
  std::optional<SceneMaterial> wall;
  std::optional<Fluid> fluid;
  std::vector<NamedLength> lengths;         ///< scene lengths other than the particle radius
  std::optional<SpeedRange> impact_speeds;  ///< required in scene files with viscoelastic
  std::vector<double> observation_times_s;
  LabLimits lab;
  std::optional<CandidateFilter> candidates;  ///< empty: every database row with a Poisson ratio
  std::optional<SimulationSpec> simulation;   ///< only `grainscale simulate` reads it
  /// /criterion: the end of a collision for every verb that solves one (docs/scene.md); empty:
  /// the verb's flag, else the one default, kDefaultEndCriterion (collision.hpp).
  std::optional<EndCriterion> criterion;

  bool has(Effect effect) const;
  /// Checks the cross-field rules (an effect's parameters present, the effects it needs listed,
  /// ranges). Throws InputError naming the JSON pointer of the field, the value and what is allowed.
  void validate() const;
};

/// Parses a scene document. `origin` (a file name) prefixes every message. Throws InputError
/// with the JSON pointer for malformed JSON, wrong types, unknown keys, missing values, unit
/// strings of the wrong dimension, out-of-range values and unused effect parameters.
Scene parse_scene(const std::string& json_text, const MaterialResolver& resolver, const std::string& origin = "");
/// Reads and parses a scene file (InputError when it cannot be read).
Scene load_scene(const std::string& path, const MaterialResolver& resolver);

}  // namespace grainscale
