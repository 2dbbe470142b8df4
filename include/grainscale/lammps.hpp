// grainscale/lammps.hpp — verification of the scaling laws by simulation: a granular system is
// translated into a LAMMPS input deck (pair_style granular, GRANULAR package; measured on LAMMPS
// 29Sep2021 = Debian's 20220106, wall parameters per version: wall_modulus_rule) that contains
// ONLY the listed effects, then run with `lmp` after its self-check deck (make_self_check_deck).
//
// The seam to the scene module: `GranularSystem` is a small explicit struct; `lammps_setup()`
// maps a Scene with a /simulation block (docs/scene.md) onto it and onto `RunOptions`.
// `scale_system()` applies the scale variables with correct or naive scaling; the exponents come
// from the similarity engine (similarity.hpp, effects.hpp), not from this module.
//
// Contact mapping (docs/model.md §2.2-2.3; LAMMPS pair_granular semantics, checked against
// tests/test_lammps.cpp, which runs the decks):
//   hertz/material:  F_el = (4/3) E_eff a xi, a = sqrt(R_eff xi)  =>  kappa = (4/3) E_eff sqrt(R_eff)
//                    (Eq. 2), with E_eff = Y/(2(1-nu^2)) for two bodies of one material.
//   viscoelastic:    LAMMPS F_damp = eta_n0 a m_eff dxi/dt; docs/model.md F_dis = (3/2) A kappa sqrt(xi)
//                    dxi/dt = 2 A E_eff a dxi/dt (Eq. 3)  =>  eta_n0 = 2 A E_eff / m_eff, per type pair.
//   end criterion:   force -> `limit_damping` (no attractive normal force); overlap -> no keyword.
//   stokes_drag:     `fix viscous` F = -gamma v, gamma = 6 pi mu R per size class (`scale` per type).
//   buoyancy:        `fix gravity` with the reduced gravity (1 - rho_f/rho_p) g (one particle density).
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

/// The effects the LAMMPS exporter can express (the names of docs/model.md §3.2).
using EffectSet = std::set<Effect>;  // Effect: grainscale/effects.hpp, shared with the scene

/// Parses an effect name for the LAMMPS layer (every effect of effects.hpp); `field` (e.g. a JSON
/// pointer) names the input in the InputError.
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

/// The fluid around the particles, SI units (docs/simulate.md "Drag and buoyancy"). Only the
/// constants of listed effects are used: viscosity for `stokes_drag`, density for `buoyancy`.
struct GranularFluid {
  double viscosity_pa_s = 0.0;  ///< mu, for `stokes_drag`
  double density_kg_m3 = 0.0;   ///< rho_f, for `buoyancy` (below the particle density)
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
  GranularFluid fluid;                             ///< used only with `stokes_drag` / `buoyancy`

  double length_m = 1.0;   ///< box extent along x
  bool periodic_x = true;  ///< periodic along x (the plane); else walls-free open box edges
  double height_m = 1.0;   ///< initial box extent along y (grows with the flow: shrink-wrapped)
  BaseKind base = BaseKind::rough;
  double base_radius_m = 0.0;  ///< rough base sphere radius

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
  correct,  ///< every listed effect's similarity condition met (docs/model.md §3.3; Table II with gravity)
  naive,    ///< lengths x alpha only; the material stays the same
};
const char* to_string(Scaling scaling);

/// The scale variables of a simulation at length factor alpha, chosen by the similarity engine
/// (choose_scale_variables) for the system's effects with no centrifuge: with `gravity`
/// lambda = sqrt(alpha), without it lambda = alpha (the engine's default for a free lambda).
ScaleVariables simulation_scale_variables(const GranularSystem& system, double alpha);

/// The system under the scale variables: lengths x alpha, velocities x alpha/lambda, lab gravity
/// n G; with `correct` the material is the similarity engine's ideal scaled material (every
/// condition of similarity_conditions() met with the original nu and rho) and the fluid its
/// ideal_scaled_fluid(); `naive` keeps material and fluid. Throws InputError when
/// the variables break the gravity condition (n G != (alpha/lambda^2) G).
GranularSystem scale_system(const GranularSystem& system, const ScaleVariables& variables, Scaling scaling);
/// Same, with simulation_scale_variables(system, alpha).
GranularSystem scale_system(const GranularSystem& system, double alpha, Scaling scaling);

/// The LAMMPS release a deck is written for (docs/simulate.md, "LAMMPS versions"): the wall
/// parameters follow its semantics. `release` is the release date YYYYMMDD (29 Sep 2021 =
/// 20210929; Debian's package version 20220106 is accepted as that date), 0 when unknown.
struct LammpsVersion {
  int release = 20210929;            ///< the default: Debian 12's LAMMPS (stable 29Sep2021, Update 2)
  std::string text = "29 Sep 2021";  ///< as printed by `lmp -h` or given with --lammps-version
};

/// First release with the refactored GRANULAR package (lammps/lammps PR #3512, "Refactoring the
/// GRANULAR package"): fix wall/gran computes hertz/material through GranSubMod::mix_stiffnessE_wall.
inline constexpr int kLammpsGranularRefactor = 20230328;

