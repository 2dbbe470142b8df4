#include "grainscale/lammps.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "grainscale/file_output.hpp"
#include "grainscale/limits.hpp"
#include "grainscale/validation.hpp"
#include "signal_cleanup.hpp"

namespace grainscale {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) { return format_number(v); }

// splitmix64: a portable generator, so a seed gives the same deck on every platform
// (std::uniform_real_distribution is implementation-defined).
struct SplitMix64 {
  unsigned long long state;
  unsigned long long next() {
    unsigned long long z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

bool has(const GranularSystem& s, Effect e) { return s.effects.count(e) != 0; }

double sphere_mass(double radius_m, double density) {
  return 4.0 / 3.0 * kPi * radius_m * radius_m * radius_m * density;
}

ElasticMaterial elastic_of(const GranularMaterial& m, double damping_s) {
  ElasticMaterial e;
  e.youngs_modulus_pa = m.youngs_modulus_pa;
  e.poisson_ratio = m.poisson_ratio;
  e.density_kg_m3 = m.density_kg_m3;
  e.damping_s = damping_s;
  return e;
}

// A frozen base sphere: finite radius, infinite mass (LAMMPS uses m_eff = m_i against atoms of
// the `fix freeze` group).
Body frozen_sphere(const ElasticMaterial& m, double radius_m) {
  Body b = Body::sphere(m, radius_m);
  b.mass_kg = std::numeric_limits<double>::infinity();
  return b;
}

struct Atom {
  int type = 0;
  double radius = 0.0, x = 0.0, y = 0.0, vx = 0.0, vy = 0.0;
};

std::vector<PlacedSphere> random_fill(const GranularSystem& s, double floor_y) {
  SplitMix64 rng{s.seed};
  const double rmax = s.mean_radius_m * (1.0 + s.radius_spread);
  const double pitch = 2.2 * rmax;
  const int cols = std::max(1, static_cast<int>(std::floor(s.length_m / pitch)));
  const double sx = s.length_m / cols;
  std::vector<PlacedSphere> out;
  out.reserve(static_cast<std::size_t>(s.fill_count));
  for (int i = 0; i < s.fill_count; ++i) {
    const int row = i / cols, col = i % cols;
    PlacedSphere p;
    p.radius_m = s.mean_radius_m * (1.0 + s.radius_spread * (2.0 * rng.uniform() - 1.0));
    // A small jitter (and a half-pitch shift every other row) so the packing is not a lattice.
    p.x_m = (col + 0.5 + 0.5 * (row % 2)) * sx + 0.05 * rmax * (2.0 * rng.uniform() - 1.0);
    if (p.x_m >= s.length_m) p.x_m -= s.length_m;
    p.y_m = floor_y + 1.1 * rmax + row * pitch;
    out.push_back(p);
  }
  return out;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

// A child (mpirun or lmp) in its own process group, its stdout and stderr on a pipe. While it
// runs, SIGINT/SIGTERM/SIGHUP are forwarded to the whole group (mpirun and every rank) and the
// group is waited for before grainscale ends (signal_cleanup.hpp); the destructor of an
// unfinished child (an exception while reading) stops the group the same way.
struct ChildProcess {
  pid_t pid = -1;
  FILE* output = nullptr;
  std::unique_ptr<detail::ForwardSignalsToGroup> forward;

  ChildProcess() = default;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& o) noexcept : pid(o.pid), output(o.output), forward(std::move(o.forward)) {
    o.pid = -1;
    o.output = nullptr;
  }
  ~ChildProcess() {
    if (output) std::fclose(output);
    if (pid > 0) detail::stop_process_group(pid, pid, SIGTERM, 5000);
  }
  // The wait status (as from waitpid); the child is reaped.
  int wait() {
    if (output) std::fclose(output);
    output = nullptr;
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    // Ranks that outlive mpirun (they should not) go with the group.
    if (::kill(-pid, 0) == 0) detail::stop_process_group(-1, pid, SIGTERM, 2000);
    forward.reset();
    pid = -1;
    return status;
  }
};

ChildProcess start_in_own_group(const std::vector<std::string>& args, const std::string& directory) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(std::string("cannot start LAMMPS: pipe: ") + std::strerror(errno));
  ChildProcess child;
  {
    // A signal between fork and the registration below waits until the group is registered.
    const detail::BlockFatalSignals hold;
    const pid_t pid = ::fork();
    if (pid < 0) {
      const int error = errno;
      ::close(fds[0]);
      ::close(fds[1]);
      throw Error(std::string("cannot start LAMMPS: fork: ") + std::strerror(error));
    }
    if (pid == 0) {  // only async-signal-safe calls until exec
      ::setpgid(0, 0);
      ::dup2(fds[1], STDOUT_FILENO);
      ::dup2(fds[1], STDERR_FILENO);
      ::pthread_sigmask(SIG_SETMASK, &hold.previous_mask(), nullptr);
      if (::chdir(directory.c_str()) != 0) ::_exit(126);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::setpgid(pid, pid);  // also here: no race with the child's own call
    child.pid = pid;
    child.forward = std::make_unique<detail::ForwardSignalsToGroup>(pid, pid);
  }
  ::close(fds[1]);
  child.output = ::fdopen(fds[0], "r");
  if (!child.output) {
    ::close(fds[0]);
    throw Error(std::string("cannot start LAMMPS: fdopen: ") + std::strerror(errno));
  }
  return child;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string error_line_of_log(const std::string& log) {
  std::istringstream in(log);
  std::string line, found;
  while (std::getline(in, line)) {
    if (line.rfind("ERROR", 0) == 0) found = line;
  }
  return found;
}

}  // namespace

Effect lammps_effect_from_string(const std::string& name, const std::string& field) {
  if (const std::optional<Effect> e = effect_from_string(name)) return *e;
  throw InputError(field + " = \"" + name + "\" is not an effect; allowed: " + effect_names());
}

const char* to_string(Scaling s) { return s == Scaling::correct ? "correct" : "naive"; }

void GranularSystem::validate() const {
  if (!effects.count(Effect::hertz)) {
    throw InputError(
        "effects: \"hertz\" is required: LAMMPS' hertz/material is the contact model "
        "every other effect is added to");
  }
  const GranularMaterial& m = material;
  require(std::isfinite(m.youngs_modulus_pa) && m.youngs_modulus_pa > 0, "material.youngs_modulus", m.youngs_modulus_pa,
          "must be a finite number > 0 Pa");
  require(std::isfinite(m.poisson_ratio) && m.poisson_ratio > -1 && m.poisson_ratio < 0.5, "material.poisson_ratio",
          m.poisson_ratio, "must lie in (-1, 0.5)");
  require(std::isfinite(m.density_kg_m3) && m.density_kg_m3 > 0, "material.density", m.density_kg_m3,
          "must be a finite number > 0 kg/m^3");
  require(std::isfinite(m.damping_s) && m.damping_s >= 0, "material.damping", m.damping_s,
          "must be a finite number >= 0 s");
  require(std::isfinite(m.friction_coefficient) && m.friction_coefficient >= 0, "material.friction",
          m.friction_coefficient, "must be a finite number >= 0");
  require(std::isfinite(m.rolling_friction_coefficient) && m.rolling_friction_coefficient >= 0,
          "material.rolling_friction", m.rolling_friction_coefficient, "must be a finite number >= 0");
  require(std::isfinite(m.surface_energy_j_m2) && m.surface_energy_j_m2 >= 0, "material.surface_energy",
          m.surface_energy_j_m2, "must be a finite number >= 0 J/m^2");
  require(std::isfinite(length_m) && length_m > 0, "length", length_m, "must be a finite number > 0 m");
  require(std::isfinite(height_m) && height_m > 0, "height", height_m, "must be a finite number > 0 m");
  for (double g : gravity_m_s2) require(std::isfinite(g), "gravity", g, "must be finite");
  if (effects.count(Effect::stokes_drag)) {
    require(std::isfinite(fluid.viscosity_pa_s) && fluid.viscosity_pa_s > 0, "fluid.viscosity", fluid.viscosity_pa_s,
            "must be a finite number > 0 Pa s (stokes_drag)");
  }
  if (effects.count(Effect::buoyancy)) {
    if (!effects.count(Effect::gravity)) {
      throw InputError("effects: \"buoyancy\" needs \"gravity\": it is the reduced gravity (1 - rho_f/rho_p) g");
    }
    require(std::isfinite(fluid.density_kg_m3) && fluid.density_kg_m3 > 0 && fluid.density_kg_m3 < m.density_kg_m3,
            "fluid.density", fluid.density_kg_m3,
            "must lie in (0, particle density = " + num(m.density_kg_m3) +
                " kg/m^3) (buoyancy; lighter particles would rise out of the open box)");
  }
  if (base == BaseKind::rough) {
    require(std::isfinite(base_radius_m) && base_radius_m > 0, "base_radius", base_radius_m,
            "must be a finite number > 0 m for a rough base");
  }
  if (spheres.empty()) {
    require(fill_count >= 1 && fill_count <= 10000000, "particles.count", fill_count, "must lie in [1, 1e7]");
    require(std::isfinite(mean_radius_m) && mean_radius_m > 0, "particles.radius.mean", mean_radius_m,
            "must be a finite number > 0 m");
    require(std::isfinite(radius_spread) && radius_spread >= 0 && radius_spread <= 0.5, "particles.radius.spread",
            radius_spread, "must lie in [0, 0.5]");
  } else {
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      const double r = spheres[i].radius_m;
      require(std::isfinite(r) && r > 0, "spheres[" + std::to_string(i) + "].radius", r,
              "must be a finite number > 0 m");
    }
  }
}

namespace {

// The system as the similarity engine sees it: its effects, one particle material (only the
// parameters of listed effects) and the magnitude of gravity.
Scene similarity_view(const GranularSystem& s) {
  Scene scene;
  scene.name = s.label;
  scene.effects.assign(s.effects.begin(), s.effects.end());
  if (has(s, Effect::gravity)) scene.gravity_m_s2 = std::hypot(s.gravity_m_s2[0], s.gravity_m_s2[1]);
  SceneMaterial& m = scene.particles;
  m.name = "particles";
  m.youngs_modulus_pa = s.material.youngs_modulus_pa;
  m.poisson_ratio = s.material.poisson_ratio;
  m.density_kg_m3 = s.material.density_kg_m3;
  if (has(s, Effect::viscoelastic)) m.damping_s = s.material.damping_s;
  if (has(s, Effect::coulomb_friction)) m.friction = s.material.friction_coefficient;
  if (has(s, Effect::rolling_friction)) m.rolling_friction = s.material.rolling_friction_coefficient;
  if (has(s, Effect::cohesion_jkr)) m.surface_energy_j_m2 = s.material.surface_energy_j_m2;
  if (has(s, Effect::stokes_drag) || has(s, Effect::buoyancy)) {
    Fluid f;
    if (has(s, Effect::stokes_drag)) f.viscosity_pa_s = s.fluid.viscosity_pa_s;
    if (has(s, Effect::buoyancy)) f.density_kg_m3 = s.fluid.density_kg_m3;
    scene.fluid = f;
  }
  return scene;
}

}  // namespace

ScaleVariables simulation_scale_variables(const GranularSystem& s, double alpha) {
  require(std::isfinite(alpha) && alpha > 0, "alpha", alpha, "must be a finite number > 0");
  ScaleOverrides overrides;
  overrides.alpha = alpha;
  return choose_scale_variables(similarity_view(s), overrides).values;
}

GranularSystem scale_system(const GranularSystem& s, double alpha, Scaling scaling) {
  return scale_system(s, simulation_scale_variables(s, alpha), scaling);
}

GranularSystem scale_system(const GranularSystem& s, const ScaleVariables& v, Scaling scaling) {
  require(std::isfinite(v.alpha) && v.alpha > 0, "alpha", v.alpha, "must be a finite number > 0");
  require(std::isfinite(v.time_factor) && v.time_factor > 0, "time_factor", v.time_factor,
          "must be a finite number > 0");
  require(std::isfinite(v.centrifuge_factor) && v.centrifuge_factor >= 1, "centrifuge_factor", v.centrifuge_factor,
          "must be a finite number >= 1");
  const Scene view = similarity_view(s);
  const std::vector<Condition> conditions = similarity_conditions(view, v);
  GranularSystem t = s;
  const double alpha = v.alpha, speed = v.alpha / v.time_factor;
  t.length_m *= alpha;
  t.height_m *= alpha;
  t.base_radius_m *= alpha;
  t.mean_radius_m *= alpha;
  for (PlacedSphere& p : t.spheres) {
    p.x_m *= alpha;
    p.y_m *= alpha;
    p.radius_m *= alpha;
    p.vx_m_s *= speed;
    p.vy_m_s *= speed;
  }
  for (const Condition& c : conditions) {
    if (c.property != Property::gravity_acceleration || c.original_value == 0.0) continue;
    const double lab = *mismatch(c, view.particles);  // log(n G / required)
    if (std::fabs(lab) > 1e-9) {
      throw InputError("scale variables alpha = " + num(alpha) + ", time_factor = " + num(v.time_factor) +
                       ", centrifuge_factor = " + num(v.centrifuge_factor) + " break the gravity condition " +
                       c.formula);
    }
  }
  // The lab provides n G (the gravity condition; n = 1 without a centrifuge).
  for (double& g : t.gravity_m_s2) g *= v.centrifuge_factor;
  if (scaling == Scaling::correct) {
    const SceneMaterial ideal = ideal_scaled_material(view.particles, conditions, "particles");
    t.material.youngs_modulus_pa = ideal.youngs_modulus_pa;
    if (ideal.damping_s) t.material.damping_s = *ideal.damping_s;
    if (ideal.friction) t.material.friction_coefficient = *ideal.friction;
    if (ideal.rolling_friction) t.material.rolling_friction_coefficient = *ideal.rolling_friction;
    if (ideal.surface_energy_j_m2) t.material.surface_energy_j_m2 = *ideal.surface_energy_j_m2;
    if (view.fluid) {
      // mu and rho_f as the similarity engine requires them around the scaled particles.
      const Fluid fluid = ideal_scaled_fluid(*view.fluid, conditions, ideal.density_kg_m3);
      if (fluid.viscosity_pa_s) t.fluid.viscosity_pa_s = *fluid.viscosity_pa_s;
      if (fluid.density_kg_m3) t.fluid.density_kg_m3 = *fluid.density_kg_m3;
    }
  }
  std::ostringstream label;
  label << to_string(scaling) << " alpha=" << num(alpha);
  t.label = label.str();
  return t;
}

void RunOptions::validate() const {
  require(std::isfinite(duration_s) && duration_s > 0, "duration", duration_s, "must be a finite number > 0 s");
  require(std::isfinite(steady_from_s) && steady_from_s >= 0 && steady_from_s < duration_s, "steady_from",
          steady_from_s, "must lie in [0, duration = " + num(duration_s) + " s)");
  require(std::isfinite(steps_per_collision) && steps_per_collision >= 5, "steps_per_collision", steps_per_collision,
          "must be a finite number >= 5");
  require(std::isfinite(reference_impact_speed_m_s) && reference_impact_speed_m_s > 0, "reference_impact_speed",
          reference_impact_speed_m_s, "must be a finite number > 0 m/s");
  require(size_classes >= 1 && size_classes <= 64, "size_classes", size_classes, "must lie in [1, 64]");
  require(std::isfinite(profile_bin_m) && profile_bin_m > 0, "profile_bin", profile_bin_m,
          "must be a finite number > 0 m");
  require(std::isfinite(profile_top_m) && profile_top_m > profile_bin_m, "profile_top", profile_top_m,
          "must be a finite number > profile_bin = " + num(profile_bin_m) + " m");
  require(std::isfinite(block_s) && block_s > 0, "block", block_s, "must be a finite number > 0 s");
  require(std::isfinite(sample_s) && sample_s > 0 && sample_s <= block_s, "sample", sample_s,
          "must lie in (0, block = " + num(block_s) + " s]");
  require(progress_lines >= 1 && progress_lines <= 100000, "progress_lines", progress_lines, "must lie in [1, 100000]");
  for (double g : binning_check_speeds_m_s) {
    require(std::isfinite(g) && g > 0, "binning_check_speeds", g, "must be finite numbers > 0 m/s");
  }
}

RunOptions scaled_run_options(const RunOptions& o, const ScaleVariables& v) {
  RunOptions t = o;
  const double lambda = v.time_factor, speed = v.alpha / v.time_factor;
  t.duration_s *= lambda;
  t.steady_from_s *= lambda;
  t.block_s *= lambda;
  t.sample_s *= lambda;
  t.reference_impact_speed_m_s *= speed;
  for (double& g : t.binning_check_speeds_m_s) g *= speed;
  t.profile_bin_m *= v.alpha;
  t.profile_top_m *= v.alpha;
  return t;
}

namespace {

bool same_material(const SceneMaterial& a, const SceneMaterial& b) {
  return a.youngs_modulus_pa == b.youngs_modulus_pa && a.poisson_ratio == b.poisson_ratio &&
         a.density_kg_m3 == b.density_kg_m3 && a.damping_s == b.damping_s && a.friction == b.friction &&
         a.rolling_friction == b.rolling_friction && a.surface_energy_j_m2 == b.surface_energy_j_m2;
}

}  // namespace

std::vector<std::string> lammps_model_warnings(const GranularSystem& s) {
  std::vector<std::string> out;
  if (!has(s, Effect::stokes_drag) && !has(s, Effect::buoyancy)) return out;
  out.push_back(
      "the LAMMPS fluid model is a fluid at rest acting on each sphere alone: Stokes drag -6 pi mu R v on its "
      "translation (fix viscous) and the reduced gravity (1 - rho_f/rho_p) g; it leaves out rotational drag, "
      "fluid flow (no hindered settling, no backflow of a settling column), added mass, lubrication between "
      "approaching surfaces and the Basset history force (docs/simulate.md)");
  if (has(s, Effect::stokes_drag) && has(s, Effect::buoyancy)) {
    double rmax = s.mean_radius_m * (1.0 + s.radius_spread);
    if (!s.spheres.empty()) {
      rmax = 0.0;
      for (const PlacedSphere& p : s.spheres) rmax = std::max(rmax, p.radius_m);
    }
    const double g = std::hypot(s.gravity_m_s2[0], s.gravity_m_s2[1]);
    const double v =
        stokes_terminal_speed_m_s(s.material.density_kg_m3, s.fluid.density_kg_m3, s.fluid.viscosity_pa_s, rmax, g);
    const double re = particle_reynolds_number(s.fluid.density_kg_m3, v, 2.0 * rmax, s.fluid.viscosity_pa_s);
    const double error = stokes_drag_relative_error(re);
    if (error > 0.01) {
      out.push_back("particle Reynolds number " + format_significant(re, 3) + " at the Stokes terminal speed " +
                    format_significant(v, 3) + " m/s of the largest spheres (R = " + format_significant(rmax, 3) +
                    " m): Stokes' law underestimates the drag by " + format_significant(100.0 * error, 3) +
                    " % (Schiller-Naumann, docs/limits.md)");
    }
  }
  return out;
}

LammpsSetup lammps_setup(const Scene& scene) {
  if (!scene.simulation) {
    throw InputError("/simulation: missing: grainscale simulate needs a simulation block (docs/scene.md)");
  }
  const SimulationSpec& sim = *scene.simulation;
  LammpsSetup setup;
  GranularSystem& s = setup.system;
  s.label = "original";
  for (std::size_t i = 0; i < scene.effects.size(); ++i) {
    s.effects.insert(lammps_effect_from_string(to_string(scene.effects[i]), "/effects/" + std::to_string(i)));
  }
  if (!s.effects.count(Effect::hertz)) {
    throw InputError(
        "/effects: \"hertz\" is required by /simulation: LAMMPS' hertz/material is the contact "
        "model every other effect is added to");
  }
  if (scene.wall) {
    if (sim.base == SimulationBase::rough) {
      throw InputError(
          "/wall: the simulated rough base is a layer of frozen particles (/simulation/base); "
          "remove /wall or use \"base\": \"flat\"");
    }
    if (!same_material(*scene.wall, scene.particles)) {
      throw InputError(
          "/wall/material: the simulated flat base is made of the particle material; a wall of "
          "another material is not supported by grainscale simulate");
    }
  }
  const SceneMaterial& m = scene.particles;
  s.material.youngs_modulus_pa = m.youngs_modulus_pa;
  s.material.poisson_ratio = m.poisson_ratio;
  s.material.density_kg_m3 = m.density_kg_m3;
  s.material.damping_s = m.damping_s.value_or(0.0);
  s.material.friction_coefficient = m.friction.value_or(0.0);
  s.material.rolling_friction_coefficient = m.rolling_friction.value_or(0.0);
  s.material.surface_energy_j_m2 = m.surface_energy_j_m2.value_or(0.0);
  if (scene.fluid) {
    s.fluid.viscosity_pa_s = scene.fluid->viscosity_pa_s.value_or(0.0);
    s.fluid.density_kg_m3 = scene.fluid->density_kg_m3.value_or(0.0);
    if (s.effects.count(Effect::buoyancy) && !(s.fluid.density_kg_m3 < s.material.density_kg_m3)) {
      throw InputError("/fluid/density = " + num(s.fluid.density_kg_m3) +
                       " kg/m^3 is out of range: must be below the particle density " + num(s.material.density_kg_m3) +
                       " kg/m^3 for grainscale simulate (buoyant particles would rise out of the open box)");
    }
  }
  // Box frame: x down the slope, y normal to the plane.
  const double g = scene.gravity_m_s2.value_or(0.0);
  s.gravity_m_s2 = {g * std::sin(sim.slope_rad), -g * std::cos(sim.slope_rad)};
  s.length_m = sim.periodic_length_m;
  s.periodic_x = true;
  s.height_m = sim.box_height_m;
  s.base = sim.base == SimulationBase::rough ? BaseKind::rough : BaseKind::flat_wall;
  s.base_radius_m = sim.base_radius_m;
  s.fill_count = sim.particle_count;
  s.mean_radius_m = scene.particle_radius_m.value_or(0.0);
  s.radius_spread = sim.radius_spread;
  s.seed = sim.seed;

  RunOptions& o = setup.run;
  o.duration_s = sim.duration_s;
  o.steady_from_s = sim.averaging_from_s;
  o.block_s = sim.block_s;
  o.sample_s = sim.sample_s;
  o.profile_bin_m = sim.profile_bin_m;
  o.profile_top_m = sim.profile_top_m;
  o.size_classes = sim.size_classes;
  o.radius_binning = sim.radius_binning;
  o.steps_per_collision = sim.steps_per_collision;
  o.reference_impact_speed_m_s = sim.reference_impact_speed_m_s;
  o.criterion = sim.end_criterion;
  if (scene.impact_speeds) {
    const double lo = scene.impact_speeds->min_m_s, hi = scene.impact_speeds->max_m_s;
    o.binning_check_speeds_m_s = lo == hi ? std::vector<double>{lo} : std::vector<double>{lo, std::sqrt(lo * hi), hi};
  }
  s.validate();
  o.validate();
  setup.warnings = lammps_model_warnings(s);
  return setup;
}

namespace {

// --- stokes_drag and buoyancy (docs/simulate.md "Drag and buoyancy") ----------------------------
// Kept in one block: make_deck calls these and writes nothing for a fluid effect it does not list.

// (1 - rho_f/rho_p) with buoyancy, else 1: fix gravity then gives the reduced gravity. The system
// has one particle material, so one density: a per-type reduced gravity is never needed.
double buoyancy_factor(const GranularSystem& s) {
  return has(s, Effect::buoyancy) ? 1.0 - s.fluid.density_kg_m3 / s.material.density_kg_m3 : 1.0;
}

// The drag relaxation time m/gamma = 2 rho R^2 / (9 mu) of the smallest sphere (infinite without
// stokes_drag). LAMMPS' velocity Verlet updates the half-step velocities of F = -gamma v like
// explicit Euler (docs/simulate.md): stable for dt < 2 tau, so the timestep must resolve it.
double drag_relaxation_time_s(const GranularSystem& s, double rmin) {
  if (!has(s, Effect::stokes_drag)) return std::numeric_limits<double>::infinity();
  return 2.0 * s.material.density_kg_m3 * rmin * rmin / (9.0 * s.fluid.viscosity_pa_s);
}

// The radius each class's gamma uses: the middle of its spheres' smallest and largest radius, so
// exactly their radius when they share one (snapped classes; explicit spheres of distinct radii
// in distinct classes); an empty class uses its centre. Index = type - 1.
std::vector<double> drag_radii(const LammpsDeck& deck, const std::vector<Atom>& atoms) {
  const std::size_t K = deck.classes.size();
  std::vector<double> lo(K, std::numeric_limits<double>::infinity()), hi(K, 0.0), out(K);
  for (const Atom& a : atoms) {
    if (a.type < 1 || static_cast<std::size_t>(a.type) > K) continue;  // the rough base
    lo[static_cast<std::size_t>(a.type - 1)] = std::min(lo[static_cast<std::size_t>(a.type - 1)], a.radius);
    hi[static_cast<std::size_t>(a.type - 1)] = std::max(hi[static_cast<std::size_t>(a.type - 1)], a.radius);
  }
  for (std::size_t c = 0; c < K; ++c) {
    out[c] = hi[c] > 0.0 ? 0.5 * (lo[c] + hi[c]) : 0.5 * (deck.classes[c].radius_min_m + deck.classes[c].radius_max_m);
  }
  return out;
}

// `fix viscous` (F = -gamma v per atom, gamma = gamma_one * scale of its type) with
// gamma_one = 6 pi mu and one `scale TYPE R` per size class: gamma = 6 pi mu R exactly per class.
// The rough base is frozen and not in the group `flow`. A comment line for buoyancy.
void write_fluid_fixes(std::ostream& in, const GranularSystem& s, const LammpsDeck& deck,
                       const std::vector<Atom>& atoms, double steps_per_collision) {
  if (has(s, Effect::buoyancy)) {
    in << "# buoyancy: fix gravity carries the reduced gravity (1 - rho_f/rho_p) g, rho_f = " << s.fluid.density_kg_m3
       << " kg/m^3, rho_p = " << s.material.density_kg_m3 << " kg/m^3\n";
  }
  if (!has(s, Effect::stokes_drag)) return;
  in << "# stokes_drag: F = -6 pi mu R v, mu = " << s.fluid.viscosity_pa_s
     << " Pa s: gamma_one = 6 pi mu [N s/m per m of radius], scale per size class = its radius [m]\n"
     << "fix drag flow viscous " << 6.0 * kPi * s.fluid.viscosity_pa_s;
  const std::vector<double> radii = drag_radii(deck, atoms);
  for (const SizeClass& c : deck.classes)
    in << " scale " << c.type << ' ' << radii[static_cast<std::size_t>(c.type - 1)];
  in << "\n";
  if (deck.timestep_s < deck.shortest_collision_s / steps_per_collision) {
    in << "# timestep = the drag relaxation time m/gamma of the smallest sphere / " << steps_per_collision
       << " (shorter than the collision above)\n";
  }
}

}  // namespace

LammpsDeck make_deck(const GranularSystem& s, const RunOptions& o) {
  s.validate();
  o.validate();
  LammpsDeck deck;
  const GranularMaterial& mat = s.material;
  const bool viscoelastic = has(s, Effect::viscoelastic);
  const double A = viscoelastic ? mat.damping_s : 0.0;
  const double Y = mat.youngs_modulus_pa, nu = mat.poisson_ratio, rho = mat.density_kg_m3;
  // E_eff of two bodies of this material, 1/E_eff = 2 (1-nu^2)/Y (docs/model.md §2.2).
  const double E_eff = Y / (2.0 * (1.0 - nu * nu));
  // Mindlin tangential stiffness per contact radius, 8 G_eff, 1/G_eff = 2 * 2(2-nu)(1+nu)/Y.
  const double kt_mindlin = 8.0 * Y / (4.0 * (2.0 - nu) * (1.0 + nu));

  // --- particles ---------------------------------------------------------------------------
  const double floor_y = s.base == BaseKind::rough ? 2.0 * s.base_radius_m : 0.0;
  const std::vector<PlacedSphere> flowing = s.spheres.empty() ? random_fill(s, floor_y) : s.spheres;
  double rmin = flowing.front().radius_m, rmax = rmin;
  for (const PlacedSphere& p : flowing) {
    rmin = std::min(rmin, p.radius_m);
    rmax = std::max(rmax, p.radius_m);
  }
  if (s.spheres.empty()) {  // the classes span the distribution, not just the drawn sample
    rmin = s.mean_radius_m * (1.0 - s.radius_spread);
    rmax = s.mean_radius_m * (1.0 + s.radius_spread);
  }
  const bool polydisperse = rmax > rmin * (1.0 + 1e-12);
  const int K = polydisperse ? o.size_classes : 1;
  const double width = (rmax - rmin) / K;
  // Snapping moves each drawn radius to its class centre: one radius per class, so the class
  // reference mass is the true mass and eta_n0 is exact for every pair.
  const bool snap = polydisperse && s.spheres.empty() && o.radius_binning == RadiusBinning::snap;
  deck.radius_binning = snap ? RadiusBinning::snap : RadiusBinning::continuous;
  for (int c = 0; c < K; ++c) {
    SizeClass sc;
    sc.type = c + 1;
    sc.radius_min_m = rmin + c * width;
    sc.radius_max_m = (c + 1 == K) ? rmax : rmin + (c + 1) * width;
    if (snap) sc.radius_min_m = sc.radius_max_m = rmin + (c + 0.5) * width;
    sc.reference_mass_kg = sc.radius_min_m == sc.radius_max_m
                               ? sphere_mass(sc.radius_min_m, rho)
                               : std::sqrt(sphere_mass(sc.radius_min_m, rho) * sphere_mass(sc.radius_max_m, rho));
    deck.classes.push_back(sc);
  }
  auto class_of = [&](double r) {
    if (K == 1) return 0;
    return std::clamp(static_cast<int>(std::floor((r - rmin) / width)), 0, K - 1);
  };
  std::vector<Atom> atoms;
  for (const PlacedSphere& p : flowing) {
    const int c = class_of(p.radius_m);
    SizeClass& sc = deck.classes[static_cast<std::size_t>(c)];
    sc.count++;
    const double r = snap ? sc.radius_min_m : p.radius_m;
    deck.max_radius_snap = std::max(deck.max_radius_snap, std::fabs(r - p.radius_m) / p.radius_m);
    atoms.push_back({c + 1, r, p.x_m, p.y_m, p.vx_m_s, p.vy_m_s});
  }
  deck.flowing_count = static_cast<int>(atoms.size());
  const int base_type = K + 1;
  if (s.base == BaseKind::rough) {
    // Touching frozen spheres: no gap a flowing sphere could fall through.
    const int n = std::max(1, static_cast<int>(std::lround(s.length_m / (2.0 * s.base_radius_m))));
    const double pitch = s.length_m / n;
    for (int i = 0; i < n; ++i) atoms.push_back({base_type, s.base_radius_m, (i + 0.5) * pitch, s.base_radius_m, 0, 0});
    deck.base_count = n;
  }
  const int ntypes = K + (s.base == BaseKind::rough ? 1 : 0);

  // --- per-pair coefficients ----------------------------------------------------------------
  auto pair_mass = [&](int ti, int tj) {  // reference m_eff of a type pair; tj = 0: wall
    const double mi = deck.classes[static_cast<std::size_t>(ti - 1)].reference_mass_kg;
    if (tj == 0 || tj == base_type) return mi;  // wall or frozen base: m_eff = m_i
    const double mj = deck.classes[static_cast<std::size_t>(tj - 1)].reference_mass_kg;
    return mi / (1.0 + mi / mj);  // as make_contact computes it, so snapped classes are exact to the bit
  };
  auto eta_n0 = [&](int ti, int tj) { return 2.0 * A * E_eff / pair_mass(ti, tj); };

  // Restitution shift from binning, with grainscale's CollisionSolver (worst corner of the classes).
  // CVODE Adams, not the automatic choice: the timestep and damping it sets are the reference of
  // the statistical comparisons (tests/test_simulate_cli.cpp), whose chaotic trajectories change
  // realisation with the last bit of the timestep; Adams keeps them those measured in docs/simulate.md.
  CollisionOptions deck_solver_options;
  deck_solver_options.method = IntegrationMethod::adams;
  CollisionSolver solver(deck_solver_options);
  const ElasticMaterial elastic = elastic_of(mat, A);
  auto restitution = [&](const Body& a, const Body& b, double damping_s, double speed_m_s) {
    const ContactPair pair = make_contact(a, b, damping_s);
    PhysicalCollision pc = collide(pair, speed_m_s, o.criterion, solver);
    return pc.result.ended ? pc.result.restitution : std::nan("");
  };
  const std::vector<double> check_speeds = o.binning_check_speeds_m_s.empty()
                                               ? std::vector<double>{o.reference_impact_speed_m_s}
                                               : o.binning_check_speeds_m_s;
  auto partner = [&](int tj, double rj) {
    if (tj == 0) return Body::wall(elastic);
    if (tj == base_type) return frozen_sphere(elastic, s.base_radius_m);
    return Body::sphere(elastic, rj);
  };
  auto shift_of = [&](int ti, int tj) {
    BinningShift shift;
    shift.type_i = ti;
    shift.type_j = tj;
    if (!viscoelastic || A == 0.0) return shift;
    const SizeClass& ci = deck.classes[static_cast<std::size_t>(ti - 1)];
    std::vector<double> rj_list{0.0};
    if (tj != 0 && tj != base_type) {
      const SizeClass& cj = deck.classes[static_cast<std::size_t>(tj - 1)];
      rj_list = {cj.radius_min_m, cj.radius_max_m};
    }
    if (rj_list.size() == 2 && rj_list[0] == rj_list[1]) rj_list.pop_back();  // snapped class
    std::vector<double> ri_list{ci.radius_min_m, ci.radius_max_m};
    if (ri_list[0] == ri_list[1]) ri_list.pop_back();
    shift.max_abs_shift = -1.0;
    for (double speed : check_speeds) {
      for (double ri : ri_list) {
        for (double rj : rj_list) {
          const Body a = Body::sphere(elastic, ri);
          const Body b = partner(tj, rj);
          const double m_true = make_contact(a, b).effective_mass_kg;
          // LAMMPS damps with eta_n0 a m_eff_true: the A it realises is A m_true / m_ref.
          const double A_binned = A * (m_true / pair_mass(ti, tj));  // exactly A for snapped classes
          const double e_exact = restitution(a, b, A, speed);
          const double e_binned = A_binned == A ? e_exact : restitution(a, b, A_binned, speed);
          const double d = std::fabs(e_binned - e_exact);
          if (d > shift.max_abs_shift) {
            shift.max_abs_shift = d;
            shift.impact_speed_m_s = speed;
            shift.restitution_exact = e_exact;
            shift.restitution_binned = e_binned;
          }
        }
      }
    }
    return shift;
  };

  // --- timestep: the shortest collision (smallest spheres) at the reference speed -----------
  {
    const Body small = Body::sphere(elastic, rmin);
    double shortest =
        collide(make_contact(small, small, A), o.reference_impact_speed_m_s, o.criterion, solver).duration_s;
    if (s.base != BaseKind::none) {
      const Body other = s.base == BaseKind::rough ? frozen_sphere(elastic, s.base_radius_m) : Body::wall(elastic);
      shortest = std::min(
          shortest,
          collide(make_contact(small, other, A), o.reference_impact_speed_m_s, o.criterion, solver).duration_s);
    }
    if (!(std::isfinite(shortest) && shortest > 0)) {
      throw SolverError("cannot choose the timestep: the reference collision did not end");
    }
    deck.shortest_collision_s = shortest;
    deck.timestep_s = shortest / o.steps_per_collision;
    const double tau_drag = drag_relaxation_time_s(s, rmin);
    if (tau_drag / o.steps_per_collision < deck.timestep_s) {
      deck.timestep_s = tau_drag / o.steps_per_collision;
      deck.notes.push_back("stokes_drag: the timestep is the drag relaxation time of the smallest sphere (" +
                           num(tau_drag) + " s) / " + num(o.steps_per_collision) + ", shorter than the collision's");
    }
  }
  deck.sample_steps = std::max(1L, std::lround(o.sample_s / deck.timestep_s));
  const long nrepeat = std::max(1L, std::lround(o.block_s / deck.timestep_s / deck.sample_steps));
  deck.block_steps = nrepeat * deck.sample_steps;
  const long blocks = static_cast<long>(std::ceil(o.duration_s / (deck.block_steps * deck.timestep_s) - 1e-9));
  deck.steps = std::max(1L, blocks) * deck.block_steps;

  // --- the deck ------------------------------------------------------------------------------
  std::ostringstream in;
  in.precision(17);
  in << "# grainscale LAMMPS deck: " << s.label << "\n"
     << "# Generated by grainscale for LAMMPS " << o.lammps_version.text << ", GRANULAR package.\n"
     << "# effects:";
  for (Effect e : s.effects) in << ' ' << to_string(e);
  in << "\n# end of collision: " << to_string(o.criterion)
     << (o.criterion == EndCriterion::force
             ? " (limit_damping: no attractive normal force)\n"
             : " (the normal force may turn attractive until the overlap returns to zero)\n")
     << "# timestep = shortest collision (" << num(deck.shortest_collision_s) << " s at "
     << num(o.reference_impact_speed_m_s) << " m/s) / " << num(o.steps_per_collision) << "\n"
     << "units si\ndimension 2\natom_style sphere\n"
     << "boundary " << (s.periodic_x ? "p" : "m") << " m p\n"
     << "processors * 1 1\ncomm_modify vel yes\n"
     << "read_data " << kDeckData << "\n";
  in << "group flow type 1:" << K << "\n";
  for (int c = 1; c <= K; ++c) in << "group class" << c << " type " << c << "\n";
  if (s.base == BaseKind::rough) in << "group base type " << base_type << "\n";

  // The pieces of one pair_coeff / wall/gran line, ONLY for the listed effects.
  auto contact_args = [&](int ti, int tj, double E_arg, bool wall) {
    std::ostringstream a;
    a.precision(17);
    const double eta = eta_n0(ti, tj);
    if (has(s, Effect::cohesion_jkr)) {
      a << "jkr " << E_arg << ' ' << eta << ' ' << nu << ' ' << mat.surface_energy_j_m2;
    } else {
      a << "hertz/material " << E_arg << ' ' << eta << ' ' << nu;
    }
    if (viscoelastic) a << " damping viscoelastic";
    if (has(s, Effect::coulomb_friction)) {
      // Mindlin with explicit 8 G_eff (fix wall/gran's NULL rule in this version is wrong too);
      // tangential damping = normal damping (x_gamma_t = 1).
      a << " tangential mindlin " << kt_mindlin << " 1.0 " << mat.friction_coefficient;
    } else {
      // LAMMPS requires a tangential model: the no-friction form (no damping, mu = 0).
      a << " tangential linear_nohistory 0.0 0.0";
    }
    if (has(s, Effect::rolling_friction)) {
      const SizeClass& ci = deck.classes[static_cast<std::size_t>(ti - 1)];
      const double r_mid = 0.5 * (ci.radius_min_m + ci.radius_max_m);
      const double r_ref = wall ? r_mid : 0.5 * r_mid;  // R_eff of the pair, roughly
      // k_roll = E_eff R, gamma_roll = 2 A E_eff R: both scale like the contact forces.
      a << " rolling sds " << E_eff * r_ref << ' ' << 2.0 * A * E_eff * r_ref << ' '
        << mat.rolling_friction_coefficient;
    }
    if (o.criterion == EndCriterion::force) a << " limit_damping";
    return a.str();
  };

  in << "pair_style granular\n";
  in << "# eta_n0 = 2 A E_eff / m_eff per type pair (m_eff from the class reference masses)\n";
  for (int i = 1; i <= K; ++i) {
    for (int j = i; j <= K; ++j) in << "pair_coeff " << i << ' ' << j << ' ' << contact_args(i, j, Y, false) << "\n";
    if (s.base == BaseKind::rough) {
      in << "pair_coeff " << i << ' ' << base_type << ' ' << contact_args(i, base_type, Y, false) << "\n";
    }
  }
  if (s.base == BaseKind::rough) {
    // Frozen against frozen: never integrated, the force is discarded by fix freeze.
    in << "pair_coeff " << base_type << ' ' << base_type << " hertz/material " << Y << " 0.0 " << nu
       << " tangential linear_nohistory 0.0 0.0\n";
  }
  const double skin = 0.5 * rmin;
  in << "neighbor " << skin << " bin\nneigh_modify delay 0 every 1 check yes\n";
  if (s.base == BaseKind::rough) in << "fix freeze base freeze\n";
  in << "fix integrate flow nve/sphere\nfix planar all enforce2d\n";
  if (s.base == BaseKind::flat_wall) {
    // The wall modulus follows the target version's fix wall/gran (wall_modulus_rule, docs/simulate.md).
    const WallModulusRule rule = wall_modulus_rule(o.lammps_version);
    const double E_wall = rule.compensate ? Y / (1.0 + nu) : Y;
    in << "# " << rule.description << " = " << E_wall << " Pa.\n"
       << "# The wall has m_eff = m and R_eff = R: one fix per size class, each with its own eta_n0.\n";
    for (int c = 1; c <= K; ++c) {
      in << "fix wall" << c << " class" << c << " wall/gran granular " << contact_args(c, 0, E_wall, true)
         << " yplane 0.0 NULL\n";
    }
  }
  if (has(s, Effect::gravity)) {
    const double g = std::hypot(s.gravity_m_s2[0], s.gravity_m_s2[1]);
    if (g > 0) {
      in << "fix gravity flow gravity " << g * buoyancy_factor(s) << " vector " << s.gravity_m_s2[0] / g << ' '
         << s.gravity_m_s2[1] / g << " 0.0\n";
    }
  }
  write_fluid_fixes(in, s, deck, atoms, o.steps_per_collision);
  in << "timestep " << deck.timestep_s << "\n";
  // Density profile: packing fraction per bin (sum of pi r^2 over the bin area), flow velocity.
  const double bin_area = s.length_m * o.profile_bin_m;
  // (atom-style variables of this version cannot read `radius` directly: via property/atom)
  in << "compute radius flow property/atom radius\n"
     << "variable phi atom PI*c_radius*c_radius/" << bin_area << "\n"
     << "compute bins flow chunk/atom bin/1d y 0.0 " << o.profile_bin_m << " bound y 0.0 " << o.profile_top_m
     << " units box discard yes nchunk once\n"
     << "fix profile flow ave/chunk " << deck.sample_steps << ' ' << nrepeat << ' ' << deck.block_steps
     << " bins v_phi vx norm none ave one file " << kDeckProfile << "\n";
  const long thermo_every = std::max(1L, deck.steps / o.progress_lines);
  in << "thermo_style custom step time ke\nthermo_modify norm no flush yes\nthermo " << thermo_every << "\n"
     << "run " << deck.steps << "\n"
     << "write_dump flow custom " << kDeckFinalDump
     << " id type radius mass x y vx vy modify sort id format float %.17g\n";
  deck.input = in.str();

  // --- binning report --------------------------------------------------------------------------
  for (int i = 1; i <= K; ++i) {
    for (int j = i; j <= K; ++j) deck.binning_shifts.push_back(shift_of(i, j));
    if (s.base == BaseKind::rough) deck.binning_shifts.push_back(shift_of(i, base_type));
    if (s.base == BaseKind::flat_wall) deck.binning_shifts.push_back(shift_of(i, 0));
  }
  for (const BinningShift& b : deck.binning_shifts)
    deck.max_binning_shift = std::max(deck.max_binning_shift, b.max_abs_shift);
  if (snap) {
    deck.notes.push_back("radii snapped to the centres of " + std::to_string(K) + " size classes (largest change " +
                         num(100.0 * deck.max_radius_snap) + " %): eta_n0 is exact for every pair");
  }
  if (viscoelastic && polydisperse && !snap) {
    deck.notes.push_back("radii binned into " + std::to_string(K) +
                         " size classes: eta_n0 per class pair uses reference masses; largest restitution shift " +
                         num(deck.max_binning_shift) + " (CollisionSolver)");
  }
  if (has(s, Effect::cohesion_jkr)) {
    deck.notes.push_back("cohesion_jkr: the timestep is chosen from the Hertz collision (JKR ignored)");
  }
  if (has(s, Effect::stokes_drag)) {
    const std::vector<double> radii = drag_radii(deck, atoms);
    double worst = 0.0;  // |gamma_class - 6 pi mu R| / (6 pi mu R) over the atoms
    for (const Atom& a : atoms) {
      if (a.type > K) continue;
      worst = std::max(worst, std::fabs(radii[static_cast<std::size_t>(a.type - 1)] - a.radius) / a.radius);
    }
    if (worst > 0.0) {
      deck.notes.push_back("stokes_drag: one gamma per size class (the middle of its radii); largest drag error " +
                           num(100.0 * worst) + " % (radii as drawn; \"snap\" makes it 0)");
    }
  }

  // --- data file ---------------------------------------------------------------------------------
  double top = s.height_m;
  for (const Atom& a : atoms) top = std::max(top, a.y + 2.0 * a.radius);
  double xlo = 0.0, xhi = s.length_m;
  if (!s.periodic_x) {
    for (const Atom& a : atoms) {
      xlo = std::min(xlo, a.x - 2.0 * a.radius);
      xhi = std::max(xhi, a.x + 2.0 * a.radius);
    }
  }
  double ylo = 0.0;
  for (const Atom& a : atoms) ylo = std::min(ylo, a.y - 2.0 * a.radius);
  std::ostringstream data;
  data.precision(17);
  data << "LAMMPS data file: grainscale " << s.label << "\n\n"
       << atoms.size() << " atoms\n"
       << ntypes << " atom types\n\n"
       << xlo << ' ' << xhi << " xlo xhi\n"
       << ylo << ' ' << top << " ylo yhi\n"
       << -rmax << ' ' << rmax << " zlo zhi\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    const Atom& a = atoms[i];
    data << i + 1 << ' ' << a.type << ' ' << 2.0 * a.radius << ' ' << rho << ' ' << a.x << ' ' << a.y << " 0\n";
  }
  data << "\nVelocities\n\n";
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    data << i + 1 << ' ' << atoms[i].vx << ' ' << atoms[i].vy << " 0 0 0 0\n";
  }
  deck.data = data.str();
  return deck;
}

