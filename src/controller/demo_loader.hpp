// Loads every stored demonstration for the controller (read-only), or reports why not; and the
// loading beacon, which keeps the bus informed while the model is built.
#pragma once

#include <signal.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "controller/config.hpp"
#include "controller/learner.hpp"

namespace ilogmr::controller {

//! What load_demos() found.
struct LoadedDemos {
  std::vector<Demo> demos;   //!< in id order
  std::int64_t samples = 0;  //!< [-] total samples
  std::string note;          //!< non-empty when the store was missing and allow_missing (start empty)
};

//! Reads the store at path with DemoStore::load_all (read-only, also on a read-only filesystem;
//! every demonstration's checksum verified). Before any sample is read, the demonstrations'
//! recorded sample counts are summed: more than `capacity` throws store::StoreError naming the
//! file, the count and the capacity. A missing file throws store::StoreError naming it, unless
//! allow_missing (then no demonstrations and a note). Throws store::StoreError, naming the file,
//! if it is not a valid store or any demonstration is corrupt: the controller must never run on
//! silently wrong data.
LoadedDemos load_demos(const std::string& path, std::size_t capacity, bool allow_missing);
//! The same for the generic path: the store must record `space`'s signature (else StoreError
//! naming both spaces); each demonstration's points become x by space.make_state (Demo::xs, ys).
LoadedDemos load_demos(const std::string& path, std::size_t capacity, bool allow_missing, const task::TaskSpace& space);

//! While the model is being built (Controller's constructor), publishes on the command-and-status
//! URL a controller_status_t with mode LOADING at the status rate and, when the initial mode is
//! reproduce, a zero command (FLAG_NO_DATA, state_seq -1) at the control rate; the first of each
//! as soon as it starts. It also waits for the daemon's terminating signals (`signals`, blocked in
//! every thread): one that arrives during the load publishes the final zero command
//! (FLAG_SHUTDOWN, unless teaching) and ends the process with exit code 0 at once (the
//! controller holds nothing to flush: the store is read-only). Only on udpm:// URLs: a file://
//! output would be overwritten by the controller's, and memq:// has no other listener.
class LoadingBeacon {
 public:
  //! True if the beacon publishes for this configuration (a udpm:// publishing URL).
  static bool applies(const ControllerConfig& config);
  //! Opens the URL and starts the thread; throws std::runtime_error if the URL cannot be opened.
  LoadingBeacon(const ControllerConfig& config, const sigset_t& signals);
  ~LoadingBeacon();  //!< stop()
  LoadingBeacon(const LoadingBeacon&) = delete;
  LoadingBeacon& operator=(const LoadingBeacon&) = delete;
  //! Stops and joins the thread and closes the URL (before the controller opens it); with
  //! final_command (the daemon exits on an error) publishes the final zero command first
  //! (FLAG_SHUTDOWN, unless teaching). Idempotent.
  void stop(bool final_command = false);
  //! [-] messages published so far.
  std::int64_t published() const { return published_.load(std::memory_order_relaxed); }

 private:
  void run();
  void publish_shutdown();

  const ControllerConfig& config_;
  sigset_t signals_;
  std::atomic<bool> stop_{false};
  std::atomic<std::int64_t> published_{0};
  std::thread thread_;
  struct Bus;
  std::unique_ptr<Bus> bus_;
};

}  // namespace ilogmr::controller
