// MPI execution of a campaign (runner.hpp). Built when CMake finds MPI (Debian's OpenMPI):
// SPACEHIL_HAVE_MPI. The coordinator (rank 0) answers each worker's message - its previous
// run's row, or nothing at first - with the next missing run index or a stop, so a slow rank
// holds nobody back, and runs runs itself on a second thread; rows are the same text the
// threaded pool writes, and the table is sorted by index at the end, so it is the same bytes
// however the runs were spread. Every MPI call is on each rank's main thread or, on a worker,
// on its watchdog while the main thread makes none (MPI_THREAD_SERIALIZED).
//
// Ctrl-C: whichever rank gets the signal stops the campaign. Rank 0 stops handing out runs
// and sends every worker an abort message, which each worker's watchdog thread polls beside
// its run (MPI_THREAD_SERIALIZED: the run's thread makes no MPI call while the watchdog lives)
// and which stops the run safely; a worker that gets the signal itself stops its run and tells
// rank 0 ("!"), which then does the same. Interrupted runs are not results: --resume makes them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/campaign/results_store.hpp"
#include "spacehil/campaign/runner.hpp"

#ifdef SPACEHIL_HAVE_MPI
// The C API only (OpenMPI's and MPICH's mpi.h otherwise pull in their C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace spacehil::campaign {

#ifdef SPACEHIL_HAVE_MPI
namespace {
constexpr int kTagResult = 1, kTagWork = 2, kTagStop = 3, kTagAbort = 4;
}

bool mpi_built() { return true; }
void mpi_init() {
  int ready = 0;
  MPI_Initialized(&ready);
  int provided = 0;
  if (!ready) MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
}
void mpi_finalize() {
  int done = 0;
  MPI_Finalized(&done);
  if (!done) MPI_Finalize();
}
int mpi_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

