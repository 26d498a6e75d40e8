// Optional real-time setup: lock the process's memory and give a thread SCHED_FIFO priority.
// Each helper reports failure as a message (typically "not permitted") and changes nothing
// else: the daemon warns and goes on.
#pragma once

#include <pthread.h>

#include <string>

namespace ilogmr::controller {

//! mlockall(MCL_CURRENT | MCL_FUTURE). Empty string on success, else why it failed.
std::string lock_memory();
//! Sets SCHED_FIFO with `priority` (1..99) on `thread`. Empty string on success, else why not.
std::string set_fifo_priority(pthread_t thread, int priority);

}  // namespace ilogmr::controller
