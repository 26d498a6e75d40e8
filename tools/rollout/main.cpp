// ilogmr-rollout: the paper's experiment (section III) in one process, without the sim or LCM.
//
// Teaches the four tasks from the scripted teacher's path generators (tools/teacher/tasks.hpp),
// sampled like the recorder does, then reproduces each task by Euler-integrating the hand with the
// model's prediction (speed limited like the controller, at the controller's 100 Hz) for the
// experiment's reproduction duration (1.25 x the task's mean demonstration duration), and scores
// the reproductions with the experiment's metrics (tools/runner/metrics.hpp). It isolates the
// algorithm from the processes: use it to compare model options quickly.
//
//   ilogmr-rollout                                          # the arm's model options
//   ilogmr-rollout --covariance-regularization 1e-3 --conditioning all
//   ilogmr-rollout --framing-weight-power 1 --framing-error-memory 0         # the paper's framing weights
//   ilogmr-rollout --only-framing 2                          # hand-object framing alone (an oracle)
//   ilogmr-rollout --verbose --trace-task 1 --trace-run 3    # per run; framings along one run
//   ilogmr-rollout --start-scale 1.5 --object-scale 2        # wider start and object squares
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "cli/app.hpp"
#include "cli/model_flags.hpp"
#include "protocol/arm_features.hpp"
#include "rollout.hpp"

namespace {

namespace metrics = ilogmr::metrics;
namespace rollout = ilogmr::rollout;
namespace scene = ilogmr::scene;
namespace teacher = ilogmr::teacher;
using ilogmr::Model;

constexpr double kRateHz = 100.0;         // [Hz] prediction and integration rate (the controller's default)
constexpr double kDurationFactor = 1.25;  // reproduction duration / mean demonstration duration (the experiment's)

struct Settings {
  ilogmr::Options model = ilogmr::arm::model_options();
  std::uint64_t seed = 1;
  int demos_per_task = 5, in_runs = 20, out_runs = 10, deg_runs = 10;
  bool no_degradation = false, diagnose = false, verbose = false;
  int trace_task = 0, trace_run = 0, only_framing = -1;
  rollout::SceneScales scales;
  std::vector<int> tasks{1, 2, 3, 4};
  std::string style = "A";
};

void add_flags(CLI::App& app, Settings& s) {
  ilogmr::cli::add_model_flags(app, s.model);
  ilogmr::cli::add_arm_framings_flag(app, s.model);
  app.add_option("--seed", s.seed, "Seed of the scenes and the demonstrations")->capture_default_str();
  app.add_option("--demos-per-task", s.demos_per_task, "Demonstrations per task")->capture_default_str();
  app.add_option("--tasks", s.tasks, "Tasks taught and reproduced, e.g. 1,2,3,4,5,6")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(1, scene::kNumRegions));
  app.add_option("--style", s.style, "The teacher's style, A or B")
      ->capture_default_str()
      ->check(CLI::IsMember({"A", "B"}));
  app.add_option("--in-runs", s.in_runs, "In-area reproductions per task")->capture_default_str();
  app.add_option("--out-runs", s.out_runs, "Reproductions per task from outside the start square")
      ->capture_default_str();
  app.add_option("--deg-runs", s.deg_runs, "Reproductions per task with only its own demonstrations")
      ->capture_default_str();
  app.add_flag("--no-degradation", s.no_degradation, "Skip the single-task runs (degradation ratio)");
  app.add_option("--start-scale", s.scales.start,
                 "Scene: the start square and the outside starts scaled about the centre by this factor (1: the "
                 "experiment's scene)")
      ->check(CLI::Range(0.1, scene::kMaxSceneScale))
      ->capture_default_str();
  app.add_option("--object-scale", s.scales.object,
                 "Scene: each object square scaled about its region's centre by this factor (1: the experiment's "
                 "scene)")
      ->check(CLI::Range(0.1, scene::kMaxSceneScale))
      ->capture_default_str();
  app.add_flag("--verbose", s.verbose,
               "Print every reproduction's evaluation (error, success, final distance, swept angle, radius ratio, "
               "mean weights)");
  app.add_flag("--diagnose", s.diagnose,
               "Print per task, at the demonstrated states: the framings' mean E_f, how many demonstrations their "
               "neighbours come from, and the share from the same task");
  app.add_option("--trace-task", s.trace_task,
                 "Print the framings (prediction, E_f, goal spread, weight) every 10 steps along one run of this "
                 "task (0: none)")
      ->capture_default_str();
  app.add_option("--trace-run", s.trace_run,
                 "Index of the run --trace-task traces: 0 .. in-runs - 1 in-area, from in-runs on the outside runs")
      ->capture_default_str();
  app.add_option("--only-framing", s.only_framing,
                 "Reproduce with this framing index alone (an oracle of the framing choice; -1: all framings)")
      ->capture_default_str();
}

