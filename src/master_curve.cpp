#include "grainscale/master_curve.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "grainscale/error.hpp"
#include "master_curve_layout.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

using namespace detail::master_curve_layout;

#include "master_curve_table.inc"

double clenshaw(const double* c, double x) {
  double b1 = 0.0, b2 = 0.0;
  for (int j = kNodes - 1; j >= 1; --j) {
    const double b0 = 2.0 * x * b1 + (c[j] - b2);
    b2 = b1;
    b1 = b0;
  }
  return x * b1 + (c[0] - b2);
}

// All three functions of a piece at x. The Chebyshev polynomials are shared and built by the
// doubling formulas T_2j = 2 T_j^2 - 1, T_2j+1 = 2 T_j T_j+1 - x: a dependency depth of 5 instead
// of Clenshaw's 23 serial steps, which is what keeps a full evaluation fast (docs/PERFORMANCE.md). For |x| <= 1
// the doubling formulas lose at most a few ulps per level, far below the table's 1e-12.
void evaluate_piece(const TablePiece& p, double x, double out[kFunctions]) {
  double t[kNodes];
  t[0] = 1.0;
  t[1] = x;
  for (int j = 2; j < kNodes; ++j) {
    const int h = j / 2;
    t[j] = (j % 2 == 0) ? 2.0 * t[h] * t[h] - 1.0 : 2.0 * t[h] * t[h + 1] - x;
  }
  for (int q = 0; q < kFunctions; ++q) {
    const double* c = p.coeff[q];
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    for (int j = 0; j < kNodes; j += 4) {
      s0 += c[j] * t[j];
      s1 += c[j + 1] * t[j + 1];
      s2 += c[j + 2] * t[j + 2];
      s3 += c[j + 3] * t[j + 3];
    }
    out[q] = (s0 + s1) + (s2 + s3);
  }
}
static_assert(kNodes % 4 == 0, "evaluate_piece sums in fours");

struct Table {
  const TablePiece* small;
  const TablePiece* begin;
  const TablePiece* end;
};

Table table_of(EndCriterion c) {
  if (c == EndCriterion::overlap) {
    return {&kOverlapSmall, std::begin(kOverlapPieces), std::end(kOverlapPieces)};
  }
  return {&kForceSmall, std::begin(kForcePieces), std::end(kForcePieces)};
}

constexpr double kSmallBetaEnd = kSmallQEnd * kSmallQEnd;

// The log piece holding t = ln(beta), and the position of t in it, in [-1, 1].
const TablePiece& log_piece(const Table& table, double t, double* x) {
  const TablePiece* p = table.begin;
  while (p + 1 != table.end && t > p->hi) ++p;
  *x = std::clamp((2.0 * t - (p->lo + p->hi)) / (p->hi - p->lo), -1.0, 1.0);
  return *p;
}

double small_piece_x(double beta) { return std::clamp(4.0 * std::sqrt(beta) - 1.0, -1.0, 1.0); }

void check_beta(double beta) {
  if (!(beta >= 0.0)) {  // also NaN
    throw InputError("beta = " + format_number(beta) + " is out of range: must be a number >= 0");
  }
}

void check_covered(double beta) {
  check_beta(beta);
  if (beta > kBetaMax) {
    throw InputError("beta = " + format_number(beta) + " is outside the master curve: must lie in [0, " +
                     format_number(kBetaMax) + "] (use the solver beyond)");
  }
}

// ln C of the overlap law eps = C beta^-5, from the table's last point.
const double kOverlapLogC = [] {
  const TablePiece& last = *(std::end(kOverlapPieces) - 1);
  return clenshaw(last.coeff[0], 1.0) + 5.0 * last.hi;
}();

static_assert(sizeof(kLargestTailEstimate) > 0, "generated table is complete");

}  // namespace

double master_curve_beta_max() { return kBetaMax; }

bool master_curve_covers(double beta) { return beta >= 0.0 && beta <= kBetaMax; }

MasterCurvePoint master_curve(double beta, EndCriterion criterion) {
  check_covered(beta);
  const Table table = table_of(criterion);
  MasterCurvePoint r;
  if (beta <= kSmallBetaEnd) {
    double f[kFunctions];
    evaluate_piece(*table.small, small_piece_x(beta), f);
    const double rate = f[0];  // -ln(eps)/beta
    r.restitution = std::exp(-beta * rate);
    r.dissipated_fraction = -std::expm1(-2.0 * beta * rate);
    r.duration = f[1];
    r.max_overlap = f[2];
  } else {
    double x = 0.0;
    const TablePiece& p = log_piece(table, std::log(beta), &x);
    double f[kFunctions];
    evaluate_piece(p, x, f);
    r.restitution = std::exp(f[0]);
    r.dissipated_fraction = -std::expm1(2.0 * f[0]);
    r.duration = std::exp(f[1]);
    r.max_overlap = std::exp(f[2]);
  }
  return r;
}

