// Benchmark: median wall time per collision solve, steps per solve, and achieved error against
// the independent high-precision reference (tests/data/collision_reference.csv), for
// beta in {0.01, 0.1, 1, 10} and rel-tol in {1e-6, 1e-8, 1e-10}. Not run by the tests.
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

}  // namespace

int main(int argc, char** argv) {
  const std::string ref_path = argc > 1 ? argv[1] : GRAINSCALE_REFERENCE_CSV;
  const auto reference = load_reference(ref_path);
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 200;
  std::printf("# collision solver benchmark: median of %d solves per row\n", repeats);
  std::printf("# reference: %s (%zu rows)\n", ref_path.c_str(), reference.size());
  std::printf("%-8s %-8s %-7s %-6s %10s %7s %7s %12s %12s\n", "beta", "crit", "rel_tol", "method",
              "median_us", "steps", "rhs", "err_eps", "relerr_dur");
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
                    to_string(r.solver.method), median, r.solver.steps, r.solver.rhs_evals, err_eps,
                    err_dur);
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
      std::printf("%-8g %-7g %10.2f %7ld %12.3e %12.3e\n", beta, rtol, times[times.size() / 2], r.steps,
                  err_eps, err_dur);
    }
  }
  std::sort(all_1e8.begin(), all_1e8.end());
  std::printf("# rel_tol 1e-8: median over rows of the per-row medians = %.2f us, max = %.2f us\n",
              all_1e8[all_1e8.size() / 2], all_1e8.back());
  return 0;
}
