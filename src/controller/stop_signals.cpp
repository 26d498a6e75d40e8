#include "controller/stop_signals.hpp"

#include <string.h>
#include <unistd.h>

namespace ilogmr::controller {

sigset_t stop_signals() {
  sigset_t s;
  sigemptyset(&s);
  for (int sig : {SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGPIPE, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU,
                  SIGXFSZ, SIGIO, SIGPWR, SIGSTKFLT}) {
    sigaddset(&s, sig);
  }
  for (int sig = SIGRTMIN; sig <= SIGRTMAX; ++sig) sigaddset(&s, sig);
  return s;
}

bool stops_daemon(int sig, const siginfo_t& info) {
  if (sig <= 0) return false;
  // A write to a pipe without a reader raises SIGPIPE in the writing thread, sent by the process
  // itself (SI_USER from its own pid); kill -PIPE from another process is a stop request.
  if (sig == SIGPIPE && info.si_code == SI_USER && info.si_pid == getpid()) return false;
  return true;
}

std::string signal_name(int sig) {
  if (sig >= SIGRTMIN && sig <= SIGRTMAX) return "SIGRTMIN+" + std::to_string(sig - SIGRTMIN);
  const char* abbrev = sigabbrev_np(sig);
  return abbrev != nullptr ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

}  // namespace ilogmr::controller
