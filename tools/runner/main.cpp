// ilogmr-experiment: the paper's experiment (section III) over the real processes.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <string>
#include <thread>

#include "cli/app.hpp"
#include "experiment.hpp"
#include "process.hpp"
#include "protocol/scene.hpp"

#ifndef ILOGMR_SOURCE_DIR
#define ILOGMR_SOURCE_DIR ""
#endif
#ifndef ILOGMR_DEFAULT_PYTHON
#define ILOGMR_DEFAULT_PYTHON ""
#endif

namespace {
std::string self_dir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? "." : p.substr(0, slash);
}

using ilogmr::runner::Config;

// Every option of the experiment, bound to cfg (no_plots: --no-plots).
void add_options(CLI::App& app, Config& cfg, bool& no_plots) {
  app.add_option("--out", cfg.out_dir, "output folder")->capture_default_str();
  app.add_option("--seed", cfg.seed, "seed of the teacher and of the scenes")->capture_default_str();
  app.add_option("--demos", cfg.demos_csv,
                 "teach from this CSV (columns demo,t,hand_x,hand_y,object_x,object_y, robot frame, m and s) "
                 "instead of the scripted teacher")
      ->check(CLI::ExistingFile);
  app.add_option(
         "--store", cfg.store_in,
         "skip teaching: reproduce from the demonstrations of this store (e.g. out/work/all.db of an earlier run)")
      ->check(CLI::ExistingFile)
      ->excludes("--demos");
  app.add_flag("--quick", cfg.quick, "few reproductions per condition (a smoke test, about a minute)");
  app.add_option("--jobs", cfg.jobs, "sim+controller pipelines run at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  app.add_option("--bin-dir", cfg.bin_dir, "folder of ilogmr-sim, -controller, -recorder, -teacher")
      ->capture_default_str();
  app.add_option("--python", cfg.python, "Python with matplotlib for the figures")->capture_default_str();
  app.add_flag("--no-plots", no_plots, "skip the PNG figures");
  app.add_option("--tasks", cfg.tasks, "scripted teacher: the tasks to teach, e.g. 1,2,3,4,5,6 (1-4: the paper's)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(1, ilogmr::scene::kNumRegions))
      ->excludes("--demos")
      ->excludes("--store");
  app.add_option("--style", cfg.style, "scripted teacher: its demonstrator, A or B (the same tasks written apart)")
      ->capture_default_str()
      ->check(CLI::IsMember({"A", "B"}))
      ->excludes("--demos")
      ->excludes("--store");
  app.add_option("--demos-per-task", cfg.demos_per_task, "scripted teacher: demonstrations per task")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--in-area-runs", cfg.in_area_runs, "reproductions per task from the start square")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--outside-runs", cfg.outside_runs, "reproductions per task from outside it")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--degradation-runs", cfg.degradation_runs, "reproductions per task and number of tasks stored")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--framing-runs", cfg.framing_runs, "task 2 reproductions with and without framings (fig. 11)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--fig12-runs", cfg.fig12_runs, "task 2 reproductions per demonstration pair (fig. 12)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--duration-factor", cfg.duration_factor,
                 "reproduction duration / the task's mean demonstration duration")
      ->capture_default_str()
      ->check(CLI::Range(0.2, 10.0));
  app.add_option("--controller-arg", cfg.controller_args,
                 "extra argument for every ilogmr-controller, repeatable (e.g. --controller-arg=--num-neighbors=100)")
      ->allow_extra_args(false);
  app.add_option("--rate-hz", cfg.rate_hz, "[Hz] sim step rate")
      ->capture_default_str()
      ->check(CLI::Range(10.0, 1000.0));
  app.add_option("--start-scale", cfg.start_scale,
                 "scale the start square and the outside ring about the centre (demonstrations and reproductions; "
                 "1: the scene of the README's results)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, ilogmr::scene::kMaxSceneScale));
  app.add_option("--object-scale", cfg.object_scale, "scale each object square about its task's centre, likewise")
      ->capture_default_str()
      ->check(CLI::Range(0.1, ilogmr::scene::kMaxSceneScale));
}

// --quick sets the run counts the user did not give explicitly.
void apply_quick(const CLI::App& app, Config& cfg) {
  const Config given = cfg;
  cfg.apply_quick();
  if (app.count("--in-area-runs")) cfg.in_area_runs = given.in_area_runs;
  if (app.count("--outside-runs")) cfg.outside_runs = given.outside_runs;
  if (app.count("--degradation-runs")) cfg.degradation_runs = given.degradation_runs;
  if (app.count("--framing-runs")) cfg.framing_runs = given.framing_runs;
  if (app.count("--fig12-runs")) cfg.fig12_runs = given.fig12_runs;
}
}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  cfg.bin_dir = self_dir();
  cfg.python = ILOGMR_DEFAULT_PYTHON;
  cfg.plot_script = std::string(ILOGMR_SOURCE_DIR) + "/tools/py/experiment_plots.py";
  const unsigned hw = std::thread::hardware_concurrency();
  cfg.jobs = hw >= 2 ? 2 : 1;
  bool no_plots = false;

  CLI::App app{
      "ilogmr-experiment: the ILO-GMR paper's experiment (section III) with the real processes. Starts "
      "ilogmr-sim and ilogmr-controller in lockstep, ilogmr-recorder and ilogmr-teacher, on a private udpm "
      "URL (ttl=0); teaches --tasks (default the paper's 4) x 5 demonstrations in shuffled order, unlabelled; "
      "then reproduces each task from in-area and outside starts, with 1..n tasks stored, with and without framings "
      "(task 2) and "
      "from two demonstrations (task 2), evaluates, and writes results.json, results.md, CSVs and PNG "
      "figures to --out."};
  add_options(app, cfg, no_plots);
  ilogmr::cli::add_version_flag(app, "ilogmr-experiment");
  ILOGMR_CLI_PARSE(app, argc, argv);
  std::sort(cfg.tasks.begin(), cfg.tasks.end());  // --tasks 2,1,2 teaches 1 and 2 (the teacher dedups too)
  cfg.tasks.erase(std::unique(cfg.tasks.begin(), cfg.tasks.end()), cfg.tasks.end());
  apply_quick(app, cfg);
  if (no_plots) cfg.python.clear();
  ilogmr::runner::install_signal_handlers();
  return ilogmr::runner::run_experiment(cfg);
}
