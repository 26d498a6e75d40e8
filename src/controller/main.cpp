// ilogmr-controller: the ILO-GMR control daemon (see --help).
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>

#include "cli/model_flags.hpp"
#include "cli/parse_exit.hpp"
#include "controller/alloc_counter.hpp"
#include "controller/config.hpp"
#include "controller/control_loop.hpp"
#include "controller/demo_loader.hpp"
#include "controller/stop_signals.hpp"
#include "protocol/channels.hpp"
#include "protocol/udpm_port.hpp"
#include "store/demo_store.hpp"

namespace ctl = ilogmr::controller;

namespace {

constexpr const char* kName = "ilogmr-controller";

// Exit codes (also in --help).
constexpr int kExitUsage = ilogmr::cli::kExitUsage;  // 2: bad flags or configuration
constexpr int kExitStore = 3;                        // the store cannot be used
constexpr int kExitLcm = 4;                          // an LCM URL cannot be opened

double elapsed_s(const std::timespec& t0) {
  std::timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec - t0.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec - t0.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  // Every stopping signal is taken by sigtimedwait() (the loading beacon's, then the loop's below),
  // so that each ends with the final zero command; every thread started later inherits the mask.
  // Blocked before the first write: a SIGPIPE of a write to a closed stderr only fails that write.
  const sigset_t signals = ctl::stop_signals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  ctl::ControllerConfig config;
  const ctl::ParseResult parsed = ctl::parse_command_line(argc, argv, config);
  if (!parsed.run) {
    (parsed.exit_code == 0 ? std::cout : std::cerr) << parsed.message;
    return parsed.exit_code;
  }
  if (config.url != ilogmr::channels::kDefaultUrl) {
    std::cerr << kName << ": LCM URL " << config.url << " (not the default " << ilogmr::channels::kDefaultUrl << ")\n";
  }
  if (!config.output_url.empty()) std::cerr << kName << ": publishing on LCM URL " << config.output_url << "\n";
  for (const std::string* url : {&config.url, &config.output_url}) {
    const std::string w = ctl::url_leaves_host_warning(*url);
    if (!w.empty()) std::cerr << kName << ": warning: " << w << "\n";
  }
  if (config.output_url.empty() && config.url.rfind("file://", 0) == 0) {
    std::cerr << kName << ": warning: a file:// input cannot be published on; commands go nowhere without "
              << "--output-url (e.g. file://out.lcmlog?mode=w)\n";
  }
  if (!config.config_file.empty() && !config.quiet) {
    std::cerr << kName << ": configuration from " << config.config_file << "\n";
  }
  try {  // a taken port is refused now, not after a long load
    ilogmr::require_udpm_port_free(config.url);
  } catch (const std::exception& e) {
    std::cerr << kName << ": error: " << e.what() << "\n";
    return kExitLcm;
  }

  std::timespec t0{};
  clock_gettime(CLOCK_MONOTONIC, &t0);
  ctl::LoadedDemos loaded;
  if (config.no_store) {
    if (!config.quiet) std::cerr << kName << ": --no-store: starting with no demonstrations\n";
  } else {
    try {
      if (!config.quiet) std::cerr << kName << ": loading demonstrations from " << config.store_path << " ...\n";
      loaded = config.generic
                   ? ctl::load_demos(config.store_path, config.model.capacity, config.allow_empty_store, config.space)
                   : ctl::load_demos(config.store_path, config.model.capacity, config.allow_empty_store);
    } catch (const ilogmr::store::StoreError& e) {
      std::cerr << kName << ": error: cannot use the demonstration store: " << e.what() << "\n";
      return kExitStore;
    } catch (const std::exception& e) {
      std::cerr << kName << ": error: cannot load " << config.store_path << ": " << e.what() << "\n";
      return kExitStore;
    }
    if (!loaded.note.empty()) std::cerr << kName << ": note: " << loaded.note << "\n";
  }
  const std::size_t num_demos = loaded.demos.size();

  // While the model is built: status LOADING and zero commands on the bus, signals answered.
  std::unique_ptr<ctl::LoadingBeacon> beacon;
  if (ctl::LoadingBeacon::applies(config)) {
    try {
      beacon = std::make_unique<ctl::LoadingBeacon>(config, signals);
    } catch (const std::exception& e) {
      std::cerr << kName << ": error: " << e.what() << "\n";
      return kExitLcm;
    }
  }
  std::unique_ptr<ctl::Controller> controller;
  try {
    controller = std::make_unique<ctl::Controller>(config, std::move(loaded.demos));
  } catch (const std::invalid_argument& e) {
    if (beacon) beacon->stop(/*final_command=*/true);
    std::cerr << kName << ": error: invalid configuration: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    if (beacon) beacon->stop(/*final_command=*/true);
    std::cerr << kName << ": error: " << config.store_path << ": " << e.what() << "\n";
    return kExitStore;
  }
  if (beacon) beacon->stop();  // the controller opens the URL next
  if (!config.quiet) {
    std::fprintf(stderr, "%s: model holds %lld samples of %zu demonstrations (built in %.2f s)\n", kName,
                 static_cast<long long>(controller->learner().store_size()), num_demos, elapsed_s(t0));
  }

  try {
    controller->start();
  } catch (const std::exception& e) {
    std::cerr << kName << ": error: " << e.what() << "\n";
    return kExitLcm;
  }
  for (const auto& w : controller->warnings()) std::cerr << kName << ": warning: " << w << " (continuing)\n";
  if (!config.quiet) {
    for (const auto& n : controller->notes()) std::cerr << kName << ": " << n << "\n";
  }
  if (!config.quiet) {
    std::fprintf(stderr, "%s: running: mode %s, %s, N=%d M=%d, framings %s; SIGINT/SIGTERM (or HUP, QUIT) stops\n",
                 kName, ctl::mode_name(config.initial_mode),
                 config.lockstep ? "lockstep" : (std::to_string(static_cast<int>(config.rate_hz)) + " Hz").c_str(),
                 config.model.num_neighbors, config.model.num_components,
                 ilogmr::cli::arm_framings_name(config.model).c_str());
  }

  const timespec wait{0, 200 * 1000 * 1000};
  double next_progress = 10.0;
  int signal_number = 0;
  for (;;) {
    siginfo_t info{};
    const int sig = sigtimedwait(&signals, &info, &wait);
    if (ctl::stops_daemon(sig, info)) {
      signal_number = sig;
      break;
    }
    if (controller->finished()) break;
    if (!config.quiet && elapsed_s(t0) >= next_progress) {
      next_progress += 10.0;
      const ctl::RunSummary s = controller->summary();
      std::fprintf(stderr,
                   "%s: ticks %lld, commands %lld, stale ticks %lld, model %lld samples, tick_allocations %lld\n",
                   kName, static_cast<long long>(s.ticks), static_cast<long long>(s.io.commands_published),
                   static_cast<long long>(s.stale_ticks), static_cast<long long>(s.store_size),
                   static_cast<long long>(s.tick_allocations));
    }
  }
  if (signal_number != 0) {
    std::cerr << kName << ": " << ctl::signal_name(signal_number) << ": stopping\n";
  } else {
    std::cerr << kName << ": input ended: stopping\n";
  }
  controller->stop();
  const ctl::RunSummary s = controller->summary();
  std::cerr << kName << ": " << s.to_string() << "\n";
  std::cerr << kName << ": "
            << (s.shutdown_command ? "final zero command (FLAG_SHUTDOWN) published"
                                   : "teach mode: no final command (the demonstrator drives the arm)")
            << "; exit\n";
  return 0;
}
