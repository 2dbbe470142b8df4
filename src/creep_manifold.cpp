#include "creep_manifold.hpp"

#include <cvode/cvode_ls.h>

#include <array>
#include <cmath>
#include <string>

#include "grainscale/error.hpp"
#include "sundials_handles.hpp"

namespace grainscale::detail {
namespace {

constexpr int kTerms = 24;
// Where the one-off integration starts (the expansion's error there is ~1e-18).
constexpr double kExitSolveY = 20.0;

struct Expansion {
  std::array<double, kTerms> a{};  // P* = -(5/4) y^2 sum a_k y^-k
  std::array<double, kTerms> b{};  // 1 / sum a_k e^k = sum b_k e^k
};

// The coefficients from substituting the series into P P' + (5/4) X^(3/2) + X^(1/2) P = 0
// (with g = y^2 sum a_k y^-k: (5/8) g dg/dy + y^4 - y^2 g = 0, order by order in 1/y).
const Expansion& expansion() {
  static const Expansion e = [] {
    Expansion x;
    x.a[0] = 1.0;
    for (int m = 1; m < kTerms; ++m) {
      double sum = 0.0;
      for (int i = 0; i < m; ++i) {
        const int j = m - 1 - i;
        sum += x.a[i] * x.a[j] * (2.0 - j);
      }
      x.a[m] = 0.625 * sum;
    }
    x.b[0] = 1.0;
    for (int k = 1; k < kTerms; ++k) {
      double sum = 0.0;
      for (int i = 1; i <= k; ++i) sum -= x.a[i] * x.b[k - i];
      x.b[k] = sum;
    }
    return x;
  }();
  return e;
}

// T(y2) - T(y1) along the manifold (either order): dT = dX/|P*| = (8/5) dy / (y sum a_k y^-k).
double time_between(double y1, double y2) {
  const Expansion& e = expansion();
  double sum = std::log(y2 / y1);
  double p1 = 1.0, p2 = 1.0;
  for (int k = 1; k < kTerms; ++k) {
    p1 /= y1;
    p2 /= y2;
    sum += e.b[k] * (p1 - p2) / k;
  }
  return 1.6 * sum;
}

// The scaled collision in the Sundman form of src/collision.cpp with beta = 1:
// dU/dsigma = V/2, dV/dsigma = -(5/4) U^4 - U^2 V, dT/dsigma = U; U = y.
int rhs(sunrealtype, N_Vector y, N_Vector ydot, void*) {
  const double* Y = N_VGetArrayPointer(y);
  double* D = N_VGetArrayPointer(ydot);
  const double u2 = Y[0] * Y[0];
  D[0] = 0.5 * Y[1];
  D[1] = -1.25 * u2 * u2 - u2 * Y[1];
  D[2] = Y[0];
  return 0;
}

int jacobian(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void*, N_Vector, N_Vector, N_Vector) {
  const double* Y = N_VGetArrayPointer(y);
  SUNMatZero(J);
  SM_ELEMENT_D(J, 0, 1) = 0.5;
  SM_ELEMENT_D(J, 1, 0) = -5.0 * Y[0] * Y[0] * Y[0] - 2.0 * Y[0] * Y[1];
  SM_ELEMENT_D(J, 1, 1) = -Y[0] * Y[0];
  SM_ELEMENT_D(J, 2, 0) = 1.0;
  return 0;
}

int root(sunrealtype, N_Vector y, sunrealtype* g, void*) {
  g[0] = N_VGetArrayPointer(y)[0];
  return 0;
}

void check(int flag, const char* call) {
  if (flag < 0) {
    throw SolverError(std::string("slow-manifold exit: CVODE call ") + call + " failed with flag " +
                      std::to_string(flag));
  }
}

struct Exit {
  double speed = 0.0, time = 0.0;
};

// One tight integration from the manifold at y = kExitSolveY to X = 0; beta-independent, so it
// runs once per process. Adams (Newton, dense) at rel-tol 1e-14 reproduces the 30-digit
// reference's V* to 3e-15; BDF at the same tolerance only to 2e-12.
Exit integrate_exit() {
  SUNContext raw = nullptr;
  if (SUNContext_Create(nullptr, &raw) != 0) throw SolverError("SUNContext_Create failed");
  ContextHandle ctx(raw);
  VectorHandle y(N_VNew_Serial(3, ctx.get()));
  MatrixHandle matrix(SUNDenseMatrix(3, 3, ctx.get()));
  CvodeHandle mem(CVodeCreate(CV_ADAMS, ctx.get()));
  if (!y || !matrix || !mem) throw SolverError("slow-manifold exit: SUNDIALS allocation failed");
  LinearSolverHandle linear(SUNLinSol_Dense(y.get(), matrix.get(), ctx.get()));
  if (!linear) throw SolverError("slow-manifold exit: SUNLinSol_Dense failed");
  double* Y = N_VGetArrayPointer(y.get());
  Y[0] = kExitSolveY;
  Y[1] = manifold_speed(kExitSolveY);
  Y[2] = 0.0;
  void* m = mem.get();
  check(CVodeInit(m, rhs, 0.0, y.get()), "CVodeInit");
  check(CVodeSStolerances(m, 1e-14, 1e-18), "CVodeSStolerances");
  check(CVodeSetLinearSolver(m, linear.get(), matrix.get()), "CVodeSetLinearSolver");
  check(CVodeSetJacFn(m, jacobian), "CVodeSetJacFn");
  check(CVodeRootInit(m, 1, root), "CVodeRootInit");
  int direction = -1;
  check(CVodeSetRootDirection(m, &direction), "CVodeSetRootDirection");
  check(CVodeSetMaxNumSteps(m, 1000000), "CVodeSetMaxNumSteps");
  double sigma = 0.0;
  const int flag = CVode(m, 1e6, y.get(), &sigma, CV_NORMAL);
  if (flag != CV_ROOT_RETURN) check(flag < 0 ? flag : -1, "CVode (exit not reached)");
  return {-Y[1], Y[2]};
}

const Exit& manifold_exit() {
  static const Exit e = integrate_exit();
  return e;
}

}  // namespace

double manifold_speed(double y) {
  const Expansion& e = expansion();
  const double inv = 1.0 / y;
  double sum = 0.0;
  for (int k = kTerms - 1; k >= 0; --k) sum = sum * inv + e.a[k];
  return -1.25 * y * y * sum;
}

double manifold_time_to_exit(double y) { return manifold_exit().time + time_between(kExitSolveY, y); }

double manifold_exit_speed() { return manifold_exit().speed; }

double time_to_exit_near_manifold(double y, double p) {
  return manifold_time_to_exit(y) + 0.8 * (p - manifold_speed(y)) / (y * y * y);
}

}  // namespace grainscale::detail
