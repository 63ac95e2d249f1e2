#pragma once
// Executing a campaign's runs: locally on a pool of worker threads (one run per thread at a
// time, each run single-threaded), or over MPI (mpi_runner.cpp: a coordinating rank hands out
// run indices one at a time and writes the results; every rank runs them, rank 0 on a thread
// beside the coordinating one).
//
// Thread safety of one run (experiment::run_experiment) was checked for the pool: the loop,
// plant, controller and robots keep their state in their own objects; the SIGINT handler is the
// CLI's (the campaign installs one for all workers, each run gets its own interrupt flag);
// MuJoCo's model compiler is serialised by mujoco_model.cpp's mutex and nothing sets MuJoCo's
// global error callbacks; Debian's libhdf5 is built thread-safe (H5_HAVE_THREADSAFE: one global
// lock in the library), checked at start by H5is_library_threadsafe() - without it the pool
// serialises whole logged runs.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "spacehil/campaign/campaign_file.hpp"
#include "spacehil/campaign/results_store.hpp"
#include "spacehil/campaign/run.hpp"

namespace spacehil::campaign {

struct Progress {
  std::uint64_t done = 0, failed = 0, total = 0;  // this execution's runs
  double elapsed = 0.0;                            // s
};
std::string progress_text(const Progress& p);  // "12/40 runs, 1 failed, 3.1 runs/s, ETA 9 s"

struct ExecutionOptions {
  int workers = 0;  // 0: every core (std::thread::hardware_concurrency)
  const volatile bool* interrupt = nullptr;  // set (SIGINT): running runs stop, none start
  std::function<void(const Progress&)> progress;  // every 0.5 s and at the end
};

struct ExecutionResult {
  std::uint64_t executed = 0, failed = 0;
  bool interrupted = false;
};

// One run as a campaign makes it: without a log, unless it is one of the first logs.first runs
// (a full log, and its scenario as DIR/logs/run_N.yaml) or, with logs.failures, it failed a
// criterion, when it is made again with a log (runs are deterministic in their seed; timeouts
// and runs that did not start are not made again).
RunRecord run_for_campaign(const Campaign& c, const Design& design, std::uint64_t index,
                           const std::string& out_dir, const volatile bool* interrupt,
                           const volatile bool* timed_out);

// Runs `todo` on a pool of threads, adding each record to `store` as it finishes.
ExecutionResult run_local(const Campaign& c, ResultsStore& store, const std::vector<std::uint64_t>& todo,
                          const ExecutionOptions& options);

// MPI: every rank calls it (after MPI_Init, mpi_init()). Rank 0 opens the store (resume as
// given), hands out the missing runs dynamically, runs some itself and writes the table; the
// others run them.
// Returns on every rank; `coordinator` is true on rank 0, which alone has a meaningful result.
struct MpiResult {
  bool coordinator = false;
  int ranks = 0;
  ExecutionResult result;
  std::string error;  // rank 0: the store could not be opened (every rank returns)
};
bool mpi_built();
void mpi_init();
void mpi_finalize();
int mpi_rank();
// shard k of `shards`: only the runs whose index % shards == k (a job-array task that is itself
// an MPI job), as run_local's todo from ResultsStore::missing.
MpiResult run_mpi(const Campaign& c, const std::string& out_dir, bool resume, const ExecutionOptions& options,
                  std::uint64_t shard = 0, std::uint64_t shards = 1);

}  // namespace spacehil::campaign
