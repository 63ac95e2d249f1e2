#pragma once
// Run logs: one HDF5 file per HIL run, one dataset per LogRecord field.
//
// The control loop hands each LogRecord to RunLogWriter::push(): a copy into a preallocated
// lock-free SPSC queue, nothing else (no allocation, lock, system call or exception). A writer
// thread (normal priority, never the loop's) drains the queue into chunked, extendible HDF5
// datasets (shuffle + deflate, which h5py and MATLAB read transparently), writing whole chunks
// as they fill and whatever is pending once `flush_interval` has passed since its last write,
// each write followed by a flush; so every record is on disk within about flush_interval of
// its push and a crash, Ctrl-C or SIGKILL leaves a readable file holding everything up to the
// last flush.
//
// Back-pressure: push() never waits; a full queue (16 s of a 1 kHz loop) drops the record and
// counts it (dropped(), the dropped_count attribute, a warning of the reader). push_wait() waits
// instead, for loops with no deadline (simulated time).
//
// File layout (HDF5 1.10 format, written in SWMR mode; see docs in run_log.cpp):
//   /<field>        one dataset per LogRecord field, named exactly like the field:
//                   [N] for scalars, [N x n] for joint arrays, [N x 3|4|6] for vectors,
//                   [N x 3 n_ee] for the per-end-effector poses of a system with several;
//                   float64, except cycle (uint64), faults and deadline_misses (uint32) and
//                   the Float32 fields of the table (timing diagnostics, estimated joint
//                   rates, measured torques, the pose error and the law's diagnostics: float32,
//                   a resolution far below their own noise; docs/performance.md).
//                   Attributes: unit, columns (comma-separated labels), description.
//   root attributes written at creation: format="spacehil-run-log", format_version, n_joints,
//                   scenario_name, scenario_yaml, spacehil_version, mujoco_version,
//                   eigen_version, hdf5_version, git_describe (when known at build time),
//                   created_utc, plus the caller's extra strings and numbers; with several
//                   end effectors also n_end_effectors and end_effectors (names, comma-separated).
//   root attributes written by close(): record_count, dropped_count, complete=1, and
//                   summary_<key> for each summary value.
// A file without complete=1 is from a run that did not close its log (crash, kill, power
// loss, write error); read_run_log() reads what it holds. Such a file still carries HDF5's
// "open for SWMR write" flag: h5py needs h5py.File(path, "r", swmr=True), other tools
// `h5clear -s FILE` first.
//
// HDF5 is used from the writer thread; other threads of the process may use HDF5 at the same
// time only with a thread-safe HDF5 build (Debian's libhdf5 is one).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/util/spsc_queue.hpp"
#include "spacehil/runtime/log_record.hpp"

