// grainscale match: ranks database materials as substitutes for a scene's particle material, with
// the free scale variables optimised per candidate (matcher.hpp).
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/error.hpp"
#include "grainscale/matcher.hpp"
#include "grainscale/report.hpp"
#include "grainscale/resolver.hpp"

namespace grainscale::cli {
namespace {

struct MatchArgs {
  std::string scene_path;
  long top = 10;
  std::optional<std::string> category;
  std::string restitution = "automatic";
  std::optional<std::string> criterion;
  int samples = MatchOptions{}.uncertainty_samples;
  unsigned long long seed = MatchOptions{}.uncertainty_seed;
  double tolerance = MatchOptions{}.tolerance;
  bool json = false;
  MaterialDbFlags db;
};

}  // namespace

void add_match_command(CLI::App& app) {
  auto args = std::make_shared<MatchArgs>();
  CLI::App* cmd =
      app.add_subcommand("match",
                         "Substitute search: ranks the database materials (those with a Poisson ratio) as lab\n"
                         "substitutes for the scene's particle material. For each candidate NLopt optimises the scale\n"
                         "variables the scene leaves free (alpha within the lab bounds, lambda without gravity, the\n"
                         "centrifuge factor n within its range) to minimise the sum of squared log-ratios of the\n"
                         "similarity conditions; reports each condition's log-ratio and percent, and the restitution\n"
                         "of the scaled collision against the original's over the impact-speed range.\n"
                         "A candidate without a damping constant is ranked on the rest and flagged 'unchecked'.\n"
                         "Examples: grainscale match examples/steel_spheres.json --top 5\n"
                         "          grainscale match examples/sediment_centrifuge.json --category mineral --json\n"
                         "Scene format (incl. the optional candidates block): docs/scene.md; keys: docs/report.md");
  cmd->add_option("scene", args->scene_path, "scene file (JSON, docs/scene.md)")->required();
  cmd->add_option("--top", args->top, "how many candidates to print, in [1, 1000]")->capture_default_str();
  cmd->add_option("--category", args->category,
                  "only database materials of this category (replaces the scene's candidates block)");
  cmd->add_option("--restitution", args->restitution,
                  "restitution from the master curve, the collision solver, or automatic (master curve where "
                  "it covers beta)")
      ->check(CLI::IsMember({"automatic", "master-curve", "solver"}))
      ->capture_default_str();
  cmd->add_option("--criterion", args->criterion, criterion_help())->check(CLI::IsMember({"overlap", "force"}));
  add_uncertainty_options(cmd, args->samples, args->seed, args->tolerance);
  cmd->add_flag("--json", args->json, "print one JSON document on stdout instead of a table");
  cmd->add_option("--db", args->db.db, "user materials database (see grainscale materials --help)");
  cmd->callback([args] {
    require_top(args->top);
    require_category(args->category);
    auto db = std::make_shared<const MaterialDatabase>(open_materials_for_reading(args->db));
    const Scene scene = load_scene(args->scene_path, database_material_resolver(db));
    MatchOptions options;
    options.category = args->category;
    options.restitution = restitution_model_from_flag(args->restitution);
    options.criterion = end_criterion_from(args->criterion, &scene);
    options.uncertainty_samples = args->samples;
    options.uncertainty_seed = args->seed;
    options.tolerance = args->tolerance;
    const MatchResult result = match_materials(scene, *db, options);
    std::cout << render_match(scene, result, static_cast<std::size_t>(args->top), args->json);
  });
}

}  // namespace grainscale::cli
