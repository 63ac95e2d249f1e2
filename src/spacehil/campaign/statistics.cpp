#include "spacehil/campaign/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "spacehil/campaign/random.hpp"

namespace spacehil::campaign {
namespace {

std::vector<double> mid_ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = rank;
    i = j + 1;
  }
  return r;
}


std::string g(double x) {
  std::ostringstream os;
  os << std::setprecision(4) << x;
  return os.str();
}

}  // namespace

std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z / (1 + z2 / nn) * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double table_number(const std::string& s) {
  if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  if (s == "inf") return HUGE_VAL;
  if (s == "-inf") return -HUGE_VAL;
  try {
    return std::stod(s);
  } catch (const std::exception&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double h = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  // Equal neighbours (infinite ones too: a time to converge of runs that never did) are the value.
  if (v[hi] == v[lo]) return v[lo];
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double spearman(const std::vector<double>& x0, const std::vector<double>& y0) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < x0.size() && i < y0.size(); ++i)
    if (std::isfinite(x0[i]) && std::isfinite(y0[i])) {
      x.push_back(x0[i]);
      y.push_back(y0[i]);
    }
  if (x.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  const auto rx = mid_ranks(x), ry = mid_ranks(y);
  const double n = static_cast<double>(rx.size());
  const double mx = std::accumulate(rx.begin(), rx.end(), 0.0) / n, my = std::accumulate(ry.begin(), ry.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mx) * (ry[i] - my);
    sxx += (rx[i] - mx) * (rx[i] - mx);
    syy += (ry[i] - my) * (ry[i] - my);
  }
  if (sxx == 0 || syy == 0) return std::numeric_limits<double>::quiet_NaN();
  return sxy / std::sqrt(sxx * syy);
}

double first_order_index(const std::vector<double>& x0, const std::vector<double>& y0, int bins) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < x0.size() && i < y0.size(); ++i)
    if (std::isfinite(x0[i]) && std::isfinite(y0[i])) {
      x.push_back(x0[i]);
      y.push_back(y0[i]);
    }
  const std::size_t n = x.size();
  if (n < 16) return std::numeric_limits<double>::quiet_NaN();
  const double nn = static_cast<double>(n);
  int m = bins > 0 ? bins : static_cast<int>(std::lround(std::sqrt(nn)));
  m = std::clamp(m, 2, 64);
  // Class of each pair by its mid-rank: equal values share a rank, hence a class.
  const auto rx = mid_ranks(x);
  std::vector<double> sum(static_cast<std::size_t>(m), 0.0), count(static_cast<std::size_t>(m), 0.0);
  std::vector<int> cls(n);
  for (std::size_t i = 0; i < n; ++i) {
    cls[i] = std::min(m - 1, static_cast<int>((rx[i] - 1.0) * m / nn));
    sum[static_cast<std::size_t>(cls[i])] += y[i];
    count[static_cast<std::size_t>(cls[i])] += 1.0;
  }
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / nn;
  double ss_total = 0, ss_within = 0, ss_between = 0;
  int classes = 0;
  for (int k = 0; k < m; ++k)
    if (count[static_cast<std::size_t>(k)] > 0) {
      ++classes;
      const double mk = sum[static_cast<std::size_t>(k)] / count[static_cast<std::size_t>(k)];
      ss_between += count[static_cast<std::size_t>(k)] * (mk - my) * (mk - my);
    }
  for (std::size_t i = 0; i < n; ++i) {
    const double mk = sum[static_cast<std::size_t>(cls[i])] / count[static_cast<std::size_t>(cls[i])];
    ss_total += (y[i] - my) * (y[i] - my);
    ss_within += (y[i] - mk) * (y[i] - mk);
  }
  if (!(ss_total > 0) || classes < 2) return std::numeric_limits<double>::quiet_NaN();
  const double ms_within = ss_within / (nn - classes);
  return std::clamp((ss_between - (classes - 1) * ms_within) / (ss_total + ms_within), 0.0, 1.0);
}