/// Parses "29 Sep 2021", "29Sep2021", "2Aug2023", "29 Sep 2021 - Update 2" or a date YYYYMMDD;
/// throws InputError naming `field`, the value and the accepted forms.
LammpsVersion parse_lammps_version(const std::string& text, const std::string& field);
/// The version `lmp -h` of this executable prints (its banner line "... Simulator - 29 Sep 2021 -
/// Update 2"); release = 0 (unknown) when the banner cannot be read. Throws Error when it cannot run.
LammpsVersion detect_lammps_version(const std::string& lmp_path);

/// How a version's fix wall/gran treats the modulus given to hertz/material (and jkr):
/// before kLammpsGranularRefactor E_eff = E/(2(1-nu)), so the deck passes E/(1+nu); from it on
/// E_eff = E/(2(1-nu^2)) (mix_stiffnessE_wall), so the deck passes E. Unknown versions (0) get the
/// newest rule and rely on the self-check.
struct WallModulusRule {
  bool compensate = false;  ///< pass E/(1+nu) instead of E
  std::string description;  ///< one line for the deck comment and the report
};
WallModulusRule wall_modulus_rule(const LammpsVersion& version);

/// How the deck runs and what it records. Times and lengths are in the system's own units;
/// `scaled_run_options()` converts them with alpha.
struct RunOptions {
  double duration_s = 1.0;                  ///< simulated time, > 0
  double steady_from_s = 0.5;               ///< profiles are averaged from here on, in [0, duration)
  double steps_per_collision = 40.0;        ///< timestep = shortest collision duration / this, >= 5
  double reference_impact_speed_m_s = 1.0;  ///< impact speed that sets the collision duration, > 0
  EndCriterion criterion = EndCriterion::force;
  int size_classes = 16;  ///< atom types for the radius distribution, in [1, 64]
  /// snap: random-fill radii move to their class centre, so every class pair's eta_n0 is exact
  /// (the distribution is `size_classes` equally spaced radii); continuous: radii stay as drawn
  /// and eta_n0 is exact only at the class reference masses. Explicit `spheres` are never snapped.
  RadiusBinning radius_binning = RadiusBinning::snap;
  /// Impact speeds at which the binning's restitution shift is computed (empty: the reference).
  std::vector<double> binning_check_speeds_m_s;
  double profile_bin_m = 0.1;    ///< bin width of the density profile along y, > 0
  double profile_top_m = 2.0;    ///< bins cover y in [0, profile_top)
  double block_s = 0.1;          ///< one block average per block_s (fix ave/chunk Nfreq)
  double sample_s = 0.01;        ///< one sample per sample_s inside a block
  int progress_lines = 100;      ///< thermo lines (progress reports) per run
  LammpsVersion lammps_version;  ///< the wall parameters follow its semantics

  void validate() const;
};

/// Run options of the scaled system: times x lambda, lengths x alpha, speeds x alpha/lambda.
RunOptions scaled_run_options(const RunOptions& options, const ScaleVariables& variables);

/// What `grainscale simulate` runs for a scene: the original system and its run options.
struct LammpsSetup {
  GranularSystem system;
  RunOptions run;
  std::vector<std::string> warnings;  ///< lammps_model_warnings(system)
};

/// What the LAMMPS model of the system's effects leaves out (empty when nothing applies): with
/// `stokes_drag` or `buoyancy`, no rotational drag, no fluid flow (no hindered settling, no
/// backflow), no added mass, no lubrication, no Basset force; with both, the particle Reynolds
/// number at the largest class's Stokes terminal speed when Stokes' law is off by more than 1 %.
std::vector<std::string> lammps_model_warnings(const GranularSystem& system);

/// Maps a scene with a /simulation block onto the LAMMPS layer (docs/scene.md, docs/simulate.md):
/// inclined plane along x with gravity (G sin theta, -G cos theta), the particle material, radii
/// uniform in R (1 +- spread), the base, and the binning checked at the scene's impact speeds
/// (min, geometric mean, max), the scene's /fluid. Throws InputError naming the JSON pointer when
/// the scene has no /simulation block, has a /wall the base is not, or a /fluid/density at or
/// above the particle density (buoyant particles would leave the open box).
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
  int type_i = 0, type_j = 0;       ///< type_j = 0 for the flat wall; the base type for the rough base
  double impact_speed_m_s = 0.0;    ///< where the worst shift occurs
  double restitution_exact = 0.0;   ///< of the worst pair, with its true A
  double restitution_binned = 0.0;  ///< of the same pair with the class pair's eta_n0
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
  double max_binning_shift = 0.0;                      ///< over all class pairs and binning check speeds
  RadiusBinning radius_binning = RadiusBinning::snap;  ///< as applied (continuous for explicit spheres)
  double max_radius_snap = 0.0;                        ///< largest |snapped - drawn| / drawn radius (0 unless snapped)
  std::vector<std::string> notes;                      ///< approximations the deck makes, for the report
};

