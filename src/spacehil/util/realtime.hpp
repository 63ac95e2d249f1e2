#pragma once
// Real-time scheduling for a loop thread: SCHED_FIFO and locked memory, asked for once before a
// run. Either may be refused (no privilege); the caller says so and runs at normal priority.
#include <string>

namespace spacehil {

struct RealtimeScheduling {
  bool fifo = false;    // SCHED_FIFO obtained
  bool locked = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) obtained
  int fifo_errno = 0;   // why SCHED_FIFO was refused (0: it was not)
  int lock_errno = 0;   // why mlockall was refused (0: it was not)
  bool obtained() const { return fifo && locked; }
};

// For the calling thread, at `priority` (1..99).
RealtimeScheduling request_realtime_scheduling(int priority = 80);

// Process-wide: glibc keeps freed heap memory for reuse instead of handing it back to the kernel
// (M_TRIM_THRESHOLD raised to 1 GB). A thread that allocates and frees large buffers over and
// over (HDF5's chunk and deflate buffers in the run-log writer) otherwise pays a madvise and
// then page faults each time: the writer's CPU per record fell 7x with it (docs/performance.md).
// The process keeps its high-water mark, as a real-time process with locked memory wants anyway.
// Idempotent; false if glibc refused.
bool keep_freed_memory() noexcept;

}  // namespace spacehil