SaltelliIndex saltelli_index(const std::vector<double>& y, std::uint64_t base_samples, int factors, int factor,
                             std::uint64_t seed, int resamples) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SaltelliIndex out{nan, nan, nan, nan, nan, nan, 0};
  const std::uint64_t block = static_cast<std::uint64_t>(factors + 2);
  if (factor < 0 || factor >= factors || y.size() < base_samples * block) return out;
  std::vector<double> fa, fb, fab;
  for (std::uint64_t j = 0; j < base_samples; ++j) {
    const double a = y[j * block], b = y[j * block + 1], ab = y[j * block + 2 + static_cast<std::uint64_t>(factor)];
    if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(ab)) continue;
    fa.push_back(a);
    fb.push_back(b);
    fab.push_back(ab);
  }
  const std::size_t n = fa.size();
  out.used = n;
  if (n < 4) return out;
  // One estimate over the base samples picked[0..n): S1 and ST.
  auto estimate = [&](const std::vector<std::size_t>* picked) {
    double mean = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t j = picked ? (*picked)[k] : k;
      mean += fa[j] + fb[j];
    }
    mean /= static_cast<double>(2 * n);
    double var = 0, vi = 0, ei = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t j = picked ? (*picked)[k] : k;
      var += (fa[j] - mean) * (fa[j] - mean) + (fb[j] - mean) * (fb[j] - mean);
      vi += (fb[j] - mean) * (fab[j] - fa[j]);  // centred: same expectation, far less variance (as SALib)
      ei += (fa[j] - fab[j]) * (fa[j] - fab[j]);
    }
    var /= static_cast<double>(2 * n - 1);
    const double nn = static_cast<double>(n);
    return std::pair<double, double>{vi / nn / var, ei / (2 * nn) / var};
  };
  const auto [s1, st] = estimate(nullptr);
  if (!std::isfinite(s1) || !std::isfinite(st)) return out;  // constant y
  out.first = s1;
  out.total = st;
  std::vector<double> b1, bt;
  std::vector<std::size_t> picked(n);
  for (int r = 0; r < resamples; ++r) {
    for (std::size_t k = 0; k < n; ++k)
      picked[k] = static_cast<std::size_t>(counter_bits(seed, 3, static_cast<std::uint64_t>(r), k) % n);
    const auto [x1, xt] = estimate(&picked);
    if (std::isfinite(x1) && std::isfinite(xt)) {
      b1.push_back(x1);
      bt.push_back(xt);
    }
  }
  out.first_low = percentile(b1, 0.025);
  out.first_high = percentile(b1, 0.975);
  out.total_low = percentile(bt, 0.025);
  out.total_high = percentile(bt, 0.975);
  return out;
}

