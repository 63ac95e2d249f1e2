// The bounded-memory percentiles against exact nearest-rank percentiles of the same samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "spacehil/util/log_histogram.hpp"

using spacehil::LogHistogram;

namespace {

double exact_percentile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  const double rank = std::ceil(q * static_cast<double>(x.size()));
  const std::size_t i = rank < 1.0 ? 0 : static_cast<std::size_t>(rank) - 1;
  return x[std::min(i, x.size() - 1)];
}

}  // namespace

TEST(LogHistogram, PercentilesWithinTwoPercentAboveTheExactOnesAndTheMaximumExact) {
  std::mt19937_64 gen(17);
  // Loop-like durations: log-normal around 2 us with a long tail, plus a few multi-ms stalls.
  std::lognormal_distribution<double> body(std::log(2e-6), 0.4);
  for (const double first_edge : {1e-9, 1e-6}) {
    LogHistogram h(first_edge);
    std::vector<double> x;
    for (int i = 0; i < 200000; ++i) x.push_back(body(gen));
    for (int i = 0; i < 50; ++i) x.push_back(1e-3 * (1 + i));
    for (const double v : x) h.add(v);
    ASSERT_EQ(h.count(), x.size());
    EXPECT_EQ(h.max(), *std::max_element(x.begin(), x.end()));
    for (const double q : {0.0, 0.01, 0.5, 0.9, 0.99, 0.999, 0.9999, 1.0}) {
      const double exact = exact_percentile(x, q), got = h.percentile(q);
      if (exact > first_edge) {
        EXPECT_GE(got, exact * (1 - 1e-12)) << "q " << q << " edge " << first_edge;
        EXPECT_LE(got, exact * 1.02 * (1 + 1e-12)) << "q " << q << " edge " << first_edge;
      } else {
        EXPECT_EQ(got, std::min(h.max(), first_edge)) << "q " << q;
      }
    }
  }
}

TEST(LogHistogram, EmptyAndOutOfRangeSamples) {
  LogHistogram h(1e-9);
  EXPECT_EQ(h.percentile(0.5), 0.0);
  EXPECT_EQ(h.max(), 0.0);
  h.add(-1.0);          // a clock stepping back counts as zero
  h.add(std::nan(""));  // and so does a non-finite value
  h.add(1e9);           // beyond the last bin: there, with the maximum exact
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.max(), 1e9);
  EXPECT_EQ(h.percentile(1.0), 1e9);
  EXPECT_LE(h.percentile(0.5), 1e-9);
}
