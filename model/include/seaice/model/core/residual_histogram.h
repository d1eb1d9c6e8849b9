#pragma once
// A histogram of relative residuals on logarithmic bins, so that the 95th percentile of every
// cell's residual over every outer step of a run (summary.json mevp_cell_residual_p95) needs a
// fixed amount of memory, adds up over runs and restarts, and is stored in restart files.
//
// Bins: kBinsPerDecade per decade from kLowestDecade to kLowestDecade + kDecades, with one bin
// below (residuals under 10^kLowestDecade, zero included) and one above (larger, and any
// non-finite residual). A quantile is reported as the upper edge of the bin it falls in, so it is
// an upper bound, at most a factor 10^(1/kBinsPerDecade) = 1.12 above the exact value.
#include <array>
#include <cstddef>

namespace seaice {

class ResidualHistogram {
 public:
  static constexpr int kBinsPerDecade = 20;
  static constexpr int kLowestDecade = -10;
  static constexpr int kDecades = 12;
  static constexpr std::size_t kBins = kBinsPerDecade * kDecades + 2;

  void add(double relative_residual);
  long long total() const;
  // The smallest bin edge below which at least a fraction q of the entries lie (0 < q <= 1);
  // 0 for an empty histogram; +infinity when the quantile lies in the overflow bin.
  double quantile(double q) const;

  const std::array<long long, kBins>& counts() const { return counts_; }
  std::array<long long, kBins>& counts() { return counts_; }
  ResidualHistogram& operator+=(const ResidualHistogram& other);
  // The entries of this histogram that `earlier` (a snapshot of it) did not yet hold.
  ResidualHistogram since(const ResidualHistogram& earlier) const;

 private:
  std::array<long long, kBins> counts_{};
};

}  // namespace seaice
