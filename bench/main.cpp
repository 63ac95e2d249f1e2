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
  }

 private:
  std::map<std::string, double> cpu_ns_;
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
