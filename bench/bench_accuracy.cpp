// Benchmark: (1) median time of one master curve evaluation; (2) time per restitution evaluation
// at matched accuracy (relative error <= 1e-8 at every beta of the study's default set) of
// CVODE in its best set-up, the master curve and DEM-style velocity Verlet. Not run by the tests;
// results in docs/PERFORMANCE.md. Times are CPU time of the thread (median of repeats).
// Usage: bench_accuracy [overlap|force]
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "collision_reference.hpp"
#include "grainscale/master_curve.hpp"
#include "grainscale/verlet.hpp"

using namespace grainscale;

namespace {

// CPU time of the calling thread, in seconds: on a shared machine, time spent descheduled
// does not count against the method being timed (wall time did, by factors up to 3 here).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

volatile double g_sink = 0.0;

// Median CPU time per call, in microseconds. Reading the thread CPU clock costs ~3 us on this
// VM, so calls are batched until one sample lasts >= 1 ms (clock share below 0.3%).
template <typename Fn>
double median_us(Fn&& fn, int samples) {
  long batch = 1;
  for (;;) {
    const double t0 = thread_cpu_s();
    double acc = 0.0;
    for (long i = 0; i < batch; ++i) acc += fn(i);
    g_sink = g_sink + acc;
    if (thread_cpu_s() - t0 >= 1e-3 || batch >= (1L << 24)) break;
    batch *= 2;
  }
  std::vector<double> t;
  for (int s = 0; s < samples; ++s) {
    double acc = 0.0;
    const double t0 = thread_cpu_s();
    for (long i = 0; i < batch; ++i) acc += fn(i);
    const double t1 = thread_cpu_s();
    g_sink = g_sink + acc;
    t.push_back(1e6 * (t1 - t0) / static_cast<double>(batch));
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

const std::vector<double> kBetas = {1e-3, 1e-2, 0.1, 1.0, 10.0};
constexpr double kTarget = 1e-8;

void master_curve_timing(EndCriterion c) {
  // 1024 betas spread log-uniformly over [1e-4, 1e4], plus 0: every piece is visited.
  std::vector<double> betas{0.0};
  for (int i = 0; i < 1023; ++i) betas.push_back(std::pow(10.0, -4.0 + 8.0 * i / 1022.0));
  const double full = median_us([&](long i) { return master_curve(betas[i & 1023], c).duration; }, 101);
  const double eps = median_us([&](long i) { return master_curve_restitution(betas[i & 1023], c); }, 101);
  const double one = median_us([&](long) { return master_curve(1.0, c).restitution; }, 101);
  std::printf(
      "master curve (%s): median %.1f ns per master_curve() (all values, betas spread over [0, 1e4]), "
      "%.1f ns per master_curve_restitution(), %.1f ns at fixed beta = 1\n",
      to_string(c), full * 1e3, eps * 1e3, one * 1e3);
}

struct Run {
  double max_error = 0.0;
  double time_us = 0.0;  // mean over betas of the median per evaluation
};

template <typename Eval>
Run measure(const std::vector<double>& ref, Eval&& eval, int samples) {
  Run r;
  for (std::size_t i = 0; i < kBetas.size(); ++i) {
    const double eps = eval(kBetas[i]);
    r.max_error = std::max(r.max_error, std::fabs(eps - ref[i]) / ref[i]);
    r.time_us += median_us([&](long) { return eval(kBetas[i]); }, samples) / static_cast<double>(kBetas.size());
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const EndCriterion c = (argc > 1 && std::strcmp(argv[1], "force") == 0) ? EndCriterion::force : EndCriterion::overlap;
  master_curve_timing(EndCriterion::overlap);
  master_curve_timing(EndCriterion::force);

  std::vector<double> ref;
  for (double b : kBetas) ref.push_back(detail::reference_collision(b, c).restitution);
  std::printf(
      "\nmatched accuracy: relative restitution error <= %.0e at every beta in {0.001, 0.01, 0.1, 1, 10}, "
      "%s end\n",
      kTarget, to_string(c));

  // CVODE: the cheapest set-up that reaches the target, over method, rel_tol and abs_tol.
  struct Best {
    std::string setup;
    Run run{1.0, 1e300};
  } best;
  for (IntegrationMethod m : {IntegrationMethod::adams, IntegrationMethod::bdf, IntegrationMethod::automatic}) {
    for (double rt : {1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11}) {
      for (double abs_factor : {0.0, 1e-3, 1e-6}) {  // 0: the default abs_tol = 1e-3 rel_tol
        CollisionOptions o;
        o.method = m;
        o.rel_tol = rt;
        o.abs_tol = abs_factor == 0.0 ? 0.0 : rt * abs_factor * 1e-3;
        CollisionSolver solver(o);
        const Run quick = measure(
            ref, [&](double b) { return solver.solve(b, c).restitution; }, 3);
        if (quick.max_error > kTarget) continue;
        const Run r = measure(
            ref, [&](double b) { return solver.solve(b, c).restitution; }, 31);
        char buf[160];
        std::snprintf(buf, sizeof buf, "CollisionSolver %s, rel_tol %.0e, abs_tol %s", to_string(m), rt,
                      abs_factor == 0.0 ? "default (1e-3 rel_tol)"
                                        : (abs_factor == 1e-3 ? "1e-6 rel_tol" : "1e-9 rel_tol"));
        std::printf("  candidate %-70s max error %.2e  %8.1f us\n", buf, r.max_error, r.time_us);
        if (r.time_us < best.run.time_us) best = {buf, r};
        break;  // looser abs_tol variants first: the first that passes is the cheapest of its kind
      }
    }
  }
  std::printf("CVODE best set-up: %s: max error %.2e, %.1f us per evaluation\n", best.setup.c_str(), best.run.max_error,
              best.run.time_us);

  const Run mc = measure(
      ref, [&](double b) { return master_curve_restitution(b, c); }, 2001);
  std::printf("master curve: max error %.2e, %.3f us per evaluation\n", mc.max_error, mc.time_us);

  // Verlet: first order in dt when beta > 0; the smallest N of a doubling sequence that reaches
  // the target, or the extrapolation from the largest N tried.
  Run v;
  long n = 10;
  for (; n <= 1280000; n *= 2) {
    VerletOptions o;
    o.steps_per_collision = n;
    v = measure(
        ref, [&](double b) { return verlet_collision(b, c, o).restitution; }, n > 100000 ? 3 : 11);
    if (v.max_error <= kTarget) break;
  }
  if (v.max_error <= kTarget) {
    std::printf("velocity Verlet: N = %ld steps per collision: max error %.2e, %.1f us per evaluation\n", n,
                v.max_error, v.time_us);
  } else {
    const double factor = v.max_error / kTarget;  // first order: N and time scale by this
    std::printf(
        "velocity Verlet: at N = %ld steps per collision max error %.2e, %.1f us per evaluation; "
        "first-order extrapolation to %.0e: N = %.1e, %.2e us per evaluation\n",
        n, v.max_error, v.time_us, kTarget, static_cast<double>(n) * factor, v.time_us * factor);
  }
  std::printf("speed-up of the master curve: %.0fx over CVODE (best set-up)\n", best.run.time_us / mc.time_us);
  return 0;
}
