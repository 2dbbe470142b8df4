// Private: an embedded explicit Runge-Kutta step over fixed-size state arrays, driven by a
// Butcher table that SUNDIALS ships (ARKodeButcherTable_LoadERK), for the collision solver's
// `rk_table` method (docs/collision.md, "Numerics").
//
// ARKODE's ERKStep takes the same steps through N_Vector operations, its stage linear
// combinations, dense output and rootfinder; for four states that machinery costs about 13 times
// the arithmetic of the step (docs/PERFORMANCE.md, "Side by side"). Here the stages are plain
// loops over the non-zero coefficients of the table, read once from SUNDIALS (the coefficients
// are not re-typed), with no allocation per step or per solve.
#pragma once

#include <array>

namespace grainscale::detail {

constexpr int kRkMaxStages = 13;
constexpr int kRkStates = 4;

struct RkTable {
  int stages = 0;
  int order = 0;            ///< q, the order of the propagated solution
  int embedding_order = 0;  ///< p, the order of the embedded solution (error estimate)
  double c[kRkMaxStages] = {};
  double b[kRkMaxStages] = {};
  double e[kRkMaxStages] = {};  ///< b - d: the error estimate is h sum e_j k_j
  // Row i of A as its non-zero entries (column, value), i > 0.
  int nonzero[kRkMaxStages] = {};
  int column[kRkMaxStages][kRkMaxStages] = {};
  double value[kRkMaxStages][kRkMaxStages] = {};
};

/// ARKODE_FEHLBERG_13_7_8 (Fehlberg's 13-stage pair, order 8 propagated, embedded order 7),
/// copied from SUNDIALS on first use. Throws SolverError if SUNDIALS does not provide it.
const RkTable& fehlberg_13_7_8();

using RkState = std::array<double, kRkStates>;

/// One step of length h from y (k0 = f(y), already known): the solution `out` and the error
/// estimate `err`. `f(const double* y, double* dydt)`.
template <typename F>
inline void rk_table_step(const RkTable& t, const F& f, const RkState& y, const RkState& k0, double h, RkState& out,
                          RkState& err) {
  double k[kRkMaxStages][kRkStates];
  for (int n = 0; n < kRkStates; ++n) k[0][n] = k0[n];
  for (int i = 1; i < t.stages; ++i) {
    double sum[kRkStates] = {0.0, 0.0, 0.0, 0.0};
    for (int m = 0; m < t.nonzero[i]; ++m) {
      const double a = t.value[i][m];
      const double* kj = k[t.column[i][m]];
      for (int n = 0; n < kRkStates; ++n) sum[n] += a * kj[n];
    }
    double z[kRkStates];
    for (int n = 0; n < kRkStates; ++n) z[n] = y[n] + h * sum[n];
    f(z, k[i]);
  }
  double sb[kRkStates] = {0.0, 0.0, 0.0, 0.0}, se[kRkStates] = {0.0, 0.0, 0.0, 0.0};
  for (int j = 0; j < t.stages; ++j) {
    for (int n = 0; n < kRkStates; ++n) {
      sb[n] += t.b[j] * k[j][n];
      se[n] += t.e[j] * k[j][n];
    }
  }
  for (int n = 0; n < kRkStates; ++n) {
    out[n] = y[n] + h * sb[n];
    err[n] = h * se[n];
  }
}

/// The cubic Hermite interpolant on a step of length h at theta in [0, 1] (y0, f0 at its start,
/// y1, f1 at its end): only used to place roots, never as a result.
inline RkState hermite(const RkState& y0, const RkState& f0, const RkState& y1, const RkState& f1, double h,
                       double theta) {
  const double t2 = theta * theta, t3 = t2 * theta;
  const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0, h10 = t3 - 2.0 * t2 + theta, h01 = -2.0 * t3 + 3.0 * t2, h11 = t3 - t2;
  RkState y{};
  for (int n = 0; n < kRkStates; ++n) y[n] = h00 * y0[n] + h * h10 * f0[n] + h01 * y1[n] + h * h11 * f1[n];
  return y;
}

}  // namespace grainscale::detail
