#include "small_vector_ops.hpp"

#include <cmath>

namespace grainscale::detail {
namespace {

constexpr int N = static_cast<int>(kSmallVectorLength);

inline double* data(N_Vector v) { return NV_DATA_S(v); }

// Inputs are read completely before the output is written: z may alias x or y, and reading
// first lets the compiler keep the four values in registers instead of reloading after stores.
void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double* X = data(x);
  const double* Y = data(y);
  double r[N];
  for (int i = 0; i < N; ++i) r[i] = a * X[i] + b * Y[i];
  double* Z = data(z);
  for (int i = 0; i < N; ++i) Z[i] = r[i];
}

void constant(double c, N_Vector z) {
  double* Z = data(z);
  for (int i = 0; i < N; ++i) Z[i] = c;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const double* X = data(x);
  const double* Y = data(y);
  double* Z = data(z);
  for (int i = 0; i < N; ++i) Z[i] = X[i] * Y[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const double* X = data(x);
  const double* Y = data(y);
  double* Z = data(z);
  for (int i = 0; i < N; ++i) Z[i] = X[i] / Y[i];
}

void scale(double c, N_Vector x, N_Vector z) {
  const double* X = data(x);
  double r[N];
  for (int i = 0; i < N; ++i) r[i] = c * X[i];
  double* Z = data(z);
  for (int i = 0; i < N; ++i) Z[i] = r[i];
}

void absolute(N_Vector x, N_Vector z) {
  const double* X = data(x);
  double* Z = data(z);
  for (int i = 0; i < N; ++i) Z[i] = std::fabs(X[i]);
}

void inverse(N_Vector x, N_Vector z) {
  const double* X = data(x);
  double* Z = data(z);
  for (int i = 0; i < N; ++i) Z[i] = 1.0 / X[i];
}

void add_const(N_Vector x, double b, N_Vector z) {
  const double* X = data(x);
  double* Z = data(z);
  for (int i = 0; i < N; ++i) Z[i] = X[i] + b;
}

double wrms_norm(N_Vector x, N_Vector w) {
  const double* X = data(x);
  const double* W = data(w);
  double sum = 0.0;
  for (int i = 0; i < N; ++i) {
    const double p = X[i] * W[i];
    sum += p * p;
  }
  return std::sqrt(sum / N);
}

double max_norm(N_Vector x) {
  const double* X = data(x);
  double m = 0.0;
  for (int i = 0; i < N; ++i) m = std::fmax(m, std::fabs(X[i]));
  return m;
}

int linear_combination(int nv, double* c, N_Vector* x, N_Vector z) {
  double acc[N];
  const double* X0 = data(x[0]);
  for (int i = 0; i < N; ++i) acc[i] = c[0] * X0[i];
  for (int k = 1; k < nv; ++k) {
    const double* Xk = data(x[k]);
    for (int i = 0; i < N; ++i) acc[i] += c[k] * Xk[i];
  }
  double* Z = data(z);  // z may alias x[0]: write only after reading everything
  for (int i = 0; i < N; ++i) Z[i] = acc[i];
  return 0;
}

int scale_add_multi(int nv, double* a, N_Vector x, N_Vector* y, N_Vector* z) {
  const double* X = data(x);
  double x0[N];
  for (int i = 0; i < N; ++i) x0[i] = X[i];
  for (int k = 0; k < nv; ++k) {
    const double* Y = data(y[k]);
    double r[N];
    for (int i = 0; i < N; ++i) r[i] = a[k] * x0[i] + Y[i];
    double* Z = data(z[k]);
    for (int i = 0; i < N; ++i) Z[i] = r[i];
  }
  return 0;
}

}  // namespace

void install_small_vector_ops(N_Vector v) {
  N_VEnableFusedOps_Serial(v, SUNTRUE);
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = prod;
  ops->nvdiv = div;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_const;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvmaxnorm = max_norm;
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
}

}  // namespace grainscale::detail
