#pragma once
// Loop timing: a monotonic clock and percentile statistics over preallocated samples.
#include <cstdint>
#include <ctime>
#include <vector>

namespace spacehil {

inline double monotonic_seconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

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
