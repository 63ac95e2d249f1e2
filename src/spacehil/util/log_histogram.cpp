#include "spacehil/util/log_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace spacehil {
namespace {

constexpr double kBinBase = 1e-6;     // s, upper edge of the first bin
constexpr double kBinGrowth = 1.02;   // 2 % per bin
constexpr int kBins = 1200;           // up to 1e-6 * 1.02^1200 = 2e4 s

}  // namespace

LogHistogram::LogHistogram() : bins_(kBins, 0) {}

void LogHistogram::add(double x) {
  if (!(x >= 0.0)) x = 0.0;
  int k = 0;
  if (x > kBinBase) k = static_cast<int>(std::ceil(std::log(x / kBinBase) / std::log(kBinGrowth)));
  k = std::clamp(k, 0, kBins - 1);
  ++bins_[static_cast<std::size_t>(k)];
  ++count_;
  max_ = std::max(max_, x);
}

double LogHistogram::percentile(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::max(1.0, std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (int k = 0; k < kBins; ++k) {
    seen += bins_[static_cast<std::size_t>(k)];
    if (seen >= rank) return std::min(max_, kBinBase * std::pow(kBinGrowth, k));
  }
  return max_;
}

}  // namespace spacehil
