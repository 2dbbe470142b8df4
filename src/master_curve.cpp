#include "grainscale/master_curve.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "grainscale/error.hpp"
#include "master_curve_layout.hpp"
#include "numeric_format.hpp"

namespace grainscale {
namespace {

using namespace detail::master_curve_layout;

#include "master_curve_table.inc"

double clenshaw(const double* c, double x) {
  double b1 = 0.0, b2 = 0.0;
  for (int j = kNodes - 1; j >= 1; --j) {
    const double b0 = 2.0 * x * b1 - b2 + c[j];
    b2 = b1;
    b1 = b0;
  }
  return x * b1 - b2 + c[0];
}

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
    const double x = small_piece_x(beta);
    const double rate = clenshaw(table.small->coeff[0], x);  // -ln(eps)/beta
    r.restitution = std::exp(-beta * rate);
    r.dissipated_fraction = -std::expm1(-2.0 * beta * rate);
    r.duration = clenshaw(table.small->coeff[1], x);
    r.max_overlap = clenshaw(table.small->coeff[2], x);
  } else {
    double x = 0.0;
    const TablePiece& p = log_piece(table, std::log(beta), &x);
    const double log_eps = clenshaw(p.coeff[0], x);
    r.restitution = std::exp(log_eps);
    r.dissipated_fraction = -std::expm1(2.0 * log_eps);
    r.duration = std::exp(clenshaw(p.coeff[1], x));
    r.max_overlap = std::exp(clenshaw(p.coeff[2], x));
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
  // CollisionSolver's achieved relative error in restitution and duration stays below
  // rel_tol (work-precision study, docs/PERFORMANCE.md); a factor 10 of margin, clamped to the
  // range CVODE accepts.
  return std::clamp(0.1 * required_accuracy, 2e-14, 1e-3);
}

CollisionEstimate CollisionEvaluator::evaluate(double beta, EndCriterion criterion) {
  check_beta(beta);
  using Source = RestitutionModel::Source;
  const bool table_fits = master_curve_covers(beta) &&
                          model_.required_accuracy >= kMasterCurveRelativeErrorBound;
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
