// The signals that stop the daemon: every terminating signal that can be caught and is not a
// program fault (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGSYS, SIGTRAP keep their default).
// They are blocked in every thread and taken with sigtimedwait(), so that each one ends with the
// final zero command. SIGPIPE is among them, but one the process raised itself (a write to a
// closed pipe, e.g. stderr whose reader went away) only makes that write fail: the daemon goes on.
#pragma once

#include <signal.h>

#include <string>

namespace ilogmr::controller {

//! SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGPIPE, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF,
//! SIGXCPU, SIGXFSZ, SIGIO, SIGPWR, SIGSTKFLT and SIGRTMIN..SIGRTMAX.
sigset_t stop_signals();
//! True if `sig` (as returned by sigtimedwait() with `info`) stops the daemon: any of
//! stop_signals() except a SIGPIPE the process raised itself (a failed write, not a request).
bool stops_daemon(int sig, const siginfo_t& info);
//! "SIGTERM", "SIGHUP", "SIGRTMIN+3", ...
std::string signal_name(int sig);

}  // namespace ilogmr::controller
