// The pieces of ilogmr-rollout: demonstrations from the scripted teacher's paths, an Euler
// reproduction with the model's prediction, tallies of the experiment's metrics.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "ilogmr/model.hpp"
#include "metrics.hpp"
#include "protocol/scene.hpp"
#include "teacher/tasks.hpp"

namespace ilogmr::rollout {

//! Scene squares scaled about their centres; 1 is the experiment's scene (protocol/scene.hpp).
//! The outside starts scale with the start square.
struct SceneScales {
  double start = 1.0;   //!< [-] start square
  double object = 1.0;  //!< [-] each object square, about its region's centre
};

//! One demonstration: its trajectory (for the metrics' reference) and its samples, taken like the
//! recorder takes them (x = arm::make_state at each sample, y = the forward finite difference of
//! the hand at the path's rate).
struct Demo {
  int task = 0;
  metrics::Trajectory traj;
  std::vector<double> xs, ys;  //!< samples (8-D state, 2-D velocity), row-major
};

//! A demonstration of task 1..6 in a scene drawn like the teacher draws it (scenes whose path
//! leaves the workspace are drawn again).
Demo make_demo(int task, teacher::Rng& rng, const SceneScales& scales, teacher::Style style = teacher::Style::kA);

//! How a reproduction runs.
struct RolloutSpec {
  int steps = 0;                            //!< [-] predictions (and Euler steps)
  double dt = 0.01;                         //!< [s] step
  double max_speed = scene::kMaxHandSpeed;  //!< [m/s] speed limit, as the controller's
  int only_framing = -1;                    //!< >= 0: predict with this framing alone (an oracle)
  int trace_every = 0;                      //!< > 0: print the framings every this many steps
};

//! A reproduction: the hand's trajectory and the mean framing weights along it.
struct Run {
  metrics::Trajectory traj;
  std::array<double, kMaxFramings> mean_weight{};
  double max_us = 0.0;         //!< [us] longest prediction
  std::vector<double> cpu_us;  //!< [us] thread CPU time of each prediction, in step order
  std::vector<int> cold;       //!< framings of each prediction whose EM started from k-means++
};

//! Reproduces from `start` with `object` by Euler integration of the model's prediction (speed
//! limited, the hand kept in the workspace); resets the model's warm start first.
Run rollout(Model& m, const scene::Vec2& start, const scene::Vec2& object, const RolloutSpec& spec);

//! Sums of evaluations of one task and condition.
struct Tally {
  int runs = 0, ok = 0;
  int buzzing = 0;  //!< [-] runs that buzz (metrics::kBuzzingReversals)
  double err = 0.0;
  std::array<double, kMaxFramings> w{};
  void add(const metrics::Evaluation& e, const Run& r);
  double rate() const { return runs ? 100.0 * ok / runs : 0.0; }  //!< [%] success
  double mean_err() const { return runs ? err / runs : 0.0; }     //!< [-] mean error
};

//! One line per reproduction (--verbose).
void print_run(const char* condition, int task, const metrics::Evaluation& e, const Run& r);

//! Per task, at every 10th demonstrated state: each framing's mean E_f, how many demonstrations its
//! neighbours come from and the share from the same task (--diagnose). `m` holds `demos` in order.
void print_diagnosis(Model& m, const std::vector<Demo>& demos, int num_neighbors);

}  // namespace ilogmr::rollout
