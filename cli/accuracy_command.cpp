// grainscale accuracy: the work-precision study — what each way of computing a collision gets
// wrong, and what it costs (docs/PERFORMANCE.md reads the diagram).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "grainscale/accuracy.hpp"
#include "grainscale/error.hpp"
#include "grainscale/master_curve.hpp"

namespace grainscale::cli {
namespace {

struct AccuracyArgs {
  std::vector<double> betas = WorkPrecisionOptions{}.betas;
  std::vector<double> rel_tols = WorkPrecisionOptions{}.rel_tols;
  std::vector<long> verlet_steps = WorkPrecisionOptions{}.verlet_steps;
  std::optional<std::string> criterion;
  double timing_budget_s = WorkPrecisionOptions{}.timing_budget_s;
  std::string reference_table;
  std::string svg;
  bool json = false;
};

// The error floor: the smallest error any CVODE set-up reached, and where.
struct Floor {
  double restitution = 1.0, duration = 1.0;
  std::string restitution_at, duration_at;
};

Floor floor_of(const WorkPrecisionStudy& s) {
  Floor f;
  for (const auto& p : s.points) {
    if (p.method.rfind("cvode", 0) != 0 || !p.all_ended) continue;
    const std::string at = p.method + " rel_tol " + short_number(p.setting_value, 3);
    if (p.max_restitution_error < f.restitution) {
      f.restitution = p.max_restitution_error;
      f.restitution_at = at;
    }
    if (p.max_duration_error < f.duration) {
      f.duration = p.max_duration_error;
      f.duration_at = at;
    }
  }
  return f;
}

std::string setting_text(const WorkPrecisionPoint& p) {
  if (p.setting == "rel_tol") return "rel_tol " + short_number(p.setting_value, 3);
  if (p.setting == "steps_per_collision") return "N = " + short_number(p.setting_value, 6);
  return "table";
}

nlohmann::json study_json(const WorkPrecisionStudy& s) {
  const auto& r = s.reference;
  const Floor f = floor_of(s);
  nlohmann::json doc;
  doc["criterion"] = to_string(s.options.criterion);
  doc["betas"] = s.options.betas;
  doc["errors"] = "relative: |value - reference| / reference, maximum over the betas";
  doc["reference"] = {{"description", r.description},
                      {"restitution", r.restitution},
                      {"duration", r.duration},
                      {"cross_check", r.cross_check},
                      {"cross_check_restitution_difference", r.cross_check_restitution},
                      {"cross_check_duration_difference", r.cross_check_duration},
                      {"table", s.options.reference_table_csv.empty() ? nlohmann::json(nullptr)
                                                                      : nlohmann::json(s.options.reference_table_csv)},
                      {"table_rows_matched", r.table_rows_matched},
                      {"table_restitution_difference", r.table_restitution},
                      {"table_duration_difference", r.table_duration}};
  doc["floor"] = {{"restitution_error", f.restitution},
                  {"restitution_at", f.restitution_at},
                  {"duration_error", f.duration},
                  {"duration_at", f.duration_at}};
  doc["points"] = nlohmann::json::array();
  for (const auto& p : s.points) {
    nlohmann::json j = {{"method", p.method},
                        {"setting", p.setting},
                        {"setting_value",
                         p.setting == "none" ? nlohmann::json(nullptr) : nlohmann::json(p.setting_value)},
                        {"all_ended", p.all_ended},
                        {"max_restitution_error", p.max_restitution_error},
                        {"max_duration_error", p.max_duration_error},
                        {"mean_time_us", p.mean_time_us},
                        {"mean_steps", p.mean_steps},
                        {"mean_rhs_evals", p.mean_rhs_evals}};
    j["samples"] = nlohmann::json::array();
    for (const auto& x : p.samples) {
      j["samples"].push_back(
          {{"beta", x.beta},
           {"ended", x.ended},
           {"restitution_error", x.ended ? nlohmann::json(x.restitution_error) : nlohmann::json(nullptr)},
           {"duration_error", x.ended ? nlohmann::json(x.duration_error) : nlohmann::json(nullptr)},
           {"time_us", x.time_us},
           {"steps", x.steps},
           {"rhs_evals", x.rhs_evals}});
    }
    doc["points"].push_back(j);
  }
  doc["wall_time_s"] = s.wall_time_s;
  return doc;
}

void print_table(const WorkPrecisionStudy& s) {
  const auto& r = s.reference;
  std::printf("Work-precision study, %s end, beta in {", to_string(s.options.criterion));
  for (std::size_t i = 0; i < s.options.betas.size(); ++i)
    std::printf("%s%s", i ? ", " : "", short_number(s.options.betas[i]).c_str());
  std::printf("}\n");
  std::printf(
      "  errors: relative to the reference, maximum over the betas; time: mean over the betas of the\n"
      "  median CPU time per evaluation; steps and rhs evaluations: mean per evaluation\n");
  std::printf("  reference: %s\n", r.description.c_str());
  std::printf("  cross-check: %s:\n    largest difference %.2e in restitution, %.2e in duration\n",
              r.cross_check.c_str(), r.cross_check_restitution, r.cross_check_duration);
  if (!s.options.reference_table_csv.empty()) {
    std::printf(
        "  high-precision table %s: %d matching rows, largest difference %.2e in restitution, %.2e in duration\n",
        s.options.reference_table_csv.c_str(), r.table_rows_matched, r.table_restitution, r.table_duration);
  }
  std::printf("\n  %-16s %-14s %12s %12s %12s %10s %10s\n", "method", "setting", "err(eps)", "err(dur)", "time [us]",
              "steps", "rhs evals");
  for (const auto& p : s.points) {
    std::printf("  %-16s %-14s %12.2e %12.2e %12.4g %10.0f %10.0f%s\n", p.method.c_str(), setting_text(p).c_str(),
                p.max_restitution_error, p.max_duration_error, p.mean_time_us, p.mean_steps, p.mean_rhs_evals,
                p.all_ended ? "" : "  (some did not end)");
  }
  const Floor f = floor_of(s);
  const double measurable = std::max({r.cross_check_restitution, r.table_restitution, 1e-16});
  std::printf("\n  smallest CVODE error: %.1e in restitution (%s), %.1e in duration (%s).\n", f.restitution,
              f.restitution_at.c_str(), f.duration, f.duration_at.c_str());
  std::printf(
      "  floor: errors below the reference's uncertainty (%.1e: its cross-check difference) cannot be\n"
      "  measured; CVODE's own floor is ~1e-12 in double precision (end time located to ~1e-15 in sigma,\n"
      "  eps from sqrt(1 - D) or -x'), reached where rel_tol <= 1e-11 and eps is not small. Where eps is\n"
      "  small (beta >= 10, overlap end: eps = 10.07 beta^-5) the solver scales its absolute tolerances\n"
      "  to that size in the creeping phase; its relative error there is 3-13 rel_tol, set by BDF's\n"
      "  error accumulation over the long creep. The master curve's proven bound is %.0e.\n",
      measurable, kMasterCurveRelativeErrorBound);
  std::printf("  wall time %.1f s\n", s.wall_time_s);
}

// ---- SVG work-precision diagram (self-made, no external assets) ----------------------------

struct Series {
  const char* method;
  const char* label;
  const char* colour;
};

// Drawn in this order: the automatic choice first, wide and pale, because it coincides with
// ERK, Adams or BDF where it picks them.
constexpr Series kSeries[] = {
    {"cvode_automatic", "automatic choice (pale band: rk_table, Adams or BDF, as it picks)", "#2ca02c"},
    {"arkode_erk", "ARKODE ERK, Fehlberg 13(7)8, rel_tol 1e-3 .. 1e-12", "#9467bd"},
    {"rk_table", "rk_table: Fehlberg 13(7)8 from SUNDIALS in plain C++, rel_tol 1e-3 .. 1e-12", "#8c564b"},
    {"cvode_adams", "CVODE Adams, rel_tol 1e-3 .. 1e-12", "#1f77b4"},
    {"cvode_bdf", "CVODE BDF, rel_tol 1e-3 .. 1e-12", "#d62728"},
    {"verlet", "velocity Verlet, N = 10 .. 1e4 steps per collision", "#ff7f0e"},
    {"master_curve", "master curve (table)", "#000000"},
};

std::string svg_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

void svg_panel(std::ostringstream& os, const WorkPrecisionStudy& s, bool restitution, double x0, double y0, double w,
               double h) {
  // x: relative error (log), y: time per evaluation in us (log).
  const double ex_lo = -14, ex_hi = 0;
  double t_lo = 1e300, t_hi = 0;
  for (const auto& p : s.points) {
    t_lo = std::min(t_lo, p.mean_time_us);
    t_hi = std::max(t_hi, p.mean_time_us);
  }
  const double ey_lo = std::floor(std::log10(std::max(t_lo, 1e-4)) - 0.3);
  const double ey_hi = std::ceil(std::log10(std::max(t_hi, 1e-3)) + 0.1);
  auto X = [&](double err) {
    const double e = std::clamp(std::log10(std::max(err, 1e-14)), ex_lo, ex_hi);
    return x0 + (e - ex_lo) / (ex_hi - ex_lo) * w;
  };
  auto Y = [&](double t) {
    const double e = std::clamp(std::log10(std::max(t, 1e-6)), ey_lo, ey_hi);
    return y0 + h - (e - ey_lo) / (ey_hi - ey_lo) * h;
  };
  os << "<rect x='" << x0 << "' y='" << y0 << "' width='" << w << "' height='" << h
     << "' fill='none' stroke='#333'/>\n";
  for (int e = static_cast<int>(ex_lo); e <= static_cast<int>(ex_hi); ++e) {
    const double x = x0 + (e - ex_lo) / (ex_hi - ex_lo) * w;
    os << "<line x1='" << svg_number(x) << "' y1='" << y0 << "' x2='" << svg_number(x) << "' y2='" << y0 + h
       << "' stroke='#ddd'/>\n";
    if (e % 2 == 0) {
      os << "<text x='" << svg_number(x) << "' y='" << y0 + h + 16 << "' font-size='11' text-anchor='middle'>1e" << e
         << "</text>\n";
    }
  }
  for (int e = static_cast<int>(ey_lo); e <= static_cast<int>(ey_hi); ++e) {
    const double y = y0 + h - (e - ey_lo) / (ey_hi - ey_lo) * h;
    os << "<line x1='" << x0 << "' y1='" << svg_number(y) << "' x2='" << x0 + w << "' y2='" << svg_number(y)
       << "' stroke='#ddd'/>\n";
    os << "<text x='" << x0 - 6 << "' y='" << svg_number(y + 4) << "' font-size='11' text-anchor='end'>1e" << e
       << "</text>\n";
  }
  // The master curve's proven bound.
  const double xb = X(kMasterCurveRelativeErrorBound);
  os << "<line x1='" << svg_number(xb) << "' y1='" << y0 << "' x2='" << svg_number(xb) << "' y2='" << y0 + h
     << "' stroke='#000' stroke-dasharray='4,3'/>\n"
     << "<text x='" << svg_number(xb + 3) << "' y='" << y0 + 12 << "' font-size='10'>table bound</text>\n";
  for (const Series& series : kSeries) {
    std::ostringstream path, marks;
    int n = 0;
    for (const auto& p : s.points) {
      if (p.method != series.method || !p.all_ended) continue;
      const double err = restitution ? p.max_restitution_error : p.max_duration_error;
      path << (n++ ? " L" : "M") << svg_number(X(err)) << ',' << svg_number(Y(p.mean_time_us));
      marks << "<circle cx='" << svg_number(X(err)) << "' cy='" << svg_number(Y(p.mean_time_us)) << "' r='"
            << (std::string(series.method) == "master_curve" ? 5 : 3) << "' fill='" << series.colour << "'><title>"
            << p.method << ' ' << setting_text(p) << ": error " << short_number(err, 3) << ", "
            << short_number(p.mean_time_us, 3) << " us</title></circle>\n";
      const bool label = (p.setting == "rel_tol" && (p.setting_value == 1e-3 || p.setting_value == 1e-12) &&
                          std::string(series.method) == "cvode_adams") ||
                         (p.setting == "steps_per_collision" && (p.setting_value == 10 || p.setting_value == 1e4));
      if (label) {
        marks << "<text x='" << svg_number(X(err) + 5) << "' y='" << svg_number(Y(p.mean_time_us) - 5)
              << "' font-size='10' fill='" << series.colour << "'>" << setting_text(p) << "</text>\n";
      }
    }
    if (n > 1) {
      const bool wide = std::string(series.method) == "cvode_automatic";
      os << "<path d='" << path.str() << "' fill='none' stroke='" << series.colour << "' stroke-width='"
         << (wide ? "7' stroke-opacity='0.35'" : "1.5'") << "/>\n";
    }
    os << marks.str();
  }
  os << "<text x='" << x0 + w / 2 << "' y='" << y0 + h + 34
     << "' font-size='12' text-anchor='middle'>relative error in " << (restitution ? "restitution" : "duration")
     << " (max over beta)</text>\n";
  os << "<text x='" << x0 - 44 << "' y='" << y0 + h / 2
     << "' font-size='12' text-anchor='middle' transform='rotate(-90 " << x0 - 44 << ' ' << y0 + h / 2
     << ")'>time per evaluation [us]</text>\n";
}

std::string study_svg(const WorkPrecisionStudy& s) {
  const double W = 1000, H = 520;
  std::ostringstream os;
  os << "<?xml version='1.0' encoding='UTF-8'?>\n"
     << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' viewBox='0 0 " << W << ' '
     << H << "' font-family='sans-serif'>\n"
     << "<rect width='100%' height='100%' fill='white'/>\n";
  std::ostringstream betas;
  for (std::size_t i = 0; i < s.options.betas.size(); ++i) betas << (i ? ", " : "") << short_number(s.options.betas[i]);
  os << "<text x='" << W / 2
     << "' y='22' font-size='15' text-anchor='middle'>Work-precision: viscoelastic Hertz collision, "
     << to_string(s.options.criterion) << " end, beta in {" << betas.str() << "}</text>\n";
  svg_panel(os, s, true, 70, 50, 400, 340);
  svg_panel(os, s, false, 570, 50, 400, 340);
  double y = 445;
  for (const Series& series : kSeries) {
    os << "<circle cx='80' cy='" << y - 4 << "' r='4' fill='" << series.colour << "'/>"
       << "<text x='92' y='" << y << "' font-size='12'>" << series.label << "</text>\n";
    y += 15;
  }
  char note[200];
  std::snprintf(note, sizeof note, "reference cross-check difference: %.1e (restitution), %.1e (duration)",
                s.reference.cross_check_restitution, s.reference.cross_check_duration);
  os << "<text x='570' y='475' font-size='11'>" << note << "</text>\n"
     << "<text x='570' y='490' font-size='11'>errors are drawn clamped to [1e-14, 1]; times: median CPU time</text>\n"
     << "</svg>\n";
  return os.str();
}

void run_accuracy(const AccuracyArgs& a) {
  WorkPrecisionOptions o;
  o.betas = a.betas;
  o.rel_tols = a.rel_tols;
  o.verlet_steps = a.verlet_steps;
  o.criterion = end_criterion_from(a.criterion);
  o.timing_budget_s = a.timing_budget_s;
  o.reference_table_csv = a.reference_table;
  o.validate();
  const WorkPrecisionStudy study =
      run_work_precision(o, [](const std::string& line) { std::cerr << "accuracy: " << line << std::endl; });
  if (!a.svg.empty()) {
    write_file_atomically(a.svg, study_svg(study));
    std::cerr << "accuracy: wrote " << a.svg << std::endl;
  }
  if (a.json) {
    print_json(study_json(study));
  } else {
    print_table(study);
  }
}

}  // namespace

void add_accuracy_command(CLI::App& app) {
  auto args = std::make_shared<AccuracyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "accuracy",
      "Work-precision study: for CVODE (Adams, BDF, automatic), ARKODE ERK and rk_table at each\n"
      "rel_tol, the master curve,\n"
      "and DEM-style velocity Verlet at N steps per collision, the relative error in restitution and\n"
      "duration against an independent reference, and the time per evaluation. Progress on stderr.\n"
      "Example: grainscale accuracy --beta 0.01,1 --svg work_precision.svg");
  cmd->add_option("--beta", args->betas, "dimensionless damping values, comma-separated, each in [0, 1e3]")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--criterion", args->criterion, criterion_help())->check(CLI::IsMember({"overlap", "force"}));
  cmd->add_option("--rel-tols", args->rel_tols, "CVODE relative tolerances, comma-separated, each in [1e-13, 1e-2]")
      ->delimiter(',');
  cmd->add_option("--verlet-steps", args->verlet_steps, "Verlet steps per collision, comma-separated, each in [2, 1e6]")
      ->delimiter(',');
  cmd->add_option("--timing-budget", args->timing_budget_s,
                  "seconds spent timing each method, setting and beta (median of >= 3 repeats), in [0, 10]")
      ->capture_default_str();
  cmd->add_option("--reference-table", args->reference_table,
                  "also compare the reference with this high-precision CSV table "
                  "(beta,criterion,restitution,dissipated_fraction,duration,...)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--svg", args->svg, "write the work-precision diagram to this SVG file");
  cmd->add_flag("--json", args->json, "print one JSON document on stdout instead of a table");
  cmd->callback([args] { run_accuracy(*args); });
}

}  // namespace grainscale::cli
