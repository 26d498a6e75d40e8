// What one reproduction episode is given (its scene) and what it produced (the hand's path, the
// framing weights, the timing seen on the bus): the data passed from the pipelines to the analysis.
#pragma once

#include <array>
#include <vector>

#include "metrics.hpp"

namespace ilogmr::runner {

//! A reproduction's scene [m, robot frame].
struct Scene {
  std::array<double, 2> start{};
  std::array<double, 2> object{};
};

//! What one reproduction episode produced.
struct EpisodeData {
  metrics::Trajectory traj;                     //!< hand path from the reset on, robot frame
  std::vector<int> weight_step;                 //!< [-] step at which each status was received
  std::vector<std::array<double, 4>> weights;   //!< [-] normalised framing weights per status
  int num_framings = 0;                         //!< [-] framings the controller reported
  std::vector<double> tick_us;                  //!< [us] controller's last-tick compute per status
  std::vector<double> tick_p99_us;              //!< [us] controller's windowed p99 per status
  std::vector<double> tick_max_us;              //!< [us] controller's windowed max per status
  std::vector<double> tick_cpu_episode_max_us;  //!< [us] controller's longest prediction of the episode so far (CPU)
  //! [us] the episode's longest prediction in the controller's thread CPU time (0: no status came).
  double tick_cpu_max_us() const {
    double m = 0.0;
    for (double c : tick_cpu_episode_max_us) m = c > m ? c : m;
    return m;
  }
  std::vector<double> latency_us;  //!< [us] state -> command on the bus, per step
  int commands = 0;                //!< [-] commands answering this episode's states
  int commands_valid = 0;          //!< [-] of which FLAG_VALID
  int commands_clamped = 0;        //!< [-] of which FLAG_CLAMPED
  double wall_s = 0.0;             //!< [s] wall time of the episode
};

}  // namespace ilogmr::runner