void write_deck(const LammpsDeck& deck, const std::string& directory) {
  if (::mkdir(directory.c_str(), 0777) != 0 && errno != EEXIST) {
    throw Error("cannot create directory " + directory + ": " + std::strerror(errno));
  }
  for (const auto& [name, content] :
       {std::pair<const char*, const std::string*>{kDeckInput, &deck.input}, {kDeckData, &deck.data}}) {
    write_file_atomically(directory + "/" + name, *content);
  }
}

std::string find_executable(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

void LammpsRunner::validate() const {
  require_integer(ranks >= 1 && ranks <= 4096, "ranks", ranks, "must lie in [1, 4096]");
}

LammpsExecutables find_lammps_executables(const LammpsRunner& runner) {
  runner.validate();
  LammpsExecutables found;
  found.lmp = find_executable(runner.lmp);
  if (found.lmp.empty()) {
    throw Error("LAMMPS executable '" + runner.lmp +
                "' not found on PATH: install Debian's package with `sudo apt-get install lammps` "
                "(it provides lmp with the GRANULAR package and OpenMPI's mpirun), or run "
                "`grainscale simulate --export DIR` and run the decks elsewhere");
  }
  if (runner.ranks > 1) {
    found.mpirun = find_executable(runner.mpirun);
    if (found.mpirun.empty()) {
      throw Error("'" + runner.mpirun +
                  "' not found on PATH: install `sudo apt-get install openmpi-bin` "
                  "(a dependency of Debian's lammps package) or use --ranks 1");
    }
  }
  return found;
}

LammpsRunResult run_lammps(const std::string& directory, const LammpsDeck& deck, const LammpsRunner& runner) {
  const LammpsExecutables found = find_lammps_executables(runner);
  const std::string& lmp = found.lmp;
  std::vector<std::string> args;
  if (runner.ranks > 1) {
    args = {found.mpirun, "-np", std::to_string(runner.ranks)};
    if (::geteuid() == 0) args.insert(args.end(), {"--allow-run-as-root", "--oversubscribe"});
  }
  args.insert(args.end(), {lmp, "-nocite", "-echo", "none", "-in", kDeckInput, "-log", kDeckLog});

  LammpsRunResult result;
  result.command = "cd " + quote(directory) + " &&";
  for (const std::string& a : args) result.command += " " + quote(a);
  const auto start = std::chrono::steady_clock::now();
  // A killed run leaves no profile or final dump that could be read as a result.
  const std::string profile = directory + "/" + kDeckProfile, dump = directory + "/" + kDeckFinalDump;
  ::unlink(profile.c_str());
  ::unlink(dump.c_str());
  const detail::RemoveOnSignal remove_profile(profile), remove_dump(dump);
  ChildProcess child = start_in_own_group(args, directory);
  FILE* pipe = child.output;
  std::string tail;  // last lines of the output, for the error message
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe)) {
    const std::string line = buf;
    tail += line;
    if (tail.size() > 8192) tail.erase(0, tail.size() - 8192);
    if (runner.progress) {
      std::istringstream ls(line);
      long step = 0;
      double t = 0, ke = 0;
      std::string rest;
      if ((ls >> step >> t >> ke) && !(ls >> rest) && deck.steps > 0) {
        runner.progress(std::min(1.0, static_cast<double>(step) / deck.steps));
      }
    }
  }
  const int status = child.wait();
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (status != 0) {
    ::unlink(profile.c_str());
    ::unlink(dump.c_str());
    std::string reason = error_line_of_log(read_text(directory + "/" + kDeckLog));
    if (reason.empty()) reason = error_line_of_log(tail);
    if (reason.empty())
      reason =
          "exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status) + "; last output:\n" + tail;
    throw Error("LAMMPS failed in " + directory + ": " + reason);
  }
  return result;
}

