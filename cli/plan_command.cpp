// grainscale plan: the experiment plan for a scene (or the embedded paper example) as text, JSON,
// Markdown or a self-contained HTML report (plan.hpp, report.hpp).
#include <CLI/CLI.hpp>

#include <sys/stat.h>

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/error.hpp"
#include "grainscale/plan.hpp"
#include "grainscale/report.hpp"
#include "grainscale/resolver.hpp"

namespace grainscale::cli {

namespace {

struct PlanArgs {
  std::string scene_path;
  std::string format = "text";
  std::optional<std::string> output;
  bool force = false;
  long top = 5;
  long frames = 10;
  std::optional<std::string> category;
  std::string restitution = "automatic";
  std::optional<std::string> criterion;
  int samples = MatchOptions{}.uncertainty_samples;
  unsigned long long seed = MatchOptions{}.uncertainty_seed;
  double tolerance = MatchOptions{}.tolerance;
  MaterialDbFlags db;
};

bool file_exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

void run_plan(const PlanArgs& a) {
  const std::optional<ReportFormat> format = report_format_from_string(a.format);
  if (!format) {
    throw InputError("--format = \"" + a.format + "\" is not a report format; allowed: text, json, markdown, html");
  }
  require_top(a.top);
  require_category(a.category);
  if (a.frames < 1 || a.frames > 1000) {
    throw InputError("--frames-per-collision = " + std::to_string(a.frames) +
                     " is out of range: must lie in [1, 1000]");
  }
  if (a.output) {
    if (a.output->empty()) throw InputError("--output = \"\" is not a file name");
    if (file_exists(*a.output) && !a.force) {
      throw InputError("--output = \"" + *a.output + "\" exists; give --force to overwrite it");
    }
  }
  auto db = std::make_shared<const MaterialDatabase>(open_materials_for_reading(a.db));
  const MaterialResolver resolver = database_material_resolver(db);
  const bool default_scene = a.scene_path.empty();
  const Scene scene = default_scene ? parse_scene(default_plan_scene_json(), resolver, "(embedded default scene)")
                                    : load_scene(a.scene_path, resolver);
  PlanOptions options;
  options.top = static_cast<std::size_t>(a.top);
  options.frames_per_collision = static_cast<int>(a.frames);
  options.match.category = a.category;
  options.match.restitution = restitution_model_from_flag(a.restitution);
  options.match.criterion = end_criterion_from(a.criterion, &scene);
  options.match.uncertainty_samples = a.samples;
  options.match.uncertainty_seed = a.seed;
  options.match.tolerance = a.tolerance;
  const Plan plan = make_plan(scene, *db, options, default_scene);
  const std::string text = render_plan(plan, *format);
  if (a.output) {
    write_file_atomically(*a.output, text);
    std::cerr << "grainscale: wrote " << to_string(*format) << " plan to " << *a.output << "\n";
  } else {
    std::cout << text;
  }
}

}  // namespace

void add_plan_command(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Experiment plan: the scale variables (alpha, lambda, n), every scaled length and observation\n"
      "time, the recommended lab material and the runners-up with their per-condition mismatch and\n"
      "sources, lab impact speeds and collision durations, the camera frame rate that resolves a\n"
      "collision, the naive-scaling prediction, validity warnings, and whether the damping could be\n"
      "checked. Without a scene: the embedded paper example (steel, R = 10 cm, L = 10 m, alpha = 0.1).\n"
      "Examples: grainscale plan\n"
      "          grainscale plan examples/steel_spheres.json --format html --output plan.html\n"
      "Keys of --format json: docs/report.md");
  cmd->add_option("scene", args->scene_path, "scene file (JSON, docs/scene.md); default: the embedded paper example");
  cmd->add_option("--format", args->format, "text, json, markdown or html")->capture_default_str();
  cmd->add_option("--output", args->output, "write to this file (atomically) instead of stdout");
  cmd->add_flag("--force", args->force, "with --output: overwrite an existing file");
  cmd->add_option("--top", args->top, "candidates listed (the recommended one included), in [1, 1000]")
      ->capture_default_str();
  cmd->add_option("--frames-per-collision", args->frames,
                  "camera rule: frames per shortest lab collision, in [1, 1000]")
      ->capture_default_str();
  cmd->add_option("--category", args->category,
                  "only database materials of this category (replaces the scene's candidates block)");
  cmd->add_option("--restitution", args->restitution, "automatic, master-curve or solver")
      ->check(CLI::IsMember({"automatic", "master-curve", "solver"}))
      ->capture_default_str();
  cmd->add_option("--criterion", args->criterion, criterion_help())->check(CLI::IsMember({"overlap", "force"}));
  add_uncertainty_options(cmd, args->samples, args->seed, args->tolerance);
  cmd->add_option("--db", args->db.db, "user materials database (see grainscale materials --help)");
  cmd->callback([args] { run_plan(*args); });
}

}  // namespace grainscale::cli
