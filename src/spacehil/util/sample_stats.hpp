#pragma once
// Percentiles over preallocated samples (the HIL loop's compute time and wake-up lateness).
#include <cstdint>
#include <ctime>
#include <vector>

#include "spacehil/util/clock.hpp"  // monotonic_seconds

namespace spacehil {

// Collects up to `capacity` samples without allocating after construction.
class SampleStats {
 public:
  explicit SampleStats(std::size_t capacity) { samples_.reserve(capacity); }
  void add(double x) {
    if (samples_.size() < samples_.capacity()) samples_.push_back(x);
  }
  std::size_t size() const { return samples_.size(); }
  // q in [0, 1]; nearest-rank percentile (0 when empty). Sorts a copy: call after the loop.
  double percentile(double q) const;
  double max() const;
  double mean() const;

 private:
  std::vector<double> samples_;
};

}  // namespace spacehil
