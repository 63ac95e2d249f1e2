#include "spacehil/util/sample_stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace spacehil {

double SampleStats::percentile(double q) const {
  if (samples_.empty()) return 0.0;
  std::vector<double> sorted = samples_;
  std::sort(sorted.begin(), sorted.end());
  const double rank = std::ceil(q * static_cast<double>(sorted.size()));
  const std::size_t idx = rank < 1.0 ? 0 : static_cast<std::size_t>(rank) - 1;
  return sorted[std::min(idx, sorted.size() - 1)];
}

double SampleStats::max() const {
  return samples_.empty() ? 0.0 : *std::max_element(samples_.begin(), samples_.end());
}

double SampleStats::mean() const {
  return samples_.empty() ? 0.0
                          : std::accumulate(samples_.begin(), samples_.end(), 0.0) /
                                static_cast<double>(samples_.size());
}

}  // namespace spacehil