struct Results {
  std::map<int, rollout::Tally> in_area, outside, alone, same_scenes;
  std::map<int, int> steps;
  double worst_us = 0.0;
  std::vector<double> cpu_us;        //!< [us] thread CPU time of every prediction
  std::vector<double> first_cpu_us;  //!< [us] of the first prediction of each reproduction (a cold start)
  double warm_max_us = 0.0;          //!< [us] largest thread CPU time of a prediction with no cold start
  double cold_mid_max_us = 0.0;      //!< [us] largest of a prediction after the first with a cold start
  int cold_mid = 0;                  //!< [-] predictions after the first of a reproduction with a cold start
};

void add_ticks(Results& res, const rollout::Run& r) {
  res.cpu_us.insert(res.cpu_us.end(), r.cpu_us.begin(), r.cpu_us.end());
  if (!r.cpu_us.empty()) res.first_cpu_us.push_back(r.cpu_us.front());
  for (std::size_t k = 0; k < r.cpu_us.size(); ++k) {
    if (r.cold[k] == 0) {
      res.warm_max_us = std::max(res.warm_max_us, r.cpu_us[k]);
    } else if (k > 0) {
      ++res.cold_mid;
      res.cold_mid_max_us = std::max(res.cold_mid_max_us, r.cpu_us[k]);
    }
  }
}

// Thread CPU time of the predictions (preemption does not count): p50, p99, max, max / p99, and
// the largest first prediction of a reproduction.
void print_tick_cpu(Results& res) {
  auto& v = res.cpu_us;
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)]; };
  const double p99 = at(0.99);
  // The process's first prediction apart: its code and data are not yet in memory and caches.
  const auto& f = res.first_cpu_us;
  const double process_first = f.empty() ? 0.0 : f.front();
  const double first = f.size() < 2 ? 0.0 : *std::max_element(f.begin() + 1, f.end());
  std::printf(
      "tick cpu [us] (thread CPU time, %zu predictions): p50 %.0f p99 %.0f max %.0f max/p99 %.2f; the process's "
      "first prediction %.0f; first tick of a later reproduction max %.0f; ticks without a cold start max %.0f; %d "
      "later ticks with a cold start, max %.0f\n",
      v.size(), at(0.5), p99, v.back(), p99 > 0.0 ? v.back() / p99 : 0.0, process_first, first, res.warm_max_us,
      res.cold_mid, res.cold_mid_max_us);
}

// In-area, outside and single-task reproductions of one task.
void run_task(int task, const Settings& s, Model& all, const std::vector<rollout::Demo>& demos,
              const metrics::TaskReference& ref, Results& res) {
  const auto region = teacher::region_from_int(task);
  teacher::Rng rng(s.seed * 1000 + static_cast<std::uint64_t>(task));
  std::vector<std::pair<scene::Vec2, scene::Vec2>> scenes;
  for (int i = 0; i < s.in_runs; ++i) {
    const scene::Vec2 start = teacher::random_start(rng, s.scales.start);
    scenes.push_back({start, teacher::random_object(region, rng, s.scales.object)});
  }
  rollout::RolloutSpec spec{res.steps.at(task), 1.0 / kRateHz, scene::kMaxHandSpeed, s.only_framing, 0};
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    rollout::RolloutSpec traced = spec;
    traced.trace_every = (static_cast<int>(i) == s.trace_run && task == s.trace_task) ? 10 : 0;
    const rollout::Run r = rollout::rollout(all, scenes[i].first, scenes[i].second, traced);
    res.worst_us = std::max(res.worst_us, r.max_us);
    add_ticks(res, r);
    const auto e = metrics::evaluate(ref, r.traj);
    if (s.verbose) rollout::print_run("in_area", task, e, r);
    res.in_area[task].add(e, r);
    if (static_cast<int>(i) < s.deg_runs) res.same_scenes[task].add(e, r);
  }
  for (int i = 0; i < s.out_runs; ++i) {
    const scene::Vec2 start = teacher::random_outside_start(rng, s.scales.start);
    rollout::RolloutSpec traced = spec;
    traced.trace_every = (s.in_runs + i == s.trace_run && task == s.trace_task) ? 10 : 0;
    const rollout::Run r = rollout::rollout(all, start, teacher::random_object(region, rng, s.scales.object), traced);
    add_ticks(res, r);
    const auto e = metrics::evaluate(ref, r.traj);
    if (s.verbose) rollout::print_run("outside", task, e, r);
    res.outside[task].add(e, r);
  }
  if (s.no_degradation) return;
  Model one(s.model);
  for (std::size_t i = 0; i < demos.size(); ++i)
    if (demos[i].task == task)
      one.insert_batch(demos[i].xs.data(), demos[i].ys.data(), demos[i].ys.size() / 2, nullptr,
                       static_cast<std::int64_t>(i));
  for (int i = 0; i < s.deg_runs && i < s.in_runs; ++i) {
    const auto& sc = scenes[static_cast<std::size_t>(i)];
    const rollout::Run r = rollout::rollout(one, sc.first, sc.second, spec);
    res.alone[task].add(metrics::evaluate(ref, r.traj), r);
  }
}

