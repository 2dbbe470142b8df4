#include "grainscale/accuracy.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <fstream>
#include <sstream>

#include "collision_reference.hpp"
#include "grainscale/error.hpp"
#include "grainscale/master_curve.hpp"
#include "grainscale/verlet.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

// CPU time of the calling thread, in seconds: on a shared machine, time spent descheduled
// does not count against the method being timed (wall time did, by factors up to 3 here).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

using Clock = std::chrono::steady_clock;

double relative_difference(double value, double reference) {
  return std::fabs(value - reference) / std::fabs(reference);
}

volatile double g_sink = 0.0;  // keeps timed calls from being optimised away

// Median CPU time per call of `fn` (returns a value to sink), in microseconds. Reading the
// thread CPU clock is a system call (its cost: docs/PERFORMANCE.md), so calls are batched until
// one timed sample lasts >= 1 ms, which keeps the clock's share small.
template <typename Fn>
double median_time_us(Fn&& fn, double budget_s) {
  long batch = 1;
  for (;;) {
    const double t0 = thread_cpu_s();
    double acc = 0.0;
    for (long i = 0; i < batch; ++i) acc += fn();
    g_sink = g_sink + acc;
    if (thread_cpu_s() - t0 >= 1e-3 || batch >= (1L << 24)) break;
    batch *= 2;
  }
  std::vector<double> samples;
  const double start = thread_cpu_s();
  while (samples.size() < 3 || (thread_cpu_s() - start < budget_s && samples.size() < 10000)) {
    const double t0 = thread_cpu_s();
    double acc = 0.0;
    for (long i = 0; i < batch; ++i) acc += fn();
    const double t1 = thread_cpu_s();
    g_sink = g_sink + acc;
    samples.push_back(1e6 * (t1 - t0) / static_cast<double>(batch));
  }
  std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
  return samples[samples.size() / 2];
}

}  // namespace

std::vector<ReferenceTableRow> read_reference_table(const std::string& path, EndCriterion criterion) {
  std::vector<ReferenceTableRow> rows;
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the reference table");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string beta, crit, eps, diss, dur;
    std::getline(ss, beta, ',');
    std::getline(ss, crit, ',');
    std::getline(ss, eps, ',');
    std::getline(ss, diss, ',');
    std::getline(ss, dur, ',');
    if (crit != to_string(criterion)) continue;
    try {
      rows.push_back({std::stod(beta), std::stod(eps), std::stod(dur)});
    } catch (const std::exception&) {
      throw InputError(path + ": malformed row: " + line);
    }
  }
  return rows;
}

namespace {

WorkPrecisionReference make_reference(const WorkPrecisionOptions& o) {
  WorkPrecisionReference ref;
  ref.description =
      "CVODE at rel_tol 1.1e-14 with pure relative error control, force bracket as a state "
      "(src/collision_reference.hpp); Adams, BDF for the overlap end at beta >= 10";
  ref.cross_check =
      "CollisionSolver (the other formulation) with BDF at rel_tol 2e-14, abs_tol 1e-30, and the "
      "reference formulation with the other CVODE method (Adams skipped for the overlap end at beta >= 100)";
  CollisionOptions tight;
  tight.rel_tol = 2e-14;
  tight.abs_tol = 1e-30;
  tight.method = IntegrationMethod::bdf;
  tight.max_steps = 10'000'000;
  CollisionSolver other(tight);
  for (double beta : o.betas) {
    const auto r = detail::reference_collision(beta, o.criterion);
    if (!r.ended) throw SolverError("reference solve at beta = " + format_number(beta) + " failed: " + r.message);
    ref.restitution.push_back(r.restitution);
    ref.duration.push_back(r.duration);
    const CollisionResult c = other.solve(beta, o.criterion);
    if (c.ended) {
      ref.cross_check_restitution =
          std::max(ref.cross_check_restitution, relative_difference(c.restitution, r.restitution));
      ref.cross_check_duration = std::max(ref.cross_check_duration, relative_difference(c.duration, r.duration));
    }
    const IntegrationMethod second =
        r.method == IntegrationMethod::bdf ? IntegrationMethod::adams : IntegrationMethod::bdf;
    if (!(second == IntegrationMethod::adams && o.criterion == EndCriterion::overlap && beta >= 100.0)) {
      const auto s = detail::reference_collision(beta, o.criterion, 1.1e-14, second);
      if (s.ended) {
        ref.cross_check_restitution =
            std::max(ref.cross_check_restitution, relative_difference(s.restitution, r.restitution));
        ref.cross_check_duration = std::max(ref.cross_check_duration, relative_difference(s.duration, r.duration));
      }
    }
  }
  if (!o.reference_table_csv.empty()) {
    for (const ReferenceTableRow& row : read_reference_table(o.reference_table_csv, o.criterion)) {
      for (std::size_t i = 0; i < o.betas.size(); ++i) {
        if (row.beta != o.betas[i]) continue;
        ++ref.table_rows_matched;
        ref.table_restitution =
            std::max(ref.table_restitution, relative_difference(row.restitution, ref.restitution[i]));
        ref.table_duration = std::max(ref.table_duration, relative_difference(row.duration, ref.duration[i]));
      }
    }
  }
  return ref;
}

WorkPrecisionPoint make_point(const char* method, const char* setting, double value) {
  WorkPrecisionPoint p;
  p.method = method;
  p.setting = setting;
  p.setting_value = value;
  return p;
}

void summarise(WorkPrecisionPoint& p) {
  double t = 0.0, steps = 0.0, rhs = 0.0;
  for (const auto& s : p.samples) {
    p.all_ended = p.all_ended && s.ended;
    if (s.ended) {
      p.max_restitution_error = std::max(p.max_restitution_error, s.restitution_error);
      p.max_duration_error = std::max(p.max_duration_error, s.duration_error);
    }
    t += s.time_us;
    steps += static_cast<double>(s.steps);
    rhs += static_cast<double>(s.rhs_evals);
  }
  const double n = static_cast<double>(p.samples.size());
  p.mean_time_us = t / n;
  p.mean_steps = steps / n;
  p.mean_rhs_evals = rhs / n;
}

std::string describe(const WorkPrecisionPoint& p) {
  std::ostringstream os;
  os.precision(3);
  os << p.method;
  if (p.setting != "none") os << ' ' << p.setting << ' ' << p.setting_value;
  os << ": restitution error " << p.max_restitution_error << ", duration error " << p.max_duration_error << ", "
     << p.mean_time_us << " us per evaluation" << (p.all_ended ? "" : " (some did not end)");
  return os.str();
}

}  // namespace

