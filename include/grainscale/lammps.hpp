// grainscale/lammps.hpp — verification of the scaling laws by simulation: a granular system is
// translated into a LAMMPS input deck (pair_style granular, GRANULAR package of LAMMPS
// 29Sep2021 = Debian's 20220106) that contains ONLY the listed effects, then run with `lmp`.
//
// The seam to the scene module: `GranularSystem` is a small explicit struct; `lammps_setup()`
// maps a Scene with a /simulation block (docs/scene.md) onto it and onto `RunOptions`.
// `scale_system()` applies the scale variables with correct or naive scaling; the exponents come
// from the similarity engine (similarity.hpp, effects.hpp), not from this module.
//
// Contact mapping (DESIGN.md §2; LAMMPS pair_granular semantics, checked against
// tests/test_lammps.cpp, which runs the decks):
//   hertz/material:  F_el = (4/3) E_eff a xi, a = sqrt(R_eff xi)  =>  kappa = (4/3) E_eff sqrt(R_eff)
//                    (Eq. 2), with E_eff = Y/(2(1-nu^2)) for two bodies of one material.
//   viscoelastic:    LAMMPS F_damp = eta_n0 a m_eff dxi/dt; DESIGN.md F_dis = (3/2) A kappa sqrt(xi)
//                    dxi/dt = 2 A E_eff a dxi/dt (Eq. 3)  =>  eta_n0 = 2 A E_eff / m_eff, per type pair.
//   end criterion:   force -> `limit_damping` (no attractive normal force); overlap -> no keyword.
#pragma once

#include <array>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"
#include "grainscale/effects.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/similarity.hpp"

namespace grainscale {

/// The effects the LAMMPS exporter can express (the names of DESIGN.md §3).
using EffectSet = std::set<Effect>;  // Effect: grainscale/effects.hpp, shared with the scene

/// Parses an effect name for the LAMMPS layer; `field` (e.g. a JSON pointer) names the input in
/// the InputError. Known effects that LAMMPS cannot express here (stokes_drag, buoyancy) are
/// InputErrors too.
Effect lammps_effect_from_string(const std::string& name, const std::string& field);

/// One granular material, SI units. Only the constants of listed effects are used.
struct GranularMaterial {
  double youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.0;
  double density_kg_m3 = 0.0;
  double damping_s = 0.0;                     ///< A, for `viscoelastic`
  double friction_coefficient = 0.0;          ///< mu, for `coulomb_friction`
  double rolling_friction_coefficient = 0.0;  ///< mu_r, for `rolling_friction`
  double surface_energy_j_m2 = 0.0;           ///< gamma, for `cohesion_jkr`
};

/// What the particles rest on (the lower edge y = 0 of the box).
enum class BaseKind {
  none,       ///< nothing: the box edge is open (only for systems without gravity towards it)
  flat_wall,  ///< a flat wall of the particle material (fix wall/gran yplane)
  rough,      ///< a row of touching, frozen spheres of radius `base_radius_m` (the paper's rough base)
};

/// A sphere placed explicitly (collision tests); 2D: z = 0.
struct PlacedSphere {
  double x_m = 0.0, y_m = 0.0, radius_m = 0.0;
  double vx_m_s = 0.0, vy_m_s = 0.0;
};

/// The simulated system. 2D (LAMMPS `dimension 2`): spheres (3D mass and moment of inertia) move
/// in the x-y plane. The box frame has x along the plane and y normal to it; an inclined plane is
/// a tilted gravity vector.
struct GranularSystem {
  std::string label = "original";
  EffectSet effects;
  GranularMaterial material;
  std::array<double, 2> gravity_m_s2{0.0, -9.81};  ///< in the box frame; used only with `gravity`

  double length_m = 1.0;         ///< box extent along x
  bool periodic_x = true;        ///< periodic along x (the plane); else walls-free open box edges
  double height_m = 1.0;         ///< initial box extent along y (grows with the flow: shrink-wrapped)
  BaseKind base = BaseKind::rough;
  double base_radius_m = 0.0;    ///< rough base sphere radius

  /// Explicit spheres (when non-empty, no random fill is made).
  std::vector<PlacedSphere> spheres;
  /// Random fill: `fill_count` spheres with radii uniform in mean*(1 +- spread), on a jittered
  /// lattice above the base, at rest.
  int fill_count = 0;
  double mean_radius_m = 0.0;
  double radius_spread = 0.0;  ///< relative half-width, in [0, 0.5]
  unsigned long long seed = 1;

