// grainscale simulate: verify the scaling laws by simulation on LAMMPS (the paper's Fig. 2).
#include <CLI/CLI.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/terminal_text.hpp"
#include "grainscale/density_profile.hpp"
#include "grainscale/error.hpp"
#include "grainscale/input_file.hpp"
#include "grainscale/lammps.hpp"
#include "grainscale/numeric_format.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/similarity.hpp"

namespace grainscale::cli {
namespace {

struct SimulateArgs {
  std::string scene;
  std::vector<double> alphas;
  std::string scaling = "both";
  std::vector<std::string> cases;
  std::optional<double> duration;
  int ranks = 1;
  std::string export_dir;
  std::string workdir;
  std::string svg;
  std::string lmp = "lmp";
  std::optional<int> size_classes;
  std::optional<std::string> criterion;
  std::optional<double> steps_per_collision;
  std::string compare_with;
  std::optional<std::string> lammps_version;
  int seeds = 1;
  bool json = false;
  bool force = false;
  MaterialDbFlags db;
};

struct Case {
  Scaling scaling = Scaling::correct;
  double alpha = 1.0;
  bool original = false;
  std::string label;
  std::string dir;
};

std::string case_label(const Case& c) {
  if (c.original) return "original";
  return std::string(to_string(c.scaling)) + " alpha=" + short_number(c.alpha, 8);
}

std::string dir_name(const Case& c) {
  if (c.original) return "original";
  std::string a = short_number(c.alpha, 8);
  for (char& ch : a) {
    if (ch == '/' || ch == ' ') ch = '_';
  }
  return std::string(to_string(c.scaling)) + "_alpha_" + a;
}

std::vector<Case> cases_of(const SimulateArgs& a, double scene_alpha) {
  std::vector<Case> out;
  Case original;
  original.original = true;
  out.push_back(original);
  auto add = [&](Scaling s, double alpha) {
    for (const Case& c : out) {
      if (!c.original && c.scaling == s && c.alpha == alpha) return;
    }
    Case c;
    c.scaling = s;
    c.alpha = alpha;
    out.push_back(c);
  };
  std::vector<double> alphas = a.alphas;
  if (alphas.empty() && a.cases.empty()) alphas.push_back(scene_alpha);
  for (double alpha : alphas) {
    if (!(std::isfinite(alpha) && alpha > 0 && alpha != 1.0 && alpha >= 1e-4 && alpha <= 1e4)) {
      throw InputError("--alpha = " + short_number(alpha, 17) +
                       " is out of range: must lie in [1e-4, 1e4] and differ from 1 (the original is always run)");
    }
    if (a.scaling != "naive") add(Scaling::correct, alpha);
    if (a.scaling != "correct") add(Scaling::naive, alpha);
  }
  for (const std::string& spec : a.cases) {
    const auto colon = spec.find(':');
    const std::string mode = spec.substr(0, colon);
    double alpha = 0.0;
    bool ok = colon != std::string::npos && (mode == "correct" || mode == "naive");
    if (ok) {
      std::string problem;
      const std::optional<double> value = parse_decimal(spec.substr(colon + 1), problem);
      alpha = value.value_or(0.0);
      ok = value && alpha >= 1e-4 && alpha <= 1e4 && alpha != 1.0;
    }
    if (!ok) {
      throw InputError("--case = \"" + spec +
                       "\" is invalid: must be correct:ALPHA or naive:ALPHA with ALPHA in [1e-4, 1e4], not 1");
    }
    add(mode == "correct" ? Scaling::correct : Scaling::naive, alpha);
  }
  for (Case& c : out) c.label = case_label(c);
  return out;
}

// One run of a case: with --seeds N > 1, each case runs N times with seeds s, s+1, ...
struct Realisation {
  unsigned long long seed = 1;
  std::string dir;
  LammpsDeck deck;
  LammpsRunResult run;
  DensityProfile profile;
};

struct CaseResult {
  Case spec;
  SelfCheckDeck self_check;
  std::string self_check_dir;
  std::vector<SelfCheckResult> self_check_results;
  std::vector<Realisation> realisations;
  ScaleVariables scale;  ///< alpha = time_factor = 1 for the original
  RunOptions options;
  LammpsDeck deck;
  LammpsRunResult run;
  DensityProfile profile;
};

// ---- SVG plot, in the manner of the paper's Fig. 2: packing fraction against height ----------
std::string svg_plot(const std::string& title, const std::vector<CaseResult>& results) {
  const double W = 720, H = 460, left = 70, right = 200, top = 40, bottom = 55;
  const double pw = W - left - right, ph = H - top - bottom;
  double hmax = 0.0, phimax = 0.0;
  for (const CaseResult& r : results) {
    for (std::size_t k = 0; k < r.profile.height_m.size(); ++k) {
      if (r.profile.packing_fraction[k] > 1e-4) hmax = std::max(hmax, r.profile.height_m[k]);
      phimax = std::max(phimax, r.profile.packing_fraction[k] + r.profile.error[k]);
    }
  }
  hmax = hmax > 0 ? hmax * 1.1 : 1.0;
  phimax = phimax > 0 ? std::ceil(phimax * 10.0) / 10.0 : 1.0;
  auto X = [&](double h) { return left + pw * h / hmax; };
  auto Y = [&](double phi) { return top + ph * (1.0 - phi / phimax); };
  const char* colours[] = {"#000000", "#1f77b4", "#2ca02c", "#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"};
  std::ostringstream s;
  s.precision(5);
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << ' ' << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << left << "\" y=\"22\" font-size=\"14\">" << title << "</text>\n"
    << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (int i = 0; i <= 5; ++i) {
    const double h = hmax * i / 5, phi = phimax * i / 5;
    s << "<line x1=\"" << X(h) << "\" y1=\"" << top + ph << "\" x2=\"" << X(h) << "\" y2=\"" << top + ph + 5
      << "\" stroke=\"black\"/><text x=\"" << X(h) << "\" y=\"" << top + ph + 18 << "\" text-anchor=\"middle\">"
      << short_number(h, 3) << "</text>\n";
    s << "<line x1=\"" << left - 5 << "\" y1=\"" << Y(phi) << "\" x2=\"" << left << "\" y2=\"" << Y(phi)
      << "\" stroke=\"black\"/><text x=\"" << left - 8 << "\" y=\"" << Y(phi) + 4 << "\" text-anchor=\"end\">"
      << short_number(phi, 3) << "</text>\n";
  }
  s << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 15
    << "\" text-anchor=\"middle\">height above the base / alpha [m]</text>\n"
    << "<text x=\"18\" y=\"" << top + ph / 2 << "\" transform=\"rotate(-90 18 " << top + ph / 2
    << ")\" text-anchor=\"middle\">packing fraction</text>\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const CaseResult& r = results[i];
    const char* c = colours[i % 8];
    const bool naive = !r.spec.original && r.spec.scaling == Scaling::naive;
    s << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.6\""
      << (naive ? " stroke-dasharray=\"6 3\"" : "") << " points=\"";
    for (std::size_t k = 0; k < r.profile.height_m.size(); ++k) {
      if (r.profile.height_m[k] > hmax) break;
      s << X(r.profile.height_m[k]) << ',' << Y(r.profile.packing_fraction[k]) << ' ';
    }
    s << "\"/>\n";
    for (std::size_t k = 0; k < r.profile.height_m.size(); ++k) {  // error bars
      if (r.profile.height_m[k] > hmax) break;
      const double p = r.profile.packing_fraction[k], e = r.profile.error[k];
      s << "<line x1=\"" << X(r.profile.height_m[k]) << "\" y1=\"" << Y(p - e) << "\" x2=\"" << X(r.profile.height_m[k])
        << "\" y2=\"" << Y(p + e) << "\" stroke=\"" << c << "\"/>\n";
    }
    const double ly = top + 15 + 20 * i;
    s << "<line x1=\"" << left + pw + 15 << "\" y1=\"" << ly << "\" x2=\"" << left + pw + 45 << "\" y2=\"" << ly
      << "\" stroke=\"" << c << "\" stroke-width=\"1.6\"" << (naive ? " stroke-dasharray=\"6 3\"" : "")
      << "/><text x=\"" << left + pw + 50 << "\" y=\"" << ly + 4 << "\">" << r.spec.label << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

nlohmann::json comparison_json(const ProfileComparison& c) {
  return {{"bins", c.bins},
          {"max_abs_difference", c.max_abs_difference},
          {"max_at_height_m", c.max_height_m},
          {"error_at_max", c.error_at_max},
          {"rms_difference", c.rms_difference},
          {"rms_error", c.rms_error},
          {"chi2_per_bin", c.chi2_per_bin},
          {"agree_within_error", c.agree}};
}

// A previous run (`simulate --json` output) to compare this one's profiles with, case by case:
// the same scene on another rank count, another machine or a cluster.
struct ReferenceRuns {
  std::string path;
  int ranks = 0;
  std::vector<std::pair<std::string, DensityProfile>> profiles;  ///< by case label

  const DensityProfile* find(const std::string& label) const {
    for (const auto& [l, p] : profiles) {
      if (l == label) return &p;
    }
    return nullptr;
  }
};

// The manifest of an export (what --compare-with needs to read the returned outputs).
constexpr const char* kExportManifest = "export.json";

// --compare-with DIR: the outputs of an export's decks run elsewhere (run_all.sh on a cluster,
// copied back): each deck's profile.grainscale, averaged as this run averages its own, by the
// case, seeds and scale of DIR/export.json.
ReferenceRuns read_export_outputs(const std::string& dir) {
  const std::string manifest = dir + "/" + kExportManifest;
  auto bad = [&](const std::string& what) {
    return InputError("--compare-with = " + dir + ": " + what +
                      " (expected an export directory of grainscale simulate --export with its runs done)");
  };
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(read_input_file(manifest, "export manifest", kMaxDataFileBytes));
  } catch (const InputError& e) {
    throw bad(e.what());
  } catch (const nlohmann::json::exception& e) {
    throw bad(manifest + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("decks") || !doc["decks"].is_array())
    throw bad(manifest + ": /decks is missing");
  ReferenceRuns ref;
  ref.path = dir;
  for (const nlohmann::json& d : doc["decks"]) {
    try {
      const double alpha = d.at("alpha").get<double>(), time_factor = d.at("time_factor").get<double>();
      const double timestep = d.at("timestep_s").get<double>(), from = d.at("steady_from_s").get<double>();
      const double bin = d.at("profile_bin_m").get<double>();
      const long from_step = static_cast<long>(std::floor(from / timestep + 1e-6));
      std::vector<DensityProfile> profiles;
      for (const nlohmann::json& z : d.at("seeds")) {
        const std::string profile = dir + "/" + z.at("sub").get<std::string>() + "/" + kDeckProfile;
        std::error_code ec;
        if (!std::filesystem::exists(profile, ec)) {
          throw bad(profile +
                    " is missing: run_all.sh has not finished this deck (or its outputs were not copied back)");
        }
        profiles.push_back(
            average_profile(read_profile_blocks(profile), from_step, bin, 1.0 / alpha, time_factor / alpha));
      }
      if (profiles.empty()) throw bad(manifest + ": a deck without seeds");
      ref.profiles.emplace_back(d.at("case").get<std::string>(),
                                profiles.size() == 1 ? profiles.front() : combine_realisations(profiles));
    } catch (const nlohmann::json::exception& e) {
      throw bad(manifest + ": " + e.what());
    }
  }
  return ref;
}

ReferenceRuns read_reference_runs(const std::string& path) {
  {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) return read_export_outputs(path);
  }
  nlohmann::json doc;
  try {
    const std::string text = read_input_file(path, "run file", kMaxDataFileBytes);
    if (text.find('\0') != std::string::npos) throw InputError(path + ": a NUL byte; not a JSON file");
    using Event = nlohmann::json::parse_event_t;
    doc = nlohmann::json::parse(text, [&](int depth, Event event, nlohmann::json&) {
      if ((event == Event::object_start || event == Event::array_start) && depth >= static_cast<int>(kMaxJsonDepth)) {
        throw InputError(path + ": nested deeper than " + std::to_string(kMaxJsonDepth) + " arrays and objects");
      }
      return true;
    });
  } catch (const InputError& e) {
    throw InputError("--compare-with = " + std::string(e.what()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError("--compare-with = " + path + ": not valid JSON (" + e.what() + ")");
  }
  auto bad = [&](const std::string& where, const std::string& what) {
    return InputError("--compare-with = " + path + ": " + where + " " + what +
                      " (expected the output of grainscale simulate --json)");
  };
  if (!doc.is_object() || !doc.contains("runs") || !doc["runs"].is_array())
    throw bad("/runs", "is missing or not an array");
  ReferenceRuns ref;
  ref.path = path;
  if (doc.contains("ranks") && doc["ranks"].is_number_integer()) ref.ranks = doc["ranks"].get<int>();
  for (std::size_t i = 0; i < doc["runs"].size(); ++i) {
    const nlohmann::json& run = doc["runs"][i];
    const std::string where = "/runs/" + std::to_string(i);
    if (!run.is_object() || !run.contains("case") || !run["case"].is_string())
      throw bad(where + "/case", "is missing or not a string");
    if (!run.contains("profile") || !run["profile"].is_object())
      throw bad(where + "/profile", "is missing or not an object");
    DensityProfile p;
    const std::pair<const char*, std::vector<double>*> columns[] = {{"height_m", &p.height_m},
                                                                    {"packing_fraction", &p.packing_fraction},
                                                                    {"error", &p.error}};
    for (const auto& [key, column] : columns) {
      const nlohmann::json& v = run["profile"].value(key, nlohmann::json());
      if (!v.is_array()) throw bad(where + "/profile/" + key, "is missing or not an array");
      for (std::size_t k = 0; k < v.size(); ++k) {
        if (!v[k].is_number() || !std::isfinite(v[k].get<double>()) ||
            (column != &p.height_m && v[k].get<double>() < 0)) {
          throw bad(where + "/profile/" + key + "/" + std::to_string(k), "is not a finite number >= 0");
        }
        column->push_back(v[k].get<double>());
      }
    }
    if (p.packing_fraction.size() != p.height_m.size() || p.error.size() != p.height_m.size()) {
      throw bad(where + "/profile", "has columns of different lengths");
    }
    p.blocks = run.value("blocks_averaged", 0);
    ref.profiles.emplace_back(run["case"].get<std::string>(), std::move(p));
  }
  return ref;
}

// The scene's alpha (lab block), the default case when neither --alpha nor --case is given.
double scene_alpha(const Scene& scene, const std::string& path) {
  const double alpha = choose_scale_variables(scene).values.alpha;
  if (alpha == 1.0) {
    throw InputError(path + ": /lab: alpha = 1 leaves nothing to compare: give /lab/alpha, --alpha or --case");
  }
  return alpha;
}

std::string binning_summary(const LammpsDeck& d) {
  std::string s = std::to_string(d.classes.size()) + " size class(es), ";
  if (d.radius_binning == RadiusBinning::snap) {
    s += "radii snapped to the class centres (largest change " + short_number(100.0 * d.max_radius_snap, 3) + " %)";
  } else {
    s += "radii as drawn";
  }
  return s + "; restitution shift from binning " + short_number(d.max_binning_shift, 3) + " (CollisionSolver)";
}

nlohmann::json lammps_version_json(const LammpsVersion& v) {
  return {{"text", v.text},
          {"release", v.release == 0 ? nlohmann::json() : nlohmann::json(v.release)},
          {"wall_modulus_compensated", wall_modulus_rule(v).compensate}};
}

// The self-check's collisions; `results` (empty for an export) adds what LAMMPS gave.
nlohmann::json self_check_json(const SelfCheckDeck& d, const std::vector<SelfCheckResult>& results) {
  nlohmann::json j = nlohmann::json::array();
  for (std::size_t i = 0; i < d.collisions.size(); ++i) {
    const SelfCheckCollision& c = d.collisions[i];
    nlohmann::json e = {{"pair", c.pair},
                        {"impact_speed_m_s", c.impact_speed_m_s},
                        {"expected_restitution", c.expected_restitution},
                        {"tolerance", c.tolerance}};
    if (i < results.size()) {
      e["restitution"] = results[i].measured;
      e["ok"] = results[i].ok;
    }
    j.push_back(e);
  }
  return j;
}

// ---- checks before the first deck is written (a failure after the runs would lose them) -------

// Flowing particles a run takes without --force (docs/ROBUSTNESS.md, "Limits": with the memory
// and time per particle measured there, 2e5 particles need about 0.2 GB per LAMMPS run and one
// to five days per case on one rank).
constexpr int kMaxParticlesWithoutForce = 200000;

void check_particle_count(const Scene& scene, const std::string& path, bool force) {
  const int count = scene.simulation ? scene.simulation->particle_count : 0;
  if (count <= kMaxParticlesWithoutForce || force) return;
  throw InputError(path + ": /simulation/particle_count = " + std::to_string(count) + " is above " +
                   std::to_string(kMaxParticlesWithoutForce) +
                   ", the bound without --force (each case holds and writes every particle, and LAMMPS time grows "
                   "with the count: see docs/ROBUSTNESS.md, Limits); give --force to run it anyway");
}

// The plot is written after all runs: its directory must exist and be writable now.
void check_svg_path(const std::string& svg) {
  if (svg.empty()) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(svg, ec)) throw Error("--svg " + svg + ": is a directory, not a file name");
  const fs::path parent = fs::path(svg).parent_path();
  const std::string dir = parent.empty() ? std::string(".") : parent.string();
  if (!fs::is_directory(dir, ec)) {
    throw Error("--svg " + svg + ": cannot write there: directory '" + dir + "' does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw Error("--svg " + svg + ": cannot write there: directory '" + dir + "': " + std::strerror(errno));
  }
}

// The decks and what LAMMPS writes next to them (data file, log, profile, final dump): measured
// 66 kB per run for tests/data/inclined_plane_small.json (100 particles: 250 B per particle in the
// data file and the final dump, 29 kB of deck, the rest log and profile). kBytesPerParticle and
// kBytesPerRun are that with a margin for long runs' logs (docs/ROBUSTNESS.md, Limits); the free
// space of the work directory's file system must hold them before the first run.
constexpr double kBytesPerParticle = 400.0;
constexpr double kBytesPerRun = 4.0e6;

void check_free_space(const std::string& root, double bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path dir = fs::absolute(root, ec);
  while (!dir.empty() && !fs::exists(dir, ec)) dir = dir.parent_path();  // the nearest existing ancestor
  if (dir.empty()) return;
  const fs::space_info space = fs::space(dir, ec);
  if (ec) return;  // no statistics for this file system: the writes report their own errors
  if (static_cast<double>(space.available) < bytes) {
    throw Error("not enough free space for the runs in '" + root + "': about " + short_number(bytes / 1e6, 3) +
                " MB needed, " + short_number(static_cast<double>(space.available) / 1e6, 3) + " MB available");
  }
}

void run_simulate(const SimulateArgs& a) {
  const Scene scene = load_scene(a.scene, cli_material_resolver(a.db));
  LammpsSetup setup;
  try {
    setup = lammps_setup(scene);
  } catch (const InputError& e) {
    throw InputError(a.scene + ": " + e.what());
  }
  if (a.duration) {
    require_positive("--duration", *a.duration, "s");
    const double frac = setup.run.steady_from_s / setup.run.duration_s;
    setup.run.duration_s = *a.duration;
    setup.run.steady_from_s = frac * *a.duration;
  }
  if (a.criterion) setup.run.criterion = end_criterion_from(a.criterion);
  if (a.size_classes) {
    if (*a.size_classes < 1 || *a.size_classes > 64) {
      throw InputError("--size-classes = " + std::to_string(*a.size_classes) + " is out of range: must lie in [1, 64]");
    }
    setup.run.size_classes = *a.size_classes;
  }
  if (a.steps_per_collision) {
    if (!(*a.steps_per_collision >= 5 && *a.steps_per_collision <= 1e7)) {
      throw InputError("--steps-per-collision = " + short_number(*a.steps_per_collision, 17) +
                       " is out of range: must lie in [5, 1e7]");
    }
    setup.run.steps_per_collision = *a.steps_per_collision;
  }
  if (a.seeds < 1 || a.seeds > 64) {
    throw InputError("--seeds = " + std::to_string(a.seeds) + " is out of range: must lie in [1, 64]");
  }
  {
    LammpsRunner runner;
    runner.ranks = a.ranks;
    runner.validate();  // the library's bound; cli/main.cpp names --ranks
  }
  const std::string name = scene.name.empty() ? "scene" : scene.name;
  std::vector<Case> cases = cases_of(a, a.alphas.empty() && a.cases.empty() ? scene_alpha(scene, a.scene) : 1.0);
  const bool export_only = !a.export_dir.empty();
  std::optional<ReferenceRuns> reference;
  if (!a.compare_with.empty()) {
    if (export_only) throw InputError("--compare-with needs a run: it cannot be combined with --export");
    reference = read_reference_runs(a.compare_with);
    bool any = false;
    for (const Case& c : cases) any = any || reference->find(c.label) != nullptr;
    if (!any) {
      std::string have;
      for (const auto& [l, p] : reference->profiles) have += (have.empty() ? "" : ", ") + l;
      throw InputError("--compare-with = " + a.compare_with + ": none of its cases (" + have +
                       ") is run here; the original is always run");
    }
  }
  const std::string root = export_only ? a.export_dir : (a.workdir.empty() ? "simulate-" + name : a.workdir);
  LammpsRunner runner;
  runner.ranks = a.ranks;
  runner.lmp = a.lmp;
  check_particle_count(scene, a.scene, a.force);
  {
    const double particles = scene.simulation ? scene.simulation->particle_count : 0;
    const double runs = static_cast<double>(cases.size() + 1) * (export_only ? 1 : a.seeds);
    check_free_space(root, runs * (kBytesPerRun + kBytesPerParticle * particles));
  }
  std::string lmp_path;
  if (!export_only) {
    check_svg_path(a.svg);
    lmp_path = find_lammps_executables(runner).lmp;
  }
  // The LAMMPS version the decks are written for: --lammps-version, else the `lmp` that runs them
  // (for --export: the local one if there is one), else the newest semantics known
  // (wall_modulus_rule, docs/simulate.md "LAMMPS versions").
  std::optional<LammpsVersion> given;
  if (a.lammps_version) given = parse_lammps_version(*a.lammps_version, "--lammps-version");
  // The version that runs the decks here (what the self-check reports); an export with
  // --lammps-version does not need it.
  std::optional<LammpsVersion> local;
  if (!export_only || !given) {
    if (lmp_path.empty()) lmp_path = find_executable(a.lmp);
    if (!lmp_path.empty()) local = detect_lammps_version(lmp_path);
  }
  setup.run.lammps_version = given   ? *given
                             : local ? *local
                                     : LammpsVersion{0, "unknown (no '" + a.lmp + "' found; newest known semantics)"};
  write_deck(LammpsDeck{}, root);  // creates the directory (empty deck files are overwritten below)
  std::remove((root + "/" + kDeckInput).c_str());
  std::remove((root + "/" + kDeckData).c_str());

  std::vector<CaseResult> results;
  for (Case& c : cases) {
    CaseResult r;
    r.spec = c;
    // The similarity engine chooses lambda for the scene's effects (sqrt(alpha) with gravity).
    r.scale = c.original ? ScaleVariables{} : simulation_scale_variables(setup.system, c.alpha);
    const GranularSystem sys = c.original ? setup.system : scale_system(setup.system, r.scale, c.scaling);
    r.options = c.original ? setup.run : scaled_run_options(setup.run, r.scale);
    c.dir = root + "/" + dir_name(c);
    r.spec.dir = c.dir;
    if (a.seeds > 1) {
      std::error_code ec;
      std::filesystem::create_directory(c.dir, ec);
      if (ec) throw Error("cannot create directory " + c.dir + ": " + ec.message());
    }
    for (int k = 0; k < a.seeds; ++k) {
      Realisation z;
      GranularSystem seeded = sys;
      seeded.seed = sys.seed + static_cast<unsigned long long>(k);
      z.seed = seeded.seed;
      // One run keeps the case directory; several get one sub-directory per seed.
      z.dir = a.seeds == 1 ? c.dir : c.dir + "/seed_" + std::to_string(z.seed);
      z.deck = make_deck(seeded, r.options);
      write_deck(z.deck, z.dir);
      r.realisations.push_back(std::move(z));
    }
    r.deck = r.realisations.front().deck;
    // The self-check deck of this case (its contact lines do not depend on the seed).
    r.self_check = make_self_check_deck(sys, r.options, r.deck);
    r.self_check_dir = root + "/" + kSelfCheckDir + "/" + dir_name(c);
    results.push_back(std::move(r));
  }
  {
    std::error_code ec;
    std::filesystem::create_directory(root + "/" + kSelfCheckDir, ec);
    if (ec) throw Error("cannot create directory " + root + "/" + kSelfCheckDir + ": " + ec.message());
  }
  if (export_only) {
    std::string script = "#!/bin/sh\n# Runs every deck of this export; each writes " + std::string(kDeckProfile) +
                         " into its directory. First the self-check decks (" + kSelfCheckDir +
                         "/): on a mismatch\n# nothing else runs (exit 3). MPIRUN (default: mpirun -np " +
                         std::to_string(a.ranks) +
                         ") and LMP (default: lmp) choose the commands.\n"
                         "# Decks written for LAMMPS " +
                         setup.run.lammps_version.text +
                         ".\n"
                         "set -e\ncd \"$(dirname \"$0\")\"\nLMP=${LMP:-lmp}\nRUN=${MPIRUN:-mpirun -np " +
                         std::to_string(a.ranks) + "}\n";
    for (const CaseResult& r : results) {
      LammpsDeck files;
      files.input = r.self_check.input;
      files.data = r.self_check.data;
      write_deck(files, r.self_check_dir);
      script += self_check_shell(r.self_check, std::string(kSelfCheckDir) + "/" + dir_name(r.spec));
    }
    script += "# --- the production runs\n";
    for (const CaseResult& r : results) {
      for (const Realisation& z : r.realisations) {
        const std::string sub = dir_name(r.spec) + (a.seeds == 1 ? "" : "/seed_" + std::to_string(z.seed));
        script += "(cd " + sub + " && $RUN $LMP -in " + kDeckInput + " -log " + kDeckLog + ")\n";
      }
    }
    write_file_atomically(root + "/run_all.sh", script);
    ::chmod((root + "/run_all.sh").c_str(), 0755);
    {
      // What --compare-with DIR needs to average the returned profiles as a local run would.
      nlohmann::json manifest;
      manifest["scene"] = name;
      manifest["criterion"] = to_string(setup.run.criterion);
      manifest["lammps_version"] = lammps_version_json(setup.run.lammps_version);
      manifest["decks"] = nlohmann::json::array();
      for (const CaseResult& r : results) {
        nlohmann::json seeds = nlohmann::json::array();
        for (const Realisation& z : r.realisations) {
          seeds.push_back(
              {{"seed", z.seed}, {"sub", dir_name(r.spec) + (a.seeds == 1 ? "" : "/seed_" + std::to_string(z.seed))}});
        }
        manifest["decks"].push_back({{"case", r.spec.label},
                                     {"alpha", r.spec.original ? 1.0 : r.spec.alpha},
                                     {"time_factor", r.scale.time_factor},
                                     {"timestep_s", r.deck.timestep_s},
                                     {"steady_from_s", r.options.steady_from_s},
                                     {"profile_bin_m", r.options.profile_bin_m},
                                     {"seeds", seeds}});
      }
      write_file_atomically(root + "/" + kExportManifest, manifest.dump(2) + "\n");
    }
    if (a.json) {
      nlohmann::json doc;
      doc["export_dir"] = root;
      doc["criterion"] = to_string(setup.run.criterion);
      doc["warnings"] = setup.warnings;  // what the LAMMPS model leaves out (lammps_model_warnings)
      doc["lammps_version"] = lammps_version_json(setup.run.lammps_version);
      doc["decks"] = nlohmann::json::array();
      for (const CaseResult& r : results) {
        nlohmann::json seeds = nlohmann::json::array();
        for (const Realisation& z : r.realisations) seeds.push_back({{"seed", z.seed}, {"dir", z.dir}});
        doc["decks"].push_back({{"case", r.spec.label},
                                {"dir", r.spec.dir},
                                {"seeds", seeds},
                                {"timestep_s", r.deck.timestep_s},
                                {"steps", r.deck.steps},
                                {"size_classes", r.deck.classes.size()},
                                {"radius_binning", to_string(r.deck.radius_binning)},
                                {"max_radius_snap", r.deck.max_radius_snap},
                                {"binning_restitution_shift", r.deck.max_binning_shift},
                                {"self_check_dir", r.self_check_dir},
                                {"self_check", self_check_json(r.self_check, {})}});
      }
      print_json(doc);
    } else {
      std::cout << "Exported " << results.size() << " LAMMPS decks to " << root
                << " (run_all.sh runs them; end criterion " << to_string(setup.run.criterion) << "):\n"
                << "  written for LAMMPS " << setup.run.lammps_version.text << ": "
                << wall_modulus_rule(setup.run.lammps_version).description << "\n"
                << "  run_all.sh first runs the self-check decks in " << root << "/" << kSelfCheckDir << "/\n";
      for (const CaseResult& r : results) {
        std::cout << "  " << r.spec.dir << "  (" << r.deck.steps << " steps of " << short_number(r.deck.timestep_s)
                  << " s)\n    binning: " << binning_summary(r.deck) << "\n";
      }
      for (const std::string& w : setup.warnings) std::cout << "  warning: " << w << "\n";
    }
    return;
  }

  // The self-checks first: a contact law that does not give grainscale's restitution on this
  // LAMMPS stops everything before the production runs (Error, exit 1).
  for (CaseResult& r : results) {
    std::cerr << "simulate: [" << r.spec.label << "] self-check: " << r.self_check.collisions.size()
              << " head-on collisions on LAMMPS " << (local ? local->text : "unknown") << "\n";
    r.self_check_results = run_self_check(r.self_check_dir, r.self_check, runner, local ? local->text : "unknown");
  }
  for (CaseResult& r : results) {
    std::vector<DensityProfile> profiles;
    for (std::size_t k = 0; k < r.realisations.size(); ++k) {
      Realisation& z = r.realisations[k];
      const std::string label =
          r.spec.label + (a.seeds == 1 ? ""
                                       : ", seed " + std::to_string(z.seed) + " (" + std::to_string(k + 1) + "/" +
                                             std::to_string(a.seeds) + ")");
      int last_decile = -1;
      runner.progress = [&](double f) {
        const int decile = static_cast<int>(f * 10.0);
        if (decile != last_decile) {
          last_decile = decile;
          std::cerr << "simulate: [" << label << "] " << decile * 10 << " %\n";
        }
      };
      std::cerr << "simulate: [" << label << "] " << z.deck.flowing_count << " particles, " << z.deck.steps
                << " steps of " << short_number(z.deck.timestep_s) << " s on " << a.ranks << " rank(s)\n";
      z.run = run_lammps(z.dir, z.deck, runner);
      const long from_step = static_cast<long>(std::floor(r.options.steady_from_s / z.deck.timestep_s + 1e-6));
      // Back to the original's units: heights / alpha, speeds / (alpha / lambda).
      z.profile = average_profile(read_profile_blocks(z.dir + "/" + kDeckProfile), from_step, r.options.profile_bin_m,
                                  1.0 / r.scale.alpha, r.scale.time_factor / r.scale.alpha);
      r.run.wall_time_s += z.run.wall_time_s;
      profiles.push_back(z.profile);
      std::cerr << "simulate: [" << label << "] done in " << short_number(z.run.wall_time_s, 4) << " s\n";
    }
    r.profile = profiles.size() == 1 ? profiles.front() : combine_realisations(profiles);
  }
  const CaseResult& original = results.front();
  std::vector<ProfileComparison> comparisons;
  for (std::size_t i = 1; i < results.size(); ++i)
    comparisons.push_back(compare_profiles(results[i].profile, original.profile));
  // Against --compare-with, case by case (nullopt: the reference has no such case).
  std::vector<std::optional<ProfileComparison>> vs_reference(results.size());
  if (reference) {
    for (std::size_t i = 0; i < results.size(); ++i) {
      if (const DensityProfile* p = reference->find(results[i].spec.label)) {
        try {
          vs_reference[i] = compare_profiles(results[i].profile, *p);
        } catch (const InputError& e) {
          // After the runs, a mismatch must not cost their results: say so and go on.
          std::cerr << "simulate: warning: --compare-with = " << reference->path << ": case " << results[i].spec.label
                    << " not compared: " << e.what() << " (the same scene and profile bins are needed)\n";
        }
      }
    }
  }

  const std::string svg_path = a.svg.empty() ? root + "/profiles.svg" : a.svg;
  write_file_atomically(svg_path, svg_plot("Density profiles, " + name + " (heights / alpha)", results));

  if (a.json) {
    nlohmann::json doc;
    doc["scene"] = name;
    doc["criterion"] = to_string(setup.run.criterion);
    doc["lammps_version"] = lammps_version_json(setup.run.lammps_version);
    doc["ranks"] = a.ranks;
    doc["seeds"] = a.seeds;
    doc["svg"] = svg_path;
    doc["warnings"] = setup.warnings;  // what the LAMMPS model leaves out (lammps_model_warnings)
    doc["runs"] = nlohmann::json::array();
    for (std::size_t i = 0; i < results.size(); ++i) {
      const CaseResult& r = results[i];
      nlohmann::json j;
      j["case"] = r.spec.label;
      j["scaling"] = r.spec.original ? "original" : to_string(r.spec.scaling);
      j["alpha"] = r.spec.original ? 1.0 : r.spec.alpha;
      j["dir"] = r.spec.dir;
      j["particles"] = r.deck.flowing_count;
      j["base_particles"] = r.deck.base_count;
      j["time_factor"] = r.scale.time_factor;
      j["size_classes"] = r.deck.classes.size();
      j["radius_binning"] = to_string(r.deck.radius_binning);
      j["max_radius_snap"] = r.deck.max_radius_snap;
      j["binning_restitution_shift"] = r.deck.max_binning_shift;
      j["binning_check_speeds_m_s"] = r.options.binning_check_speeds_m_s.empty()
                                          ? std::vector<double>{r.options.reference_impact_speed_m_s}
                                          : r.options.binning_check_speeds_m_s;
      j["timestep_s"] = r.deck.timestep_s;
      j["steps"] = r.deck.steps;
      j["self_check"] = self_check_json(r.self_check, r.self_check_results);
      j["wall_time_s"] = r.run.wall_time_s;
      j["blocks_averaged"] = r.profile.blocks;
      j["realisations"] = nlohmann::json::array();
      for (const Realisation& z : r.realisations) {
        j["realisations"].push_back(
            {{"seed", z.seed},
             {"dir", z.dir},
             {"wall_time_s", z.run.wall_time_s},
             {"profile", {{"packing_fraction", z.profile.packing_fraction}, {"error", z.profile.error}}}});
      }
      j["profile"] = {{"height_m", r.profile.height_m},
                      {"packing_fraction", r.profile.packing_fraction},
                      {"error", r.profile.error}};
      j["mean_height_m"] = {{"drift", r.profile.mean_height_drift_m},
                            {"drift_error", r.profile.mean_height_drift_error_m}};
      j["flow_speed_m_s"] = {{"blocks", r.profile.block_flow_speed_m_s},
                             {"drift", r.profile.flow_speed_drift_m_s},
                             {"drift_error", r.profile.flow_speed_drift_error_m_s}};
      if (i > 0) j["vs_original"] = comparison_json(comparisons[i - 1]);
      if (vs_reference[i]) j["vs_reference"] = comparison_json(*vs_reference[i]);
      doc["runs"].push_back(j);
    }
    if (reference) doc["reference"] = {{"file", reference->path}, {"ranks", reference->ranks}};
    print_json(doc);
    return;
  }
  std::cout << "Scaling verified by simulation (LAMMPS, " << a.ranks << " rank(s)"
            << (a.seeds > 1 ? ", " + std::to_string(a.seeds) + " seeds per case" : std::string())
            << "): " << escape_control_characters(name) << "\nend criterion: " << to_string(setup.run.criterion) << "\n"
            << "Profiles: packing fraction against height / alpha; differences against the original with\n"
            << (a.seeds > 1 ? "the statistical error from the scatter between the seeds' runs.\n\n"
                            : "the statistical error of block averages (one run; --seeds N for independent runs).\n\n");
  std::printf("  %-20s %8s %12s %9s %10s %10s %10s %10s %9s %7s\n", "case", "blocks", "wall time s", "max |d|",
              "err@max", "rms d", "rms err", "chi2/bin", "v drift", "agree");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const CaseResult& r = results[i];
    const std::string drift =
        short_number(r.profile.flow_speed_drift_m_s, 2) + "+-" + short_number(r.profile.flow_speed_drift_error_m_s, 1);
    if (i == 0) {
      std::printf("  %-20s %8d %12.1f %9s %10s %10s %10s %10s %9s %7s\n", r.spec.label.c_str(), r.profile.blocks,
                  r.run.wall_time_s, "-", "-", "-", "-", "-", drift.c_str(), "-");
      continue;
    }
    const ProfileComparison& c = comparisons[i - 1];
    std::printf("  %-20s %8d %12.1f %9.4f %10.4f %10.4f %10.4f %10.2f %9s %7s\n", r.spec.label.c_str(),
                r.profile.blocks, r.run.wall_time_s, c.max_abs_difference, c.error_at_max, c.rms_difference,
                c.rms_error, c.chi2_per_bin, drift.c_str(), c.agree ? "yes" : "NO");
  }
  if (reference) {
    std::cout << "\n  Against " << reference->path
              << (reference->ranks > 0 ? " (" + std::to_string(reference->ranks) + " rank(s))"
                                       : std::string(" (an export's outputs)"))
              << ", case by case:\n";
    std::printf("  %-20s %8s %9s %10s %10s %10s %10s %7s\n", "case", "blocks", "max |d|", "err@max", "rms d", "rms err",
                "chi2/bin", "agree");
    for (std::size_t i = 0; i < results.size(); ++i) {
      if (!vs_reference[i]) continue;
      const ProfileComparison& c = *vs_reference[i];
      std::printf("  %-20s %8d %9.4f %10.4f %10.4f %10.4f %10.2f %7s\n", results[i].spec.label.c_str(),
                  results[i].profile.blocks, c.max_abs_difference, c.error_at_max, c.rms_difference, c.rms_error,
                  c.chi2_per_bin, c.agree ? "yes" : "NO");
    }
  }
  std::cout << "\n  LAMMPS " << setup.run.lammps_version.text << ": "
            << wall_modulus_rule(setup.run.lammps_version).description << "\n";
  for (const CaseResult& r : results) {
    double worst = 0.0;
    for (const SelfCheckResult& c : r.self_check_results) {
      worst = std::max(worst, std::fabs(c.measured - c.collision.expected_restitution) / c.collision.tolerance);
    }
    std::cout << "  self-check (" << r.spec.label << "): " << r.self_check_results.size()
              << " collisions passed, largest |difference| / tolerance " << short_number(worst, 2) << "\n";
  }
  std::cout << "\n  (v drift: change of the mean flow speed [m/s, original units] over the averaging window,\n"
               "   last third minus first third; many errors means no steady state yet)\n"
            << "  plot: " << svg_path << "\n";
  for (const CaseResult& r : results) {
    std::cout << "  binning (" << r.spec.label << "): " << binning_summary(r.deck) << "\n";
    for (const std::string& n : r.deck.notes) std::cout << "  note (" << r.spec.label << "): " << n << "\n";
  }
  for (const std::string& w : setup.warnings) std::cout << "  warning: " << w << "\n";
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Verify the scaling laws by simulation on LAMMPS (Poschel et al. 2001, Fig. 2): run the original\n"
      "and the scaled systems, compare their time-averaged density profiles (heights / alpha).\n"
      "Example: grainscale simulate examples/inclined_plane.json --case correct:0.0625 --case correct:16 \\\n"
      "           --case naive:16 --case naive:49");
  cmd->add_option("scene", args->scene, "scene file with a /simulation block (JSON, docs/scene.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--alpha", args->alphas, "scale factor(s) alpha (default: the scene's lab.alpha)");
  cmd->add_option("--scaling", args->scaling, "for each --alpha: correct, naive or both")
      ->check(CLI::IsMember({"correct", "naive", "both"}))
      ->capture_default_str();
  cmd->add_option("--case", args->cases, "extra case MODE:ALPHA (correct:16, naive:49), repeatable");
  cmd->add_option("--duration", args->duration, "simulated time of the original system [s] (scaled: x sqrt(alpha))");
  cmd->add_option("--ranks", args->ranks, "MPI ranks per run (1: lmp; N > 1: mpirun -np N lmp)")->capture_default_str();
  cmd->add_option("--export", args->export_dir, "write the decks (and run_all.sh) to DIR and stop");
  cmd->add_option("--workdir", args->workdir, "directory of the runs (default: simulate-<scene name>)");
  cmd->add_option("--svg", args->svg, "write the plot here (default: <workdir>/profiles.svg)");
  cmd->add_option("--lmp", args->lmp, "LAMMPS executable")->capture_default_str();
  cmd->add_option("--lammps-version", args->lammps_version,
                  "write the decks for this LAMMPS release (29Sep2021, 2Aug2023, YYYYMMDD); default: the\n"
                  "version `lmp -h` prints, for --export the newest known semantics when no lmp is found");
  cmd->add_option("--criterion", args->criterion, criterion_help() + " (replaces /simulation/end_criterion)")
      ->check(CLI::IsMember({"overlap", "force"}));
  cmd->add_option("--size-classes", args->size_classes, "atom types for the radius distribution, in [1, 64]");
  cmd->add_option("--steps-per-collision", args->steps_per_collision, "timestep = collision duration / this, >= 5");
  cmd->add_option("--seeds", args->seeds,
                  "independent runs per case (the scene's seed, seed+1, ...), in [1, 64]; with N > 1 the\n"
                  "profile is their mean and its error comes from their scatter")
      ->capture_default_str();
  cmd->add_option("--compare-with", args->compare_with,
                  "also compare each case with the same case of this earlier `simulate --json` output\n"
                  "(e.g. another rank count), or of an --export directory whose decks ran elsewhere\n"
                  "(run_all.sh on a cluster, outputs copied back): key vs_reference")
      ->check(CLI::ExistingPath);
  cmd->add_option("--db", args->db.db, "user materials database (see grainscale materials --help)");
  cmd->add_flag("--json", args->json, "print one JSON document on stdout instead of a table");
  cmd->add_flag("--force", args->force,
                "run a /simulation/particle_count above the bound of docs/ROBUSTNESS.md (2e5) anyway");
  cmd->callback([args] { run_simulate(*args); });
}

}  // namespace grainscale::cli
