// grainscale scale: the similarity conditions of a scene (or of one material given by flags),
// the scale variables, every scaled length and time, and what naive scaling would do.
#include <CLI/CLI.hpp>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/collision.hpp"
#include "grainscale/error.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/similarity.hpp"
#include "grainscale/similarity_report.hpp"
#include "grainscale/terminal_text.hpp"

namespace grainscale::cli {
namespace {

struct ScaleArgs {
  std::string scene_path;
  std::optional<double> alpha, centrifuge, time_factor;
  std::optional<std::string> material;
  std::optional<double> youngs, poisson, density, damping, friction, radius;
  double gravity = 9.81;
  std::vector<double> lengths, times, speeds;
  std::optional<std::string> criterion;
  bool json = false;
  MaterialDbFlags db;
};

bool any_material_flag(const ScaleArgs& a) {
  return a.material || a.youngs || a.poisson || a.density || a.damping || a.friction || a.radius ||
         !a.lengths.empty() || !a.times.empty() || !a.speeds.empty();
}

// The scene-less form: gravity + hertz, plus viscoelastic / coulomb_friction when the material
// knows A / mu. Flags are checked here so that messages name them.
Scene scene_from_flags(const ScaleArgs& a) {
  if (!a.alpha) throw InputError("--alpha is required without a scene file");
  Scene s;
  s.name = "command line";
  if (a.material) {
    const MaterialResolver resolver = cli_material_resolver(a.db);
    std::optional<SceneMaterial> m = resolver.find(*a.material);
    if (!m) {
      throw InputError("--material = \"" + *a.material + "\" is not a known material (searched " +
                       resolver.description + ")");
    }
    s.particles = *m;
  } else {
    if (!a.youngs || !a.poisson || !a.density) {
      throw InputError("give a scene file, --material NAME, or all of --youngs, --poisson, --density");
    }
    s.particles.name = "command-line material";
    s.particles.source = "given on the command line";
  }
  if (a.youngs) {
    require_positive("--youngs", *a.youngs, "Pa");
    s.particles.youngs_modulus_pa = *a.youngs;
  }
  if (a.poisson) {
    require_poisson_ratio("--poisson", *a.poisson);
    s.particles.poisson_ratio = *a.poisson;
  }
  if (a.density) {
    require_positive("--density", *a.density, "kg/m^3");
    s.particles.density_kg_m3 = *a.density;
  }
  if (a.damping) {
    require_positive("--damping", *a.damping, "s");
    s.particles.damping_s = *a.damping;
  }
  if (a.friction) {
    require_positive("--friction", *a.friction, "");
    s.particles.friction = *a.friction;
  }
  require_positive("--gravity", a.gravity, "m/s^2");
  s.gravity_m_s2 = a.gravity;
  s.effects = {Effect::gravity, Effect::hertz};
  if (s.particles.damping_s) s.effects.push_back(Effect::viscoelastic);
  if (s.particles.friction) s.effects.push_back(Effect::coulomb_friction);
  if (a.radius) {
    require_positive("--radius", *a.radius, "m");
    s.particle_radius_m = *a.radius;
  }
  for (std::size_t i = 0; i < a.lengths.size(); ++i) {
    require_positive("--length", a.lengths[i], "m");
    s.lengths.push_back({"length_" + std::to_string(i + 1), a.lengths[i]});
  }
  for (double t : a.times) {
    require_positive("--time", t, "s");
    s.observation_times_s.push_back(t);
  }
  if (!a.speeds.empty()) {
    if (a.speeds.size() > 2) throw InputError("--speed takes one or two values (min, max) in m/s");
    for (double g : a.speeds) require_positive("--speed", g, "m/s");
    s.impact_speeds =
        SpeedRange{std::min(a.speeds.front(), a.speeds.back()), std::max(a.speeds.front(), a.speeds.back())};
  }
  s.lab.alpha = a.alpha;
  return s;
}

void write_table(std::ostream& out, const Scene& scene, const SimilarityReport& r) {
  auto n = [](double v) { return short_number(v, 6); };
  out << "scene: " << scene.name << "\neffects:";
  for (Effect e : r.effects) out << ' ' << to_string(e);
  out << "\nend criterion: " << to_string(r.criterion) << "\n\nscale variables\n";
  for (const ScaleVariable* v : {&r.scale.alpha, &r.scale.time_factor, &r.scale.centrifuge_factor}) {
    out << "  " << std::left << std::setw(18) << v->name << std::setw(14) << n(v->value) << std::setw(16)
        << to_string(v->status) << v->reason << '\n';
  }
  out << "\nconditions                                      original      required      condition\n";
  for (const Condition& c : r.conditions) {
    const std::string label = c.subject + " " + to_string(c.property);
    out << "  " << std::left << std::setw(46) << label << std::setw(14) << n(c.original_value) << std::setw(14)
        << n(c.required_value) << c.formula << '\n';
    if (c.property == Property::elastic_constant) {
      const SceneMaterial& m = c.subject == "wall" ? *scene.wall : scene.particles;
      out << "  " << std::setw(46) << (c.subject + " Y/(1-nu^2) [Pa], same density") << std::setw(14)
          << n(c.original_value * m.density_kg_m3) << std::setw(14) << n(c.required_value * m.density_kg_m3)
          << "K rho\n";
    }
  }
  if (!r.lengths.empty()) {
    out << "\nlengths                     original [m]  scaled [m]\n";
    for (const ScaledLength& l : r.lengths) {
      out << "  " << std::left << std::setw(26) << l.name << std::setw(14) << n(l.original_m) << n(l.scaled_m) << '\n';
    }
  }
  if (!r.observation_times.empty()) {
    out << "\nobservation times           original [s]  scaled [s]\n";
    for (const ScaledTime& t : r.observation_times) {
      out << "  " << std::setw(26) << "" << std::setw(14) << n(t.original_s) << n(t.scaled_s) << '\n';
    }
  }
  out << "\nnaive scaling (same materials)\n";
  if (r.naive.beta_factor) out << "  beta factor " << n(*r.naive.beta_factor) << " (alpha^(-1) (alpha/lambda)^(1/5))\n";
  if (!r.naive.collisions.empty()) {
    out << "  pair                speed [m/s]  beta        restitution  scaled eps   naive beta  naive eps\n";
    for (const CollisionComparison& c : r.naive.collisions) {
      out << "  " << std::left << std::setw(20) << c.pair << std::setw(13) << n(c.impact_speed_m_s) << std::setw(12)
          << n(c.original.beta) << std::setw(13) << n(c.original.restitution) << std::setw(13)
          << n(c.scaled.restitution) << std::setw(12) << n(c.naive.beta) << n(c.naive.restitution) << '\n';
    }
  }
  if (!r.naive.note.empty()) out << "  " << r.naive.note << '\n';
  for (const std::string& w : r.warnings) out << "warning: " << w << '\n';
}

// Scene names and descriptions, material names and notes come from users: escaped for the terminal.
void print_table(const Scene& scene, const SimilarityReport& r) {
  std::ostringstream out;
  write_table(out, scene, r);
  std::cout << escape_control_characters(out.str());
}

void run_scale(const ScaleArgs& a) {
  Scene scene;
  if (!a.scene_path.empty()) {
    if (any_material_flag(a)) {
      throw InputError(
          "material and geometry flags (--material, --youngs, --radius, --time, ...) "
          "cannot be combined with a scene file: edit the scene instead");
    }
    scene = load_scene(a.scene_path, cli_material_resolver(a.db));
  } else {
    scene = scene_from_flags(a);
  }
  ScaleOverrides overrides;
  if (a.alpha) {
    require_positive("--alpha", *a.alpha, "");
    overrides.alpha = a.alpha;
  }
  if (a.centrifuge) {
    if (!(std::isfinite(*a.centrifuge) && *a.centrifuge >= 1.0)) {
      throw InputError("--centrifuge = " + short_number(*a.centrifuge, 17) + " is out of range: must be >= 1");
    }
    if (!scene.has(Effect::gravity)) throw InputError("--centrifuge needs the gravity effect in the scene");
    overrides.centrifuge_factor = a.centrifuge;
  }
  if (a.time_factor) {
    require_positive("--time-factor", *a.time_factor, "");
    if (scene.has(Effect::gravity)) {
      throw InputError("--time-factor cannot be given with gravity: gravity fixes lambda = sqrt(alpha / n)");
    }
    overrides.time_factor = a.time_factor;
  }
  SimilarityOptions options;
  options.criterion = end_criterion_from(a.criterion, &scene);
  const SimilarityReport report = analyse_similarity(scene, overrides, options);
  if (a.json) {
    std::cout << similarity_report_json(scene, report) << '\n';
  } else {
    print_table(scene, report);
  }
}

}  // namespace

void add_scale_command(CLI::App& app) {
  auto args = std::make_shared<ScaleArgs>();
  CLI::App* cmd = app.add_subcommand(
      "scale",
      "Similarity scaling: which scaled material properties, times and lengths keep the dynamics\n"
      "of a scene when every length is multiplied by alpha (Poeschel et al., PRE 64, 011308 (2001)).\n"
      "Only the scene's effects impose conditions; gravity fixes the time factor lambda = sqrt(alpha/n).\n"
      "Also predicts what naive scaling (same materials) does to beta and the restitution.\n"
      "Examples: grainscale scale examples/steel_spheres.json --json\n"
      "          grainscale scale --alpha 0.1 --material steel --time 100\n"
      "Scene format: docs/scene.md");
  cmd->add_option("scene", args->scene_path, "scene file (JSON, docs/scene.md)");
  cmd->add_option("--alpha", args->alpha, "length factor alpha > 0 (overrides the scene's lab block)");
  cmd->add_option("--centrifuge", args->centrifuge, "centrifuge factor n >= 1 (needs gravity)");
  cmd->add_option("--time-factor", args->time_factor, "time factor lambda > 0 (only without gravity)");
  cmd->add_option("--material", args->material, "without a scene: a material name (steel, plexiglass)");
  cmd->add_option("--youngs", args->youngs, "without a scene: Young's modulus Y [Pa]");
  cmd->add_option("--poisson", args->poisson, "without a scene: Poisson ratio nu, in (-1, 0.5)");
  cmd->add_option("--density", args->density, "without a scene: density rho [kg/m^3]");
  cmd->add_option("--damping", args->damping, "without a scene: dissipative constant A [s] (adds viscoelastic)");
  cmd->add_option("--friction", args->friction, "without a scene: friction coefficient mu (adds coulomb_friction)");
  cmd->add_option("--radius", args->radius, "without a scene: particle radius [m]");
  cmd->add_option("--length", args->lengths, "without a scene: a system length to scale [m] (repeatable)");
  cmd->add_option("--time", args->times, "without a scene: an observation time to scale [s] (repeatable)");
  cmd->add_option("--speed", args->speeds, "without a scene: impact speed(s) [m/s], min and max, for the restitution");
  cmd->add_option("--gravity", args->gravity, "without a scene: gravitational acceleration G [m/s^2]")
      ->capture_default_str();
  cmd->add_option("--criterion", args->criterion, criterion_help())->check(CLI::IsMember({"overlap", "force"}));
  cmd->add_flag("--json", args->json, "print one JSON document on stdout instead of a table");
  cmd->add_option("--db", args->db.db, "user materials database (see grainscale materials --help)");
  cmd->callback([args] { run_scale(*args); });
}

}  // namespace grainscale::cli
