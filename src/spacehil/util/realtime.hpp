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

}  // namespace spacehil
