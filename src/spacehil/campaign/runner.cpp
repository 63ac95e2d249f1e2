#include "spacehil/campaign/runner.hpp"

#include <H5public.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

namespace spacehil::campaign {
namespace fs = std::filesystem;

std::string progress_text(const Progress& p) {
  std::ostringstream os;
  const double rate = p.elapsed > 0 ? static_cast<double>(p.done) / p.elapsed : 0.0;
  os << p.done << "/" << p.total << " runs, " << p.failed << " failed, " << std::fixed
     << std::setprecision(rate < 10 ? 2 : 1) << rate << " runs/s";
  if (p.done > 0 && p.done < p.total)
    os << ", ETA " << std::setprecision(0) << static_cast<double>(p.total - p.done) / rate << " s";
  else
    os << ", " << std::setprecision(1) << p.elapsed << " s";
  return os.str();
}

namespace {

std::mutex& unsafe_hdf5_mutex() {
  static std::mutex m;
  return m;
}

bool hdf5_thread_safe() {
  hbool_t ts = 0;
  return H5is_library_threadsafe(&ts) >= 0 && ts;
}

RunRecord execute_logged(const Campaign& c, const Design& design, std::uint64_t index,
                         const std::string& log_dir, const volatile bool* interrupt,
                         const volatile bool* timed_out) {
  RunOptions o;
  o.write_log = true;
  o.log_dir = log_dir;
  o.interrupt = interrupt;
  o.timed_out = timed_out;
  std::error_code ec;
  fs::create_directories(log_dir, ec);
  {
    std::ofstream f(fs::path(log_dir) / (run_label(index) + ".yaml"));
    f << run_scenario_yaml(c, run_input(c, design, index));
  }
  // A library without its own lock: one logged run at a time in this process.
  std::unique_lock<std::mutex> lock(unsafe_hdf5_mutex(), std::defer_lock);
  if (!hdf5_thread_safe()) lock.lock();
  return execute_run(c, design, index, o);
}

}  // namespace

RunRecord run_for_campaign(const Campaign& c, const Design& design, std::uint64_t index,
                           const std::string& out_dir, const volatile bool* interrupt,
                           const volatile bool* timed_out) {
  const std::string log_dir = (fs::path(out_dir) / "logs").string();
  if (index < static_cast<std::uint64_t>(c.keep_first))
    return execute_logged(c, design, index, log_dir, interrupt, timed_out);
  RunOptions o;
  o.interrupt = interrupt;
  o.timed_out = timed_out;
  RunRecord r = execute_run(c, design, index, o);
  const bool again = c.keep_failures && !r.pass && !r.interrupted && r.status != "timeout" &&
                     r.status != "invalid_scenario" && r.status != "error";
  if (again) {
    const double wall = r.wall_time;
    RunRecord logged = execute_logged(c, design, index, log_dir, interrupt, timed_out);
    if (logged.interrupted) return r;  // keep the record; the log is incomplete
    r.log_path = logged.log_path;
    r.wall_time = wall;
  }
  return r;
}

ExecutionResult run_local(const Campaign& c, ResultsStore& store, const std::vector<std::uint64_t>& todo,
                          const ExecutionOptions& opt) {
  const Design design = c.design();
  int workers = opt.workers > 0 ? opt.workers : static_cast<int>(std::thread::hardware_concurrency());
  workers = std::max(1, std::min<int>(workers, static_cast<int>(std::max<std::size_t>(1, todo.size()))));

  struct Slot {
    std::mutex m;
    bool busy = false;
    std::chrono::steady_clock::time_point start;
    volatile bool stop = false, timed_out = false;
  };
  std::vector<std::unique_ptr<Slot>> slots;
  for (int w = 0; w < workers; ++w) slots.push_back(std::make_unique<Slot>());
  std::atomic<std::size_t> next{0};
  std::atomic<std::uint64_t> done{0}, failed{0};
  std::atomic<bool> interrupted{false}, finished{false};
  const auto t0 = std::chrono::steady_clock::now();
  std::mutex error_mutex;
  std::string store_error;

  auto worker = [&](int w) {
    Slot& s = *slots[static_cast<std::size_t>(w)];
    for (;;) {
      if (interrupted.load()) return;
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) return;
      {
        const std::lock_guard lock(s.m);
        s.busy = true;
        s.start = std::chrono::steady_clock::now();
        s.stop = false;
        s.timed_out = false;
      }
      RunRecord r = run_for_campaign(c, design, todo[k], store.dir(), &s.stop, &s.timed_out);
      {
        const std::lock_guard lock(s.m);
        s.busy = false;
      }
      if (r.interrupted) return;
      try {
        store.add(r);
      } catch (const std::exception& e) {
        const std::lock_guard lock(error_mutex);
        store_error = e.what();
        interrupted.store(true);
        return;
      }
      done.fetch_add(1);
      if (!r.pass) failed.fetch_add(1);
    }
  };
  // The watchdog: the user's interrupt to every run, a run's time limit to its own.
  std::thread monitor([&] {
    auto last = std::chrono::steady_clock::now();
    while (!finished.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      const auto now = std::chrono::steady_clock::now();
      const bool user = opt.interrupt != nullptr && *opt.interrupt;
      if (user) interrupted.store(true);
      for (auto& sp : slots) {
        const std::lock_guard lock(sp->m);
        if (!sp->busy) continue;
        if (user || interrupted.load()) sp->stop = true;
        if (c.time_limit_s > 0 && std::chrono::duration<double>(now - sp->start).count() > c.time_limit_s) {
          sp->timed_out = true;
          sp->stop = true;
        }
      }
      if (opt.progress && now - last > std::chrono::milliseconds(500)) {
        last = now;
        opt.progress({done.load(), failed.load(), todo.size(), std::chrono::duration<double>(now - t0).count()});
      }
    }
  });
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back(worker, w);
  for (auto& t : pool) t.join();
  finished.store(true);
  monitor.join();
  if (!store_error.empty()) throw ResultsStoreError(store_error);
  if (opt.progress)
    opt.progress({done.load(), failed.load(), todo.size(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
  return {done.load(), failed.load(), interrupted.load()};
}

}  // namespace spacehil::campaign
