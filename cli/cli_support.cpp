#include "cli_support.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <iostream>

#include <algorithm>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "grainscale/file_output.hpp"
#include "grainscale/resolver.hpp"

namespace grainscale::cli {

namespace {

// A field's flag. With `prefix`, the flag goes before the library's message ("--rel-tols: rel_tol
// = ..."): the flag takes a list and the message names one element. Otherwise it replaces the
// first mention of the field as a word ("rel_tol = 0 ..." -> "--rel-tol = 0 ..."), or goes before
// the message when it does not mention it.
struct FlagOfField {
  const char* verb;  ///< "" for every verb
  const char* field;
  const char* flag;
  bool prefix = false;
};

const FlagOfField kFlagOfField[] = {
    {"", "busy_timeout_ms", "--busy-timeout-ms"},
    {"", "user_db_path", "--db"},
    {"collide", "body 1 youngs_modulus", "--youngs"},
    {"collide", "body 1 poisson_ratio", "--poisson"},
    {"collide", "body 1 density", "--density"},
    {"collide", "body 1 damping", "--damping"},
    {"collide", "body 2 youngs_modulus", "--youngs2"},
    {"collide", "body 2 poisson_ratio", "--poisson2"},
    {"collide", "body 2 density", "--density2"},
    {"collide", "body 2 damping", "--damping2"},
    {"collide", "rel_tol", "--rel-tol"},
    {"collide", "max_steps", "--max-steps"},
    {"accuracy", "betas", "--betas"},
    {"accuracy", "beta", "--beta"},
    {"accuracy", "rel_tol", "--rel-tols", true},
    {"accuracy", "verlet_steps", "--verlet-steps", true},
    {"accuracy", "timing_budget_s", "--timing-budget"},
    {"materials list", "category", "--category"},
    {"materials list", "youngs_modulus_pa", "--youngs-min/--youngs-max"},
    {"materials list", "density_kg_m3", "--density-min/--density-max"},
    {"simulate", "ranks", "--ranks"},
    {"match", "category", "--category"},
    {"plan", "category", "--category"},
};

bool is_word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

// Where `word` first stands as a whole word in `text`, else npos.
std::size_t find_word(const std::string& text, const std::string& word) {
  for (std::size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const std::size_t end = at + word.size();
    if ((at == 0 || !is_word_char(text[at - 1])) && (end == text.size() || !is_word_char(text[end]))) return at;
  }
  return std::string::npos;
}

}  // namespace

std::string message_naming_flag(const InputError& e, const std::string& verb) {
  const std::string what = e.what();
  const std::string& field = e.field();
  if (field.empty()) return what;
  for (const FlagOfField& row : kFlagOfField) {
    if (field != row.field || (*row.verb && verb != row.verb)) continue;
    const std::size_t at = row.prefix ? std::string::npos : find_word(what, field);
    if (at == std::string::npos) return std::string(row.flag) + ": " + what;
    return what.substr(0, at) + row.flag + what.substr(at + field.size());
  }
  return what;
}

nlohmann::json json_or_null(std::optional<double> value) {
  if (!value || !std::isfinite(*value)) return nullptr;
  return *value;
}

void print_json(const nlohmann::json& doc) { std::cout << doc.dump(2) << '\n'; }

void write_file_atomically(const std::string& path, const std::string& content) {
  grainscale::write_file_atomically(path, content, ExistingFile::replace);
}

void write_output_file(const std::string& flag, const std::string& path, const std::string& content, bool force) {
  if (!force && path_exists(path)) refuse_to_overwrite(flag, path);
  try {
    grainscale::write_file_atomically(path, content, force ? ExistingFile::replace : ExistingFile::refuse);
  } catch (const InputError&) {
    refuse_to_overwrite(flag, path);  // created by someone else while we computed
  }
}

void refuse_to_overwrite(const std::string& flag, const std::string& path) {
  throw InputError(flag + " " + path + ": the file already exists; use --force to replace it");
}

void check_output_file(const std::string& flag, const std::string& path, bool force) {
  if (!force && path_exists(path)) refuse_to_overwrite(flag, path);
}

MaterialDatabaseOptions material_db_options(const MaterialDbFlags& flags) {
  // An empty --db is refused by the flag grammar (cli/main.cpp); an empty variable would silently
  // mean the default database, into which a write would then go.
  const char* env = std::getenv("GRAINSCALE_DB");
  if (!flags.db && env && !*env) {
    throw InputError("GRAINSCALE_DB is set but empty: give a database file, or unset it to use the default");
  }
  MaterialDatabaseOptions options;
  options.user_db_path = default_user_db_path(flags.db);
  options.create_parent_directories = is_default_user_db_location(flags.db);
  options.busy_timeout_ms = flags.busy_timeout_ms;
  options.validate();
  return options;
}

MaterialDatabase open_materials_for_reading(const MaterialDbFlags& flags) {
  MaterialDatabaseOptions options = material_db_options(flags);
  try {
    MaterialDatabase db(options);
    if (options.user_db_path && !db.has_user_db() && !options.create_parent_directories) {
      std::cerr << "grainscale: note: user database '" << *options.user_db_path
                << "' does not exist (yet); using the shipped materials only\n";
    }
    return db;
  } catch (const DatabaseLockedError&) {
    throw;  // a transient lock, not a bad file: the shipped rows alone would look like "no user rows"
  } catch (const DatabaseError& e) {
    std::cerr << "grainscale: warning: " << e.what() << "\n"
              << "grainscale: warning: ignoring the user database; using the shipped materials only\n";
    options.user_db_path.reset();
    return MaterialDatabase(options);
  }
}

MaterialDatabase open_materials_for_writing(const MaterialDbFlags& flags) {
  return MaterialDatabase(material_db_options(flags));
}

MaterialResolver cli_material_resolver(const MaterialDbFlags& flags) {
  return database_material_resolver(std::make_shared<const MaterialDatabase>(open_materials_for_reading(flags)));
}

std::string short_number(double value, int digits) { return format_significant(value, digits); }

void require_top(long top) {
  if (top < 1 || top > 1000) {
    throw InputError("--top = " + std::to_string(top) + " is out of range: must lie in [1, 1000]");
  }
}

void require_category(const std::optional<std::string>& category) {
  if (!category) return;
  const std::vector<std::string>& all = material_categories();
  if (std::find(all.begin(), all.end(), *category) != all.end()) return;
  std::string list;
  for (const std::string& a : all) list += (list.empty() ? "" : ", ") + a;
  throw InputError("--category = \"" + *category + "\" is not a material category; allowed: " + list);
}

RestitutionModel restitution_model_from_flag(const std::string& name) {
  RestitutionModel m;
  if (name == "master-curve") m.source = RestitutionModel::Source::master_curve;
  else if (name == "solver") m.source = RestitutionModel::Source::solver;
  else m.source = RestitutionModel::Source::automatic;
  return m;
}

EndCriterion end_criterion_from(const std::optional<std::string>& flag, const Scene* scene) {
  if (flag) return *flag == "overlap" ? EndCriterion::overlap : EndCriterion::force;
  if (scene && scene->criterion) return *scene->criterion;
  return kDefaultEndCriterion;
}

void add_uncertainty_options(CLI::App* cmd, int& samples, unsigned long long& seed, double& tolerance) {
  cmd->add_option("--samples", samples,
                  "Monte Carlo samples of the data uncertainty, in [0, 1e6] (0: none; docs/ranking.md)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", seed, "seed of those samples, an integer >= 0 (the same seed gives the same output)")
      ->check(CLI::Validator(
          [](const std::string& text) {
            return !text.empty() && text.find_first_not_of("0123456789") == std::string::npos
                       ? std::string()
                       : "= " + text + " is not allowed: must be a decimal integer >= 0";
          },
          "integer >= 0"))
      ->capture_default_str();
  cmd->add_option("--tolerance", tolerance, "a condition counts as met within this relative mismatch, in (0, 1)")
      ->check(CLI::Validator(
          [](const std::string& text) {
            std::string problem;
            const std::optional<double> v = parse_decimal(text, problem);
            if (!v) return "'" + text + "' " + problem;
            if (!(*v > 0.0 && *v < 1.0)) return "= " + text + " is out of range: must lie in (0, 1)";
            return std::string();
          },
          "in (0, 1)"))
      ->capture_default_str();
}

std::string criterion_help() {
  return std::string(
             "end of a collision: force (the contact force returns to zero: the bodies separate) or "
             "overlap (the overlap returns to zero); default: the scene's /criterion, else ") +
         to_string(kDefaultEndCriterion);
}

}  // namespace grainscale::cli