namespace spacehil::io {

// ---- The dataset table (shared by the writer, the reader and the CSV export) ----

// Float32: a double in LogRecord, stored as float32 (RunLogOptions::single_precision), since
// its resolution (6e-8 relative) is far below the quantity's own noise or accuracy.
enum class LogFieldType { Float64, Float32, UInt64, UInt32 };

struct LogField {
  const char* name;           // == the LogRecord member name == the dataset name
  std::size_t offset;         // offsetof(LogRecord, member)
  LogFieldType type;
  // 1: scalar (1-D dataset); 0: one per joint (n); 3, 4, 6; -3: three per end effector (3 x
  // n_ee, end effector k in columns 3k..3k+2), written only for systems with several.
  int columns;
  const char* unit;           // "unit" attribute ("1": dimensionless)
  const char* column_units;   // comma-separated, one per column, where they differ; else ""
  const char* column_labels;  // comma-separated ("" for scalars; joints are 1..n)
  const char* group;          // CSV file stem: timing, joints, satellite, end_effector, control
  const char* description;
};

// Every LogRecord field, in declaration order.
std::span<const LogField> log_fields();
// nullptr when `name` is not a LogRecord field.
const LogField* find_log_field(const std::string& name);
// Columns of the field's dataset for an n-joint arm with n_ee end effectors.
int log_field_columns(const LogField& field, int n_joints, int n_ee = 1);
// A field with a block of columns per end effector (r_ees_ine, ...).
inline bool log_field_per_end_effector(const LogField& field) { return field.columns < 0; }
// Whether a log of a system with n_ee end effectors has the field's dataset: the
// per-end-effector ones only when n_ee > 1 (with one, r_ee_ine and its kin say it all).
inline bool log_field_present(const LogField& field, int n_ee) {
  return !log_field_per_end_effector(field) || n_ee > 1;
}
// Bytes of one record in the file before compression (the sum over the datasets' rows): an
// upper bound of a log's size per record, apart from a few kB of metadata. single_precision:
// as RunLogOptions::single_precision.
std::size_t log_record_bytes(int n_joints, bool single_precision = true, int n_ee = 1);
// Column labels (1..n for joint arrays; NAME_x, NAME_y, ... per end effector, NAME from
// `end_effectors` (1, 2, ... without them); empty for scalars).
std::vector<std::string> log_field_column_labels(const LogField& field, int n_joints,
                                                 const std::vector<std::string>& end_effectors = {});
// Unit of one column (0-based) of the field.
std::string log_field_column_unit(const LogField& field, int column);

// Versions recorded in every log: spacehil_version, mujoco_version, eigen_version,
// hdf5_version (the library in use), and git_describe when the build defined it.
std::map<std::string, std::string> run_log_versions();

namespace detail {
// The calling thread's HDF5 error stack as one line (its distinct messages joined by "; "),
// then clears the stack. "" when the stack is empty.
std::string take_hdf5_error();
// Turns HDF5's automatic error printing off on the calling thread while it lives (HDF5 keeps
// this setting per thread in thread-safe builds); restores the previous setting.
class Hdf5QuietScope {
 public:
  Hdf5QuietScope() noexcept;
  ~Hdf5QuietScope();
  Hdf5QuietScope(const Hdf5QuietScope&) = delete;
  Hdf5QuietScope& operator=(const Hdf5QuietScope&) = delete;

 private:
  int (*func_)(std::int64_t, void*) = nullptr;  // H5E_auto2_t
  void* data_ = nullptr;
};
}  // namespace detail

// ---- Writer ----

struct RunLogAttributes {
  std::string scenario_name;
  std::string scenario_yaml;                   // the scenario file's text, as loaded
  std::map<std::string, std::string> strings;  // extra root attributes (e.g. robot)
  std::map<std::string, double> numbers;       // extra root attributes (e.g. control_period)
  // The system's end effectors in the model's order. With more than one the log has the
  // per-end-effector datasets (r_ees_ine, ...) and the root attributes end_effectors (the names,
  // comma-separated) and n_end_effectors.
  std::vector<std::string> end_effectors;
};

struct RunLogOptions {
  // Records; rounded up to a power of two. 16 384: 16 s of a 1 kHz loop, 40x the longest batch
  // write + flush seen on a loaded machine (0.4 s); a longer stall drops records in real time
  // (counted: dropped(), dropped_count). 13 MB, all resident (and locked under mlockall).
  std::size_t queue_capacity = std::size_t{1} << 14;
  double flush_interval = 0.5;                       // s; at most this long between flushes
  // HDF5 chunk length (rows). A chunk that fills within flush_interval is written once; one
  // that does not is written at each flush, compressed again each time, its earlier copies
  // left as dead space (a 1 kHz log in real time with 1024-row chunks: 2.2x the size).
  // run_log_chunk_records() picks one from the record rate.
  std::size_t chunk_records = 1024;
  // Shuffle + deflate (zlib) on every dataset, the filters every HDF5 reader has (h5py,
  // MATLAB's h5read); 0: stored uncompressed. Level 1 packs nearly as well as 9 on these
  // columns for a fraction of the CPU (docs/performance.md).
  int deflate_level = 1;
  std::size_t batch_records = 8192;  // the writer writes (and flushes) at least this often
  // s; the writer's sleep when the queue is empty. Each wake-up costs CPU: at 2 ms the idle
  // polling of a 1 kHz real-time run cost more than the writing (18 vs 11 us per record).
  double poll_interval = 0.02;
  // Writes between closing and reopening the datasets, which drops the chunk indexes HDF5 keeps
  // in memory for open datasets (a run's memory would otherwise grow by ~30 B per chunk);
  // 0: never.
  std::size_t reopen_every = 64;
  // The table's Float32 fields stored as float32; false: every floating-point field float64.
  bool single_precision = true;
};

// A chunk length for records arriving every `record_period` seconds: the rows that arrive in
// 90 % of the flush interval (450 at 1 kHz and 0.5 s), within [32, 1024].
std::size_t run_log_chunk_records(double record_period, double flush_interval = 0.5);

class RunLogWriter {
 public:
  // Creates the file (truncating an existing one), its datasets and root attributes, and
  // starts the writer thread. File errors do not throw: the writer is then !healthy(), error()
  // says why and push() drops everything. Throws std::invalid_argument for n_joints outside
  // [1, kMaxJoints] or invalid options, std::bad_alloc when the queue cannot be allocated.
  RunLogWriter(std::string path, int n_joints, const RunLogAttributes& attributes,
               const RunLogOptions& options = {});
  ~RunLogWriter();  // close({}) unless closed
  RunLogWriter(const RunLogWriter&) = delete;
  RunLogWriter& operator=(const RunLogWriter&) = delete;

