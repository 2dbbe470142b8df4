#include "collision_reference.hpp"

#include <cvode/cvode_ls.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "sundials_handles.hpp"

namespace grainscale::detail {
namespace {

// u = sqrt(x), ds = u dsigma (docs/model.md §6), plus the dissipated energy W and the force bracket w.
enum State { U = 0, V = 1, S = 2, W = 3, F = 4 };
constexpr int kStates = 5;
constexpr int kRoots = 2;  // 0: end of collision, 1: v = 0 (maximum overlap)

struct Problem {
  double beta = 0.0;
  bool force_end = false;
};

int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const double* Y = N_VGetArrayPointer(y);
  double* D = N_VGetArrayPointer(ydot);
  const double u = Y[U], v = Y[V], u2 = u * u, b = p->beta;
  D[U] = 0.5 * v;
  D[V] = -1.25 * u2 * u2 - b * u2 * v;
  D[S] = u;
  D[W] = b * u2 * v * v;
  D[F] = 1.25 * u * v - b * u2 * Y[F];
  return 0;
}

int jacobian(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
  const auto* p = static_cast<const Problem*>(data);
  const double* Y = N_VGetArrayPointer(y);
  const double u = Y[U], v = Y[V], b = p->beta;
  SUNMatZero(J);
  SM_ELEMENT_D(J, U, V) = 0.5;
  SM_ELEMENT_D(J, V, U) = -5.0 * u * u * u - 2.0 * b * u * v;
  SM_ELEMENT_D(J, V, V) = -b * u * u;
  SM_ELEMENT_D(J, S, U) = 1.0;
  SM_ELEMENT_D(J, W, U) = 2.0 * b * u * v * v;
  SM_ELEMENT_D(J, W, V) = 2.0 * b * u * u * v;
  SM_ELEMENT_D(J, F, U) = 1.25 * v - 2.0 * b * u * Y[F];
  SM_ELEMENT_D(J, F, V) = 1.25 * u;
  SM_ELEMENT_D(J, F, F) = -b * u * u;
  return 0;
}

int roots(sunrealtype, N_Vector y, sunrealtype* g, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const double* Y = N_VGetArrayPointer(y);
  // Force end: w equals (5/4) u|u| + beta v while u >= 0; continuing it as w - (5/2) u^2 for
  // u < 0 keeps it falling, so a step that jumps over the force root and the closing overlap at
  // once (tiny beta: they are a few 1e-3 apart in sigma) still shows the sign change.
  const double u = Y[U];
  g[0] = p->force_end ? (u >= 0.0 ? Y[F] : Y[F] - 2.5 * u * u) : u;
  g[1] = Y[V];
  return 0;
}

void capture_error(int code, const char* module, const char* function, char* msg, void* data) {
  *static_cast<std::string*>(data) =
      std::string(module) + "/" + function + " (flag " + std::to_string(code) + "): " + msg;
}

void check(int flag, const char* call) {
  if (flag < 0) throw SolverError(std::string("CVODE call ") + call + " failed with flag " + std::to_string(flag));
}

}  // namespace