std::vector<ChunkBlock> read_profile_blocks(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read the LAMMPS profile " + path + " (did the run finish?)");
  std::vector<ChunkBlock> blocks;
  std::string line;
  long rows_left = 0;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<double> v;
    double x;
    while (ls >> x) v.push_back(x);
    if (rows_left == 0) {
      if (v.size() != 3) throw Error(path + ":" + std::to_string(line_no) + ": expected 'step chunks count'");
      ChunkBlock b;
      b.step = static_cast<long>(v[0]);
      rows_left = static_cast<long>(v[1]);
      blocks.push_back(b);
    } else {
      if (v.size() != 5) throw Error(path + ":" + std::to_string(line_no) + ": expected 'chunk coord count phi vx'");
      blocks.back().count.push_back(v[2]);
      blocks.back().packing_fraction.push_back(v[3]);
      blocks.back().vx_sum_m_s.push_back(v[4]);
      --rows_left;
    }
  }
  if (rows_left != 0) throw Error(path + ": the last block is incomplete");
  return blocks;
}

std::vector<FinalAtom> read_final_dump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read the final LAMMPS dump " + path);
  std::string line;
  bool atoms = false;
  std::vector<FinalAtom> out;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: ATOMS", 0) == 0) {
      atoms = true;
      continue;
    }
    if (line.rfind("ITEM:", 0) == 0) {
      atoms = false;
      continue;
    }
    if (!atoms) continue;
    std::istringstream ls(line);
    FinalAtom a;
    if (ls >> a.id >> a.type >> a.radius_m >> a.mass_kg >> a.x_m >> a.y_m >> a.vx_m_s >> a.vy_m_s) out.push_back(a);
  }
  return out;
}

