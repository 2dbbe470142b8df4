// grainscale collide: one two-body collision, in SI (material flags) or dimensionless (--beta).
#include <CLI/CLI.hpp>

#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/collision.hpp"
#include "grainscale/collision_report.hpp"
#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"
#include "grainscale/limits.hpp"
#include "grainscale/material_database.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale::cli {
namespace {

struct BodyFlags {
  std::optional<double> youngs, poisson, density, damping, radius;
  std::optional<double> yield_strength;  // [Pa]: from --yield-strength(2) or the named material
};

struct CollideArgs {
  BodyFlags first, second;
  std::optional<std::string> material, material2;  // database names; explicit flags override them
  MaterialDbFlags db;
  bool wall = false;
  std::optional<double> speed;
  std::optional<double> yield_strength, yield_strength2;  // [Pa]; only the limit warnings use them
  std::optional<double> beta;
  std::string criterion = to_string(kDefaultEndCriterion);
  std::string method = "auto";
  double rel_tol = CollisionOptions{}.rel_tol;
  long max_steps = CollisionOptions{}.max_steps;
  std::string trajectory;
  bool force = false;
  bool json = false;
};

// The named material supplies the values the user did not give explicitly.
void fill_from_material(BodyFlags& f, const Material& m) {
  if (!f.youngs) f.youngs = m.youngs_modulus_pa;
  if (!f.poisson) f.poisson = m.poisson_ratio;
  if (!f.density) f.density = m.density_kg_m3;
  if (!f.damping) f.damping = m.damping_s;
  if (!f.yield_strength) f.yield_strength = m.yield_strength_pa;
}

ElasticMaterial material_from(const BodyFlags& f, const std::string& suffix) {
  auto need = [&](const std::optional<double>& v, const char* flag) {
    if (!v) {
      throw InputError(std::string("--") + flag + suffix +
                       " is required (or use --beta for a dimensionless collision)");
    }
    return *v;
  };
  ElasticMaterial m;
  m.youngs_modulus_pa = need(f.youngs, "youngs");
  m.poisson_ratio = need(f.poisson, "poisson");
  m.density_kg_m3 = need(f.density, "density");
  m.damping_s = f.damping;
  return m;  // make_contact() validates it ("body 1 youngs_modulus", ...: flags by cli_support.cpp)
}

std::vector<EndCriterion> criteria_of(const std::string& name) {
  if (name == "overlap") return {EndCriterion::overlap};
  if (name == "force") return {EndCriterion::force};
  return {EndCriterion::overlap, EndCriterion::force};
}

IntegrationMethod method_of(const std::string& name) {
  if (name == "adams") return IntegrationMethod::adams;
  if (name == "bdf") return IntegrationMethod::bdf;
  if (name == "adams-bdf") return IntegrationMethod::adams_then_bdf;
  if (name == "erk") return IntegrationMethod::erk;
  if (name == "erk-bdf") return IntegrationMethod::erk_then_bdf;
  if (name == "rk-table") return IntegrationMethod::rk_table;
  return IntegrationMethod::automatic;
}

std::string trajectory_csv(const CollisionReport& report) {
  const std::optional<CollisionScales>& scales = report.scales;
  std::ostringstream out;
  out.precision(17);
  if (scales) {
    out << "criterion,time_s,overlap_m,overlap_rate_m_s,force_n\n";
  } else {
    out << "criterion,time_tau0,overlap_xi0,overlap_rate_g,force_m_g2_per_xi0\n";
  }
  for (const CollisionRun& run : report.runs) {
    const char* criterion = to_string(run.result.criterion);
    for (const auto& p : run.trajectory) {
      if (scales) {
        out << criterion << ',' << p.time * scales->tau0_s << ',' << p.overlap * scales->xi0_m << ','
            << p.overlap_rate * scales->impact_speed_m_s << ',' << p.force * scales->force0_n << '\n';
      } else {
        out << criterion << ',' << p.time << ',' << p.overlap << ',' << p.overlap_rate << ',' << p.force << '\n';
      }
    }
  }
  return out.str();
}

void print_warnings(const std::vector<std::string>& warnings) {
  if (warnings.empty()) return;
  std::cout << '\n';
  for (const auto& w : warnings) std::cout << "  warning: " << w << '\n';
}

void print_table(const CollisionReport& report) {
  const std::optional<ContactPair>& pair = report.pair;
  const std::optional<CollisionScales>& scales = report.scales;
  std::vector<CollisionResult> results;
  std::vector<std::optional<PhysicalCollision>> si;
  for (const CollisionRun& run : report.runs) {
    results.push_back(run.result);
    si.push_back(run.physical);
  }
  std::cout << "Viscoelastic Hertz collision";
  if (scales) {
    std::cout << " at impact speed " << short_number(scales->impact_speed_m_s) << " m/s\n";
    std::cout << "  effective radius  " << short_number(pair->effective_radius_m) << " m\n"
              << "  effective mass    " << short_number(pair->effective_mass_kg) << " kg\n"
              << "  effective modulus " << short_number(pair->effective_modulus_pa) << " Pa\n"
              << "  damping A         " << short_number(*pair->damping_s) << " s (" << to_string(pair->damping_rule)
              << ")\n"
              << "  xi0 = " << short_number(scales->xi0_m) << " m, tau0 = " << short_number(scales->tau0_s) << " s\n";
    if (pair->damping_rule == PairDamping::compliance_weighted) {
      std::cout << "  note: the pair's A is the compliance-weighted mean of the two materials' "
                   "values, an approximation (no exact rule exists)\n";
    }
  } else {
    std::cout << " (dimensionless)\n";
  }
  std::cout << "  beta = " << short_number(results.front().beta, 10) << "\n\n";
  std::printf("  %-24s", "end criterion");
  for (const auto& r : results) std::printf("%22s", to_string(r.criterion));
  std::printf("\n");
  auto row = [&](const char* label, auto get) {
    std::printf("  %-24s", label);
    for (std::size_t i = 0; i < results.size(); ++i) std::printf("%22s", get(i).c_str());
    std::printf("\n");
  };
  auto when_ended = [&](std::size_t i, double v, int digits = 12) {
    return results[i].ended ? short_number(v, digits) : std::string("-");
  };
  row("restitution", [&](std::size_t i) { return when_ended(i, results[i].restitution); });
  row("dissipated fraction", [&](std::size_t i) { return when_ended(i, results[i].dissipated_fraction, 10); });
  if (scales) {
    row("duration [s]", [&](std::size_t i) { return when_ended(i, si[i]->duration_s, 10); });
    row("max overlap [m]", [&](std::size_t i) { return when_ended(i, si[i]->max_overlap_m, 10); });
    row("peak force [N]", [&](std::size_t i) { return when_ended(i, si[i]->peak_force_n, 10); });
  }
  row("duration [tau0]", [&](std::size_t i) { return when_ended(i, results[i].duration, 10); });
  row("max overlap [xi0]", [&](std::size_t i) { return when_ended(i, results[i].max_overlap, 10); });
  row("ended", [&](std::size_t i) { return std::string(to_string(results[i].termination)); });
  row("method", [&](std::size_t i) { return std::string(to_string(results[i].solver.method)); });
  row("steps", [&](std::size_t i) { return std::to_string(results[i].solver.steps); });
  row("rhs evaluations", [&](std::size_t i) { return std::to_string(results[i].solver.rhs_evals); });
  for (const auto& r : results) {
    if (!r.ended) std::cout << "  " << to_string(r.criterion) << ": " << r.message << '\n';
  }
}

void run_collide(const CollideArgs& a) {
  if (!a.trajectory.empty()) check_output_file("--trajectory", a.trajectory, a.force);  // before the work
  CollisionOptions options;
  options.rel_tol = a.rel_tol;
  options.max_steps = a.max_steps;
  options.method = method_of(a.method);
  options.validate();

  CollisionRequest request;
  request.options = options;
  request.criteria = criteria_of(a.criterion);
  request.record_trajectory = !a.trajectory.empty();
  BodyFlags flags1 = a.first, flags2 = a.second;
  flags1.yield_strength = a.yield_strength;
  flags2.yield_strength = a.yield_strength2;
  if (a.beta) {
    require_non_negative("--beta", *a.beta, "");
    request.beta = *a.beta;
  } else {
    BodyFlags& f1 = flags1;
    BodyFlags& f2 = flags2;
    if (a.material || a.material2) {
      const MaterialDatabase db = open_materials_for_reading(a.db);
      if (a.material) fill_from_material(f1, db.get(*a.material));
      if (a.material2) fill_from_material(f2, db.get(*a.material2));
    }
    // Body 2 is body 1's material unless given: so is its yield strength.
    if (!a.material2 && !f2.yield_strength) f2.yield_strength = f1.yield_strength;
    const ElasticMaterial m1 = material_from(f1, "");
    if (!f2.youngs) f2.youngs = f1.youngs;
    if (!f2.poisson) f2.poisson = f1.poisson;
    if (!f2.density) f2.density = f1.density;
    if (!f2.damping) f2.damping = f1.damping;
    const ElasticMaterial m2 = material_from(f2, "2");
    if (!a.first.radius) throw InputError("--radius is required (or use --beta)");
    require_positive("--radius", *a.first.radius, "m");
    const Body b1 = Body::sphere(m1, *a.first.radius);
    Body b2;
    if (a.wall) {
      if (a.second.radius) throw InputError("--radius2 cannot be combined with --wall");
      b2 = Body::wall(m2);
    } else {
      const double r2 = a.second.radius.value_or(*a.first.radius);
      require_positive("--radius2", r2, "m");
      b2 = Body::sphere(m2, r2);
    }
    if (!a.speed) throw InputError("--speed is required (impact speed in m/s)");
    require_positive("--speed", *a.speed, "m/s");
    if (a.yield_strength) require_positive("--yield-strength", *a.yield_strength, "Pa");
    if (a.yield_strength2) require_positive("--yield-strength2", *a.yield_strength2, "Pa");
    if (!make_contact(b1, b2).damping_s) {
      throw InputError("--damping is required: the dissipative constant A in s (0 for an elastic collision)");
    }
    request.body1 = b1;
    request.body2 = b2;
    request.impact_speed_m_s = *a.speed;
    request.limits.yield_strength1_pa = flags1.yield_strength;
    request.limits.yield_strength2_pa = flags2.yield_strength;
  }

  const CollisionReport report = run_collisions(request);
  if (!a.trajectory.empty()) write_output_file("--trajectory", a.trajectory, trajectory_csv(report), a.force);
  if (a.json) {
    std::cout << collision_report_json(report) << '\n';
  } else {
    print_table(report);
    print_warnings(report.warnings);
  }
  // A solver failure is a failure (exit 1), after the results that did end have been printed.
  for (const CollisionRun& run : report.runs) {
    const CollisionResult& r = run.result;
    if (r.termination != Termination::solver_failure) continue;
    throw SolverError("the collision solver gave up on the " + std::string(to_string(r.criterion)) +
                      " end at beta = " + format_number(r.beta) + " (" + r.message + ")");
  }
}

}  // namespace

