#pragma once
// A campaign's statistics from its results table: success probability with a Wilson score
// interval, outcome percentiles, the worst runs, and which dispersed input drives each outcome
// (Spearman rank correlation).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "spacehil/campaign/results_store.hpp"

namespace spacehil::campaign {

// Wilson score interval for k successes in n trials at normal quantile z (1.96: 95 %).
std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z = 1.959963984540054);
// Linear interpolation between order statistics (numpy's default, Hyndman-Fan type 7), p in [0, 1].
double percentile(std::vector<double> values, double p);
// Spearman's rho (Pearson correlation of mid-ranks, ties averaged); NaN for fewer than 3 pairs
// or a constant column. Pairs with a non-finite member are left out.
double spearman(const std::vector<double>& x, const std::vector<double>& y);

struct CampaignStatistics {
  std::uint64_t runs = 0, passed = 0;
  double pass_low = 0.0, pass_high = 0.0;  // 95 % Wilson
  std::vector<std::pair<std::string, std::uint64_t>> status_counts;
  struct OutcomeStats {
    std::string name;
    std::uint64_t finite = 0;
    double p05 = 0, p50 = 0, p95 = 0, max = 0;
  };
  std::vector<OutcomeStats> outcomes;
  struct Sensitivity {
    std::string outcome, input;
    double rho = 0.0;
  };
  std::vector<Sensitivity> sensitivity;  // the strongest input per outcome (|rho|)
  std::vector<std::pair<std::uint64_t, std::string>> worst;  // failed runs first, then largest final error
};

CampaignStatistics campaign_statistics(const Campaign& c, const ResultsTable& t);
// The text of summary.txt (`command` reproduces a run: "<command> --run N").
std::string statistics_text(const Campaign& c, const CampaignStatistics& s, const std::string& command);

}  // namespace spacehil::campaign
