// One running system for the experiment: ilogmr-sim and ilogmr-controller in lockstep on a
// private LCM URL (optionally with ilogmr-recorder and ilogmr-teacher), plus the experiment's
// Bus. Reproduction episodes: reset the scene, let the controller drive for a number of steps,
// and collect the hand's path, the framing weights and the timing seen on the bus.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bus.hpp"
#include "episode.hpp"
#include "metrics.hpp"
#include "process.hpp"

namespace ilogmr::runner {

//! Where the programs are and how they are called (the only place that knows their flags).
struct Programs {
  std::string bin_dir;     //!< folder holding ilogmr-sim, ilogmr-controller, ilogmr-recorder, ilogmr-teacher
  double rate_hz = 100.0;  //!< [Hz] sim step rate (dt = 1 / rate_hz)
  std::vector<std::string> controller_extra;  //!< appended to every controller command line
  std::vector<std::string> teacher_extra;     //!< appended to the scripted teacher's command line
  std::string path(const std::string& program) const { return bin_dir + "/" + program; }
  std::vector<std::string> sim(const std::string& url) const;
  //! framings: "" for the paper's three, "all" for one over all 8 dimensions.
  std::vector<std::string> controller(const std::string& url, const std::string& store,
                                      const std::string& framings) const;
  std::vector<std::string> recorder(const std::string& url, const std::string& store) const;
  //! csv empty: the scripted teacher (tasks "1,2,3,4"); else teach the CSV's demonstrations.
  std::vector<std::string> teacher(const std::string& url, const std::string& tasks, int demos_per_task,
                                   std::uint64_t seed, const std::string& csv) const;
  //! Checks that the programs exist and are executable (the recorder and the teacher only if
  //! `teaching`); throws naming the missing ones.
  void check(bool teaching) const;
};

//! A private udpm URL (ttl=0) for as long as the object lives: no other pipeline, of this process
//! or of any concurrent runner, is handed the same port, so runs never hear each other.
//! The port is random, outside the kernel's ephemeral range (no unbound socket can be given it),
//! free for LCM's receive bind when checked (protocol/udpm_port.hpp), and held by an flock on
//! $TMPDIR/ilogmr-udpm-<port>.lock (released by the kernel even if this process dies).
class UdpmReservation {
 public:
  //! Throws std::runtime_error if no port is found in 200 tries.
  UdpmReservation();
  //! The first of these ports that is neither reserved nor taken; throws if none is.
  explicit UdpmReservation(const std::vector<int>& candidates);
  ~UdpmReservation();
  UdpmReservation(const UdpmReservation&) = delete;
  UdpmReservation& operator=(const UdpmReservation&) = delete;
  const std::string& url() const { return url_; }
  int port() const { return port_; }

 private:
  bool try_port(int port, std::string& problem);
  int lock_fd_ = -1;
  int port_ = 0;
  std::string url_;
};

struct PipelineOptions {
  std::string name;      //!< tag for logs and errors ("teach", "deg-t1-k2", ...)
  std::string url;       //!< LCM URL; "" (the default) reserves a private one (UdpmReservation)
  std::string store;     //!< the controller's store file
  std::string framings;  //!< "" (paper) or "all"
  std::string log_dir;   //!< children's logs go to <log_dir>/<name>-<program>.log
  std::chrono::milliseconds ready_timeout{30000};  //!< start-up budget
};

//! Not thread-safe: one thread owns a Pipeline (and must outlive it: children die with it).
class Pipeline {
 public:
  //! Starts the sim and the controller and waits until both talk. Throws with the logs' tails
  //! if either fails to start.
  Pipeline(const Programs& programs, PipelineOptions options);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  Bus& bus() { return *bus_; }
  const PipelineOptions& options() const { return options_; }
  //! Requests a controller mode and waits until its status reports it. Throws on timeout.
  void set_mode(int mode, std::chrono::milliseconds timeout = std::chrono::milliseconds(10000));
  //! Starts ilogmr-recorder on `store` (kept until the pipeline stops or stop_recorder()).
  void start_recorder(const std::string& store);
  void stop_recorder();
  //! Runs ilogmr-teacher to completion (polls, checks the other children); throws on failure or
  //! timeout. Progress callback receives END events seen so far.
  void run_teacher(const std::string& tasks, int demos_per_task, std::uint64_t seed, const std::string& csv,
                   std::chrono::seconds timeout, const std::function<void(int)>& on_demo_end);
  //! Waits until the controller's status reports `demos` demonstrations. Throws on timeout.
  void wait_controller_demos(std::int64_t demos, std::chrono::milliseconds timeout);
  //! One reproduction: reset to `scene`, record `steps` states of the new episode.
  EpisodeData run_episode(const Scene& scene, int steps);
  //! Throws (with the log's tail) if a child has exited.
  void check_alive();
  //! Stops every child (controller first, so its last zero command still reaches the sim).
  void stop();

 private:
  [[noreturn]] void fail(const std::string& what);

  Programs programs_;
  PipelineOptions options_;
  std::unique_ptr<UdpmReservation> reservation_;  //!< when options.url was ""
  std::unique_ptr<Bus> bus_;
  std::unique_ptr<Process> sim_;
  std::unique_ptr<Process> controller_;
  std::unique_ptr<Process> recorder_;
};

}  // namespace ilogmr::runner
