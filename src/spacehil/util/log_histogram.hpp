#pragma once
// Streaming percentiles of latencies in bounded memory (the FRI controller's answer latency and
// wake-up lateness): no samples are kept, so a run of any length costs the same.
#include <cstdint>
#include <vector>

namespace spacehil {

// Percentiles of a positive quantity (latencies, lateness) without storing samples: bins
// growing by 2 % from 1 us, so the values read back are within 2 % (below 1 us: the first bin).
class LogHistogram {
 public:
  LogHistogram();
  void add(double seconds);
  std::uint64_t count() const { return count_; }
  double max() const { return max_; }
  double percentile(double q) const;  // q in [0, 1]; 0 when empty

 private:
  std::vector<std::uint64_t> bins_;
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

}  // namespace spacehil
