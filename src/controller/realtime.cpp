#include "controller/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace ilogmr::controller {

std::string lock_memory() {
  // With MCL_FUTURE every later allocation must fit under RLIMIT_MEMLOCK, or it fails: a model
  // rebuild would then run out of memory. Without the privilege to exceed the limit, do not lock.
  rlimit limit{};
  if (geteuid() != 0 && getrlimit(RLIMIT_MEMLOCK, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    return "mlockall not attempted: RLIMIT_MEMLOCK is " + std::to_string(limit.rlim_cur) +
           " bytes and later allocations (model rebuilds) would fail beyond it; raise it (ulimit -l unlimited) "
           "or run with CAP_IPC_LOCK";
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {};
  const int err = errno;
  return std::string("mlockall failed: ") + std::strerror(err) +
         (err == EPERM || err == ENOMEM ? " (needs CAP_IPC_LOCK or a higher RLIMIT_MEMLOCK)" : "");
}

std::string set_fifo_priority(pthread_t thread, int priority) {
  const int lo = sched_get_priority_min(SCHED_FIFO);
  const int hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    return "SCHED_FIFO priority " + std::to_string(priority) + " out of range [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]";
  }
  sched_param param{};
  param.sched_priority = priority;
  const int err = pthread_setschedparam(thread, SCHED_FIFO, &param);
  if (err == 0) return {};
  return std::string("SCHED_FIFO failed: ") + std::strerror(err) +
         (err == EPERM ? " (needs CAP_SYS_NICE or an RLIMIT_RTPRIO)" : "");
}

}  // namespace ilogmr::controller
