// Runs all benchmarks, then prints each spacehil routine's median against its MuJoCo peer
// measured in the same run (the machine is shared: ratios travel better than times).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

namespace {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string name = r.benchmark_name();
      // With repetitions, keep the median aggregate; without, the single run.
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      std::string base = r.run_name.function_name;
      cpu_ns_[base] = r.GetAdjustedCPUTime();
      const std::string full = r.run_name.function_name + (r.run_name.args.empty() ? "" : "/" + r.run_name.args);
      real_[full] = r.GetAdjustedRealTime();
      cpu_[full] = r.GetAdjustedCPUTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatios() const {
    std::printf("\nspacehil vs MuJoCo 2.2.2, same run, CPU time per call (median when repeated):\n");
    std::printf("%-32s %12s %12s %10s\n", "routine", "spacehil ns", "MuJoCo ns", "MuJoCo/us");
    for (const auto& [name, ours] : cpu_ns_) {
      if (name.rfind("BM_MJ_", 0) == 0) continue;
      const std::string peer = "BM_MJ_" + name.substr(3);
      const auto it = cpu_ns_.find(peer);
      if (it == cpu_ns_.end()) continue;
      std::printf("%-32s %12.1f %12.1f %9.2fx\n", name.substr(3).c_str(), ours, it->second,
                  it->second / ours);
    }
    const auto fwd = cpu_ns_.find("BM_MJ_Forward");
    const auto fd = cpu_ns_.find("BM_ForwardDynamics");
    if (fwd != cpu_ns_.end() && fd != cpu_ns_.end())
      std::printf("%-32s %12.1f %12.1f %9.2fx\n", "ForwardDynamics vs mj_forward", fd->second,
                  fwd->second, fwd->second / fd->second);
    // Campaigns (bench_campaign.cpp): the same 16 runs in every benchmark, wall time.
    for (const char* bed : {"Ideal", "Mujoco"}) {
      const std::string b = bed;
      const auto bare = real_.find("BM_BareLoop" + b), one = real_.find("BM_CampaignPool" + b + "/1"),
                 two = real_.find("BM_CampaignPool" + b + "/2");
      if (bare == real_.end() || one == real_.end()) continue;
      const double bare_cpu = cpu_.at(bare->first), one_cpu = cpu_.at(one->first);
      std::printf("\ncampaign, %s test-bed, 16 runs of the paper's 20 s scenario (process CPU time; wall):\n", bed);
      std::printf("  bare loop %.1f ms = %.2f runs/s per core (wall %.1f ms)\n", bare_cpu, 16e3 / bare_cpu, bare->second);
      std::printf("  campaign, 1 worker %.1f ms (wall %.1f ms): overhead %+.2f %% CPU, %+.2f %% wall\n", one_cpu,
                  one->second, 100.0 * (one_cpu / bare_cpu - 1.0), 100.0 * (one->second / bare->second - 1.0));
      const auto summary = cpu_.find("BM_CampaignPoolSummaryOnly" + b + "/1");
      if (summary != cpu_.end())
        std::printf("  campaign, 1 worker, trajectory_outcomes: false %.1f ms: overhead %+.2f %% CPU\n",
                    summary->second, 100.0 * (summary->second / bare_cpu - 1.0));
      const auto obs = cpu_.find("BM_BareLoopObserved" + b);
      if (obs != cpu_.end())
        std::printf("  of which the record observer (bare loop + observer %.1f ms): %+.2f %% CPU\n", obs->second,
                    100.0 * (obs->second / bare_cpu - 1.0));
      if (two != real_.end())
        std::printf("  campaign, 2 workers %.1f ms: scaling 1 -> 2 workers %.2fx\n", two->second,
                    one->second / two->second);
    }
  }

 private:
  std::map<std::string, double> cpu_ns_;
  std::map<std::string, double> real_, cpu_;  // in the benchmark's unit
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