// ---- LAMMPS versions and their wall rule (docs/simulate.md, "LAMMPS versions") ----------------

LammpsVersion parse_lammps_version(const std::string& text, const std::string& field) {
  auto bad = [&]() {
    return InputError(field + " = \"" + text +
                      "\" is not a LAMMPS version: expected a release such as \"29Sep2021\", \"29 Sep 2021\", "
                      "\"2Aug2023\", \"stable_2Aug2023_update1\" or a date YYYYMMDD (Debian's 20220106)");
  };
  std::string t = text;
  if (t.rfind("stable_", 0) == 0) t.erase(0, 7);
  for (const char* cut : {" - ", "_update", "_Update", " Update"}) {
    const auto at = t.find(cut);
    if (at != std::string::npos) t.erase(at);
  }
  std::string compact;
  for (char c : t) {
    if (c != ' ' && c != '\t') compact += c;
  }
  int year = 0, month = 0, day = 0;
  const bool digits =
      !compact.empty() && std::all_of(compact.begin(), compact.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (digits && compact.size() == 8) {
    const int v = std::stoi(compact);
    year = v / 10000;
    month = v / 100 % 100;
    day = v % 100;
  } else {
    static const char* months[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
    std::size_t i = 0;
    while (i < compact.size() && i < 2 && compact[i] >= '0' && compact[i] <= '9') ++i;
    if (i == 0 || compact.size() != i + 7) throw bad();
    day = std::stoi(compact.substr(0, i));
    const std::string mon = compact.substr(i, 3), yr = compact.substr(i + 3);
    for (int m = 0; m < 12; ++m) {
      if (mon == months[m]) month = m + 1;
    }
    if (!std::all_of(yr.begin(), yr.end(), [](char c) { return c >= '0' && c <= '9'; })) throw bad();
    year = std::stoi(yr);
  }
  if (year < 2000 || year > 2100 || month < 1 || month > 12 || day < 1 || day > 31) throw bad();
  LammpsVersion v;
  v.release = year * 10000 + month * 100 + day;
  v.text = text;
  return v;
}

LammpsVersion detect_lammps_version(const std::string& lmp_path) {
  ChildProcess child = start_in_own_group({lmp_path, "-h"}, ".");
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, child.output)) {
    if (out.size() < 65536) out += buf;
  }
  const int status = child.wait();
  // The banner: "Large-scale Atomic/Molecular Massively Parallel Simulator - 29 Sep 2021 - Update 2"
  const std::string marker = "Parallel Simulator - ";
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    const auto at = line.find(marker);
    if (at == std::string::npos) continue;
    std::string version = line.substr(at + marker.size());
    while (!version.empty() && (version.back() == '\r' || version.back() == ' ')) version.pop_back();
    try {
      return parse_lammps_version(version, "lmp -h");
    } catch (const InputError&) {
      return LammpsVersion{0, version};
    }
  }
  if (status != 0 && out.empty()) throw Error("cannot run '" + lmp_path + " -h' to read the LAMMPS version");
  return LammpsVersion{0, "unknown (no version banner in `" + lmp_path + " -h`)"};
}

