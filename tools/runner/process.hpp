// Child processes of the experiment: spawn with output to a log file, wait with a timeout, stop
// with SIGTERM then SIGKILL. A child dies with the thread that spawned it (PR_SET_PDEATHSIG), so
// none outlives a crashed or killed experiment.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace ilogmr::runner {

//! Set by SIGINT/SIGTERM once install_signal_handlers() ran; long loops poll it.
extern std::atomic<bool> g_interrupted;
//! Installs SIGINT/SIGTERM handlers that only set g_interrupted (and ignores SIGPIPE).
void install_signal_handlers();
//! Throws std::runtime_error("interrupted") if g_interrupted is set.
void throw_if_interrupted();

class Process {
 public:
  //! Starts argv[0] (a path) with argv, stdin from /dev/null, stdout and stderr appended to
  //! log_path. Throws std::runtime_error naming the program if it cannot be started (including
  //! a failed exec). Not thread-safe per object; the spawning thread must outlive the child.
  Process(std::string name, std::vector<std::string> argv, const std::string& log_path);
  ~Process();  //!< stop() unless already reaped
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  //! The command line, space separated (for logs and errors).
  std::string command_line() const;
  //! True while the child has not exited (reaps it if it has).
  bool running();
  //! Waits up to `timeout` for the child to exit. Exit code, or 128 + signal if it was killed;
  //! nullopt on timeout. Returns early (nullopt) when g_interrupted is set.
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  //! SIGTERM, wait up to `grace`, then SIGKILL. Returns the exit status as in wait_for.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  //! The last `bytes` of the log file (for error messages).
  std::string log_tail(std::size_t bytes = 2000) const;
  //! Exit status once reaped.
  std::optional<int> exit_status() const { return status_; }

 private:
  bool reap(bool block);

  std::string name_;
  std::vector<std::string> argv_;
  std::string log_path_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

}  // namespace ilogmr::runner