  // Control loop (one producer thread). Copies the record into the queue; false (and the
  // record counted in dropped()) when the queue is full, after close() or after an error.
  // Lock-free, allocation-free, never waits, never throws.
  bool push(const LogRecord& record) noexcept {
    if (!accepting_.load(std::memory_order_relaxed) || !try_push(record)) {
      producer_.dropped.store(producer_.dropped.load(std::memory_order_relaxed) + 1,
                              std::memory_order_relaxed);
      return false;
    }
    producer_.pushed.store(producer_.pushed.load(std::memory_order_relaxed) + 1,
                           std::memory_order_relaxed);
    return true;
  }

  // Producer, where no deadline is at stake (simulated time, as fast as possible): waits while
  // the queue is full, so that the writer, not the queue, sets the pace and nothing is dropped.
  // False (counted in dropped()) after close() or an error. Allocation-free; sleeps.
  bool push_wait(const LogRecord& record) noexcept {
    while (accepting_.load(std::memory_order_relaxed) && !try_push(record)) {
      producer_.waits.store(producer_.waits.load(std::memory_order_relaxed) + 1,
                            std::memory_order_relaxed);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (!accepting_.load(std::memory_order_relaxed)) return push(record);  // counts the drop
    producer_.pushed.store(producer_.pushed.load(std::memory_order_relaxed) + 1,
                           std::memory_order_relaxed);
    return true;
  }

  // Any thread; lock-free.
  bool healthy() const noexcept { return healthy_.load(std::memory_order_acquire); }
  std::uint64_t pushed() const noexcept { return producer_.pushed.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept {
    return producer_.dropped.load(std::memory_order_relaxed);
  }
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_acquire); }
  // Times push_wait() found the queue full and slept.
  std::uint64_t full_waits() const noexcept {
    return producer_.waits.load(std::memory_order_relaxed);
  }
  // CPU time of the writer thread so far [s] (its own clock, updated after each batch and when
  // it ends): what logging costs the machine, apart from the producer's copy.
  double writer_cpu_seconds() const noexcept {
    return writer_cpu_seconds_.load(std::memory_order_relaxed);
  }
  std::uint64_t flushes() const noexcept { return flushes_.load(std::memory_order_relaxed); }
  // Longest batch write + flush so far [s] (the writer thread's worst stall).
  double max_write_seconds() const noexcept {
    return max_write_seconds_.load(std::memory_order_relaxed);
  }
  std::size_t queue_capacity() const noexcept { return queue_.capacity(); }
  // Bytes a record takes in the queue: only the columns this log has (n joints, not
  // kMaxJoints; per-end-effector blocks only with several), in place of sizeof(LogRecord).
  std::size_t queued_record_bytes() const noexcept { return queue_.slot_bytes(); }
  std::size_t queued_approx() const noexcept { return queue_.size_approx(); }
  const std::string& path() const noexcept { return path_; }
  int n_joints() const noexcept { return n_; }
  int n_end_effectors() const noexcept { return n_ee_; }