CampaignStatistics campaign_statistics(const Campaign& c, const ResultsTable& t) {
  CampaignStatistics s;
  s.runs = t.rows.size();
  const int pass_col = t.column("pass"), status_col = t.column("status"), index_col = t.column("index");
  const int reason_col = t.column("reason");
  std::map<std::string, std::uint64_t> counts;
  for (const auto& r : t.rows) {
    if (pass_col >= 0 && r[static_cast<std::size_t>(pass_col)] == "1") ++s.passed;
    if (status_col >= 0) ++counts[r[static_cast<std::size_t>(status_col)]];
  }
  s.status_counts.assign(counts.begin(), counts.end());
  std::tie(s.pass_low, s.pass_high) = wilson_interval(s.passed, s.runs);
  auto column = [&](const std::string& name, bool completed_only) {
    std::vector<double> v;
    const int k = t.column(name);
    for (const auto& r : t.rows) {
      const bool done = status_col >= 0 && r[static_cast<std::size_t>(status_col)] == "completed";
      v.push_back(k < 0 || (completed_only && !done) ? std::numeric_limits<double>::quiet_NaN()
                                                     : table_number(r[static_cast<std::size_t>(k)]));
    }
    return v;
  };
  for (int o = 0; o < kOutcomeCount; ++o) {
    const std::string name = outcome_name(static_cast<Outcome>(o));
    const auto v = column(name, true);
    std::vector<double> f;
    for (double x : v)
      if (!std::isnan(x)) f.push_back(x);
    CampaignStatistics::OutcomeStats os;
    os.name = name;
    os.finite = f.size();
    os.p05 = percentile(f, 0.05);
    os.p50 = percentile(f, 0.50);
    os.p95 = percentile(f, 0.95);
    os.max = f.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(f.begin(), f.end());
    s.outcomes.push_back(os);
    CampaignStatistics::Sensitivity best{name, "", std::numeric_limits<double>::quiet_NaN(), "",
                                         std::numeric_limits<double>::quiet_NaN()};
    std::vector<double> rho_row, s1_row;
    for (const auto& in : c.input_columns) {
      const auto x = column(in, false);
      const double rho = spearman(x, v), s1 = first_order_index(x, v);
      rho_row.push_back(rho);
      s1_row.push_back(s1);
      if (std::isfinite(rho) && !(std::fabs(rho) <= std::fabs(best.rho))) {
        best.input = in;
        best.rho = rho;
      }
      if (std::isfinite(s1) && !(s1 <= best.first_order)) {
        best.first_order_input = in;
        best.first_order = s1;
      }
    }
    s.matrix_rows.push_back(name);
    s.spearman_matrix.push_back(rho_row);
    s.first_order_matrix.push_back(s1_row);
    if (!best.input.empty()) s.sensitivity.push_back(best);
  }
  {
    // Success (every run, failed ones too) against each input.
    std::vector<double> pass;
    for (const auto& r : t.rows) pass.push_back(pass_col >= 0 && r[static_cast<std::size_t>(pass_col)] == "1" ? 1.0 : 0.0);
    std::vector<double> rho_row, s1_row;
    for (const auto& in : c.input_columns) {
      const auto x = column(in, false);
      rho_row.push_back(spearman(x, pass));
      s1_row.push_back(first_order_index(x, pass));
    }
    s.matrix_rows.push_back("pass");
    s.spearman_matrix.push_back(rho_row);
    s.first_order_matrix.push_back(s1_row);
  }
  if (c.sampling == SamplingMethod::Saltelli) {
    // y by run index (a resumed or sharded table may miss some: NaN), per matrix row.
    const int factors = static_cast<int>(c.factor_names.size());
    std::vector<std::uint64_t> index;
    for (const auto& r : t.rows) index.push_back(std::stoull(r[static_cast<std::size_t>(index_col)]));
    for (const auto& row : s.matrix_rows) {
      const auto v = column(row, row != "pass");  // pass: 1/0 for every run; outcomes: completed runs
      std::vector<double> y(c.runs, std::numeric_limits<double>::quiet_NaN());
      for (std::size_t k = 0; k < v.size(); ++k)
        if (index[k] < c.runs) y[index[k]] = v[k];
      std::vector<SaltelliIndex> out;
      for (int f = 0; f < factors; ++f) out.push_back(saltelli_index(y, c.base_samples, factors, f, c.seed));
      s.saltelli.push_back(out);
    }
  }
  // Worst runs: the failed ones, then by final position error; a run without one (it did not
  // complete: refused, thrown, timed out) is the worst of all, not the last of the failures.
  std::vector<std::tuple<int, double, std::uint64_t, std::string>> order;
  const int e_col = t.column("final_position_error_m");
  for (const auto& r : t.rows) {
    const bool failed = pass_col >= 0 && r[static_cast<std::size_t>(pass_col)] != "1";
    const double e = e_col >= 0 ? table_number(r[static_cast<std::size_t>(e_col)]) : 0.0;
    std::string why = status_col >= 0 ? r[static_cast<std::size_t>(status_col)] : "";
    if (reason_col >= 0 && !r[static_cast<std::size_t>(reason_col)].empty()) why += ": " + r[static_cast<std::size_t>(reason_col)];
    if (failed) {
      std::string crit;
      for (const auto& k : c.criteria) {
        const int col = t.column(k.column);
        if (col >= 0 && r[static_cast<std::size_t>(col)] != "1") crit += (crit.empty() ? "" : ", ") + k.text;
      }
      if (!crit.empty()) why += " (fails " + crit + ")";
    }
    order.emplace_back(failed ? 0 : 1, std::isnan(e) ? -HUGE_VAL : -e,
                       std::stoull(r[static_cast<std::size_t>(index_col)]), why);
  }
  std::sort(order.begin(), order.end());
  for (std::size_t i = 0; i < order.size() && i < 5; ++i)
    s.worst.emplace_back(std::get<2>(order[i]), std::get<3>(order[i]));
  return s;
}