void print_table(const Settings& s, Results& res) {
  std::printf(
      "| task | in-area success | in-area error | outside success | outside error | alone error | "
      "degradation ratio | mean weights in-area (F1 start / F2 robot / F3 object) | runs buzzing (10+ reversals) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (int task : s.tasks) {
    const rollout::Tally& a = res.in_area[task];
    const rollout::Tally& b = res.outside[task];
    const double ratio = res.alone[task].runs ? res.same_scenes[task].mean_err() / res.alone[task].mean_err() : 0.0;
    std::printf("| %d %s | %.0f %% (%d) | %.3f | %.0f %% (%d) | %.3f | %.3f | %.2f | %.2f / %.2f / %.2f | %d |\n", task,
                metrics::task_name(task), a.rate(), a.runs, a.mean_err(), b.rate(), b.runs, b.mean_err(),
                res.alone[task].mean_err(), ratio, a.w[0] / a.runs, a.w[1] / a.runs, a.w[2] / a.runs,
                a.buzzing + b.buzzing);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ilogmr-rollout: in-process rollout of the tasks (default the paper's four): teach from the scripted teacher's "
      "paths, reproduce by Euler integration of the model's prediction, score with the experiment's "
      "metrics."};
  Settings s;
  add_flags(app, s);
  ilogmr::cli::add_version_flag(app, "ilogmr-rollout");
  ILOGMR_CLI_PARSE(app, argc, argv);
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed_s = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  teacher::Rng rng(s.seed);
  std::vector<rollout::Demo> demos;
  for (int d = 0; d < s.demos_per_task; ++d)
    for (int task : s.tasks)
      demos.push_back(rollout::make_demo(task, rng, s.scales, teacher::style_from_string(s.style)));
  std::map<int, metrics::TaskReference> refs;
  Results res;
  for (int task : s.tasks) {
    std::vector<metrics::Trajectory> tr;
    double dur = 0.0;
    for (const auto& d : demos)
      if (d.task == task) {
        tr.push_back(d.traj);
        dur += d.traj.t.back();
      }
    refs.emplace(task, metrics::make_reference(task, tr));
    res.steps[task] =
        std::max(10, static_cast<int>(std::lround(kDurationFactor * dur / static_cast<double>(tr.size()) * kRateHz)));
  }
  Model all(s.model);
  for (std::size_t i = 0; i < demos.size(); ++i)  // each demonstration its own id (Options::goal_consistency)
    all.insert_batch(demos[i].xs.data(), demos[i].ys.data(), demos[i].ys.size() / 2, nullptr,
                     static_cast<std::int64_t>(i));
  const ilogmr::Options& o = s.model;
  std::printf(
      "store %zu samples; N=%d M=%d reg=%g conditioning=%s framings=%s framing-error-memory=%d "
      "framing-weight-power=%g\n",
      all.size(), o.num_neighbors, o.num_components, o.covariance_regularization,
      ilogmr::cli::conditioning_name(o.conditioning).c_str(), ilogmr::cli::arm_framings_name(o).c_str(),
      o.framing_error_memory, o.framing_weight_power);
  if (s.diagnose) rollout::print_diagnosis(all, demos, o.num_neighbors);

  for (int task : s.tasks) {
    run_task(task, s, all, demos, refs.at(task), res);
    std::fprintf(stderr, "task %d done (%.0f s)\n", task, elapsed_s());
  }
  print_table(s, res);
  std::printf("steps per task:");
  for (int task : s.tasks) std::printf(" %d", res.steps[task]);
  std::printf("; worst predict %.0f us; wall %.0f s\n", res.worst_us, elapsed_s());
  print_tick_cpu(res);
  return 0;
}
