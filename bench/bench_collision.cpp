// Benchmark: median wall time per collision solve, steps per solve, and achieved error against
// the independent high-precision reference (tests/data/collision_reference.csv), for
// beta in {0.01, 0.1, 1, 10} and rel-tol in {1e-6, 1e-8, 1e-10}; then, at rel-tol 1e-8, the
// automatic choice (rk_table there: SUNDIALS' Fehlberg 13(7)8 table in plain C++) beside CVODE
// Adams, ARKODE ERKStep (the same table) and plain-C++ explicit peers on the same system
// (bench/explicit_baseline.hpp), with the ratios and the cost per step; then the large-beta grid.
// Not run by the tests.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "explicit_baseline.hpp"
#include "grainscale/accuracy.hpp"
#include "grainscale/collision.hpp"

using namespace grainscale;

namespace {

// The straightforward set-up the issue compares against: CVODE BDF with a dense Newton solver on
// Eq. (6) itself, x'' = -(5/4) x^(3/2) - beta sqrt(x) x', from s = 0, rootfinding on x
// (overlap end), fresh CVODE memory per solve. Kept here only as the baseline of the benchmark.
struct Naive {
  double beta;
};
int naive_rhs(double, N_Vector y, N_Vector yd, void* d) {
  const double b = static_cast<Naive*>(d)->beta;
  const double* Y = N_VGetArrayPointer(y);
  double* D = N_VGetArrayPointer(yd);
  const double x = Y[0] > 0 ? Y[0] : 0.0;
  D[0] = Y[1];
  D[1] = -1.25 * x * std::sqrt(x) - b * std::sqrt(x) * Y[1];
  return 0;
}
int naive_root(double, N_Vector y, double* g, void*) {
  g[0] = N_VGetArrayPointer(y)[0];
  return 0;
}
struct NaiveResult {
  double restitution, duration;
  long steps;
};
NaiveResult naive_solve(double beta, double rtol) {
  SUNContext ctx;
  SUNContext_Create(nullptr, &ctx);
  N_Vector y = N_VNew_Serial(2, ctx);
  N_VGetArrayPointer(y)[0] = 0.0;
  N_VGetArrayPointer(y)[1] = 1.0;
  void* mem = CVodeCreate(CV_BDF, ctx);
  Naive data{beta};
  CVodeInit(mem, naive_rhs, 0.0, y);
  CVodeSetUserData(mem, &data);
  CVodeSStolerances(mem, rtol, rtol * 1e-3);
  SUNMatrix A = SUNDenseMatrix(2, 2, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  CVodeSetLinearSolver(mem, LS, A);
  CVodeRootInit(mem, 1, naive_root);
  int dir = -1;
  CVodeSetRootDirection(mem, &dir);
  CVodeSetMaxNumSteps(mem, 100000);
  double t = 0.0;
  NaiveResult r{NAN, NAN, 0};
  if (CVode(mem, 1e4, y, &t, CV_NORMAL) == CV_ROOT_RETURN) {
    r.restitution = -N_VGetArrayPointer(y)[1];
    r.duration = t;
  }
  CVodeGetNumSteps(mem, &r.steps);
  CVodeFree(&mem);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return r;
}

// The reference rows by (beta, criterion), read with the accuracy module's reader.
std::map<std::pair<double, std::string>, ReferenceTableRow> load_reference(const std::string& path) {
  std::map<std::pair<double, std::string>, ReferenceTableRow> out;
  for (const EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
    for (const ReferenceTableRow& r : read_reference_table(path, c)) out[{r.beta, to_string(c)}] = r;
  }
  return out;
}

template <typename Fn>
double median_us(int repeats, Fn&& fn) {
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    fn();
    auto t1 = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Rel-tol 1e-8 over beta in {0.01, 0.1, 1, 10} x both ends: each method's median per solve,
// then the median over the eight rows, and the worst errors.
void side_by_side(const std::map<std::pair<double, std::string>, ReferenceTableRow>& reference, int repeats) {
  struct Peer {
    const char* name;
    std::vector<double> medians;
    double max_err_eps = 0.0, max_err_dur = 0.0, steps = 0.0, us_per_step = 0.0;
  };
  std::vector<Peer> peers = {
      {"automatic", {}}, {"cvode_adams", {}}, {"arkode_erk", {}}, {"plain_dp54", {}}, {"plain_rk4", {}}};
  auto solver_for = [](IntegrationMethod m) {
    CollisionOptions o;
    o.rel_tol = 1e-8;
    o.method = m;
    return CollisionSolver(o);
  };
  CollisionSolver automatic = solver_for(IntegrationMethod::automatic);
  CollisionSolver adams = solver_for(IntegrationMethod::adams);
  CollisionSolver erk = solver_for(IntegrationMethod::erk);
  std::printf(
      "\n# rel-tol 1e-8 side by side (plain_rk4: fixed sigma-step 0.004; plain_dp54 at rel-tol 1e-10,\n"
      "# where it reaches the solver's accuracy; errors: eps absolute, duration relative)\n");
  std::printf("%-12s %-6s %-8s %10s %7s %12s %12s\n", "method", "beta", "crit", "median_us", "steps", "err_eps",
              "relerr_dur");
  for (double beta : {0.01, 0.1, 1.0, 10.0}) {
    for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
      const ReferenceTableRow& ref = reference.at({beta, to_string(c)});
      const bool force = c == EndCriterion::force;
      for (Peer& p : peers) {
        const std::string name = p.name;
        double eps = NAN, dur = NAN, us = 0.0;
        long steps = 0;
        if (name == "plain_dp54" || name == "plain_rk4") {
          auto run = [&] {
            return name == "plain_dp54" ? bench::adaptive_dp54(beta, force, 1e-10)
                                        : bench::fixed_rk4(beta, force, 0.004);
          };
          const bench::ExplicitResult r = run();
          us = median_us(repeats, run);
          eps = r.restitution;
          dur = r.duration;
          steps = r.steps;
        } else {
          CollisionSolver& s = name == "automatic" ? automatic : name == "cvode_adams" ? adams : erk;
          const CollisionResult r = s.solve(beta, c);
          us = median_us(repeats, [&] { s.solve(beta, c); });
          eps = r.restitution;
          dur = r.duration;
          steps = r.solver.steps;
        }
        const double e_eps = std::fabs(eps - ref.restitution), e_dur = std::fabs(dur / ref.duration - 1.0);
        p.medians.push_back(us);
        p.max_err_eps = std::max(p.max_err_eps, e_eps);
        p.max_err_dur = std::max(p.max_err_dur, e_dur);
        p.steps += static_cast<double>(steps) / 8.0;
        p.us_per_step += us / static_cast<double>(std::max(steps, 1L)) / 8.0;
        std::printf("%-12s %-6g %-8s %10.2f %7ld %12.3e %12.3e\n", p.name, beta, to_string(c), us, steps, e_eps, e_dur);
      }
    }
  }
  std::printf("\n# summary, rel-tol 1e-8, 8 rows: median of the per-row medians\n");
  const double automatic_us = median_of(peers[0].medians);
  for (const Peer& p : peers) {
    const double m = median_of(p.medians);
    std::printf(
        "%-12s median %8.2f us  mean steps %7.1f  us/step %.3f  max err eps %.2e  max relerr dur %.2e  "
        "ratio to automatic %.2f\n",
        p.name, m, p.steps, p.us_per_step, p.max_err_eps, p.max_err_dur, m / automatic_us);
  }
}

// The large-beta grid of the acceptance test: every case must end.
void large_beta(int repeats) {
  std::printf("\n# large beta, default rel-tol: median per solve (each must be < 2000 us)\n");
  std::printf("%-8s %-8s %-15s %10s %7s %14s %s\n", "beta", "crit", "method", "median_us", "steps", "restitution",
              "termination");
  CollisionSolver solver;
  for (double beta : {1e3, 1e4, 1e5, 1e6, 1e8, 1e10}) {
    for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
      const CollisionResult r = solver.solve(beta, c);
      const double us = median_us(std::max(repeats / 4, 5), [&] { solver.solve(beta, c); });
      std::printf("%-8g %-8s %-15s %10.2f %7ld %14.6e %s\n", beta, to_string(c), to_string(r.solver.method), us,
                  r.solver.steps, r.restitution, to_string(r.termination));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string ref_path = argc > 1 ? argv[1] : GRAINSCALE_REFERENCE_CSV;
  const auto reference = load_reference(ref_path);
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 200;
  std::printf("# collision solver benchmark: median of %d solves per row\n", repeats);
  std::printf("# reference: %s (%zu rows)\n", ref_path.c_str(), reference.size());
  std::printf("%-8s %-8s %-7s %-6s %10s %7s %7s %12s %12s\n", "beta", "crit", "rel_tol", "method", "median_us", "steps",
              "rhs", "err_eps", "relerr_dur");
  std::vector<double> all_1e8;
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    for (double beta : {0.01, 0.1, 1.0, 10.0}) {
      for (EndCriterion c : {EndCriterion::overlap, EndCriterion::force}) {
        CollisionOptions o;
        o.rel_tol = rtol;
        CollisionSolver solver(o);
        std::vector<double> times;
        CollisionResult r;
        for (int i = 0; i < repeats; ++i) {
          auto t0 = std::chrono::steady_clock::now();
          r = solver.solve(beta, c);
          auto t1 = std::chrono::steady_clock::now();
          times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        }
        std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
        const double median = times[times.size() / 2];
        if (rtol == 1e-8) all_1e8.push_back(median);
        auto it = reference.find({beta, to_string(c)});
        double err_eps = NAN, err_dur = NAN;
        if (it != reference.end()) {
          err_eps = std::fabs(r.restitution - it->second.restitution);
          err_dur = std::fabs(r.duration - it->second.duration) / it->second.duration;
        }
        std::printf("%-8g %-8s %-7g %-6s %10.2f %7ld %7ld %12.3e %12.3e\n", beta, to_string(c), rtol,
                    to_string(r.solver.method), median, r.solver.steps, r.solver.rhs_evals, err_eps, err_dur);
      }
    }
  }
  std::printf("\n# baseline: CVODE BDF + dense Newton on Eq. (6) in s, fresh memory per solve, overlap end\n");
  std::printf("%-8s %-7s %10s %7s %12s %12s\n", "beta", "rel_tol", "median_us", "steps", "err_eps", "relerr_dur");
  for (double rtol : {1e-8, 1e-10}) {
    for (double beta : {0.01, 0.1, 1.0, 10.0}) {
      std::vector<double> times;
      NaiveResult r{};
      for (int i = 0; i < repeats; ++i) {
        auto t0 = std::chrono::steady_clock::now();
        r = naive_solve(beta, rtol);
        auto t1 = std::chrono::steady_clock::now();
        times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
      std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
      auto it = reference.find({beta, "overlap"});
      double err_eps = NAN, err_dur = NAN;
      if (it != reference.end()) {
        err_eps = std::fabs(r.restitution - it->second.restitution);
        err_dur = std::fabs(r.duration - it->second.duration) / it->second.duration;
      }
      std::printf("%-8g %-7g %10.2f %7ld %12.3e %12.3e\n", beta, rtol, times[times.size() / 2], r.steps, err_eps,
                  err_dur);
    }
  }
  std::sort(all_1e8.begin(), all_1e8.end());
  std::printf("# rel_tol 1e-8: median over rows of the per-row medians = %.2f us, max = %.2f us\n", median_of(all_1e8),
              all_1e8.back());
  side_by_side(reference, repeats);
  large_beta(repeats);
  return 0;
}