WallModulusRule wall_modulus_rule(const LammpsVersion& v) {
  WallModulusRule r;
  if (v.release != 0 && v.release < kLammpsGranularRefactor) {
    r.compensate = true;
    r.description =
        "LAMMPS " + v.text +
        " (before 28 Mar 2023): fix wall/gran computes E_eff = E/(2(1-nu)) for hertz/material, dmt and jkr; "
        "the one-material value is E/(2(1-nu^2)), so the wall is given E/(1+nu)";
  } else if (v.release != 0) {
    r.description = "LAMMPS " + v.text +
                    " (28 Mar 2023 or later): fix wall/gran hertz/material computes E_eff = E/(2(1-nu^2)) "
                    "(GranSubMod::mix_stiffnessE_wall), so the wall is given E";
  } else {
    r.description = "LAMMPS version " + v.text +
                    " not known: the newest known rule (28 Mar 2023 or later: E_eff = E/(2(1-nu^2))), the wall is "
                    "given E; the self-check deck tests it";
  }
  return r;
}

// ---- the self-check deck ------------------------------------------------------------------------

namespace {

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// A copied contact line for the self-check: with cohesion_jkr, `jkr E eta nu gamma` becomes
// `hertz/material E eta nu` (the CollisionSolver has no adhesion; every other word stays).
std::string without_jkr(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  std::string w;
  while (in >> w) words.push_back(w);
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i] == "jkr" && i + 4 < words.size()) {
      out += (out.empty() ? "" : " ") + std::string("hertz/material ") + words[i + 1] + ' ' + words[i + 2] + ' ' +
             words[i + 3];
      i += 4;
      continue;
    }
    out += (out.empty() ? "" : " ") + words[i];
  }
  return out;
}

}  // namespace