double master_curve_restitution(double beta, EndCriterion criterion) {
  check_beta(beta);
  if (beta > kBetaMax) {
    if (criterion == EndCriterion::overlap && std::isfinite(beta)) {
      return std::exp(kOverlapLogC - 5.0 * std::log(beta));
    }
    check_covered(beta);
  }
  const Table table = table_of(criterion);
  if (beta <= kSmallBetaEnd) return std::exp(-beta * clenshaw(table.small->coeff[0], small_piece_x(beta)));
  double x = 0.0;
  const TablePiece& p = log_piece(table, std::log(beta), &x);
  return std::exp(clenshaw(p.coeff[0], x));
}

// ---------------------------------------------------------------------------------------------

void RestitutionModel::validate() const {
  if (!(required_accuracy >= 1e-10 && required_accuracy <= 1e-2)) {
    throw InputError("required_accuracy = " + format_number(required_accuracy) +
                     " is out of range: must lie in [1e-10, 1e-2]");
  }
}

const char* to_string(RestitutionModel::Source s) {
  switch (s) {
    case RestitutionModel::Source::master_curve: return "master_curve";
    case RestitutionModel::Source::solver: return "solver";
    case RestitutionModel::Source::automatic: return "automatic";
  }
  return "automatic";
}

CollisionEvaluator::CollisionEvaluator(RestitutionModel model) : model_(model) { model_.validate(); }
CollisionEvaluator::~CollisionEvaluator() = default;
CollisionEvaluator::CollisionEvaluator(CollisionEvaluator&&) noexcept = default;
CollisionEvaluator& CollisionEvaluator::operator=(CollisionEvaluator&&) noexcept = default;

double CollisionEvaluator::solver_rel_tol(double required_accuracy) {
  // Measured (docs/PERFORMANCE.md, "Work-precision study"): with pure relative error control
  // (abs_tol 1e-30), CollisionSolver's relative error in restitution stays below 62 rel_tol for
  // rel_tol in [1e-10, 1e-4] and beta in [1e-3, 100], both ends (force end: below 3 rel_tol).
  // With the default abs_tol it does not: eps ~ 10 beta^-5 is then resolved only in absolute
  // terms. A factor 100 keeps the achieved error below the required accuracy.
  return std::clamp(0.01 * required_accuracy, 2e-14, 1e-3);
}

CollisionEstimate CollisionEvaluator::evaluate(double beta, EndCriterion criterion) {
  check_beta(beta);
  using Source = RestitutionModel::Source;
  const bool table_fits = master_curve_covers(beta) && model_.required_accuracy >= kMasterCurveRelativeErrorBound;
  CollisionEstimate e;
  if (model_.source == Source::master_curve || (model_.source == Source::automatic && table_fits)) {
    e.values = master_curve(beta, criterion);
    e.source = Source::master_curve;
    return e;
  }
  const double rel_tol = solver_rel_tol(model_.required_accuracy);
  if (!solver_ || solver_->options().rel_tol != rel_tol) {
    CollisionOptions options;
    options.rel_tol = rel_tol;
    options.abs_tol = 1e-30;  // pure relative control: keeps tiny eps accurate in relative terms
    options.max_steps = 10'000'000;
    solver_ = std::make_unique<CollisionSolver>(options);
  }
  const CollisionResult r = solver_->solve(beta, criterion);
  e.source = Source::solver;
  e.rel_tol = rel_tol;
  e.ended = r.ended;
  e.message = r.message;
  e.values = {r.restitution, r.dissipated_fraction, r.duration, r.max_overlap};
  return e;
}

namespace detail::master_curve_layout {

std::vector<PieceRange> table_pieces(EndCriterion criterion) {
  const Table table = table_of(criterion);
  std::vector<PieceRange> out{{true, table.small->lo, table.small->hi}};
  for (const TablePiece* p = table.begin; p != table.end; ++p) out.push_back({false, p->lo, p->hi});
  return out;
}

}  // namespace detail::master_curve_layout

}  // namespace grainscale
