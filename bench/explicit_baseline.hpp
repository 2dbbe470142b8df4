// Benchmark peers: what a careful user would write in plain C++ for one collision on the same
// Sundman-regularised system as CollisionSolver (docs/collision.md, "Numerics"):
//   du/dsigma = v/2, dv/dsigma = -(5/4) u^4 - beta u^2 v, ds/dsigma = u, dW/dsigma = beta u^2 v^2,
// with an adaptive Dormand-Prince 5(4) pair or a fixed-step classical Runge-Kutta 4, the end found
// as a sign change of the end function within a step and located by secant iteration on the
// length of a re-taken step (each iterate a full-order step, no interpolation). Restitution as
// in the solver: sqrt(1 - 2W) while 2W < 0.5, else -v. No creeping phase (beta <= 10 here).
#pragma once

#include <algorithm>
#include <cmath>

namespace bench {

struct ExplicitResult {
  bool ended = false;
  double restitution = 0.0, duration = 0.0;
  long steps = 0, rhs_evals = 0;
};

struct Collision {
  double beta = 0.0;
  bool force_end = false;

  void rhs(const double* y, double* d) const {
    const double u = y[0], v = y[1], u2 = u * u;
    d[0] = 0.5 * v;
    d[1] = -1.25 * u2 * u2 - beta * u2 * v;
    d[2] = u;
    d[3] = beta * u2 * v * v;
  }
  // Overlap end: u; force end: the force bracket (5/4) u|u| + beta v (both fall through zero).
  double end_function(const double* y) const { return force_end ? 1.25 * y[0] * std::fabs(y[0]) + beta * y[1] : y[0]; }
};

// One Dormand-Prince 5(4) step of length h: the 5th-order solution and the error estimate.
inline void dp54_step(const Collision& c, const double* y, double h, double* out, double* err) {
  static constexpr double a21 = 1.0 / 5, a31 = 3.0 / 40, a32 = 9.0 / 40, a41 = 44.0 / 45, a42 = -56.0 / 15,
                          a43 = 32.0 / 9, a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                          a54 = -212.0 / 729, a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                          a64 = 49.0 / 176, a65 = -5103.0 / 18656, b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192,
                          b5 = -2187.0 / 6784, b6 = 11.0 / 84, e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                          e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
  double k[7][4], t[4];
  c.rhs(y, k[0]);
  for (int i = 0; i < 4; ++i) t[i] = y[i] + h * a21 * k[0][i];
  c.rhs(t, k[1]);
  for (int i = 0; i < 4; ++i) t[i] = y[i] + h * (a31 * k[0][i] + a32 * k[1][i]);
  c.rhs(t, k[2]);
  for (int i = 0; i < 4; ++i) t[i] = y[i] + h * (a41 * k[0][i] + a42 * k[1][i] + a43 * k[2][i]);
  c.rhs(t, k[3]);
  for (int i = 0; i < 4; ++i) t[i] = y[i] + h * (a51 * k[0][i] + a52 * k[1][i] + a53 * k[2][i] + a54 * k[3][i]);
  c.rhs(t, k[4]);
  for (int i = 0; i < 4; ++i) {
    t[i] = y[i] + h * (a61 * k[0][i] + a62 * k[1][i] + a63 * k[2][i] + a64 * k[3][i] + a65 * k[4][i]);
  }
  c.rhs(t, k[5]);
  for (int i = 0; i < 4; ++i) {
    out[i] = y[i] + h * (b1 * k[0][i] + b3 * k[2][i] + b4 * k[3][i] + b5 * k[4][i] + b6 * k[5][i]);
  }
  c.rhs(out, k[6]);
  for (int i = 0; i < 4; ++i) {
    err[i] = h * (e1 * k[0][i] + e3 * k[2][i] + e4 * k[3][i] + e5 * k[4][i] + e6 * k[5][i] + e7 * k[6][i]);
  }
}

// One classical Runge-Kutta 4 step.
inline void rk4_step(const Collision& c, const double* y, double h, double* out, double*) {
  double k1[4], k2[4], k3[4], k4[4], t[4];
  c.rhs(y, k1);
  for (int i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k1[i];
  c.rhs(t, k2);
  for (int i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k2[i];
  c.rhs(t, k3);
  for (int i = 0; i < 4; ++i) t[i] = y[i] + h * k3[i];
  c.rhs(t, k4);
  for (int i = 0; i < 4; ++i) out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

// Secant iteration on the step length theta in (0, h] for end_function(step(y, theta)) = 0.
template <typename Step>
void locate_end(const Collision& c, const double* y, double h, Step step, double* out, long& evals, int stages) {
  double err[4];
  double a = 0.0, ga = c.end_function(y), b = h;
  step(c, y, b, out, err);
  double gb = c.end_function(out);
  for (int k = 0; k < 30 && std::fabs(b - a) > 1e-15 * h; ++k) {
    const double theta = b - gb * (b - a) / (gb - ga);
    a = b;
    ga = gb;
    b = std::clamp(theta, 0.0, h);
    step(c, y, b, out, err);
    evals += stages;
    gb = c.end_function(out);
    if (gb == 0.0) break;
  }
}

inline void finish(const Collision& c, const double* y, ExplicitResult& r) {
  const double d = 2.0 * y[3] + (c.force_end ? std::pow(y[0], 5.0) : 0.0);
  r.ended = true;
  r.restitution = d < 0.5 ? std::sqrt(1.0 - d) : -y[1];
  r.duration = y[2];
}

// Adaptive Dormand-Prince 5(4), error per component against atol + rtol |y|.
inline ExplicitResult adaptive_dp54(double beta, bool force_end, double rtol, long max_steps = 100000) {
  const Collision c{beta, force_end && beta > 0.0};
  ExplicitResult r;
  double y[4] = {0.0, 1.0, 0.0, 0.0}, next[4], err[4];
  const double atol[4] = {rtol * 1e-3, rtol * 1e-3, rtol * 1e-3, std::max(rtol * 1e-3 * std::min(beta, 1.0), 1e-300)};
  double h = 1e-3;
  bool turned = false;
  while (r.steps < max_steps) {
    dp54_step(c, y, h, next, err);
    r.rhs_evals += 7;
    double e = 0.0;
    for (int i = 0; i < 4; ++i) {
      e = std::max(e, std::fabs(err[i]) / (atol[i] + rtol * std::max(std::fabs(y[i]), std::fabs(next[i]))));
    }
    const double factor = std::clamp(0.9 * std::pow(std::max(e, 1e-10), -0.2), 0.2, 5.0);
    if (e > 1.0) {
      h *= factor;
      continue;
    }
    ++r.steps;
    if (next[1] < 0.0) turned = true;
    if ((turned || c.force_end) && c.end_function(y) > 0.0 && c.end_function(next) <= 0.0) {
      locate_end(c, y, h, dp54_step, next, r.rhs_evals, 7);
      finish(c, next, r);
      return r;
    }
    std::copy(next, next + 4, y);
    h *= factor;
  }
  return r;
}

// Fixed-step classical Runge-Kutta 4 with `h` in sigma.
inline ExplicitResult fixed_rk4(double beta, bool force_end, double h, long max_steps = 10000000) {
  const Collision c{beta, force_end && beta > 0.0};
  ExplicitResult r;
  double y[4] = {0.0, 1.0, 0.0, 0.0}, next[4];
  bool turned = false;
  while (r.steps < max_steps) {
    rk4_step(c, y, h, next, nullptr);
    r.rhs_evals += 4;
    ++r.steps;
    if (next[1] < 0.0) turned = true;
    if ((turned || c.force_end) && c.end_function(y) > 0.0 && c.end_function(next) <= 0.0) {
      locate_end(c, y, h, rk4_step, next, r.rhs_evals, 4);
      finish(c, next, r);
      return r;
    }
    std::copy(next, next + 4, y);
  }
  return r;
}

}  // namespace bench
