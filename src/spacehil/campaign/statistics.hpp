#pragma once
// A campaign's statistics from its results table: success probability with a Wilson score
// interval, outcome percentiles, the worst runs, and which dispersed input drives each outcome:
// Spearman rank correlation (monotone effects) and first-order variance-based (Sobol) indices
// estimated from the campaign's own samples (any sampling, no extra runs).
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

// A number of the results table: "nan", "inf", "-inf", a decimal; anything else (an empty
// cell) is NaN.
double table_number(const std::string& text);
// Spearman's rho (Pearson correlation of mid-ranks, ties averaged); NaN for fewer than 3 pairs
// or a constant column. Pairs with a non-finite member are left out.
double spearman(const std::vector<double>& x, const std::vector<double>& y);

// First-order sensitivity index S = Var(E[Y | X]) / Var(Y) from given data (no Saltelli
// design): the pairs are cut into `bins` classes of equal count by the rank of x (ties kept in
// one class, so a discrete input gets a class per value at most), E[Y | X] is the class mean,
// and the between-class variance is bias-corrected as omega squared of the one-way analysis of
// variance, (SS_between - (M - 1) MS_within) / (SS_total + MS_within) (Hays 1963), so an input
// with no effect gives about 0 rather than (M - 1) / N. bins = 0: round(sqrt(N)), within
// [2, 64]. Pairs with a non-finite member are left out; NaN for fewer than 16 pairs or a
// constant y. The estimator of e.g. Plischke, "An effective algorithm for computing global
// sensitivity indices (EASI)", Reliab. Eng. Syst. Saf. 95 (2010) 354-360, with equal-count
// classes in place of its Fourier filter.
double first_order_index(const std::vector<double>& x, const std::vector<double>& y, int bins = 0);

// First-order and total-effect indices of one factor from a Saltelli design (sampling.hpp,
// SamplingMethod::Saltelli): y[run] for the design's runs 0 .. N (F + 2) - 1, NaN where a run
// has no value. With m and V the mean and variance of the f(A) and f(B) values (m changes
// nothing in expectation, since E f(AB_i) = E f(A), but removes the mean's share of the noise):
//   S1_i = mean_j (f(B)_j - m) (f(AB_i)_j - f(A)_j) / V    (Saltelli et al. 2010, Table 2 (b))
//   ST_i = mean_j (f(A)_j - f(AB_i)_j)^2 / (2 V)           (Jansen 1999; Saltelli 2010 (f))
// Base samples with a NaN among their three values are left out. The intervals are the 2.5 and
// 97.5 % percentiles of `resamples` bootstrap draws of the base samples, drawn by counter from
// `seed`, so they are reproducible. NaN with fewer than 4 usable base samples or a constant y.
struct SaltelliIndex {
  double first = 0, first_low = 0, first_high = 0;
  double total = 0, total_low = 0, total_high = 0;
  std::uint64_t used = 0;  // base samples
};
SaltelliIndex saltelli_index(const std::vector<double>& y, std::uint64_t base_samples, int factors, int factor,
                             std::uint64_t seed, int resamples = 200);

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
    std::string first_order_input;  // the input of the largest first-order index
    double first_order = 0.0;
  };
  std::vector<Sensitivity> sensitivity;  // the strongest input per outcome (|rho|)
  // Every outcome (rows, kOutcomeCount, completed runs) against every input (columns,
  // Campaign::input_columns); NaN where not defined. The pass indicator (every run) is the
  // last row: which input decides success.
  std::vector<std::string> matrix_rows;
  std::vector<std::vector<double>> spearman_matrix, first_order_matrix;
  // sampling: saltelli only: per matrix row and factor (Campaign::factor_names).
  std::vector<std::vector<SaltelliIndex>> saltelli;
  // Failed runs first (those without a final error, which did not complete, before the rest),
  // then largest final error; at most 5.
  std::vector<std::pair<std::uint64_t, std::string>> worst;
};

CampaignStatistics campaign_statistics(const Campaign& c, const ResultsTable& t);
// The text of summary.txt (`command` reproduces a run: "<command> --run N").
std::string statistics_text(const Campaign& c, const CampaignStatistics& s, const std::string& command);

}  // namespace spacehil::campaign