  /// Throws InputError naming the field, its value and the allowed range.
  void validate() const;
};

enum class Scaling {
  correct,  ///< every listed effect's similarity condition met (DESIGN.md §3; Table II with gravity)
  naive,    ///< lengths x alpha only; the material stays the same
};
const char* to_string(Scaling scaling);

/// The scale variables of a simulation at length factor alpha, chosen by the similarity engine
/// (choose_scale_variables) for the system's effects with no centrifuge: with `gravity`
/// lambda = sqrt(alpha), without it lambda = alpha (the engine's default for a free lambda).
ScaleVariables simulation_scale_variables(const GranularSystem& system, double alpha);

/// The system under the scale variables: lengths x alpha, velocities x alpha/lambda, lab gravity
/// n G; with `correct` the material is the similarity engine's ideal scaled material (every
/// condition of similarity_conditions() met with the original nu and rho). Throws InputError when
/// the variables break the gravity condition (n G != (alpha/lambda^2) G).
GranularSystem scale_system(const GranularSystem& system, const ScaleVariables& variables, Scaling scaling);
/// Same, with simulation_scale_variables(system, alpha).
GranularSystem scale_system(const GranularSystem& system, double alpha, Scaling scaling);

/// How the deck runs and what it records. Times and lengths are in the system's own units;
/// `scaled_run_options()` converts them with alpha.
struct RunOptions {
  double duration_s = 1.0;                  ///< simulated time, > 0
  double steady_from_s = 0.5;               ///< profiles are averaged from here on, in [0, duration)
  double steps_per_collision = 40.0;        ///< timestep = shortest collision duration / this, >= 5
  double reference_impact_speed_m_s = 1.0;  ///< impact speed that sets the collision duration, > 0
  EndCriterion criterion = EndCriterion::force;
  int size_classes = 16;                    ///< atom types for the radius distribution, in [1, 64]
  /// snap: random-fill radii move to their class centre, so every class pair's eta_n0 is exact
  /// (the distribution is `size_classes` equally spaced radii); continuous: radii stay as drawn
  /// and eta_n0 is exact only at the class reference masses. Explicit `spheres` are never snapped.
  RadiusBinning radius_binning = RadiusBinning::snap;
  /// Impact speeds at which the binning's restitution shift is computed (empty: the reference).
  std::vector<double> binning_check_speeds_m_s;
  double profile_bin_m = 0.1;               ///< bin width of the density profile along y, > 0
  double profile_top_m = 2.0;               ///< bins cover y in [0, profile_top)
  double block_s = 0.1;                     ///< one block average per block_s (fix ave/chunk Nfreq)
  double sample_s = 0.01;                   ///< one sample per sample_s inside a block
  int progress_lines = 100;                 ///< thermo lines (progress reports) per run

