// The experiment's results, computed from what it recorded and apart from their rendering
// (report.hpp): aggregates per condition and task, the degradation levels, fig. 11 and fig. 12,
// the timing, and the paper's claims checked against Targets.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "episode.hpp"
#include "experiment.hpp"
#include "metrics.hpp"

namespace ilogmr::runner {

//! The paper's claims (section III) as numbers: the one place that states them.
struct Targets {
  double in_area_success = 0.95;    //!< [-] min success rate per task from starts in the start square
  double outside_success = 0.80;    //!< [-] min success rate per task from starts outside it
  double degradation_ratio = 1.10;  //!< [-] max mean error with every task stored / with the task's own only
};

//! A demonstration as the evaluation sees it.
struct Demo {
  std::int64_t id = 0;    //!< store id
  int task = 0;           //!< task of the object (evaluation only)
  int index_in_task = 0;  //!< [-] 1-based, in store order
  metrics::Trajectory traj;
};

//! One planned reproduction.
struct RunSpec {
  int run = 0;            //!< global id, index into ExperimentRecord::runs
  std::string condition;  //!< in_area, outside, degradation, framings, no_framings, fig12_alike, fig12_distinct
  int task = 0;           //!< task (evaluation only)
  int level = 0;          //!< [-] tasks stored (in_area, degradation); 0 otherwise
  std::string job;        //!< pipeline that ran it
  Scene scene;
  int steps = 0;  //!< [-] reproduction length
};

struct RunResult {
  RunSpec spec;
  EpisodeData data;
  metrics::Evaluation eval;
  bool done = false;  //!< the episode ran (and was evaluated)
};

//! Fig. 12: the pair of task 2's demonstrations a condition was taught with.
struct DemoPair {
  std::string key;                          //!< "alike" or "distinct"
  std::array<int, 2> demos{};               //!< [-] Demo::index_in_task of the two
  std::array<std::int64_t, 2> store_ids{};  //!< Demo::id of the two
  std::array<double, 3> distance{};         //!< [-] normalised DTW between them, per metrics::Frame
};

//! Everything the experiment recorded: the input of analyse() and of the report.
struct ExperimentRecord {
  Config config;
  std::string demos_source;  //!< where the demonstrations came from (for the report)
  std::vector<Demo> demos;
  std::vector<int> tasks;                      //!< tasks present in the demonstrations, ascending
  std::map<int, metrics::TaskReference> refs;  //!< per task
  std::map<int, double> demo_duration;         //!< [s] mean per task
  std::map<int, int> steps;                    //!< [-] reproduction steps per task
  std::vector<RunResult> runs;
  std::map<std::pair<int, int>, std::vector<int>> degradation_sets;  //!< (task, level) -> tasks stored
  std::array<double, 2> fig11_start{};                    //!< [m] the fixed start of the framings / no_framings runs
  std::vector<DemoPair> fig12_pairs;                      //!< alike, distinct (empty: fig. 12 not run)
  double wall_s = 0.0, teach_s = 0.0, reproduce_s = 0.0;  //!< [s]

  //! The runs that are done with this condition, task (0: any) and level (-1: any), in run order.
  std::vector<const RunResult*> select(const std::string& condition, int task, int level = -1) const;
};

//! Aggregate of a set of runs.
struct Aggregate {
  int runs = 0;
  double success_rate = 0.0;  //!< [-]
  metrics::Summary error;     //!< [-] metrics::Evaluation::error
  //! [-] runs that buzz (metrics::kBuzzingReversals or more metrics::Evaluation::reversals)
  int buzzing = 0;
  std::array<double, 4> mean_weight{};  //!< [-] framing weights averaged over every status received
  int num_framings = 0;
  //! The framing of the largest mean weight (a metrics::Frame); -1 without framings.
  int winning_framing() const;
};
Aggregate aggregate(const std::vector<const RunResult*>& runs);

//! The demonstrations of one task.
struct TaskDemos {
  int count = 0;
  //! [-] each demonstration's error against the task's other ones (the demonstrator's own spread).
  metrics::Summary leave_one_out_error;
};

struct DegradationLevel {
  int level = 0;             //!< [-] tasks stored
  std::string tasks_stored;  //!< "2,3"
  Aggregate runs;            //!< the last level: the in-area runs on the same scenes
};

struct Degradation {
  std::vector<DegradationLevel> levels;  //!< 1 .. the number of tasks (empty levels: no runs)
  std::optional<double> ratio;           //!< [-] mean error, every task stored / the task's own only
};

struct FramingsVsNone {
  Aggregate framings, no_framings;
  double error_ratio = 0.0;  //!< [-] framings / no_framings mean error (0 if the latter is 0)
};

struct Fig12 {
  const DemoPair* pair = nullptr;
  Aggregate reproduction;  //!< runs 0: not reproduced
};

//! The controller's own tick figures (from its status) and the bus round trip.
struct Timing {
  std::size_t tick_samples = 0;
  double tick_p50_us = 0.0, tick_p99_us = 0.0, tick_p99_worst_window_us = 0.0, tick_max_us = 0.0;
  double tick_cpu_episode_max_us = 0.0;  //!< [us] longest prediction of any episode, thread CPU time
  std::size_t bus_samples = 0;
  double bus_p50_us = 0.0, bus_p99_us = 0.0, bus_max_us = 0.0;
  std::int64_t reproduction_steps = 0, commands = 0, commands_valid = 0, commands_clamped = 0;
};

//! One of the paper's claims checked.
struct TargetCheck {
  std::string key;            //!< in_area_success_task1, ..., framings_beat_none_task2
  std::string target;         //!< what is asked (">= 0.95")
  std::vector<double> value;  //!< what was measured (one value, or several compared)
  bool met = false;
};

struct Results {
  std::map<int, TaskDemos> demos;                  //!< per task
  std::map<int, Aggregate> in_area, outside;       //!< per task (runs 0: none)
  std::map<int, Degradation> degradation;          //!< per task
  std::optional<FramingsVsNone> framings_vs_none;  //!< fig. 11
  std::vector<Fig12> fig12;                        //!< one per ExperimentRecord::fig12_pairs
  Timing timing;
  std::vector<TargetCheck> targets;  //!< in-area, outside, degradation per task, then fig. 11
};

Results analyse(const ExperimentRecord& record, const Targets& targets = {});

}  // namespace ilogmr::runner