/// File names inside a run directory.
inline constexpr const char* kDeckInput = "in.grainscale";
inline constexpr const char* kDeckData = "data.grainscale";
inline constexpr const char* kDeckProfile = "profile.grainscale";
inline constexpr const char* kDeckFinalDump = "final.grainscale";
inline constexpr const char* kDeckLog = "log.lammps";

/// Builds the deck. Throws InputError when the system or the options are invalid or use an
/// effect combination LAMMPS cannot express here (`hertz` is required).
LammpsDeck make_deck(const GranularSystem& system, const RunOptions& options);

/// Writes in.grainscale and data.grainscale into `directory` (created when missing).
void write_deck(const LammpsDeck& deck, const std::string& directory);

// ---- the self-check deck (docs/simulate.md, "Self-check") ------------------------------------
// The production deck's own contact lines (group, pair_style, pair_coeff, neighbor, fix freeze,
// fix integrate/planar and every fix wall/gran line, copied verbatim from LammpsDeck::input)
// applied to head-on two-body collisions whose restitution grainscale's CollisionSolver knows.
// The class pairs that matter: the smallest class (type 1) and the largest (type K) with
// themselves and each other, and each of them against the wall or the rough base. Every other
// class pair's coefficients come from the same formula with radii in between.

struct FinalAtom;
struct LammpsRunner;

/// One head-on collision of the self-check.
struct SelfCheckCollision {
  std::string pair;            ///< e.g. "class 1 - class 16", "class 16 - wall", "class 1 - base"
  int type_i = 0, type_j = 0;  ///< type_j = 0: the flat wall
  std::string kind;            ///< "pair", "wall" or "base" (a frozen base sphere)
  long id_a = 0, id_b = 0;     ///< atom ids: a moves (+x towards b, or -y towards the wall/base); id_b = 0 for the wall
  double radius_i_m = 0.0, radius_j_m = 0.0;  ///< radius_j = 0 for the wall
  double impact_speed_m_s = 0.0;
  double expected_restitution = 0.0;  ///< CollisionSolver (CVODE), the production deck's criterion
  double collision_s = 0.0;           ///< CollisionSolver's duration
  double tolerance = 0.0;             ///< kSelfCheckErrorPerStep * timestep / collision_s
};

/// Velocity Verlet's restitution error for the velocity-dependent damping force is first order in
/// dt/t_c: measured |delta eps| <= 0.21 dt/t_c over 4 materials (beta up to ~1), both end criteria,
/// pair and wall, at 2000, 20000 and 50000 steps per collision (docs/simulate.md, Acceptance 1).
/// The self-check allows 0.5 dt/t_c (2.4 times the largest measured error).
inline constexpr double kSelfCheckErrorPerStep = 0.5;
/// Steps per collision of the self-check (its timestep: the shortest check collision / this, or
/// the production deck's steps per collision when that is larger): 2.5e-4 tolerance at most.
inline constexpr double kSelfCheckStepsPerCollision = 2000.0;
/// The sub-directory of a run or export that holds the self-check deck.
inline constexpr const char* kSelfCheckDir = "self_check";

struct SelfCheckDeck {
  std::string input;  ///< in.grainscale
  std::string data;   ///< data.grainscale
  double timestep_s = 0.0;
  long steps = 0;
  std::string lammps_version;  ///< RunOptions::lammps_version.text the deck was written for
  std::vector<SelfCheckCollision> collisions;
};

/// Builds the self-check of `production` (made by make_deck(system, options)). With cohesion_jkr
/// the copied `jkr E eta nu gamma` becomes `hertz/material E eta nu` (CollisionSolver has no
/// adhesion); everything else is the production text.
SelfCheckDeck make_self_check_deck(const GranularSystem& system, const RunOptions& options,
                                   const LammpsDeck& production);

/// LAMMPS' restitution of each collision from the final dump, against the expected one.
struct SelfCheckResult {
  SelfCheckCollision collision;
  double measured = 0.0;
  bool ok = false;
};
std::vector<SelfCheckResult> evaluate_self_check(const SelfCheckDeck& deck, const std::vector<FinalAtom>& atoms);

/// Writes the self-check deck into `directory`, runs it and evaluates it. Throws Error on a
/// mismatch: "LAMMPS self-check failed on LAMMPS <version>: <pair>: expected restitution E, got
/// G (tolerance T) ...; the production runs were not started".
std::vector<SelfCheckResult> run_self_check(const std::string& directory, const SelfCheckDeck& deck,
                                            const LammpsRunner& runner, const std::string& version_text);

/// The POSIX sh + awk block run_all.sh runs first: it runs the self-check deck in `subdir` with
/// "$RUN" "$LMP", compares the final dump with the expected values embedded in it and exits 3
/// with the same message as run_self_check on a mismatch.
std::string self_check_shell(const SelfCheckDeck& deck, const std::string& subdir);

/// How `lmp` is started.
struct LammpsRunner {
  int ranks = 1;            ///< 1: `lmp`; > 1: `mpirun -np N lmp`
  std::string lmp = "lmp";  ///< executable name or path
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
LammpsRunResult run_lammps(const std::string& directory, const LammpsDeck& deck, const LammpsRunner& runner);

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
