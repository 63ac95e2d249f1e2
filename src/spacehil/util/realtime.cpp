#include "spacehil/util/realtime.hpp"

#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>

namespace spacehil {

RealtimeScheduling request_realtime_scheduling(int priority) {
  RealtimeScheduling r;
  sched_param sp{};
  sp.sched_priority = priority;
  r.fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  if (!r.fifo) r.fifo_errno = errno;
  r.locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  if (!r.locked) r.lock_errno = errno;
  return r;
}

bool keep_freed_memory() noexcept { return mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1; }

}  // namespace spacehil
