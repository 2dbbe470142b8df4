// grainscale materials: list/show/search the shipped and user materials, add/import into the user
// database, export. See docs/materials.md.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/error.hpp"
#include "grainscale/material_reports.hpp"
#include "grainscale/material_database.hpp"
#include "grainscale/material_formats.hpp"
#include "grainscale/terminal_text.hpp"

namespace grainscale::cli {
namespace {

struct ListArgs {
  std::optional<std::string> category;
  std::string origin = "all";
  std::optional<double> youngs_min, youngs_max, density_min, density_max;
  bool json = false;
};

struct ShowArgs {
  std::string name;
  bool json = false;
};

struct SearchArgs {
  std::optional<double> elastic_constant;
  std::optional<double> tolerance;
  int top = 10;
  bool json = false;
};

struct AddArgs {
  std::string name, aliases, category, source, notes;
  std::optional<double> youngs, poisson, density, damping, friction, surface_energy;
  std::optional<double> restitution, restitution_speed, restitution_radius;
  std::string damping_source, friction_source, surface_energy_source, restitution_source;
};

struct ExportArgs {
  std::string format = "csv";
  std::string origin = "all";
  std::string output;
  bool force = false;
};

struct MaterialsArgs {
  MaterialDbFlags db;
  ListArgs list;
  ShowArgs show;
  SearchArgs search;
  AddArgs add;
  std::string import_file;
  ExportArgs exported;
};

std::optional<MaterialOrigin> origin_of(const std::string& s) {
  if (s == "shipped") return MaterialOrigin::shipped;
  if (s == "user") return MaterialOrigin::user;
  return std::nullopt;
}

std::string or_dash(const std::optional<double>& v, int digits = 6) {
  return v ? short_number(*v, digits) : std::string("-");
}

std::size_t name_width(const std::vector<Material>& ms, std::size_t floor = 4) {
  std::size_t w = floor;
  for (const auto& m : ms) w = std::max(w, m.name.size());
  return std::min<std::size_t>(w, 60);
}

// Text from the database (names, sources, notes) as printed in a table: control characters
// escaped, so a row another tool wrote cannot drive the terminal (JSON escapes them itself).
std::string safe(const std::string& text) { return escape_control_characters(text); }

// ---- list ----------------------------------------------------------------------------------

void run_list(const MaterialsArgs& a) {
  const MaterialDatabase db = open_materials_for_reading(a.db);
  MaterialFilter filter;
  filter.category = a.list.category;
  filter.origin = origin_of(a.list.origin);
  filter.youngs_modulus_pa = {a.list.youngs_min, a.list.youngs_max};
  filter.density_kg_m3 = {a.list.density_min, a.list.density_max};
  filter.validate();
  const std::vector<Material> ms = db.list(filter);
  if (a.list.json) {
    std::cout << materials_to_json(ms) << '\n';
    return;
  }
  const int w = static_cast<int>(name_width(ms));
  std::printf("%-*s  %-9s  %11s  %6s  %12s  %12s  %s\n", w, "NAME", "CATEGORY", "Y [Pa]", "nu", "rho [kg/m^3]",
              "K [m^2/s^2]", "ORIGIN");
  for (const auto& m : ms) {
    std::printf("%-*s  %-9s  %11s  %6s  %12s  %12s  %s\n", w, safe(m.name).c_str(), safe(m.category).c_str(),
                short_number(m.youngs_modulus_pa, 4).c_str(), or_dash(m.poisson_ratio, 4).c_str(),
                short_number(m.density_kg_m3, 5).c_str(), or_dash(m.elastic_constant_m2_s2(), 4).c_str(),
                to_string(m.origin));
  }
  std::printf("%zu material%s. Sources and details: grainscale materials show NAME\n", ms.size(),
              ms.size() == 1 ? "" : "s");
}

// ---- show ----------------------------------------------------------------------------------

void run_show(const MaterialsArgs& a) {
  const MaterialDatabase db = open_materials_for_reading(a.db);
  const Material m = db.get(a.show.name);
  const std::vector<RestitutionRecord> measured = db.restitution_measurements(m.name);
  if (a.show.json) {
    std::cout << material_details_json(m, measured) << '\n';
    return;
  }
  auto line = [](const char* label, const std::string& value) {
    std::printf("  %-22s %s\n", label, safe(value).c_str());
  };
  auto quantity = [](const std::optional<double>& v, const char* unit) {
    return v ? short_number(*v) + (*unit ? " " : "") + unit : std::string("unknown");
  };
  auto text = [](const std::string& s) { return s.empty() ? std::string("-") : s; };
  std::string aliases;
  for (const auto& al : m.aliases) aliases += (aliases.empty() ? "" : "; ") + al;
  std::printf("%s  (%s, %s)\n", safe(m.name).c_str(), safe(m.category).c_str(), to_string(m.origin));
  line("aliases", text(aliases));
  line("Young's modulus Y", quantity(m.youngs_modulus_pa, "Pa"));
  line("Poisson ratio nu", quantity(m.poisson_ratio, ""));
  line("density rho", quantity(m.density_kg_m3, "kg/m^3"));
  line("K = Y/(rho(1-nu^2))", m.elastic_constant_m2_s2() ? quantity(m.elastic_constant_m2_s2(), "m^2/s^2")
                                                         : std::string("unknown (no Poisson ratio)"));
  line("source (Y, nu, rho)", m.source);
  line("damping A", quantity(m.damping_s, "s") +
                        (m.damping_uncertainty_s ? " +/- " + quantity(m.damping_uncertainty_s, "s") : std::string()) +
                        (m.damping_flag.empty() ? std::string() : " (fit flag: " + m.damping_flag + ")"));
  if (!m.damping_source.empty()) line("  source", m.damping_source);
  line("friction mu", quantity(m.friction, ""));
  if (!m.friction_source.empty()) line("  source", m.friction_source);
  line("surface energy gamma", quantity(m.surface_energy_j_m2, "J/m^2"));
  if (!m.surface_energy_source.empty()) line("  source", m.surface_energy_source);
  if (m.restitution) {
    std::string r = short_number(m.restitution->value);
    r += " (impact speed " + quantity(m.restitution->speed_m_s, "m/s") + ", radius " +
         quantity(m.restitution->radius_m, "m") + ")";
    line("restitution e", r);
  } else {
    line("restitution e", "unknown");
  }
  if (!m.restitution_source.empty()) line("  source", m.restitution_source);
  line("yield strength",
       quantity(m.yield_strength_pa, "Pa") + (m.yield_strength_uncertainty_pa
                                                  ? " +/- " + quantity(m.yield_strength_uncertainty_pa, "Pa")
                                                  : std::string()));
  if (!m.yield_strength_source.empty()) line("  source", m.yield_strength_source);
  line("notes", text(m.notes));
  std::size_t fittable = 0;
  for (const RestitutionRecord& r : measured) fittable += r.fittable();
  std::printf("  restitution measurements: %zu (%zu with impact speed and radius, which a damping fit needs)\n",
              measured.size(), fittable);
  for (const RestitutionRecord& r : measured) {
    const std::string against = r.counterpart_kind == "same"   ? "an equal sphere"
                                : r.counterpart_kind == "wall" ? "a wall of " + r.counterpart
                                                               : "a sphere of " + r.counterpart;
    std::printf("    e = %s%s on %s, speed %s, radius %s  %s\n      %s\n", short_number(r.restitution).c_str(),
                r.restitution_uncertainty ? (" +/- " + short_number(*r.restitution_uncertainty)).c_str() : "",
                safe(against).c_str(), quantity(r.impact_speed_m_s, "m/s").c_str(), quantity(r.radius_m, "m").c_str(),
                safe(r.provenance).c_str(), safe(r.source).c_str());
  }
}

// ---- search --------------------------------------------------------------------------------

std::string signed_number(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%+.*f", digits, v);
  return buf;
}

void run_search(const MaterialsArgs& a) {
  const SearchArgs& s = a.search;
  if (!s.elastic_constant) throw InputError("--elastic-constant is required: the target K in m^2/s^2");
  require_positive("--elastic-constant", *s.elastic_constant, "m^2/s^2");
  if (s.tolerance) require_positive("--tolerance", *s.tolerance, "");
  if (s.top < 1) throw InputError("--top = " + std::to_string(s.top) + " is out of range: must be >= 1");
  const MaterialDatabase db = open_materials_for_reading(a.db);
  const auto matches = db.search_by_elastic_constant(*s.elastic_constant, s.tolerance, static_cast<std::size_t>(s.top));
  const std::vector<std::string> skipped = materials_without_poisson_ratio(db);
  if (s.json) {
    std::cout << elastic_search_json(*s.elastic_constant, s.tolerance, matches, skipped) << '\n';
    return;
  }
  std::printf("Materials closest to K = %s m^2/s^2, ranked by |ln(K / K_target)|",
              short_number(*s.elastic_constant).c_str());
  if (s.tolerance) std::printf(", within a factor %s", short_number(1.0 + *s.tolerance).c_str());
  std::printf("\n");
  std::vector<Material> names;
  for (const auto& m : matches) names.push_back(m.material);
  const int w = static_cast<int>(name_width(names));
  std::printf("  %3s  %-*s  %-9s  %12s  %10s  %9s  %s\n", "#", w, "NAME", "CATEGORY", "K [m^2/s^2]", "ln(K/Kt)",
              "MISMATCH", "ORIGIN");
  int rank = 0;
  for (const auto& m : matches) {
    std::printf("  %3d  %-*s  %-9s  %12s  %10s  %8s%%  %s\n", ++rank, w, safe(m.material.name).c_str(),
                safe(m.material.category).c_str(), short_number(m.elastic_constant_m2_s2, 5).c_str(),
                signed_number(m.log_ratio, 4).c_str(), signed_number(m.mismatch_percent, 1).c_str(),
                to_string(m.material.origin));
  }
  if (matches.empty()) std::printf("  (no material within the tolerance)\n");
  if (!skipped.empty()) {
    std::printf("  %zu material%s without a Poisson ratio (K unknown) were not ranked:", skipped.size(),
                skipped.size() == 1 ? "" : "s");
    for (std::size_t i = 0; i < skipped.size(); ++i) std::printf("%s %s", i ? ";" : "", safe(skipped[i]).c_str());
    std::printf("\n");
  }
}

// ---- add -----------------------------------------------------------------------------------

bool is_word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// The library names fields (youngs_modulus_pa); the user typed flags (--youngs).
std::string fields_to_flags(std::string message) {
  static const std::vector<std::pair<std::string, std::string>> map{{"name", "--name"},
                                                                    {"aliases", "--aliases"},
                                                                    {"category", "--category"},
                                                                    {"youngs_modulus_pa", "--youngs"},
                                                                    {"poisson_ratio", "--poisson"},
                                                                    {"density_kg_m3", "--density"},
                                                                    {"damping_s", "--damping"},
                                                                    {"damping_source", "--damping-source"},
                                                                    {"friction", "--friction"},
                                                                    {"friction_source", "--friction-source"},
                                                                    {"surface_energy_j_m2", "--surface-energy"},
                                                                    {"surface_energy_source",
                                                                     "--surface-energy-source"},
                                                                    {"restitution", "--restitution"},
                                                                    {"restitution_speed_m_s", "--restitution-speed"},
                                                                    {"restitution_radius_m", "--restitution-radius"},
                                                                    {"restitution_source", "--restitution-source"},
                                                                    {"source", "--source"},
                                                                    {"notes", "--notes"}};
  // Field names sit before the first ':' or quote (values are quoted): the leading word, and
  // column names (they contain '_') such as in "damping_s is set but damping_source is empty".
  const std::size_t limit = std::min({message.find('\''), message.find(':'), message.size()});
  std::string out;
  std::size_t i = 0;
  while (i < message.size()) {
    if (i < limit && is_word_char(message[i]) && (i == 0 || !is_word_char(message[i - 1]))) {
      std::size_t j = i;
      while (j < message.size() && is_word_char(message[j])) ++j;
      const std::string word = message.substr(i, j - i);
      const auto it = std::find_if(map.begin(), map.end(), [&](const auto& p) { return p.first == word; });
      const bool is_field = it != map.end() && (i == 0 || word.find('_') != std::string::npos);
      out += is_field ? it->second : word;
      i = j;
    } else {
      out += message[i++];
    }
  }
  return out;
}

std::vector<std::string> split_semicolons(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (!s.empty()) {
    const std::size_t end = s.find(';', start);
    std::string part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
    // Tolerate "a; b" on the command line.
    while (!part.empty() && part.front() == ' ') part.erase(0, 1);
    while (!part.empty() && part.back() == ' ') part.pop_back();
    if (!part.empty()) out.push_back(part);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

void run_add(const MaterialsArgs& a) {
  const AddArgs& f = a.add;
  if (!f.youngs) throw InputError("--youngs is required: Young's modulus Y in Pa");
  if (!f.density) throw InputError("--density is required: the density rho in kg/m^3");
  if (!f.restitution && (f.restitution_speed || f.restitution_radius)) {
    throw InputError(std::string(f.restitution_speed ? "--restitution-speed" : "--restitution-radius") +
                     " needs --restitution (the measured value those conditions belong to)");
  }
  Material m;
  m.name = f.name;
  m.aliases = split_semicolons(f.aliases);
  m.category = f.category;
  m.youngs_modulus_pa = *f.youngs;
  m.poisson_ratio = f.poisson;
  m.density_kg_m3 = *f.density;
  m.damping_s = f.damping;
  m.damping_source = f.damping_source;
  m.friction = f.friction;
  m.friction_source = f.friction_source;
  m.surface_energy_j_m2 = f.surface_energy;
  m.surface_energy_source = f.surface_energy_source;
  if (f.restitution) m.restitution = MeasuredRestitution{*f.restitution, f.restitution_speed, f.restitution_radius};
  m.restitution_source = f.restitution_source;
  m.source = f.source;
  m.notes = f.notes;
  m.origin = MaterialOrigin::user;
  try {
    m.validate();
  } catch (const InputError& e) {
    throw InputError(fields_to_flags(e.what()));
  }
  MaterialDatabase db = open_materials_for_writing(a.db);
  db.add(m);
  std::cout << "added '" << m.name << "' to user database " << *db.user_db_path() << '\n';
}

// ---- import / export ------------------------------------------------------------------------

void run_import(const MaterialsArgs& a) {
  MaterialDatabase db = open_materials_for_writing(a.db);
  const std::size_t n = db.import_file(a.import_file);
  std::cout << "imported " << n << " material" << (n == 1 ? "" : "s") << " from " << a.import_file
            << " into user database " << *db.user_db_path() << '\n';
}

void run_export(const MaterialsArgs& a) {
  if (!a.exported.output.empty()) check_output_file("--output", a.exported.output, a.exported.force);
  const MaterialDatabase db = open_materials_for_reading(a.db);
  MaterialFilter filter;
  filter.origin = origin_of(a.exported.origin);
  const auto ms = db.list(filter);
  const std::string text = a.exported.format == "json" ? materials_to_json(ms) + "\n" : materials_to_csv(ms);
  if (a.exported.output.empty()) {
    std::cout << text;
  } else {
    write_output_file("--output", a.exported.output, text, a.exported.force);
    std::cerr << "exported " << ms.size() << " materials to " << a.exported.output << '\n';
  }
}

std::string category_help() {
  std::string s;
  for (const auto& c : material_categories()) s += (s.empty() ? "" : ", ") + c;
  return s;
}

}  // namespace

void add_materials_command(CLI::App& app) {
  auto args = std::make_shared<MaterialsArgs>();
  CLI::App* cmd =
      app.add_subcommand("materials",
                         "The materials database: the shipped table (built into grainscale, read-only) plus your own\n"
                         "additions in a user database (--db PATH, else $GRAINSCALE_DB, else\n"
                         "$XDG_DATA_HOME/grainscale/materials.db or ~/.local/share/grainscale/materials.db).\n"
                         "Examples: grainscale materials show plexiglass\n"
                         "          grainscale materials search --elastic-constant 2.92e6");
  cmd->require_subcommand(1);
  // Unknown options of a subcommand fall through to this level, so --db works in any position.
  cmd->fallthrough();
  cmd->add_option("--db", args->db.db,
                  "user database file (default: $GRAINSCALE_DB, else the XDG data directory); read-only verbs "
                  "warn and use the shipped data alone when it is unusable");
  cmd->add_option("--busy-timeout-ms", args->db.busy_timeout_ms,
                  "how long a write waits for another process's write transaction [ms], in [0, 600000]")
      ->capture_default_str();

  CLI::App* list = cmd->add_subcommand("list", "List materials as a table (or --json), optionally filtered.");
  list->add_option("--category", args->list.category, "only this category: " + category_help());
  list->add_option("--origin", args->list.origin, "only shipped or user rows, or all")
      ->check(CLI::IsMember({"all", "shipped", "user"}))
      ->capture_default_str();
  list->add_option("--youngs-min", args->list.youngs_min, "smallest Young's modulus [Pa]");
  list->add_option("--youngs-max", args->list.youngs_max, "largest Young's modulus [Pa]");
  list->add_option("--density-min", args->list.density_min, "smallest density [kg/m^3]");
  list->add_option("--density-max", args->list.density_max, "largest density [kg/m^3]");
  list->add_flag("--json", args->list.json, "print one JSON document {count, materials: [...]} on stdout");
  list->callback([args] { run_list(*args); });

  CLI::App* show = cmd->add_subcommand("show", "Show one material with every value and its source.");
  show->add_option("name", args->show.name, "name or alias (case-insensitive)")->required();
  show->add_flag("--json", args->show.json, "print the material as one JSON object");
  show->callback([args] { run_show(*args); });

  CLI::App* search = cmd->add_subcommand(
      "search",
      "Rank materials by their elastic constant K = Y/(rho(1-nu^2)) against a target, closest first\n"
      "by |ln(K/K_target)|; the mismatch is given as that log-ratio and in percent. Materials without\n"
      "a Poisson ratio have no K and are listed as not ranked.");
  search->add_option("--elastic-constant", args->search.elastic_constant, "target K [m^2/s^2], > 0")->required();
  search->add_option("--tolerance", args->search.tolerance,
                     "keep only materials within a factor (1 + REL) of the target either way, REL > 0");
  search->add_option("--top", args->search.top, "show at most N materials, N >= 1")->capture_default_str();
  search->add_flag("--json", args->search.json, "print one JSON document on stdout");
  search->callback([args] { run_search(*args); });

  CLI::App* add = cmd->add_subcommand(
      "add",
      "Add one material to the user database (created on first use). Every value needs its source.\n"
      "Example: grainscale materials add --name 'my PMMA' --category polymer --youngs 3.1e9 \\\n"
      "           --poisson 0.37 --density 1190 --source 'supplier data sheet, 2024'");
  add->add_option("--name", args->add.name, "unique name (names and aliases are unique, ignoring case)")->required();
  add->add_option("--aliases", args->add.aliases, "other names, separated by ';'");
  add->add_option("--category", args->add.category, "one of " + category_help())->required();
  add->add_option("--youngs", args->add.youngs, "Young's modulus Y [Pa], > 0 (column youngs_modulus_pa)");
  add->add_option("--poisson", args->add.poisson, "Poisson ratio nu in (-1, 0.5); omit when unknown");
  add->add_option("--density", args->add.density, "density rho [kg/m^3], > 0 (column density_kg_m3)");
  add->add_option("--damping", args->add.damping, "dissipative constant A [s], >= 0 (column damping_s)");
  add->add_option("--damping-source", args->add.damping_source, "source of --damping (required with it)");
  add->add_option("--friction", args->add.friction, "Coulomb friction coefficient mu, >= 0");
  add->add_option("--friction-source", args->add.friction_source, "source of --friction (required with it)");
  add->add_option("--surface-energy", args->add.surface_energy, "JKR surface energy gamma [J/m^2], >= 0");
  add->add_option("--surface-energy-source", args->add.surface_energy_source,
                  "source of --surface-energy (required with it)");
  add->add_option("--restitution", args->add.restitution, "measured normal coefficient of restitution, in (0, 1]");
  add->add_option("--restitution-speed", args->add.restitution_speed, "impact speed of that measurement [m/s], > 0");
  add->add_option("--restitution-radius", args->add.restitution_radius, "sphere radius of that measurement [m], > 0");
  add->add_option("--restitution-source", args->add.restitution_source, "source of --restitution (required with it)");
  add->add_option("--source", args->add.source, "source of Y, nu and rho")->required();
  add->add_option("--notes", args->add.notes, "caveats");
  add->callback([args] { run_add(*args); });

  CLI::App* import = cmd->add_subcommand(
      "import",
      "Add every material of a CSV file (the shipped file's columns, see docs/materials.md) or a JSON\n"
      "file (as written by export --format json) to the user database, in one transaction: one\n"
      "invalid row imports nothing, and the error names the row and the field.");
  import->add_option("file", args->import_file, "FILE.csv or FILE.json")->required();
  import->callback([args] { run_import(*args);
});

CLI::App* exported = cmd->add_subcommand("export", "Write materials as CSV (importable) or JSON, to stdout or a file.");
exported->add_option("--format", args->exported.format, "csv or json")
    ->check(CLI::IsMember({"csv", "json"}))
    ->capture_default_str();
exported->add_option("--origin", args->exported.origin, "all, shipped or user rows")
    ->check(CLI::IsMember({"all", "shipped", "user"}))
    ->capture_default_str();
exported->add_option("--output", args->exported.output,
                     "write to this file instead of stdout (atomically: a failed write leaves no partial\n"
                     "file); an existing file is refused unless --force is given");
exported->add_flag("--force", args->exported.force, "replace an existing --output file");
exported->callback([args] { run_export(*args); });
}  // namespace grainscale::cli

}  // namespace grainscale::cli
