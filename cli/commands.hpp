// One function per CLI verb: each registers its subcommand, options and callback on the app.
#pragma once

namespace CLI {
class App;
}

namespace grainscale::cli {

void add_collide_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_materials_command(CLI::App& app);
void add_accuracy_command(CLI::App& app);
void add_scale_command(CLI::App& app);
void add_match_command(CLI::App& app);
void add_plan_command(CLI::App& app);
void add_fit_damping_command(CLI::App& app);

}  // namespace grainscale::cli