SelfCheckDeck make_self_check_deck(const GranularSystem& s, const RunOptions& o, const LammpsDeck& production) {
  SelfCheckDeck check;
  check.lammps_version = o.lammps_version.text;
  const int K = static_cast<int>(production.classes.size());
  if (K == 0) throw Error("make_self_check_deck: the production deck has no size classes");
  const double rho = s.material.density_kg_m3;
  const double A = has(s, Effect::viscoelastic) ? s.material.damping_s : 0.0;
  const ElasticMaterial elastic = elastic_of(s.material, A);
  // The radius whose mass is the class reference mass: its eta_n0 is exact (snapped: the centre).
  auto class_radius = [&](int type) {
    const double m = production.classes[static_cast<std::size_t>(type - 1)].reference_mass_kg;
    return std::cbrt(m / (4.0 / 3.0 * kPi * rho));
  };
  const int base_type = K + 1;
  std::vector<int> types{1};
  if (K > 1) types.push_back(K);
  struct Planned {
    int ti, tj;  // tj = 0: wall; base_type: frozen base sphere
  };
  std::vector<Planned> planned;
  for (std::size_t a = 0; a < types.size(); ++a) {
    for (std::size_t b = a; b < types.size(); ++b) planned.push_back({types[a], types[b]});
  }
  for (int t : types) {
    if (s.base == BaseKind::flat_wall) planned.push_back({t, 0});
    if (s.base == BaseKind::rough) planned.push_back({t, base_type});
  }
  const double g = o.reference_impact_speed_m_s;
  CollisionOptions solver_options;
  solver_options.method = IntegrationMethod::adams;  // as make_deck's own collisions
  CollisionSolver solver(solver_options);
  double shortest = std::numeric_limits<double>::infinity(), longest = 0.0, rmax = 0.0;
  for (const Planned& p : planned) {
    SelfCheckCollision c;
    c.type_i = p.ti;
    c.type_j = p.tj == base_type ? base_type : p.tj;
    c.radius_i_m = class_radius(p.ti);
    Body a = Body::sphere(elastic, c.radius_i_m);
    Body b = Body::wall(elastic);
    c.kind = p.tj == 0 ? "wall" : (p.tj == base_type ? "base" : "pair");
    if (p.tj == 0) {
      c.pair = "class " + std::to_string(p.ti) + " - wall";
    } else if (p.tj == base_type) {
      c.radius_j_m = s.base_radius_m;
      b = frozen_sphere(elastic, s.base_radius_m);
      c.pair = "class " + std::to_string(p.ti) + " - base";
    } else {
      c.radius_j_m = class_radius(p.tj);
      b = Body::sphere(elastic, c.radius_j_m);
      c.pair = "class " + std::to_string(p.ti) + " - class " + std::to_string(p.tj);
    }
    c.impact_speed_m_s = g;
    const PhysicalCollision pc = collide(make_contact(a, b, A), g, o.criterion, solver);
    if (!pc.result.ended || !(pc.duration_s > 0) || !std::isfinite(pc.duration_s)) {
      throw SolverError("self-check: the CollisionSolver collision " + c.pair + " at " + num(g) + " m/s did not end");
    }
    c.expected_restitution = pc.result.restitution;
    c.collision_s = pc.duration_s;
    shortest = std::min(shortest, c.collision_s);
    longest = std::max(longest, c.collision_s);
    rmax = std::max({rmax, c.radius_i_m, c.radius_j_m});
    check.collisions.push_back(c);
  }
  check.timestep_s = shortest / std::max(kSelfCheckStepsPerCollision, o.steps_per_collision);
  for (SelfCheckCollision& c : check.collisions)
    c.tolerance = kSelfCheckErrorPerStep * check.timestep_s / c.collision_s;
  // Each collision in its own column, 8 r_max apart: no body reaches another column within the run.
  const double gap = 3.5 * g * check.timestep_s;  // contact after ~3.5 steps
  const double spacing = 8.0 * rmax, y_pair = 6.0 * rmax;
  struct Atom3 {
    int type;
    double r, x, y, vx, vy;
  };
  std::vector<Atom3> atoms;
  for (std::size_t k = 0; k < check.collisions.size(); ++k) {
    SelfCheckCollision& c = check.collisions[k];
    const double x0 = (static_cast<double>(k) + 0.5) * spacing;
    if (c.type_j == 0) {  // onto the flat wall y = 0
      atoms.push_back({c.type_i, c.radius_i_m, x0, c.radius_i_m + gap, 0.0, -g});
      c.id_a = static_cast<long>(atoms.size());
    } else if (c.type_j == base_type) {  // onto a frozen base sphere
      atoms.push_back({base_type, c.radius_j_m, x0, c.radius_j_m, 0.0, 0.0});
      c.id_b = static_cast<long>(atoms.size());
      atoms.push_back({c.type_i, c.radius_i_m, x0, 2.0 * c.radius_j_m + c.radius_i_m + gap, 0.0, -g});
      c.id_a = static_cast<long>(atoms.size());
    } else {  // two spheres along x, head-on, centre-of-mass frame not needed: g is the relative speed
      atoms.push_back({c.type_i, c.radius_i_m, x0 - c.radius_i_m - 0.5 * gap, y_pair, 0.5 * g, 0.0});
      c.id_a = static_cast<long>(atoms.size());
      atoms.push_back({c.type_j, c.radius_j_m, x0 + c.radius_j_m + 0.5 * gap, y_pair, -0.5 * g, 0.0});
      c.id_b = static_cast<long>(atoms.size());
    }
  }
  check.steps = static_cast<long>(std::ceil((1.2 * longest + 3.5 * check.timestep_s) / check.timestep_s)) + 20;

  std::ostringstream in;
  in.precision(17);
  in << "# grainscale self-check deck of: " << s.label << "\n"
     << "# Head-on two-body collisions with the production deck's own contact lines (copied below),\n"
     << "# compared by run_all.sh / grainscale simulate with grainscale's CollisionSolver restitution.\n"
     << "# Generated for LAMMPS " << o.lammps_version.text << "; timestep = shortest check collision / "
     << num(std::max(kSelfCheckStepsPerCollision, o.steps_per_collision)) << "\n"
     << "units si\ndimension 2\natom_style sphere\nboundary m m p\nprocessors * 1 1\ncomm_modify vel yes\n"
     << "read_data " << kDeckData << "\n";
  std::istringstream lines(production.input);
  std::string line;
  int copied = 0;
  while (std::getline(lines, line)) {
    const bool contact = starts_with(line, "group ") || starts_with(line, "pair_style ") ||
                         starts_with(line, "pair_coeff ") || starts_with(line, "neighbor ") ||
                         starts_with(line, "neigh_modify ") || starts_with(line, "fix freeze ") ||
                         starts_with(line, "fix integrate ") || starts_with(line, "fix planar ") ||
                         (starts_with(line, "fix wall") && line.find(" wall/gran ") != std::string::npos);
    if (!contact) continue;
    in << (has(s, Effect::cohesion_jkr) ? without_jkr(line) : line) << "\n";
    ++copied;
  }
  if (copied == 0) throw Error("make_self_check_deck: no contact lines in the production deck");
  in << "timestep " << check.timestep_s << "\n"
     << "thermo_style custom step time ke\nthermo_modify norm no flush yes\nthermo " << std::max(1L, check.steps / 10)
     << "\n"
     << "run " << check.steps << "\n"
     << "write_dump all custom " << kDeckFinalDump
     << " id type radius mass x y vx vy modify sort id format float %.17g\n";
  check.input = in.str();

  double xhi = spacing * static_cast<double>(check.collisions.size()), yhi = y_pair + 2.0 * rmax;
  std::ostringstream data;
  data.precision(17);
  const int ntypes = K + (s.base == BaseKind::rough ? 1 : 0);
  data << "LAMMPS data file: grainscale self-check of " << s.label << "\n\n"
       << atoms.size() << " atoms\n"
       << ntypes << " atom types\n\n"
       << 0.0 << ' ' << xhi << " xlo xhi\n"
       << 0.0 << ' ' << yhi << " ylo yhi\n"
       << -rmax << ' ' << rmax << " zlo zhi\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    const Atom3& a = atoms[i];
    data << i + 1 << ' ' << a.type << ' ' << 2.0 * a.r << ' ' << rho << ' ' << a.x << ' ' << a.y << " 0\n";
  }
  data << "\nVelocities\n\n";
  for (std::size_t i = 0; i < atoms.size(); ++i)
    data << i + 1 << ' ' << atoms[i].vx << ' ' << atoms[i].vy << " 0 0 0 0\n";
  check.data = data.str();
  return check;
}

