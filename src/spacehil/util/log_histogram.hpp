#pragma once
// Streaming percentiles of durations in bounded memory (the HIL loop's compute time and wake-up
// lateness, the FRI controller's answer latency): no samples are kept, so a run of any length
// costs the same (about 12 kB).
#include <cstdint>
#include <vector>

namespace spacehil {

// Percentiles of a positive quantity without storing samples: bins growing by 2 % from
// `first_bin_edge` up to 2e4 s. Error bound: percentile(q) of samples above the first edge is
// the upper edge of the bin holding the exact nearest-rank percentile x_q, so
// x_q <= percentile(q) <= 1.02 x_q, and never above max() (which is exact); below the first
// edge it reads min(max(), first_bin_edge).
class LogHistogram {
 public:
  explicit LogHistogram(double first_bin_edge = 1e-6);
  void add(double seconds);
  std::uint64_t count() const { return count_; }
  double max() const { return max_; }
  double percentile(double q) const;  // q in [0, 1]; 0 when empty

 private:
  double base_;
  std::vector<std::uint64_t> bins_;
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

}  // namespace spacehil
