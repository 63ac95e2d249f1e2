// The run-log writer's cost per record, on its own thread, and the loop's side: push(), the
// record packed into the queue (BM_RunLogPush). Records: the paper's 20 s experiment on the MuJoCo
// test-bed (20 001 records, with the test-bed's encoder and torque-sensor noise, so that they
// compress like a real run's), made once; each iteration writes them all through a fresh
// RunLogWriter and closes it. The iteration time is the writer thread's own CPU time
// (CLOCK_THREAD_CPUTIME_ID), so the figure does not depend on what else the machine runs.
//
// Arguments: deflate level (0: no filter), single precision (1: the table's Float32 fields as
// float32), keep freed memory (1: as RunLogWriter sets it; 0: glibc's default trimming, the
// state before util/realtime.hpp's keep_freed_memory()), chunk rows, batch rows (8192: records
// arrive faster than written, as in simulated time; 500: a 1 kHz loop in real time, whose
// writer writes and flushes every 0.5 s; 450: the same with whole chunks only).
// Counters: us_per_record (writer CPU), bytes_per_record (the file).
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <string>
#include <vector>

#include "spacehil/io/run_log.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "spacehil/runtime/hil_loop.hpp"
#include "spacehil/runtime/pacing.hpp"
#include "spacehil/scenario/scenario.hpp"
#include "spacehil/util/realtime.hpp"

using namespace spacehil;
namespace fs = std::filesystem;

namespace {

const std::vector<LogRecord>& paper_records() {
  static const std::vector<LogRecord> records = [] {
    const Scenario sc = paper_scenario_default();
    MujocoTestbed robot(sc.system.arm, sc.theta_initial, sc.testbed, sc.seed);
    SimulatedTimePacer pacer(robot);
    std::vector<LogRecord> out;
    out.reserve(loop_cycles(sc.duration, sc.control_period) + 1);
    LoopOptions lo;
    lo.log = [&out](const LogRecord& r) {
      out.push_back(r);
      return true;
    };
    run_hil_loop(sc, robot, pacer, lo);
    return out;
  }();
  return records;
}

void BM_RunLogWriter(benchmark::State& st) {
  const std::vector<LogRecord>& records = paper_records();
  io::RunLogOptions options;
  options.deflate_level = static_cast<int>(st.range(0));
  options.single_precision = st.range(1) != 0;
  options.chunk_records = static_cast<std::size_t>(st.range(3));
  options.batch_records = static_cast<std::size_t>(st.range(4));
  const fs::path dir = fs::temp_directory_path() / ("spacehil_bench_log_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "bench.h5").string();
  io::RunLogAttributes attributes;
  attributes.scenario_name = "bench";
  double cpu = 0.0, bytes = 0.0;
  for (auto _ : st) {
    io::RunLogWriter w(path, 7, attributes, options);
    if (st.range(2) == 0) mallopt(M_TRIM_THRESHOLD, 128 * 1024);  // glibc's default
    for (const LogRecord& r : records) w.push_wait(r);
    if (!w.close()) st.SkipWithError(w.error().c_str());
    st.SetIterationTime(w.writer_cpu_seconds());
    cpu += w.writer_cpu_seconds();
    bytes += static_cast<double>(fs::file_size(path));
  }
  keep_freed_memory();
  const double n = static_cast<double>(st.iterations()) * static_cast<double>(records.size());
  st.counters["us_per_record"] = 1e6 * cpu / n;
  st.counters["bytes_per_record"] = bytes / n;
  fs::remove_all(dir);
}
// Before issue 17 (no filter, float64, glibc trimming, 1024-row chunks), one change at a time,
// and the writer as run_experiment() sets it up now (chunks of 450 rows for 1 kHz), each as
// fast as possible and at the batches of a 1 kHz real-time loop.
BENCHMARK(BM_RunLogWriter)
    ->ArgNames({"deflate", "float32", "keep_freed", "chunk", "batch"})
    ->Args({0, 0, 0, 1024, 8192})
    ->Args({1, 0, 0, 1024, 8192})
    ->Args({1, 0, 1, 1024, 8192})
    ->Args({1, 1, 1, 1024, 8192})
    ->Args({1, 1, 1, 450, 8192})
    ->Args({0, 0, 0, 1024, 500})
    ->Args({1, 1, 1, 1024, 500})
    ->Args({1, 1, 1, 450, 450})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// The control loop's cost of logging: push() of the paper's records into the queue, the writer
// held so that only the producer runs; when the queue is full the timer stops while the writer
// drains it. Counter queued_bytes: a record's size in the queue (sizeof(LogRecord) before the
// records were packed to the log's columns).
void BM_RunLogPush(benchmark::State& st) {
  const std::vector<LogRecord>& records = paper_records();
  const fs::path dir = fs::temp_directory_path() / ("spacehil_bench_push_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  io::RunLogAttributes attributes;
  attributes.scenario_name = "bench";
  io::RunLogWriter w((dir / "push.h5").string(), 7, attributes);
  w.hold_writer();
  std::size_t k = 0;
  for (auto _ : st) {
    if (!w.push(records[k++ % records.size()])) {
      st.PauseTiming();
      w.release_writer();
      while (w.queued_approx() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      w.hold_writer();
      st.ResumeTiming();
    }
  }
  w.release_writer();
  st.counters["queued_bytes"] = static_cast<double>(w.queued_record_bytes());
  st.counters["record_bytes"] = static_cast<double>(sizeof(LogRecord));
  w.close();
  fs::remove_all(dir);
}
BENCHMARK(BM_RunLogPush)->Unit(benchmark::kNanosecond);

}  // namespace
