// grainscale command line. Errors are mapped to exit codes here and only here:
//   0 success, 2 bad input or usage, 1 a failure while computing (solver, database, I/O).
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>

#include "commands.hpp"
#include "grainscale/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "grainscale: scale a granular system to lab size and keep its dynamics\n"
      "(Pöschel, Saluëña & Schwager, PRE 64, 011308 (2001))",
      "grainscale"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "grainscale 0.1.0");
  grainscale::cli::add_collide_command(app);
  grainscale::cli::add_simulate_command(app);
  grainscale::cli::add_materials_command(app);
  grainscale::cli::add_accuracy_command(app);
  grainscale::cli::add_scale_command(app);
  grainscale::cli::add_match_command(app);
  grainscale::cli::add_plan_command(app);
  grainscale::cli::add_fit_damping_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string verbs;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) {
      verbs += " " + sub->get_name();
      if (argc > 1 && sub->get_name() == argv[1]) known = true;
    }
    if (argc > 1 && argv[1][0] != '-' && !known) {
      std::cerr << "grainscale: error: unknown verb '" << argv[1] << "'; the verbs are:" << verbs
                << "\nRun grainscale --help for usage.\n";
      return 2;
    }
    std::cerr << "grainscale: error: " << e.what() << "\n"
              << "Run with --help for usage.\n";
    return 2;
  } catch (const grainscale::InputError& e) {
    std::cerr << "grainscale: error: " << e.what() << '\n';
    return 2;
  } catch (const grainscale::Error& e) {
    std::cerr << "grainscale: failed: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "grainscale: internal error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