std::string statistics_text(const Campaign& c, const CampaignStatistics& s, const std::string& command) {
  std::ostringstream os;
  os << "campaign          " << c.name << " (" << c.source << "), seed " << c.seed << ", "
     << to_string(c.sampling) << ", " << s.runs << " of " << c.runs << " runs\n";
  os << "passed            " << s.passed << " of " << s.runs << " = "
     << g(s.runs ? 100.0 * static_cast<double>(s.passed) / static_cast<double>(s.runs) : 0.0)
     << " %, 95 % Wilson interval [" << g(100 * s.pass_low) << ", " << g(100 * s.pass_high) << "] %\n";
  os << "criteria          ";
  for (std::size_t i = 0; i < c.criteria.size(); ++i) os << (i ? "; " : "") << c.criteria[i].text;
  os << "\nstatus           ";
  for (const auto& [k, n] : s.status_counts) os << " " << k << " " << n;
  os << "\n\noutcome (completed runs)          p5         p50        p95        max\n";
  for (const auto& o : s.outcomes)
    os << std::left << std::setw(30) << o.name << std::right << std::setw(11) << g(o.p05) << std::setw(11)
       << g(o.p50) << std::setw(11) << g(o.p95) << std::setw(11) << g(o.max) << "\n";
  if (!s.sensitivity.empty()) {
    os << "\nmost sensitive input per outcome: Spearman rank correlation rho; first-order index S1\n"
          "(share of the outcome's variance its input alone explains, from the campaign's samples)\n";
    for (const auto& x : s.sensitivity) {
      os << "  " << std::left << std::setw(30) << x.outcome << std::right << " rho " << std::setw(5) << std::fixed
         << std::setprecision(2) << x.rho << std::defaultfloat << "  " << std::left << std::setw(34) << x.input;
      if (!x.first_order_input.empty())
        os << " S1 " << std::fixed << std::setprecision(2) << x.first_order << std::defaultfloat << "  "
           << x.first_order_input;
      os << std::right << "\n";
    }
  }
  if (!s.saltelli.empty()) {
    os << "\nvariance-based indices from Saltelli's design (" << c.base_samples << " base samples, "
       << c.factor_names.size() + 2 << " runs each): first order S1 and total effect ST with 95 % bootstrap\n"
          "intervals; the three factors of the largest ST per outcome\n";
    auto f2 = [](double x) {
      std::ostringstream o;
      o << std::fixed << std::setprecision(2) << x;
      return o.str();
    };
    for (std::size_t r = 0; r < s.saltelli.size(); ++r) {
      std::vector<std::size_t> order;
      for (std::size_t f = 0; f < s.saltelli[r].size(); ++f)
        if (std::isfinite(s.saltelli[r][f].total)) order.push_back(f);
      if (order.empty()) continue;
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return s.saltelli[r][a].total > s.saltelli[r][b].total; });
      for (std::size_t k = 0; k < order.size() && k < 3; ++k) {
        const auto& x = s.saltelli[r][order[k]];
        os << "  " << std::left << std::setw(30) << (k == 0 ? s.matrix_rows[r] : "") << std::setw(38)
           << c.factor_names[order[k]] << std::right << " S1 " << std::setw(5) << f2(x.first) << " ["
           << f2(x.first_low) << ", " << f2(x.first_high) << "]  ST " << std::setw(5) << f2(x.total) << " ["
           << f2(x.total_low) << ", " << f2(x.total_high) << "]\n";
      }
    }
  }
  if (!s.worst.empty()) {
    os << "\nworst runs (reproduce one with: " << command << " --run N)\n";
    for (const auto& [i, why] : s.worst) os << "  run " << i << ": " << why << "\n";
  }
  return os.str();
}

}  // namespace spacehil::campaign
