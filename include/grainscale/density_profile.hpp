// grainscale/density_profile.hpp — time-averaged density profiles perpendicular to the plane, from
// block averages, and their comparison between an original and a scaled system.
//
// Statistics: the steady part of a run is cut into blocks (one fix ave/chunk output each). The
// profile is the mean of the block means, its error the standard error of that mean
// (std of blocks / sqrt(blocks)), enlarged by blocking analysis (blocks merged pairwise while at
// least 4 remain; the largest estimate is kept) so that correlations longer than a block count.
#pragma once

#include <string>
#include <vector>

#include "grainscale/lammps.hpp"

namespace grainscale {

struct DensityProfile {
  std::vector<double> height_m;          ///< bin centre, rescaled to the original system (1/alpha)
  std::vector<double> packing_fraction;  ///< area fraction of the bin (invariant under scaling)
  std::vector<double> error;             ///< standard error of the mean (blocking analysis)
  int blocks = 0;
  /// Independent runs averaged (combine_realisations); 1 for a single run.
  int realisations = 1;
  /// Mean flow speed along the plane per block (all bins), rescaled by 1/sqrt(alpha) [m/s].
  std::vector<double> block_flow_speed_m_s;
  /// Mean height of the particles per block (first moment of the profile), rescaled [m].
  std::vector<double> block_mean_height_m;
  /// Drift of the mean height over the steady window: (mean of last third - mean of first third)
  /// and its error; a drift of many errors means the system is still relaxing.
  double mean_height_drift_m = 0.0, mean_height_drift_error_m = 0.0;
  double flow_speed_drift_m_s = 0.0, flow_speed_drift_error_m_s = 0.0;
};

/// Averages the blocks whose step is > `from_step`. `height_scale` multiplies bin heights
/// (1/alpha), `speed_scale` speeds (1/sqrt(alpha)). Throws Error with fewer than 2 blocks.
DensityProfile average_profile(const std::vector<ChunkBlock>& blocks, long from_step, double bin_width_m,
                               double height_scale, double speed_scale);

/// Combines independent realisations of one system (runs that differ only in their random seed):
/// the mean profile and, per bin, the standard error of that mean from the scatter between the
/// runs (sample standard deviation / sqrt(N)), never below what the runs' own block errors give
/// (sqrt(sum e_k^2) / N). A single run's block errors miss fluctuations slower than its window
/// (docs/simulate.md); the scatter between runs does not. The flow-speed and mean-height block
/// series are those of all runs in order; the drifts are the runs' mean drift with the error of
/// that mean. Throws InputError with fewer than 2 runs or bins that differ.
DensityProfile combine_realisations(const std::vector<DensityProfile>& runs);

struct ProfileComparison {
  int bins = 0;                     ///< bins compared (where either profile is non-empty)
  double max_abs_difference = 0.0;  ///< max |phi_a - phi_b|
  double max_height_m = 0.0;        ///< where it occurs
  double error_at_max = 0.0;        ///< sqrt(err_a^2 + err_b^2) there
  double rms_difference = 0.0;      ///< sqrt(mean (phi_a - phi_b)^2)
  double rms_error = 0.0;           ///< sqrt(mean (err_a^2 + err_b^2)): the RMS difference noise alone gives
  double chi2_per_bin = 0.0;        ///< mean (phi_a - phi_b)^2 / (err_a^2 + err_b^2)
  /// chi2_per_bin <= `agreement_chi2_per_bin`: the profiles agree within their statistical error.
  bool agree = false;
};

/// Default threshold: for ~15-30 bins, chi2/bin > 2 has a probability below ~1 % for agreeing
/// profiles with Gaussian errors.
inline constexpr double kAgreementChi2PerBin = 2.0;

/// Compares two profiles with identical bins (bins of the scaled system are alpha times wider, so
/// rescaled they coincide). Throws InputError when the bins differ.
ProfileComparison compare_profiles(const DensityProfile& a, const DensityProfile& b,
                                   double agreement_chi2_per_bin = kAgreementChi2PerBin);

}  // namespace grainscale
