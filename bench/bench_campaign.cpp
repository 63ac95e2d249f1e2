// Campaign throughput (issue 11): runs per second per core on the ideal and the MuJoCo
// test-beds, the campaign's overhead per run against a bare loop of the same runs in one
// process, and the pool's scaling from 1 to 2 workers. Every benchmark makes the same 16 runs
// of the paper's 20 s scenario (dispersed initial joint angles and satellite mass) per
// iteration, so their times compare directly; main.cpp prints the ratios.
//
//   taskset -c 1 build/bench/spacehil_bench --benchmark_filter='Campaign|BareLoop|PaperRun'
//   build/bench/spacehil_bench --benchmark_filter='CampaignPool'       # scaling: both cores
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "spacehil/campaign/campaign_file.hpp"
#include "spacehil/campaign/results_store.hpp"
#include "spacehil/campaign/run.hpp"
#include "spacehil/campaign/runner.hpp"
#include "spacehil/experiment/run_experiment.hpp"

#ifndef SPACEHIL_SCENARIO_DIR
#define SPACEHIL_SCENARIO_DIR "scenarios"
#endif

using namespace spacehil;
namespace fs = std::filesystem;

namespace {

constexpr int kRuns = 16;

campaign::Campaign make_campaign(const std::string& base, int runs, bool trajectory = true) {
  const std::string text = "base: " + std::string(SPACEHIL_SCENARIO_DIR) + "/" + base +
                           "\nseed: 7\nruns: " + std::to_string(runs) +
                           "\nsampling: random\n"
                           "dispersions:\n"
                           "  - key: initial.theta_deg\n    normal: {mean: 0, std: 2}\n    apply: add\n"
                           "  - key: satellite.mass_kg\n    uniform: {low: 0.8, high: 1.2}\n    apply: scale\n"
                           "criteria:\n  - {outcome: final_position_error_m, max: 0.001}\n"
                           "logs: {first: 0, failures: false}\n" +
                           std::string(trajectory ? "" : "trajectory_outcomes: false\n");
  return campaign::load_campaign_string(text, "bench_campaign.yaml");
}

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("spacehil_bench_" + name + "_" + std::to_string(::getpid()));
}

// The peer: the same runs' scenarios made beforehand, then run_experiment on each, no log.
void bare_loop(benchmark::State& st, const std::string& base, bool observed = false) {
  const auto c = make_campaign(base, kRuns);
  const auto design = c.design();
  std::vector<Scenario> scenarios;
  for (int i = 0; i < kRuns; ++i) scenarios.push_back(campaign::run_scenario(c, campaign::run_input(c, design, i)));
  ExperimentOptions eo;
  eo.write_log = false;
  // The breakdown: with a record observer, the loop fills a log record every cycle, which the
  // campaign needs for its trajectory outcomes (max error, time to converge).
  double sink = 0;
  if (observed) eo.observe = [&sink](const LogRecord& r) { sink += r.error[0]; };
  for (auto _ : st)
    for (const auto& sc : scenarios) {
      const auto r = run_experiment(sc, eo);
      benchmark::DoNotOptimize(r.summary.final_position_error);
    }
  st.SetItemsProcessed(st.iterations() * kRuns);  // items/s = runs per second (per core, pinned)
}

// The campaign: a pool of `workers` threads through ResultsStore (scenario YAML in, row out,
// the partial table flushed per run, the watchdog thread), the same 16 runs.
void campaign_pool(benchmark::State& st, const std::string& base, int workers, bool trajectory = true) {
  const auto c = make_campaign(base, kRuns, trajectory);
  const fs::path dir = scratch("pool");
  std::vector<std::uint64_t> todo;
  for (int i = 0; i < kRuns; ++i) todo.push_back(static_cast<std::uint64_t>(i));
  campaign::ExecutionOptions eo;
  eo.workers = workers;
  for (auto _ : st) {
    st.PauseTiming();
    fs::remove_all(dir);
    auto store = std::make_unique<campaign::ResultsStore>(c, dir.string(), false);
    st.ResumeTiming();
    const auto r = campaign::run_local(c, *store, todo, eo);
    store->write_table();
    benchmark::DoNotOptimize(r.executed);
  }
  fs::remove_all(dir);
  st.SetItemsProcessed(st.iterations() * kRuns);
}

void BM_BareLoopIdeal(benchmark::State& st) { bare_loop(st, "ideal.yaml"); }
void BM_BareLoopObservedIdeal(benchmark::State& st) { bare_loop(st, "ideal.yaml", true); }
// Making one run's scenario: the base YAML tree with the run's values, parsed.
void BM_CampaignRunScenario(benchmark::State& st) {
  const auto c = make_campaign("ideal.yaml", kRuns);
  const auto design = c.design();
  std::uint64_t i = 0;
  for (auto _ : st) {
    const Scenario sc = campaign::run_scenario(c, campaign::run_input(c, design, i++ % kRuns));
    benchmark::DoNotOptimize(sc.duration);
  }
}
void BM_CampaignPoolIdeal(benchmark::State& st) { campaign_pool(st, "ideal.yaml", static_cast<int>(st.range(0))); }
// trajectory_outcomes: false - no per-cycle record (no time to converge, no maximum error).
void BM_CampaignPoolSummaryOnlyIdeal(benchmark::State& st) {
  campaign_pool(st, "ideal.yaml", static_cast<int>(st.range(0)), false);
}
void BM_BareLoopMujoco(benchmark::State& st) { bare_loop(st, "paper.yaml"); }
void BM_CampaignPoolMujoco(benchmark::State& st) { campaign_pool(st, "paper.yaml", static_cast<int>(st.range(0))); }

// Wall time: a pool's work is on its threads, not on the benchmark's.
BENCHMARK(BM_BareLoopIdeal)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_BareLoopObservedIdeal)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_CampaignRunScenario)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CampaignPoolIdeal)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_CampaignPoolSummaryOnlyIdeal)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_BareLoopMujoco)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);
BENCHMARK(BM_CampaignPoolMujoco)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);

}  // namespace
