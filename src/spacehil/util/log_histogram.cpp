#include "spacehil/util/log_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace spacehil {
namespace {

constexpr double kBinGrowth = 1.02;  // 2 % per bin
constexpr double kTop = 2e4;         // s, upper edge of the last bin

int bin_count(double base) {
  return static_cast<int>(std::ceil(std::log(kTop / base) / std::log(kBinGrowth))) + 1;
}

}  // namespace

LogHistogram::LogHistogram(double first_bin_edge)
    : base_(first_bin_edge), bins_(static_cast<std::size_t>(bin_count(first_bin_edge)), 0) {}

void LogHistogram::add(double x) {
  if (!(x >= 0.0)) x = 0.0;
  int k = 0;
  if (x > base_) k = static_cast<int>(std::ceil(std::log(x / base_) / std::log(kBinGrowth)));
  k = std::clamp(k, 0, static_cast<int>(bins_.size()) - 1);
  ++bins_[static_cast<std::size_t>(k)];
  ++count_;
  max_ = std::max(max_, x);
}

double LogHistogram::percentile(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::max(1.0, std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (int k = 0; k < static_cast<int>(bins_.size()); ++k) {
    seen += bins_[static_cast<std::size_t>(k)];
    // The last bin also holds everything beyond it: there only the maximum is known.
    if (seen >= rank)
      return k + 1 == static_cast<int>(bins_.size()) ? max_
                                                      : std::min(max_, base_ * std::pow(kBinGrowth, k));
  }
  return max_;
}

}  // namespace spacehil
