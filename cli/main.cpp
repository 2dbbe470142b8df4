// grainscale command line. Errors are mapped to exit codes here and only here:
//   0 success, 2 bad input or usage, 1 a failure while computing (solver, database, I/O, memory,
//   standard output that could not be written).
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <new>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "grainscale/terminal_text.hpp"
#include "grainscale/version.hpp"

namespace {

// Standard output is a file like any other: a full disk, /dev/full or a file-size limit must not
// end in exit 0 with a truncated report. Flushed and checked once, at exit, for every verb.
int finish_standard_output(int exit_code) {
  errno = 0;
  std::cout.flush();
  const bool stream_failed = !std::cout;
  const bool flush_failed = std::fflush(stdout) != 0 || std::ferror(stdout);
  if (!stream_failed && !flush_failed) return exit_code;
  int error = errno;
  // The error of a write inside the verb is long gone: one more byte (the output is incomplete
  // anyway) shows the reason, e.g. ENOSPC or EFBIG.
  if (error == 0 && ::write(STDOUT_FILENO, "\n", 1) < 0) error = errno;
  std::cerr << "grainscale: failed: cannot write standard output: " << (error ? std::strerror(error) : "write error")
            << '\n';
  return exit_code == 0 ? 1 : exit_code;
}

// One value grammar for every flag (docs/ROBUSTNESS.md): no empty values, and numbers in the
// decimal grammar of grainscale/numeric_format.hpp (CLI11 alone would read "0x10" as 16, "inf"
// and "nan" as numbers, and "" as nothing or 0).
CLI::Validator strict_value(const std::string& type_name) {
  const bool integer = type_name.find("INT") != std::string::npos;
  const bool number =
      integer || type_name.find("FLOAT") != std::string::npos || type_name.find("NUMBER") != std::string::npos;
  return CLI::Validator(
      [integer, number](std::string& value) -> std::string {
        std::string problem;
        if (value.empty()) return "the value is empty";
        if (integer) {
          if (!grainscale::parse_decimal_integer(value, problem)) return "'" + value + "' " + problem;
        } else if (number && !grainscale::parse_decimal(value, problem)) {
          return "'" + value + "' " + problem;
        }
        return std::string();
      },
      "", "strict value");
}

void apply_strict_values(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    if (option->get_type_size_max() > 0) option->check(strict_value(option->get_type_name()));
  }
  for (CLI::App* sub : app.get_subcommands({})) apply_strict_values(*sub);
}

// The verb and its sub-verbs as parsed ("materials list"), for the flag table of cli_support.cpp.
std::string verb_path(const CLI::App& app) {
  std::string path;
  for (const CLI::App* a = &app; !a->get_subcommands().empty();) {
    a = a->get_subcommands().front();
    path += (path.empty() ? "" : " ") + a->get_name();
  }
  return path;
}

std::string verb_of(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] != '-') return argv[i];
  }
  return "grainscale";
}

int run(int argc, char** argv) {
  CLI::App app{
      "grainscale: scale a granular system to lab size and keep its dynamics\n"
      "(Pöschel, Saluëña & Schwager, PRE 64, 011308 (2001))",
      "grainscale"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("grainscale ") + grainscale::kVersion);
  grainscale::cli::add_collide_command(app);
  grainscale::cli::add_simulate_command(app);
  grainscale::cli::add_materials_command(app);
  grainscale::cli::add_accuracy_command(app);
  grainscale::cli::add_scale_command(app);
  grainscale::cli::add_match_command(app);
  grainscale::cli::add_plan_command(app);
  grainscale::cli::add_fit_damping_command(app);
  apply_strict_values(app);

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
    // Messages quote names and values from files: escaped like every text output.
    const std::string message = grainscale::cli::message_naming_flag(e, verb_path(app));
    std::cerr << "grainscale: error: " << grainscale::escape_control_characters(message) << '\n';
    return 2;
  } catch (const grainscale::Error& e) {
    std::cerr << "grainscale: failed: " << grainscale::escape_control_characters(e.what()) << '\n';
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "grainscale: failed: out of memory while running '" << verb_of(argc, argv)
              << "' (the input is too large for the memory available)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "grainscale: internal error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Under a file-size limit (ulimit -f, as batch schedulers set) a write fails with EFBIG, which
  // is reported and cleaned up, instead of SIGXFSZ killing the process mid-write.
  std::signal(SIGXFSZ, SIG_IGN);
  return finish_standard_output(run(argc, argv));
}