MpiResult run_mpi(const Campaign& c, const std::string& out_dir, bool resume, const ExecutionOptions& opt,
                  std::uint64_t shard, std::uint64_t shards) {
  MpiResult out;
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  out.ranks = size;
  out.coordinator = rank == 0;
  const Design design = c.design();

  if (rank == 0) {
    std::unique_ptr<ResultsStore> store;
    std::vector<std::uint64_t> todo;
    int ok = 1;
    try {
      store = std::make_unique<ResultsStore>(c, out_dir, resume);
      todo = store->missing(c.runs, shard, shards);
    } catch (const std::exception& e) {
      out.error = e.what();
      ok = 0;
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (!ok) return out;
    if (size == 1) {  // no workers: the coordinator runs them itself, one at a time
      ExecutionOptions one = opt;
      one.workers = 1;
      out.result = run_local(c, *store, todo, one);
      store->write_table();
      return out;
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto last = t0;
    // Rank 0 runs runs too, on a thread of its own that makes no MPI call: the coordinator
    // waking every 200 us costs a core little, while an idle rank cost a third of this 2-core
    // machine's start-up and held one core of every node from the runs. The state below is
    // shared with that thread, under `m`.
    std::mutex m;
    std::size_t next = 0;
    bool stopping = false, aborted = false;
    struct Local {
      bool busy = false, done = false;
      std::chrono::steady_clock::time_point start;
      volatile bool stop = false, timed_out = false;
    } local;
    std::string local_error;  // a row the table could not take
    auto take = [&](std::uint64_t* index) {
      const std::lock_guard lock(m);
      if (stopping || next >= todo.size()) return false;
      *index = todo[next++];
      return true;
    };
    std::thread self([&] {
      for (std::uint64_t index = 0;;) {
        {
          const std::lock_guard lock(m);
          if (stopping || next >= todo.size()) break;
          index = todo[next++];
          local.busy = true;
          local.start = std::chrono::steady_clock::now();
          local.stop = false;
          local.timed_out = false;
        }
        RunRecord r = run_for_campaign(c, design, index, out_dir, &local.stop, &local.timed_out);
        bool fault = false;
        if (!r.interrupted) try {
            store->add(r);
          } catch (const std::exception& e) {
            const std::lock_guard lock(m);
            local_error = e.what();
            fault = true;
          }
        const std::lock_guard lock(m);
        local.busy = false;
        if (r.interrupted || fault) {
          stopping = stopping || fault;
          break;
        }
        ++out.result.executed;
        if (!r.pass) ++out.result.failed;
      }
      const std::lock_guard lock(m);
      local.done = true;
    });
    int active = size - 1;
    // When each worker's run is due (handed out + the mean run time so far): the coordinator
    // probes every 200 us only near the first due time and sleeps up to 5 ms before it. Probing
    // every 200 us throughout woke rank 0 5000 times a second and made its own runs 11 % slower.
    using clock = std::chrono::steady_clock;
    std::vector<clock::time_point> due(static_cast<std::size_t>(size), clock::time_point::max());
    double wall_sum = 0.0;
    std::uint64_t wall_count = 0;
    std::vector<MPI_Request> aborts;
    std::vector<char> stopped(static_cast<std::size_t>(size), 0);  // sent its stop: gone
    std::string buffer;
    // Every worker still there stops its running run (once).
    auto abort_workers = [&] {
      if (aborted) return;
      aborted = true;
      for (int r = 1; r < size; ++r)
        if (!stopped[static_cast<std::size_t>(r)]) {
          aborts.emplace_back();
          MPI_Isend(nullptr, 0, MPI_CHAR, r, kTagAbort, MPI_COMM_WORLD, &aborts.back());
        }
    };
    for (;;) {
      const auto now = std::chrono::steady_clock::now();
      bool self_done = false, stop_now = false;
      {
        // The local run's watchdog: the user's interrupt and its time limit.
        const std::lock_guard lock(m);
        if (opt.interrupt != nullptr && *opt.interrupt) stopping = true;
        if (local.busy) {
          if (stopping) local.stop = true;
          if (c.time_limit_s > 0 && std::chrono::duration<double>(now - local.start).count() > c.time_limit_s) {
            local.timed_out = true;
            local.stop = true;
          }
        }
        self_done = local.done;
        stop_now = stopping;
      }
      if (stop_now) abort_workers();
      if (active == 0 && self_done) break;
      if (opt.progress && now - last > std::chrono::milliseconds(500)) {
        last = now;
        std::uint64_t done = 0, failed = 0;
        {
          const std::lock_guard lock(m);
          done = out.result.executed;
          failed = out.result.failed;
        }
        opt.progress({done, failed, todo.size(), std::chrono::duration<double>(now - t0).count()});
      }
      int flag = 0;
      MPI_Status st;
      if (active > 0) MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st);
      if (!flag) {
        auto pause = std::chrono::microseconds(200);
        const auto first = *std::min_element(due.begin(), due.end());
        if (first != clock::time_point::max() && first - now > std::chrono::milliseconds(2))
          pause = std::min<std::chrono::microseconds>(
              std::chrono::milliseconds(5),
              std::chrono::duration_cast<std::chrono::microseconds>(first - now - std::chrono::milliseconds(2)));
        std::this_thread::sleep_for(pause);
        continue;
      }
      due[static_cast<std::size_t>(st.MPI_SOURCE)] = clock::time_point::max();
      int count = 0;
      MPI_Get_count(&st, MPI_CHAR, &count);
      buffer.assign(static_cast<std::size_t>(count), '\0');
      MPI_Recv(buffer.data(), count, MPI_CHAR, st.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (count == 1 && buffer[0] == '!') {  // the worker was interrupted itself: everyone stops
        {
          const std::lock_guard lock(m);
          stopping = true;
        }
        abort_workers();
      } else if (count > 0) {
        // "<pass>\x1f<wall>\x1f<row>"
        const std::size_t a = buffer.find('\x1f'), b = buffer.find('\x1f', a + 1);
        const bool pass = buffer.substr(0, a) == "1";
        const double wall = std::strtod(buffer.c_str() + a + 1, nullptr);
        if (std::isfinite(wall) && wall > 0.0) {
          wall_sum += wall;
          ++wall_count;
        }
        const std::string row = buffer.substr(b + 1);
        try {
          store->add_line(std::stoull(row.substr(0, row.find(','))), row, wall);
          const std::lock_guard lock(m);
          ++out.result.executed;
          if (!pass) ++out.result.failed;
        } catch (const std::exception& e) {  // not thrown past the running thread: stop, then throw
          const std::lock_guard lock(m);
          local_error = e.what();
          stopping = true;
        }
      }
      unsigned long long index = 0;
      std::uint64_t taken = 0;
      if (take(&taken)) {
        index = taken;
        MPI_Send(&index, 1, MPI_UNSIGNED_LONG_LONG, st.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
        if (wall_count > 0)
          due[static_cast<std::size_t>(st.MPI_SOURCE)] =
              clock::now() + std::chrono::duration_cast<clock::duration>(
                                 std::chrono::duration<double>(wall_sum / static_cast<double>(wall_count)));
      } else {
        MPI_Send(nullptr, 0, MPI_CHAR, st.MPI_SOURCE, kTagStop, MPI_COMM_WORLD);
        stopped[static_cast<std::size_t>(st.MPI_SOURCE)] = 1;
        --active;
      }
    }
    self.join();
    if (!local_error.empty()) {
      // The table could not take a row (disk full, ...): what the pool does, after the workers.
      if (!aborts.empty()) MPI_Waitall(static_cast<int>(aborts.size()), aborts.data(), MPI_STATUSES_IGNORE);
      throw ResultsStoreError(local_error);
    }
    out.result.interrupted = stopping && out.result.executed < todo.size();
    if (!aborts.empty()) MPI_Waitall(static_cast<int>(aborts.size()), aborts.data(), MPI_STATUSES_IGNORE);
    store->write_table();
    if (opt.progress)
      opt.progress({out.result.executed, out.result.failed, todo.size(),
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
    return out;
  }

  int ok = 0;
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ok) return out;
  std::string message;  // empty: ready for a run
  bool aborted = false;  // rank 0's abort received: the next answer is a stop
  for (;;) {
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
    MPI_Status st;
    for (;;) {
      MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
      if (st.MPI_TAG != kTagAbort) break;
      MPI_Recv(nullptr, 0, MPI_CHAR, 0, kTagAbort, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      aborted = true;
    }
    if (st.MPI_TAG == kTagStop) {
      MPI_Recv(nullptr, 0, MPI_CHAR, 0, kTagStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      // An abort sent while this rank was idle arrives before the stop (same sender, ordered).
      return out;
    }
    unsigned long long index = 0;
    MPI_Recv(&index, 1, MPI_UNSIGNED_LONG_LONG, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    volatile bool stop = false, timed_out = false;
    // Beside the run: its time limit, this rank's own Ctrl-C, and rank 0's abort.
    // Woken by the run's end, not only by its 20 ms tick: a sleeping watchdog held every
    // run's result back by up to 20 ms (a 45 ms run took 65), which made MPI 1.4x the pool.
    std::mutex m;
    std::condition_variable cv;
    bool running = true;
    std::thread watchdog([&] {
      const auto t0 = std::chrono::steady_clock::now();
      std::unique_lock lock(m);
      while (!cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return !running; })) {
        if (c.time_limit_s > 0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > c.time_limit_s) {
          timed_out = true;
          stop = true;
        }
        if (opt.interrupt != nullptr && *opt.interrupt) stop = true;
        if (!aborted) {
          int flag = 0;
          MPI_Iprobe(0, kTagAbort, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
          if (flag) {
            MPI_Recv(nullptr, 0, MPI_CHAR, 0, kTagAbort, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            aborted = true;
            stop = true;
          }
        }
      }
    });
    RunRecord r = run_for_campaign(c, design, index, out_dir, &stop, &timed_out);
    {
      std::lock_guard lock(m);
      running = false;
    }
    cv.notify_one();
    watchdog.join();
    if (r.interrupted) {
      // Not a result. Rank 0 knows already (its abort), or learns it from this rank ("!").
      message = aborted ? std::string() : std::string("!");
      continue;
    }
    ++out.result.executed;
    message = std::string(r.pass ? "1" : "0") + '\x1f' + format_number(r.wall_time) + '\x1f' + csv_row(c, r);
  }
}

#else

bool mpi_built() { return false; }
void mpi_init() {}
void mpi_finalize() {}
int mpi_rank() { return 0; }
MpiResult run_mpi(const Campaign&, const std::string&, bool, const ExecutionOptions&, std::uint64_t, std::uint64_t) {
  MpiResult r;
  r.error = "this spacehil was built without MPI (install libopenmpi-dev and rebuild)";
  r.coordinator = true;
  return r;
}

#endif

}  // namespace spacehil::campaign
