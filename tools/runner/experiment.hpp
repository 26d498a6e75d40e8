// The paper's experiment (section III) over the real processes: teach, reproduce under each
// condition, evaluate, write results and figures. See tools/runner/README.md for the protocol
// and the metrics.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "metrics.hpp"

namespace ilogmr::runner {

struct Config {
  std::string out_dir = "out";         //!< outputs
  std::uint64_t seed = 1;              //!< teacher and scene seed
  std::string demos_csv;               //!< teach from this CSV instead of the scripted teacher
  std::string store_in;                //!< reproduce from this store's demonstrations (no teaching)
  bool quick = false;                  //!< few runs per condition (a smoke test)
  int jobs = 2;                        //!< [-] pipelines (sim + controller) run concurrently
  std::string bin_dir;                 //!< folder of the four programs
  std::string python;                  //!< interpreter for the plots ("" : no plots)
  std::string plot_script;             //!< tools/py/experiment_plots.py
  std::vector<int> tasks{1, 2, 3, 4};  //!< scripted teacher: the tasks taught (1..6)
  std::string style = "A";             //!< scripted teacher: its demonstrator style (A or B)
  int demos_per_task = 5;              //!< [-] scripted teacher
  int in_area_runs = 20;               //!< [-] per task
  int outside_runs = 10;               //!< [-] per task
  int degradation_runs = 10;           //!< [-] per task and number of tasks stored
  int framing_runs = 10;               //!< [-] fig. 11, per variant
  int fig12_runs = 10;                 //!< [-] fig. 12, per pair
  double duration_factor = 1.25;       //!< [-] reproduction duration / the task's mean demonstration duration
  double rate_hz = 100.0;              //!< [Hz] sim step rate
  //! [-] the start square's and the outside ring's half-sizes x this (scene.hpp; 1: the scene of
  //! the README's results), for the teacher's demonstrations and the reproductions' starts.
  double start_scale = 1.0;
  double object_scale = 1.0;                 //!< [-] the object squares' half-sizes x this, likewise
  std::vector<std::string> controller_args;  //!< extra arguments for every ilogmr-controller
  metrics::Criteria criteria;                //!< success thresholds
  //! Applies --quick (fewer runs); call once after parsing.
  void apply_quick();
};

//! Runs everything; returns the process exit code (0: finished, whatever the targets say;
//! 1: the experiment could not run). Errors are printed on stderr.
int run_experiment(const Config& config);

}  // namespace ilogmr::runner
