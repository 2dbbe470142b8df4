#include "grainscale/density_profile.hpp"

#include <algorithm>
#include <cmath>

#include "grainscale/error.hpp"

namespace grainscale {
namespace {

struct MeanError {
  double mean = 0.0, error = 0.0;
};

MeanError mean_error(const std::vector<double>& v, std::size_t begin, std::size_t end) {
  MeanError r;
  const std::size_t n = end - begin;
  if (n == 0) return r;
  for (std::size_t i = begin; i < end; ++i) r.mean += v[i];
  r.mean /= static_cast<double>(n);
  if (n < 2) return r;
  double ss = 0.0;
  for (std::size_t i = begin; i < end; ++i) ss += (v[i] - r.mean) * (v[i] - r.mean);
  r.error = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
  return r;
}

// Standard error of the mean of a correlated series by blocking (Flyvbjerg & Petersen, J. Chem.
// Phys. 91, 461 (1989)): neighbouring blocks are merged pairwise while at least 4 remain, and the
// largest of the estimates is taken, so correlations longer than one block do not shrink the error.
double blocked_error(std::vector<double> v) {
  double worst = mean_error(v, 0, v.size()).error;
  while (v.size() >= 8) {
    std::vector<double> merged;
    for (std::size_t i = 0; i + 1 < v.size(); i += 2) merged.push_back(0.5 * (v[i] + v[i + 1]));
    v = std::move(merged);
    worst = std::max(worst, mean_error(v, 0, v.size()).error);
  }
  return worst;
}

}  // namespace

DensityProfile average_profile(const std::vector<ChunkBlock>& all, long from_step, double bin_width_m,
                               double height_scale, double speed_scale) {
  std::vector<const ChunkBlock*> blocks;
  for (const ChunkBlock& b : all) {
    if (b.step > from_step) blocks.push_back(&b);
  }
  if (blocks.size() < 2) {
    throw Error("only " + std::to_string(blocks.size()) +
                " block(s) in the steady part of the run: at least 2 are needed for an error estimate");
  }
  const std::size_t bins = blocks.front()->packing_fraction.size();
  DensityProfile p;
  p.blocks = static_cast<int>(blocks.size());
  for (std::size_t k = 0; k < bins; ++k) {
    std::vector<double> v;
    for (const ChunkBlock* b : blocks) v.push_back(b->packing_fraction.at(k));
    const MeanError me = mean_error(v, 0, v.size());
    p.height_m.push_back((k + 0.5) * bin_width_m * height_scale);
    p.packing_fraction.push_back(me.mean);
    p.error.push_back(blocked_error(v));
  }
  for (const ChunkBlock* b : blocks) {
    double n = 0.0, vx = 0.0, moment = 0.0, mass = 0.0;
    for (std::size_t k = 0; k < bins; ++k) {
      n += b->count[k];
      vx += b->vx_sum_m_s[k];
      moment += b->packing_fraction[k] * (k + 0.5) * bin_width_m;
      mass += b->packing_fraction[k];
    }
    p.block_flow_speed_m_s.push_back(n > 0 ? vx / n * speed_scale : 0.0);
    p.block_mean_height_m.push_back(mass > 0 ? moment / mass * height_scale : 0.0);
  }
  // Drift: last third against first third of the steady window.
  const std::size_t n = blocks.size(), third = std::max<std::size_t>(1, n / 3);
  auto drift = [&](const std::vector<double>& v, double& d, double& e) {
    const MeanError first = mean_error(v, 0, third), last = mean_error(v, n - third, n);
    d = last.mean - first.mean;
    e = std::hypot(first.error, last.error);
  };
  drift(p.block_mean_height_m, p.mean_height_drift_m, p.mean_height_drift_error_m);
  drift(p.block_flow_speed_m_s, p.flow_speed_drift_m_s, p.flow_speed_drift_error_m_s);
  return p;
}

DensityProfile combine_realisations(const std::vector<DensityProfile>& runs) {
  if (runs.size() < 2) {
    throw InputError("combine_realisations needs at least 2 runs, got " + std::to_string(runs.size()));
  }
  const std::size_t bins = runs.front().height_m.size();
  for (std::size_t r = 1; r < runs.size(); ++r) {
    if (runs[r].height_m.size() != bins || runs[r].packing_fraction.size() != bins || runs[r].error.size() != bins) {
      throw InputError("realisation " + std::to_string(r) + " has " + std::to_string(runs[r].height_m.size()) +
                       " bins, the first " + std::to_string(bins));
    }
  }
  const double n = static_cast<double>(runs.size());
  DensityProfile c;
  c.realisations = static_cast<int>(runs.size());
  c.height_m = runs.front().height_m;
  for (std::size_t k = 0; k < bins; ++k) {
    double mean = 0.0, within = 0.0;
    for (const DensityProfile& p : runs) {
      mean += p.packing_fraction[k];
      within += p.error[k] * p.error[k];
    }
    mean /= n;
    double scatter = 0.0;
    for (const DensityProfile& p : runs) scatter += (p.packing_fraction[k] - mean) * (p.packing_fraction[k] - mean);
    const double between_se = std::sqrt(scatter / (n - 1.0) / n);
    c.packing_fraction.push_back(mean);
    c.error.push_back(std::max(between_se, std::sqrt(within) / n));
  }
  std::vector<double> height_drifts, speed_drifts;
  for (const DensityProfile& p : runs) {
    c.blocks += p.blocks;
    c.block_flow_speed_m_s.insert(c.block_flow_speed_m_s.end(), p.block_flow_speed_m_s.begin(),
                                  p.block_flow_speed_m_s.end());
    c.block_mean_height_m.insert(c.block_mean_height_m.end(), p.block_mean_height_m.begin(),
                                 p.block_mean_height_m.end());
    height_drifts.push_back(p.mean_height_drift_m);
    speed_drifts.push_back(p.flow_speed_drift_m_s);
  }
  const MeanError h = mean_error(height_drifts, 0, height_drifts.size());
  const MeanError v = mean_error(speed_drifts, 0, speed_drifts.size());
  c.mean_height_drift_m = h.mean;
  c.mean_height_drift_error_m = h.error;
  c.flow_speed_drift_m_s = v.mean;
  c.flow_speed_drift_error_m_s = v.error;
  return c;
}

ProfileComparison compare_profiles(const DensityProfile& a, const DensityProfile& b, double threshold) {
  if (a.height_m.size() != b.height_m.size()) {
    throw InputError("profiles have different bins (" + std::to_string(a.height_m.size()) + " and " +
                     std::to_string(b.height_m.size()) + ")");
  }
  ProfileComparison c;
  double sum_d2 = 0.0, sum_e2 = 0.0, chi2 = 0.0;
  for (std::size_t k = 0; k < a.height_m.size(); ++k) {
    if (std::fabs(a.height_m[k] - b.height_m[k]) > 1e-6 * std::max(1e-300, std::fabs(a.height_m[k]))) {
      throw InputError("profiles have different bin heights at bin " + std::to_string(k));
    }
    if (a.packing_fraction[k] <= 0.0 && b.packing_fraction[k] <= 0.0) continue;
    const double d = a.packing_fraction[k] - b.packing_fraction[k];
    const double e2 = a.error[k] * a.error[k] + b.error[k] * b.error[k];
    ++c.bins;
    sum_d2 += d * d;
    sum_e2 += e2;
    // A bin with zero block-to-block variance in both runs (e.g. the frozen base region) carries
    // no statistical information; the floor (an error of 1e-3 in packing fraction) keeps a real
    // difference there visible without letting one such bin dominate.
    chi2 += d * d / std::max(e2, 1e-6);
    if (std::fabs(d) > c.max_abs_difference) {
      c.max_abs_difference = std::fabs(d);
      c.max_height_m = a.height_m[k];
      c.error_at_max = std::sqrt(e2);
    }
  }
  if (c.bins > 0) {
    c.rms_difference = std::sqrt(sum_d2 / c.bins);
    c.rms_error = std::sqrt(sum_e2 / c.bins);
    c.chi2_per_bin = chi2 / c.bins;
  }
  c.agree = c.bins > 0 && c.chi2_per_bin <= threshold;
  return c;
}

}  // namespace grainscale