void WorkPrecisionOptions::validate() const {
  if (betas.empty()) throw InputError("betas is empty: give at least one beta", "betas");
  for (double b : betas) {
    if (!(std::isfinite(b) && b >= 0.0 && b <= 1e3)) {
      throw InputError("beta = " + format_number(b) + " is out of range: must lie in [0, 1e3]", "beta");
    }
  }
  for (double t : rel_tols) {
    if (!(t >= 1e-13 && t <= 1e-2)) {
      throw InputError("rel_tol = " + format_number(t) + " is out of range: must lie in [1e-13, 1e-2]", "rel_tol");
    }
  }
  for (long n : verlet_steps) {
    if (n < 2 || n > 1'000'000) {
      throw InputError("verlet steps = " + std::to_string(n) + " is out of range: must lie in [2, 1e6]",
                       "verlet_steps");
    }
  }
  if (!(timing_budget_s >= 0.0 && timing_budget_s <= 10.0)) {
    throw InputError("timing_budget_s = " + format_number(timing_budget_s) + " is out of range: must lie in [0, 10]",
                     "timing_budget_s");
  }
}

WorkPrecisionStudy run_work_precision(const WorkPrecisionOptions& options,
                                      const std::function<void(const std::string&)>& progress) {
  options.validate();
  const auto start = Clock::now();
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  WorkPrecisionStudy study;
  study.options = options;
  say("reference: " + std::to_string(options.betas.size()) + " tight solves and cross-checks");
  study.reference = make_reference(options);
  const auto& ref = study.reference;
  const EndCriterion crit = options.criterion;
  const std::size_t nb = options.betas.size();

  auto sample = [&](std::size_t i, bool ended, double eps, double dur) {
    WorkPrecisionSample s;
    s.beta = options.betas[i];
    s.ended = ended;
    if (ended) {
      s.restitution_error = relative_difference(eps, ref.restitution[i]);
      s.duration_error = relative_difference(dur, ref.duration[i]);
    }
    return s;
  };

  const std::pair<const char*, IntegrationMethod> cvode_methods[] = {{"cvode_adams", IntegrationMethod::adams},
                                                                     {"cvode_bdf", IntegrationMethod::bdf},
                                                                     {"cvode_automatic", IntegrationMethod::automatic},
                                                                     {"arkode_erk", IntegrationMethod::erk},
                                                                     {"rk_table", IntegrationMethod::rk_table}};
  for (const auto& [name, method] : cvode_methods) {
    for (double rel_tol : options.rel_tols) {
      WorkPrecisionPoint p = make_point(name, "rel_tol", rel_tol);
      CollisionOptions co;
      co.rel_tol = rel_tol;
      co.method = method;
      CollisionSolver solver(co);
      for (std::size_t i = 0; i < nb; ++i) {
        const double beta = options.betas[i];
        const CollisionResult r = solver.solve(beta, crit);
        WorkPrecisionSample s = sample(i, r.ended, r.restitution, r.duration);
        s.steps = r.solver.steps;
        s.rhs_evals = r.solver.rhs_evals;
        s.time_us = median_time_us([&] { return solver.solve(beta, crit).restitution; }, options.timing_budget_s);
        p.samples.push_back(s);
      }
      summarise(p);
      say(describe(p));
      study.points.push_back(std::move(p));
    }
  }

  {
    WorkPrecisionPoint p = make_point("master_curve", "none", 0.0);
    for (std::size_t i = 0; i < nb; ++i) {
      const double beta = options.betas[i];
      const MasterCurvePoint m = master_curve(beta, crit);
      WorkPrecisionSample s = sample(i, true, m.restitution, m.duration);
      s.time_us = median_time_us([&] { return master_curve(beta, crit).restitution; }, options.timing_budget_s);
      p.samples.push_back(s);
    }
    summarise(p);
    say(describe(p));
    study.points.push_back(std::move(p));
  }

  for (long n : options.verlet_steps) {
    WorkPrecisionPoint p = make_point("verlet", "steps_per_collision", static_cast<double>(n));
    VerletOptions vo;
    vo.steps_per_collision = n;
    for (std::size_t i = 0; i < nb; ++i) {
      const double beta = options.betas[i];
      const VerletResult r = verlet_collision(beta, crit, vo);
      WorkPrecisionSample s = sample(i, r.ended, r.restitution, r.duration);
      s.steps = r.steps;
      s.rhs_evals = r.force_evals;
      s.time_us = median_time_us([&] { return verlet_collision(beta, crit, vo).restitution; }, options.timing_budget_s);
      p.samples.push_back(s);
    }
    summarise(p);
    say(describe(p));
    study.points.push_back(std::move(p));
  }
  study.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return study;
}

}  // namespace grainscale