std::vector<SelfCheckResult> evaluate_self_check(const SelfCheckDeck& deck, const std::vector<FinalAtom>& atoms) {
  auto find = [&](long id) -> const FinalAtom& {
    for (const FinalAtom& a : atoms) {
      if (a.id == id) return a;
    }
    throw Error("self-check: atom " + std::to_string(id) + " missing from the final dump");
  };
  std::vector<SelfCheckResult> out;
  for (const SelfCheckCollision& c : deck.collisions) {
    SelfCheckResult r;
    r.collision = c;
    const FinalAtom& a = find(c.id_a);
    // pair: the separation speed along x over the impact speed; wall and frozen base: vy of a.
    r.measured =
        c.kind == "pair" ? (find(c.id_b).vx_m_s - a.vx_m_s) / c.impact_speed_m_s : a.vy_m_s / c.impact_speed_m_s;
    r.ok = std::isfinite(r.measured) && std::fabs(r.measured - c.expected_restitution) <= c.tolerance;
    out.push_back(r);
  }
  return out;
}

std::vector<SelfCheckResult> run_self_check(const std::string& directory, const SelfCheckDeck& deck,
                                            const LammpsRunner& runner, const std::string& version_text) {
  LammpsDeck as_deck;
  as_deck.input = deck.input;
  as_deck.data = deck.data;
  as_deck.steps = deck.steps;
  write_deck(as_deck, directory);
  LammpsRunner quiet = runner;
  quiet.progress = nullptr;
  run_lammps(directory, as_deck, quiet);
  const std::vector<SelfCheckResult> results =
      evaluate_self_check(deck, read_final_dump(directory + "/" + kDeckFinalDump));
  std::string failures;
  for (const SelfCheckResult& r : results) {
    if (r.ok) continue;
    failures += "\n  " + r.collision.pair + ": expected restitution " +
                format_number(r.collision.expected_restitution) + ", got " + format_number(r.measured) +
                " (tolerance " + format_number(r.collision.tolerance) + ")";
  }
  if (!failures.empty()) {
    throw Error("LAMMPS self-check failed on LAMMPS " + version_text + " (deck written for " + deck.lammps_version +
                "):" + failures + "\n  the contact lines do not give grainscale's restitution on this LAMMPS (" +
                directory + "); the production runs were not started");
  }
  return results;
}

