#include "seaice/model/core/residual_histogram.h"

#include <cmath>
#include <limits>

namespace seaice {

void ResidualHistogram::add(double relative_residual) {
  std::size_t bin;
  if (!std::isfinite(relative_residual)) {
    bin = kBins - 1;
  } else if (!(relative_residual > 0.0)) {
    bin = 0;
  } else {
    const double position = (std::log10(relative_residual) - kLowestDecade) * kBinsPerDecade;
    if (position < 0.0) {
      bin = 0;
    } else if (position >= static_cast<double>(kBins - 2)) {
      bin = kBins - 1;
    } else {
      bin = 1 + static_cast<std::size_t>(position);
    }
  }
  ++counts_[bin];
}

long long ResidualHistogram::total() const {
  long long sum = 0;
  for (const long long c : counts_) sum += c;
  return sum;
}

double ResidualHistogram::quantile(double q) const {
  const long long n = total();
  if (n == 0) return 0.0;
  const double wanted = q * static_cast<double>(n);
  long long below = 0;
  for (std::size_t bin = 0; bin < kBins; ++bin) {
    below += counts_[bin];
    if (static_cast<double>(below) >= wanted) {
      if (bin == kBins - 1) return std::numeric_limits<double>::infinity();
      // Bin b (1 <= b <= kBins - 2) ends at 10^(kLowestDecade + b / kBinsPerDecade).
      return std::pow(10.0, kLowestDecade + static_cast<double>(bin) / kBinsPerDecade);
    }
  }
  return std::numeric_limits<double>::infinity();
}

ResidualHistogram& ResidualHistogram::operator+=(const ResidualHistogram& other) {
  for (std::size_t bin = 0; bin < kBins; ++bin) counts_[bin] += other.counts_[bin];
  return *this;
}

ResidualHistogram ResidualHistogram::since(const ResidualHistogram& earlier) const {
  ResidualHistogram difference;
  for (std::size_t bin = 0; bin < kBins; ++bin)
    difference.counts_[bin] = counts_[bin] - earlier.counts_[bin];
  return difference;
}

}  // namespace seaice
