// grainscale fit-damping: the dissipative constant A fitted to measured restitution (CSV), with
// its uncertainty, the residuals, and optionally stored in the user materials database.
// Method and rules: include/grainscale/calibration.hpp, docs/calibration.md.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/terminal_text.hpp"
#include "grainscale/calibration.hpp"
#include "grainscale/calibration_report.hpp"
#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"
#include "grainscale/material_database.hpp"

namespace grainscale::cli {
namespace {

using ojson = nlohmann::ordered_json;

struct FitDampingArgs {
  std::string data;
  std::optional<std::string> material;
  MaterialDbFlags db;
  std::optional<double> youngs, poisson, density, radius, radius2;
  bool wall = false;
  std::optional<std::string> criterion;
  std::string model = "auto";
  std::optional<double> min_damping, max_damping;
  bool save = false;
  std::optional<std::string> save_as;
  bool json = false;
};

// Shortest text that reads back as the same double, for messages naming a flag's value.
std::string exact_number(double v) {
  char buf[32];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

bool has_material_overrides(const FitDampingArgs& a) { return a.youngs || a.poisson || a.density; }

std::string override_flags(const FitDampingArgs& a) {
  std::string s;
  if (a.youngs) s += "--youngs";
  if (a.poisson) s += std::string(s.empty() ? "" : ", ") + "--poisson";
  if (a.density) s += std::string(s.empty() ? "" : ", ") + "--density";
  return s;
}

// Everything that can be checked before the (possibly slow) fit, so bad usage exits 2 at once.
void check_save_flags(const FitDampingArgs& a, const std::optional<Material>& material, const MaterialDatabase& db) {
  if (a.save_as && a.save_as->empty()) throw InputError("--save-as is empty: give the name of the new user material");
  const bool saving = a.save || a.save_as;
  if (!saving) return;
  if (!a.material) {
    throw InputError(
        "--save needs --material NAME: the database row the fitted A belongs to (add a new material "
        "first with `grainscale materials add`)");
  }
  if (has_material_overrides(a)) {
    throw InputError("--save cannot be combined with " + override_flags(a) +
                     ": the fitted A belongs to the constants used in the fit, which would differ from those of '" +
                     material->name + "' in the database");
  }
  if (a.save_as) {
    if (auto taken = db.find(*a.save_as)) {
      throw InputError("--save-as = '" + *a.save_as + "' is already taken by the " + to_string(taken->origin) +
                       " material '" + taken->name + "' (names and aliases are unique, ignoring case)");
    }
  } else if (material->origin == MaterialOrigin::shipped) {
    throw InputError("--save: '" + material->name +
                     "' is a shipped material, which stays read-only: give --save-as NAME to store a user copy "
                     "of it with the fitted A");
  }
}

ElasticMaterial elastic_from(const FitDampingArgs& a, const std::optional<Material>& material) {
  std::optional<double> youngs = a.youngs, poisson = a.poisson, density = a.density;
  if (material) {
    if (!youngs) youngs = material->youngs_modulus_pa;
    if (!poisson) poisson = material->poisson_ratio;
    if (!density) density = material->density_kg_m3;
  }
  auto need = [&](const std::optional<double>& v, const char* flag, const char* what) {
    if (v) return *v;
    if (material) {
      throw InputError(std::string(flag) + " is required: material '" + material->name + "' has no " + what);
    }
    throw InputError(std::string(flag) + " is required (" + what + "), or give --material NAME");
  };
  ElasticMaterial m;
  m.youngs_modulus_pa = need(youngs, "--youngs", "Young's modulus [Pa]");
  m.poisson_ratio = need(poisson, "--poisson", "Poisson ratio");
  m.density_kg_m3 = need(density, "--density", "density [kg/m^3]");
  require_positive("--youngs", m.youngs_modulus_pa, "Pa");
  require_poisson_ratio("--poisson", m.poisson_ratio);
  require_positive("--density", m.density_kg_m3, "kg/m^3");
  return m;
}

RestitutionModel::Source source_of(const std::string& name) {
  if (name == "master-curve") return RestitutionModel::Source::master_curve;
  if (name == "solver") return RestitutionModel::Source::solver;
  return RestitutionModel::Source::automatic;
}

std::string today_utc() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[16];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", &tm);
  return buf;
}

std::string absolute_path(const std::string& path) {
  std::error_code ec;
  const auto abs = std::filesystem::absolute(path, ec);
  return ec ? path : abs.lexically_normal().string();
}

std::string damping_source_of(const FitDampingArgs& a, const DampingFitResult& fit) {
  return "fit-damping of " + absolute_path(a.data) + " (" + std::to_string(fit.points.size()) + " points, criterion " +
         to_string(fit.criterion) + ", " + today_utc() + "; sigma(A) = " + short_number(fit.damping_uncertainty_s, 3) +
         " s, chi2/dof = " + short_number(fit.reduced_chi2, 3) + (fit.weighted ? "" : " unweighted") + ")";
}

struct SaveOutcome {
  Material row;
  bool created = false;
  std::optional<double> previous_damping_s;
  std::string database;
};

SaveOutcome save_fit(const FitDampingArgs& a, const Material& fitted_material, const DampingFitResult& fit,
                     MaterialDatabase& db) {
  const std::string source = damping_source_of(a, fit);
  SaveOutcome out;
  out.database = db.user_db_path().value_or("");
  out.previous_damping_s = fitted_material.damping_s;
  if (a.save_as) {
    Material copy = fitted_material;
    copy.name = *a.save_as;
    copy.aliases.clear();  // they belong to the original row and must stay unique
    copy.origin = MaterialOrigin::user;
    copy.damping_s = fit.damping_s;
    copy.damping_source = source;
    copy.notes = "user copy of the " + std::string(to_string(fitted_material.origin)) + " material '" +
                 fitted_material.name + "' with A from grainscale fit-damping" +
                 (fitted_material.notes.empty() ? std::string() : ". Original notes: " + fitted_material.notes);
    db.add(copy);  // one transaction
    out.row = copy;
    out.created = true;
    out.previous_damping_s.reset();
  } else {
    out.row = db.set_user_damping(fitted_material.name, fit.damping_s, source);  // one transaction
  }
  return out;
}

ojson fit_json(const FitDampingArgs& a, const ContactPair& pair, const std::optional<Material>& material,
               const DampingFitResult& fit, const std::optional<SaveOutcome>& saved) {
  DampingFitContext context;
  context.data_file = a.data;
  if (material) context.material = material->name;
  context.partner_is_wall = a.wall;
  ojson doc = ojson::parse(damping_fit_json(fit, pair, context));
  if (saved) {
    doc["saved"] = {{"material", saved->row.name},
                    {"created", saved->created},
                    {"database", saved->database},
                    {"damping_s", fit.damping_s},
                    {"damping_source", saved->row.damping_source},
                    {"previous_damping_s",
                     saved->previous_damping_s ? ojson(*saved->previous_damping_s) : ojson(nullptr)}};
  } else {
    doc["saved"] = nullptr;
  }
  return doc;
}

void print_fit_table(const FitDampingArgs& a, const ContactPair& pair, const std::optional<Material>& material,
                     const ElasticMaterial& elastic, const DampingFitResult& fit,
                     const std::optional<SaveOutcome>& saved) {
  const double rel = 100.0 * fit.log_damping_uncertainty;
  std::printf("Damping fit (%s criterion, %zu points from %s)\n", to_string(fit.criterion), fit.points.size(),
              a.data.c_str());
  std::printf("  A = %s s +- %s s (%s %%, 1 sigma; interval %s .. %s s)\n", short_number(fit.damping_s, 8).c_str(),
              short_number(fit.damping_uncertainty_s, 3).c_str(), short_number(rel, 3).c_str(),
              short_number(fit.damping_s * std::exp(-fit.log_damping_uncertainty), 6).c_str(),
              short_number(fit.damping_s * std::exp(fit.log_damping_uncertainty), 6).c_str());
  std::printf("  status %s", to_string(fit.status));
  if (!fit.message.empty()) std::printf(": %s", fit.message.c_str());
  std::printf("\n  chi2 = %s, dof = %d, chi2/dof = %s (%s)\n", short_number(fit.chi2, 6).c_str(), fit.dof,
              short_number(fit.reduced_chi2, 4).c_str(),
              fit.weighted ? "weighted by the stated uncertainties; sigma(A) from them"
                           : "unweighted, no uncertainties given; sigma(A) scaled by sqrt(chi2/dof)");
  std::printf("  material %s: Y = %s Pa, nu = %s, rho = %s kg/m^3; %s\n",
              material ? ("'" + escape_control_characters(material->name) + "'" +
                          (has_material_overrides(a) ? " with overrides" : ""))
                             .c_str()
                       : "(flags)",
              short_number(elastic.youngs_modulus_pa).c_str(), short_number(elastic.poisson_ratio).c_str(),
              short_number(elastic.density_kg_m3).c_str(),
              a.wall ? ("sphere R = " + short_number(*a.radius) + " m on a wall").c_str()
                     : ("spheres R = " + short_number(*a.radius) + " m and " +
                        short_number(a.radius2.value_or(*a.radius)) + " m")
                           .c_str());
  std::printf("  R_eff = %s m, m_eff = %s kg, kappa = %s N/m^1.5; eps(beta) from %s; %d chi2 evaluations\n\n",
              short_number(pair.effective_radius_m).c_str(), short_number(pair.effective_mass_kg).c_str(),
              short_number(pair.kappa_n_m1_5).c_str(), fit.restitution_source.c_str(), fit.evaluations);
  std::printf("  %4s  %12s  %10s  %10s  %10s  %11s  %10s  %12s\n", "#", "speed [m/s]", "measured", "sigma", "fitted",
              "residual", "beta", "duration [s]");
  int i = 0;
  for (const auto& p : fit.points) {
    std::printf("  %4d  %12s  %10s  %10s  %10s  %11s  %10s  %12s\n", ++i,
                short_number(p.measurement.impact_speed_m_s).c_str(), short_number(p.measurement.restitution).c_str(),
                p.measurement.uncertainty ? short_number(*p.measurement.uncertainty, 3).c_str() : "-",
                short_number(p.fitted_restitution).c_str(), short_number(p.residual, 3).c_str(),
                short_number(p.beta, 5).c_str(), short_number(p.duration_s, 4).c_str());
  }
  for (const auto& w : fit.warnings) std::printf("  warning: %s\n", w.c_str());
  if (saved) {
    std::printf("\n%s '%s' in user database %s: damping_s = %s s", saved->created ? "created" : "updated",
                saved->row.name.c_str(), saved->database.c_str(), short_number(fit.damping_s, 8).c_str());
    if (saved->previous_damping_s) std::printf(" (was %s s)", short_number(*saved->previous_damping_s, 8).c_str());
    std::printf("\n  damping_source: %s\n", saved->row.damping_source.c_str());
  }
}

void run_fit_damping(const FitDampingArgs& a) {
  // Flags first (exit 2 before any work).
  if (!a.radius) throw InputError("--radius is required: the radius of the sphere(s) in m");
  require_positive("--radius", *a.radius, "m");
  if (a.wall && a.radius2) throw InputError("--radius2 cannot be combined with --wall");
  if (a.radius2) require_positive("--radius2", *a.radius2, "m");
  if (a.min_damping) require_positive("--min-damping", *a.min_damping, "s");
  if (a.max_damping) require_positive("--max-damping", *a.max_damping, "s");
  if (a.min_damping && a.max_damping && !(*a.min_damping < *a.max_damping)) {
    throw InputError("--min-damping = " + exact_number(*a.min_damping) +
                     " s is out of range: must be below --max-damping = " + exact_number(*a.max_damping) + " s");
  }
  const bool saving = a.save || a.save_as.has_value();
  std::optional<MaterialDatabase> db;
  std::optional<Material> material;
  if (a.material || saving) {
    db.emplace(saving ? open_materials_for_writing(a.db) : open_materials_for_reading(a.db));
    if (a.material) material = db->get(*a.material);
  }
  if (db) check_save_flags(a, material, *db);
  const ElasticMaterial elastic = elastic_from(a, material);

  const std::vector<RestitutionMeasurement> data = read_restitution_csv(a.data);
  if (data.size() < 2) {
    throw InputError(a.data + ": " + std::to_string(data.size()) + " data row" + (data.size() == 1 ? "" : "s") +
                     ": need at least 2 to fit A and estimate its uncertainty");
  }

  const Body body = Body::sphere(elastic, *a.radius);
  const Body partner = a.wall ? Body::wall(elastic) : Body::sphere(elastic, a.radius2.value_or(*a.radius));
  DampingFitOptions options;
  options.criterion = end_criterion_from(a.criterion);
  options.model.source = source_of(a.model);
  options.min_damping_s = a.min_damping;
  options.max_damping_s = a.max_damping;
  const DampingFitResult fit = fit_damping(body, partner, data, options);
  const ContactPair pair = make_contact(body, partner);

  std::optional<SaveOutcome> saved;
  const bool can_save = fit.status == DampingFitStatus::converged && std::isfinite(fit.damping_uncertainty_s);
  if (saving && can_save) saved = save_fit(a, *material, fit, *db);

  if (a.json) {
    std::cout << fit_json(a, pair, material, fit, saved).dump(2) << '\n';  // keys in the documented order
  } else {
    print_fit_table(a, pair, material, elastic, fit, saved);
  }
  if (saving && !can_save) {
    throw Error("not saved: the fit did not converge inside the search bounds (status " +
                std::string(to_string(fit.status)) + "): " + fit.message);
  }
}

}  // namespace

void add_fit_damping_command(CLI::App& app) {
  auto args = std::make_shared<FitDampingArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fit-damping",
      "Fit the viscoelastic dissipative constant A [s] to measured coefficients of restitution by\n"
      "weighted least squares in ln A through the collision model (master curve, or the CVODE\n"
      "solver beyond it). Reports A, its 1-sigma uncertainty (linearised covariance; scaled by\n"
      "chi2/dof when the data have no uncertainty column), chi2, and per point the fitted\n"
      "restitution, the residual and beta. --save stores A in the user materials database.\n"
      "Data: CSV with a header naming impact_speed_m_s,restitution[,uncertainty]; '#' lines are\n"
      "comments. See docs/calibration.md.\n"
      "Example: grainscale fit-damping --data drops.csv --material steel --radius 0.01\n"
      "         grainscale fit-damping --data drops.csv --material steel --radius 0.01 --save-as 'my steel'");
  cmd->add_option("--data", args->data, "CSV file of measurements: impact_speed_m_s,restitution[,uncertainty]")
      ->required();
  cmd->add_option("--material", args->material,
                  "the material of both bodies, from the materials database (name or alias); --youngs,\n"
                  "--poisson, --density override its values (not with --save)");
  cmd->add_option("--db", args->db.db,
                  "user materials database (default: $GRAINSCALE_DB, else the XDG data directory)");
  cmd->add_option("--busy-timeout-ms", args->db.busy_timeout_ms,
                  "how long --save waits for another process's write transaction [ms], in [0, 600000]")
      ->capture_default_str();
  cmd->add_option("--youngs", args->youngs, "Young's modulus Y [Pa], > 0");
  cmd->add_option("--poisson", args->poisson, "Poisson ratio nu, in (-1, 0.5)");
  cmd->add_option("--density", args->density, "density rho [kg/m^3], > 0");
  cmd->add_option("--radius", args->radius, "radius of the sphere [m], > 0")->required();
  cmd->add_option("--radius2", args->radius2, "radius of the partner sphere [m], > 0 (default: --radius)");
  cmd->add_flag("--wall", args->wall, "the partner is a flat wall of the same material (infinite radius and mass)");
  cmd->add_option("--criterion", args->criterion, criterion_help() + "; use the same one wherever the fitted A is used")
      ->check(CLI::IsMember({"overlap", "force"}));
  cmd->add_option("--model", args->model,
                  "how eps(beta) is computed: auto (master curve where it covers beta, error <= 1e-10;\n"
                  "the solver beyond), master-curve, or solver (CVODE at rel_tol 1e-12; slower)")
      ->check(CLI::IsMember({"auto", "master-curve", "solver"}))
      ->capture_default_str();
  cmd->add_option("--min-damping", args->min_damping,
                  "lower bound of the search [s], > 0 (default: where the largest beta is 1e-9)");
  cmd->add_option("--max-damping", args->max_damping,
                  "upper bound of the search [s], > --min-damping (default: where the largest beta is 1e4)");
  cmd->add_flag("--save", args->save,
                "store A and its source in the user database row of --material (a user row is updated;\n"
                "a shipped row is read-only: use --save-as)");
  cmd->add_option("--save-as", args->save_as,
                  "store A in a new user material NAME, a copy of --material's row with the fitted A\n"
                  "(implies --save)");
  cmd->add_flag("--json", args->json, "print one JSON document on stdout instead of a table");
  cmd->callback([args] { run_fit_damping(*args); });
}

}  // namespace grainscale::cli