  // Any thread (takes a mutex: not for the control loop). Empty while healthy.
  std::string error() const;

  // After the loop: stops accepting, drains the queue, flushes, writes record_count,
  // dropped_count, complete=1 and summary_<key> attributes, closes the file. Returns
  // healthy(). Idempotent; never throws. Call from one thread, not concurrently with push().
  bool close(const std::map<std::string, double>& summary = {}) noexcept;
  bool closed() const noexcept { return closed_; }

  // Tests and benchmarks: hold_writer() blocks until the writer thread is idle between
  // batches and keeps it there (records stay queued, no flushes) until release_writer(). It
  // lets the producer side be measured alone and a full queue be provoked.
  void hold_writer();
  void release_writer();

 private:
  struct alignas(kQueueCacheLine) ProducerCounters {
    std::atomic<std::uint64_t> pushed{0};
    std::atomic<std::uint64_t> dropped{0};
    std::atomic<std::uint64_t> waits{0};
  };

  // A contiguous run of bytes of LogRecord that the log keeps, and where it goes in a packed
  // record (fields in table order, each with its log's columns only).
  struct PackedSegment {
    std::size_t record_offset, packed_offset, bytes;
  };
  struct PackedLayout {
    std::vector<PackedSegment> segments;  // adjacent fields merged
    std::vector<std::size_t> field_offset;  // per log_fields() entry, in the packed record
    std::size_t bytes = 0;
  };
  static PackedLayout packed_layout(int n_joints, int n_ee);
  bool try_push(const LogRecord& record) noexcept {
    return queue_.try_push([this, &record](unsigned char* slot) {
      const auto* from = reinterpret_cast<const unsigned char*>(&record);
      for (const PackedSegment& s : layout_.segments)
        std::memcpy(slot + s.packed_offset, from + s.record_offset, s.bytes);
    });
  }
  void create_file(const RunLogAttributes& attributes);
  void writer_main() noexcept;
  bool write_batch(std::size_t rows) noexcept;  // writes batch_[0, rows) and flushes
  void fail(const std::string& message) noexcept;
  void store_writer_cpu_time() noexcept;  // writer thread
  void close_handles() noexcept;
  void write_final_attributes(const std::map<std::string, double>& summary) noexcept;

  const std::string path_;
  const int n_;
  const int n_ee_;  // >= 1
  const RunLogOptions options_;
  const PackedLayout layout_;  // read-only after construction
  SpscSlotQueue queue_;
  ProducerCounters producer_;

  std::atomic<bool> accepting_{false};
  std::atomic<bool> healthy_{true};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> flushes_{0};
  std::atomic<double> max_write_seconds_{0.0};
  std::atomic<double> writer_cpu_seconds_{0.0};
  mutable std::mutex error_mutex_;
  std::string error_;

  // Writer thread state (HDF5 handles are used by one thread at a time: the constructor,
  // then the writer thread, then close() after joining it).
  std::int64_t file_ = -1;                 // hid_t
  std::vector<std::int64_t> datasets_;     // hid_t per log_fields() entry (-1: not in this log)
  std::vector<unsigned char> batch_;       // preallocated, batch_records packed records
  std::size_t batch_size_ = 0;
  std::vector<unsigned char> column_buffer_;  // preallocated, batch_records * widest row
  std::chrono::steady_clock::time_point last_flush_{};

  std::mutex hold_mutex_;
  std::condition_variable hold_cv_;
  bool hold_requested_ = false;
  bool holding_ = false;

  std::thread thread_;
  bool closed_ = false;
};

}  // namespace spacehil::io