  void validate() const;
};

/// Run options of the scaled system: times x lambda, lengths x alpha, speeds x alpha/lambda.
RunOptions scaled_run_options(const RunOptions& options, const ScaleVariables& variables);

/// What `grainscale simulate` runs for a scene: the original system and its run options.
struct LammpsSetup {
  GranularSystem system;
  RunOptions run;
};

/// Maps a scene with a /simulation block onto the LAMMPS layer (docs/scene.md, docs/simulate.md):
/// inclined plane along x with gravity (G sin theta, -G cos theta), the particle material, radii
/// uniform in R (1 +- spread), the base, and the binning checked at the scene's impact speeds
/// (min, geometric mean, max). Throws InputError naming the JSON pointer when the scene has no
/// /simulation block, lists an effect LAMMPS cannot express here, or has a /wall the base is not.
LammpsSetup lammps_setup(const Scene& scene);

/// One size class = one LAMMPS atom type.
struct SizeClass {
  int type = 0;
  double radius_min_m = 0.0, radius_max_m = 0.0;  ///< equal when the radii are snapped to the centre
  double reference_mass_kg = 0.0;  ///< sqrt(m_min m_max) (snapped: the mass): what its pair coefficients assume
  int count = 0;
};

/// How binning radii into classes shifts the restitution of a class pair (grainscale's own
/// CollisionSolver at RunOptions::binning_check_speeds_m_s): the worst pair of radii inside the two
/// classes, at the worst of those speeds.
struct BinningShift {
  int type_i = 0, type_j = 0;      ///< type_j = 0 for the flat wall; the base type for the rough base
  double impact_speed_m_s = 0.0;   ///< where the worst shift occurs
  double restitution_exact = 0.0;  ///< of the worst pair, with its true A
  double restitution_binned = 0.0; ///< of the same pair with the class pair's eta_n0
  double max_abs_shift = 0.0;
};

struct LammpsDeck {
  std::string input;  ///< the LAMMPS input script (in.grainscale)
  std::string data;   ///< the read_data file (data.grainscale)
  double timestep_s = 0.0;
  long steps = 0;
  long block_steps = 0;   ///< Nfreq of fix ave/chunk
  long sample_steps = 0;  ///< Nevery
  double shortest_collision_s = 0.0;
  int flowing_count = 0, base_count = 0;
  std::vector<SizeClass> classes;
  std::vector<BinningShift> binning_shifts;
  double max_binning_shift = 0.0;  ///< over all class pairs and binning check speeds
  RadiusBinning radius_binning = RadiusBinning::snap;  ///< as applied (continuous for explicit spheres)
  double max_radius_snap = 0.0;    ///< largest |snapped - drawn| / drawn radius (0 unless snapped)
  std::vector<std::string> notes;  ///< approximations the deck makes, for the report
};

/// File names inside a run directory.
inline constexpr const char* kDeckInput = "in.grainscale";
inline constexpr const char* kDeckData = "data.grainscale";
inline constexpr const char* kDeckProfile = "profile.grainscale";
inline constexpr const char* kDeckFinalDump = "final.grainscale";
inline constexpr const char* kDeckLog = "log.lammps";

/// Debian's LAMMPS 20220106 (29Sep2021) fix wall/gran computes the hertz/material/jkr/dmt effective
/// modulus of a sphere on a wall as E/(2(1-nu)) instead of E/(2(1-nu^2)). The exporter passes
/// E/(1+nu) to the wall to restore the correct law; tests/test_lammps.cpp checks that the installed
/// version still needs it.
inline constexpr bool kCompensateWallModulus = true;

/// Builds the deck. Throws InputError when the system or the options are invalid or use an
/// effect combination LAMMPS cannot express here (`hertz` is required).
LammpsDeck make_deck(const GranularSystem& system, const RunOptions& options);

/// Writes in.grainscale and data.grainscale into `directory` (created when missing).
void write_deck(const LammpsDeck& deck, const std::string& directory);

/// How `lmp` is started.
struct LammpsRunner {
  int ranks = 1;                 ///< 1: `lmp`; > 1: `mpirun -np N lmp`
  std::string lmp = "lmp";       ///< executable name or path
  std::string mpirun = "mpirun";
  /// Called with the completed fraction in [0, 1] as thermo lines arrive.
  std::function<void(double)> progress;
  /// InputError with field() "ranks" unless ranks lies in [1, 4096].
  void validate() const;
};

/// Path of an executable found on PATH (or the given path when it contains '/' and is
/// executable); empty when there is none.
std::string find_executable(const std::string& name);

/// The paths of `lmp` and (for ranks > 1) `mpirun` that run_lammps would start.
struct LammpsExecutables {
  std::string lmp;
  std::string mpirun;  ///< empty for ranks == 1
};
/// Error naming the executable and how to install it when one is missing; InputError for ranks
/// outside [1, 4096] (LammpsRunner::validate()).
/// run_lammps calls it; `simulate` calls it before writing the first deck.
LammpsExecutables find_lammps_executables(const LammpsRunner& runner);

struct LammpsRunResult {
  double wall_time_s = 0.0;
  std::string command;
};

/// Runs the deck in `directory` (which must hold it). Throws Error when lmp/mpirun is missing
/// (with the install command) or LAMMPS fails (with the ERROR line of its log).
LammpsRunResult run_lammps(const std::string& directory, const LammpsDeck& deck,
                           const LammpsRunner& runner);

/// One block of fix ave/chunk output: per bin (index = bin), averaged over the block's samples.
struct ChunkBlock {
  long step = 0;
  std::vector<double> count;             ///< mean number of atoms in the bin
  std::vector<double> packing_fraction;  ///< sum of pi r^2 / bin area
  std::vector<double> vx_sum_m_s;        ///< sum of vx over the atoms in the bin
};

/// Reads profile.grainscale (throws Error when missing or malformed).
std::vector<ChunkBlock> read_profile_blocks(const std::string& path);

/// Final per-atom state of the flowing particles (write_dump at the end of the run), sorted by id.
struct FinalAtom {
  long id = 0;
  int type = 0;
  double radius_m = 0.0, mass_kg = 0.0, x_m = 0.0, y_m = 0.0, vx_m_s = 0.0, vy_m_s = 0.0;
};
std::vector<FinalAtom> read_final_dump(const std::string& path);

}  // namespace grainscale