std::string self_check_shell(const SelfCheckDeck& deck, const std::string& subdir) {
  std::ostringstream sh;
  sh.precision(17);
  sh << "# --- self-check (docs/simulate.md, \"Self-check\"): the production decks' own contact lines on\n"
     << "# head-on collisions; expected restitution from grainscale's CollisionSolver, tolerance\n"
     << "# " << num(kSelfCheckErrorPerStep) << " dt/t_c. A mismatch stops here: no production run starts.\n"
     << "version=$($LMP -h 2>/dev/null | sed -n 's/.*Parallel Simulator - //p' | head -n 1)\n"
     << "[ -n \"$version\" ] || version=unknown\n"
     << "(cd " << subdir << " && $RUN $LMP -in " << kDeckInput << " -log " << kDeckLog << " > /dev/null) || {\n"
     << "  echo \"LAMMPS self-check deck " << subdir << " failed to run on LAMMPS $version: $(grep '^ERROR' " << subdir
     << "/" << kDeckLog << " 2>/dev/null | tail -n 1); the production runs were not started\" >&2\n"
     << "  exit 3\n}\n"
     << "awk -v version=\"$version\" -v written=" << quote(deck.lammps_version) << " '\n"
     << "  FNR == NR { if ($0 ~ /^ITEM: ATOMS/) { atoms = 1; next } if ($0 ~ /^ITEM:/) { atoms = 0; next }\n"
     << "              if (atoms) { vx[$1] = $7; vy[$1] = $8 } next }\n"
     << "  { # pair id_a id_b kind speed expected tolerance (kind: pair, wall, base)\n"
     << "    got = ($4 == \"pair\") ? (vx[$3] - vx[$2]) / $5 : vy[$2] / $5\n"
     << "    d = got - $6; if (d < 0) d = -d\n"
     << "    if (!(d <= $7)) { bad = 1; gsub(/_/, \" \", $1)\n"
     << "      msg = msg sprintf(\"\\n  %s: expected restitution %.6g, got %.6g (tolerance %.2g)\", $1, $6, got, $7) } "
        "}\n"
     << "  END { if (bad) { printf \"LAMMPS self-check failed on LAMMPS %s (deck written for %s):%s\\n\", version, "
        "written, msg > \"/dev/stderr\"\n"
     << "          print \"  the contact lines do not give grainscale'\"'\"'s restitution on this LAMMPS; the "
        "production runs were not started\" > \"/dev/stderr\"\n"
     << "          exit 3 }\n"
     << "        printf \"self-check passed on LAMMPS %s: %d collisions\\n\", version, FNR }' " << subdir << "/"
     << kDeckFinalDump << " - <<'EXPECTED'\n";
  for (const SelfCheckCollision& c : deck.collisions) {
    std::string pair = c.pair;
    for (char& ch : pair) {
      if (ch == ' ') ch = '_';
    }
    sh << pair << ' ' << c.id_a << ' ' << c.id_b << ' ' << c.kind << ' ' << c.impact_speed_m_s << ' '
       << c.expected_restitution << ' ' << c.tolerance << "\n";
  }
  sh << "EXPECTED\n";
  return sh.str();
}

}  // namespace grainscale
