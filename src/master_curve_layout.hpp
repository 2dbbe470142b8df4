// Private: the layout of the master curve table, shared by its generator and its evaluator.
#pragma once

#include <vector>

#include "grainscale/collision.hpp"

namespace grainscale::detail::master_curve_layout {

constexpr int kNodes = 24;             ///< Chebyshev nodes (and coefficients) per piece and function
constexpr int kFunctions = 3;          ///< restitution, duration, maximum overlap
constexpr double kSmallQEnd = 0.5;     ///< the small piece covers sqrt(beta) in [0, 0.5]
constexpr double kBetaMax = 1e4;       ///< upper end of the table
constexpr int kInitialLogPieces = 4;   ///< log pieces before adaptive bisection
constexpr double kTailTarget = 2e-12;  ///< bisect a piece while its last coefficients exceed this
constexpr double kMinLogWidth = 0.1;   ///< never bisect below this width in ln(beta)

/// One Chebyshev piece: lo, hi in the piece variable, coefficients of the three functions.
struct TablePiece {
  double lo, hi;
  double coeff[kFunctions][kNodes];
  double tail;
};

/// Range of one piece of the shipped table, in beta (for tests that probe between the nodes).
struct PieceRange {
  bool in_sqrt_beta;  ///< the piece variable is sqrt(beta) (else ln beta)
  double lo, hi;      ///< in the piece variable
};

/// The pieces of the shipped table for one criterion, small piece first, in increasing beta.
std::vector<PieceRange> table_pieces(EndCriterion criterion);

}  // namespace grainscale::detail::master_curve_layout