void add_collide_command(CLI::App& app) {
  auto args = std::make_shared<CollideArgs>();
  CLI::App* cmd = app.add_subcommand(
      "collide",
      "Solve one two-body viscoelastic Hertz collision: restitution, duration, maximum overlap,\n"
      "peak force. Give the material and geometry (SI units), or --beta for the dimensionless form.\n"
      "Example: grainscale collide --youngs 20.6e10 --poisson 0.29 --density 7700 --damping 2e-5 \\\n"
      "           --radius 0.1 --speed 1");
  cmd->add_option("--material", args->material,
                  "body 1's material from the materials database (name or alias); explicit --youngs,\n"
                  "--poisson, --density, --damping override its values");
  cmd->add_option("--material2", args->material2, "body 2's material (default: body 1's); --youngs2 etc. override it");
  cmd->add_option("--db", args->db.db, "user materials database (see grainscale materials --help)");
  cmd->add_option("--youngs", args->first.youngs, "Young's modulus Y of body 1 [Pa]");
  cmd->add_option("--poisson", args->first.poisson, "Poisson ratio nu of body 1, in (-1, 0.5)");
  cmd->add_option("--density", args->first.density, "density rho of body 1 [kg/m^3]");
  cmd->add_option("--damping", args->first.damping, "dissipative constant A of body 1 [s], >= 0");
  cmd->add_option("--radius", args->first.radius, "radius of body 1 [m]");
  cmd->add_option("--youngs2", args->second.youngs, "Young's modulus of body 2 [Pa] (default: body 1's)");
  cmd->add_option("--poisson2", args->second.poisson, "Poisson ratio of body 2 (default: body 1's)");
  cmd->add_option("--density2", args->second.density, "density of body 2 [kg/m^3] (default: body 1's)");
  cmd->add_option("--damping2", args->second.damping, "A of body 2 [s] (default: body 1's)");
  cmd->add_option("--radius2", args->second.radius, "radius of body 2 [m] (default: body 1's)");
  cmd->add_flag("--wall", args->wall, "body 2 is a flat wall (infinite radius and mass) of the second material");
  cmd->add_option("--speed", args->speed, "impact speed g [m/s]");
  cmd->add_option("--yield-strength", args->yield_strength,
                  "yield strength of body 1 [Pa], > 0: warn when the impact is past first yield\n"
                  "(p0 = 1.60 Y, docs/limits.md)");
  cmd->add_option("--yield-strength2", args->yield_strength2, "yield strength of body 2 [Pa] (default: body 1's)");
  cmd->add_option("--beta", args->beta, "dimensionless damping beta >= 0: solve Eq. (6) directly, no material");
  cmd->add_option("--criterion", args->criterion, criterion_help() + "; both: solve and print both")
      ->check(CLI::IsMember({"overlap", "force", "both"}));
  cmd->add_option("--method", args->method,
                  "integrator: adams, bdf, adams-bdf (Adams to the creeping phase, then BDF), erk (ARKODE\n"
                  "explicit Runge-Kutta 8(7)), erk-bdf (ERK to the creeping phase, then BDF), rk-table (the\n"
                  "same Fehlberg 13(7)8 table from SUNDIALS, stepped in plain C++) or auto (by beta)")
      ->check(CLI::IsMember({"adams", "bdf", "adams-bdf", "erk", "erk-bdf", "rk-table", "auto"}))
      ->capture_default_str();
  cmd->add_option("--rel-tol", args->rel_tol, "relative tolerance of the integrator, in (1e-14, 1e-2]")
      ->capture_default_str();
  cmd->add_option("--max-steps", args->max_steps, "step limit per collision, >= 10")->capture_default_str();
  cmd->add_option("--trajectory", args->trajectory,
                  "write the trajectory (time, overlap, overlap rate, force; SI) to this CSV file\n"
                  "(atomically: a failed write leaves no partial file); an existing file is refused\n"
                  "unless --force is given");
  cmd->add_flag("--force", args->force, "replace an existing --trajectory file");
  cmd->add_flag("--json", args->json, "print one JSON document on stdout instead of a table");
  // --beta is the whole dimensionless collision: a material or geometry flag beside it would be
  // ignored, so the pair is refused naming both ("--beta excludes --youngs").
  CLI::Option* beta = cmd->get_option("--beta");
  for (const char* name : {"--material", "--material2", "--youngs", "--poisson", "--density", "--damping", "--radius",
                           "--youngs2", "--poisson2", "--density2", "--damping2", "--radius2", "--wall", "--speed"}) {
    beta->excludes(cmd->get_option(name));
  }
  cmd->callback([args] { run_collide(*args); });
}

}  // namespace grainscale::cli
