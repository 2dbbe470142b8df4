// Shared helpers of the command-line verbs: option checks that name the flag, JSON output,
// atomic file writes.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "grainscale/error.hpp"
#include "grainscale/master_curve.hpp"
#include "grainscale/material_database.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/validation.hpp"  // require_positive("--flag", ...): the one range check

namespace grainscale::cli {

/// The message of `e` as the CLI prints it (cli/main.cpp): the one table from the fields of
/// library errors (InputError::field()) to the flags that set them puts the flag of its field
/// for `verb` ("collide", "materials list", ...) where the message names the field; unchanged
/// when the table has no row. Library messages name fields, never flags.
std::string message_naming_flag(const InputError& e, const std::string& verb);

/// Number as JSON, or null when empty.
nlohmann::json json_or_null(std::optional<double> value);

/// Prints one JSON document (indented) to stdout.
void print_json(const nlohmann::json& doc);

/// Writes `content` to `path` via a temporary file in the same directory and a rename, so a
/// failure never leaves a half-written file (grainscale/file_output.hpp); replaces an existing
/// file. Throws grainscale::Error on failure.
void write_file_atomically(const std::string& path, const std::string& content);

/// For output files named by a flag whose convention is "refuse unless --force" (collide
/// --trajectory, materials export --output): check_output_file() before the work starts, then
/// write_output_file() (atomic; an existing file is an InputError naming the flag and --force).
void check_output_file(const std::string& flag, const std::string& path, bool force);
void write_output_file(const std::string& flag, const std::string& path, const std::string& content, bool force);
[[noreturn]] void refuse_to_overwrite(const std::string& flag, const std::string& path);

/// Where the materials come from: the --db flag (else $GRAINSCALE_DB, else the XDG default) and
/// the busy timeout for the user database.
struct MaterialDbFlags {
  std::optional<std::string> db;
  int busy_timeout_ms = MaterialDatabaseOptions{}.busy_timeout_ms;
};

MaterialDatabaseOptions material_db_options(const MaterialDbFlags& flags);

/// For verbs that only read: a user database that cannot be used (corrupt, newer schema, ...) is
/// reported on stderr as a warning and the shipped materials are used alone. A locked one is an
/// error (DatabaseLockedError, exit 1), as for writes.
MaterialDatabase open_materials_for_reading(const MaterialDbFlags& flags);
/// For verbs that write: any problem with the user database is an error (DatabaseError, exit 1).
MaterialDatabase open_materials_for_writing(const MaterialDbFlags& flags);

/// Scene material names resolved through the materials database (read-only use, see above).
MaterialResolver cli_material_resolver(const MaterialDbFlags& flags);

/// --top N in [1, 1000] (match, plan).
void require_top(long top);
/// --category: one of material_categories().
void require_category(const std::optional<std::string>& category);
/// --restitution automatic | master-curve | solver (CLI11 checks the value).
RestitutionModel restitution_model_from_flag(const std::string& name);

/// --criterion overlap | force (CLI11 checks the value): the flag, else the scene's /criterion,
/// else kDefaultEndCriterion. One rule for every verb that solves a collision.
EndCriterion end_criterion_from(const std::optional<std::string>& flag, const Scene* scene = nullptr);
/// The help text of --criterion, naming the default.
std::string criterion_help();

/// --samples N (Monte Carlo samples of the data uncertainty, [0, 1e6]), --seed S, --tolerance REL
/// ((0, 1)) of match and plan (docs/ranking.md); MatchOptions::validate() checks the ranges.
void add_uncertainty_options(CLI::App* cmd, int& samples, unsigned long long& seed, double& tolerance);

/// "%.6g"-style short number for tables.
std::string short_number(double value, int digits = 6);

}  // namespace grainscale::cli