ReferenceCollision reference_collision(double beta, EndCriterion criterion, double rel_tol, IntegrationMethod method) {
  if (!(std::isfinite(beta) && beta >= 0.0)) {
    throw InputError("beta = " + format_number(beta) + " is out of range: must be a finite number >= 0");
  }
  if (!(rel_tol >= 1.1e-14 && rel_tol <= 1e-2)) {
    throw InputError("rel_tol = " + format_number(rel_tol) + " is out of range: must lie in [1.1e-14, 1e-2]");
  }
  Problem problem{beta, criterion == EndCriterion::force && beta > 0.0};
  if (method == IntegrationMethod::automatic) {
    method = (criterion == EndCriterion::overlap && beta >= 10.0) ? IntegrationMethod::bdf : IntegrationMethod::adams;
  }
  SUNContext raw_ctx = nullptr;
  if (SUNContext_Create(nullptr, &raw_ctx) != 0) throw SolverError("SUNContext_Create failed");
  ContextHandle ctx(raw_ctx);
  VectorHandle y(N_VNew_Serial(kStates, raw_ctx));
  if (!y) throw SolverError("N_VNew_Serial failed");
  double* Y = N_VGetArrayPointer(y.get());
  Y[U] = 0.0;
  Y[V] = 1.0;
  Y[S] = 0.0;
  Y[W] = 0.0;
  Y[F] = beta;
  CvodeHandle mem(CVodeCreate(method == IntegrationMethod::bdf ? CV_BDF : CV_ADAMS, raw_ctx));
  if (!mem) throw SolverError("CVodeCreate failed");
  std::string last_error;
  void* m = mem.get();
  check(CVodeSetErrHandlerFn(m, capture_error, &last_error), "CVodeSetErrHandlerFn");
  check(CVodeInit(m, rhs, 0.0, y.get()), "CVodeInit");
  check(CVodeSetUserData(m, &problem), "CVodeSetUserData");
  check(CVodeSStolerances(m, rel_tol, 1e-30), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(m, 20'000'000), "CVodeSetMaxNumSteps");
  check(CVodeRootInit(m, kRoots, roots), "CVodeRootInit");
  int directions[kRoots] = {-1, -1};
  check(CVodeSetRootDirection(m, directions), "CVodeSetRootDirection");
  check(CVodeSetNoInactiveRootWarn(m), "CVodeSetNoInactiveRootWarn");
  MatrixHandle matrix;
  LinearSolverHandle linear;
  NonlinearSolverHandle nonlinear;
  if (method == IntegrationMethod::bdf) {
    matrix = MatrixHandle(SUNDenseMatrix(kStates, kStates, raw_ctx));
    linear = LinearSolverHandle(SUNLinSol_Dense(y.get(), matrix.get(), raw_ctx));
    if (!matrix || !linear) throw SolverError("SUNDenseMatrix/SUNLinSol_Dense failed");
    check(CVodeSetLinearSolver(m, linear.get(), matrix.get()), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(m, jacobian), "CVodeSetJacFn");
  } else {
    nonlinear = NonlinearSolverHandle(SUNNonlinSol_FixedPoint(y.get(), 0, raw_ctx));
    if (!nonlinear) throw SolverError("SUNNonlinSol_FixedPoint failed");
    check(CVodeSetNonlinearSolver(m, nonlinear.get()), "CVodeSetNonlinearSolver");
  }

  ReferenceCollision r;
  r.method = method;
  // Generous sigma horizon: sigma_end grows like a power of beta for the overlap end.
  const double horizon = 1e3 * std::pow(1.0 + beta, 4.0) + 1e4;
  double sigma = 0.0;
  for (;;) {
    const int flag = CVode(m, horizon, y.get(), &sigma, CV_NORMAL);
    if (flag == CV_ROOT_RETURN) {
      int found[kRoots] = {0, 0};
      CVodeGetRootInfo(m, found);
      if (found[1]) r.max_overlap = std::max(r.max_overlap, Y[U] * Y[U]);
      if (found[0]) {
        r.ended = true;
        break;
      }
    } else if (flag < 0) {
      r.message = "CVODE failed: " + (last_error.empty() ? "flag " + std::to_string(flag) : last_error);
      break;
    } else if (sigma >= horizon) {
      r.message = "time horizon reached at s = " + format_number(Y[S]);
      break;
    }
  }
  long n = 0;
  CVodeGetNumSteps(m, &n);
  r.steps = n;
  CVodeGetNumRhsEvals(m, &n);
  r.rhs_evals = n;
  if (r.ended) {
    const double u5 = std::pow(Y[U], 5);
    r.dissipated_fraction = 2.0 * Y[W] + (problem.force_end ? u5 : 0.0);
    // Energy balance is the sharper estimate while the loss is small; -v resolves tiny eps.
    r.restitution = r.dissipated_fraction < 0.5 ? std::sqrt(1.0 - r.dissipated_fraction) : -Y[V];
    r.duration = Y[S];
  }
  return r;
}

}  // namespace grainscale::detail
