// 02_rollout: the paper's experiment (section III) in one process, without the sim or LCM.
//
// Teaches the four tasks from the scripted teacher's path generators (tools/teacher/tasks.hpp),
// sampled like the recorder does (x = arm::make_state at each sample, y = forward finite
// difference of the hand at the path's rate), then reproduces each task by Euler-integrating the
// hand with the model's prediction (speed limited like the controller) for the experiment's
// reproduction duration (1.25 x the task's mean demonstration duration), and scores the
// reproductions with the experiment's metrics (tools/runner/metrics.hpp). It isolates the
// algorithm from the processes: use it to compare Options quickly.
//
//   ilogmr-example-rollout                                 # defaults of ilogmr::Options
//   ilogmr-example-rollout --covariance-regularization 1e-4 --conditioning all
//   ilogmr-example-rollout --weight-power 1 --error-memory 0 --onset 0   # the paper's weights, demos from rest
//   ilogmr-example-rollout --only-framing 2                 # hand-object framing alone (an oracle)
//   ilogmr-example-rollout --density absolute --density-power 2   # w_f also times p(x_q | lambda_f)^2
//   ilogmr-example-rollout --verbose --trace-task 1 --trace-run 3   # per run; framings along one run
//   ilogmr-example-rollout --start-scale 1.5 --object-scale 2       # wider start and object squares
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "ilogmr/model.hpp"
#include "metrics.hpp"
#include "protocol/arm_features.hpp"
#include "protocol/scene.hpp"
#include "teacher/tasks.hpp"

namespace {

using ilogmr::Model;
using ilogmr::Options;
using ilogmr::Prediction;
using ilogmr::Status;
namespace metrics = ilogmr::metrics;
namespace teacher = ilogmr::teacher;
namespace scene = ilogmr::scene;

struct Demo {
  int task = 0;
  metrics::Trajectory traj;
  std::vector<double> xs, ys;  // samples (8-D state, 2-D velocity)
};

teacher::TaskOptions g_task_options;
// Scene squares scaled about their centres (--start-scale, --object-scale); 1 is the experiment's
// scene (scene.hpp). The outside starts scale with the start square.
double g_start_scale = 1.0;
double g_object_scale = 1.0;

Demo make_demo(int task, teacher::Rng& rng) {
  const auto corner = teacher::corner_from_int(task);
  Demo d;
  d.task = task;
  for (;;) {  // the teacher redraws scenes whose path leaves the workspace
    const scene::Vec2 start = teacher::random_start(rng, g_start_scale);
    const scene::Vec2 object = teacher::random_object(corner, rng, g_object_scale);
    const teacher::RefPath p = teacher::make_task(corner, start, object, rng, g_task_options);
    if (!teacher::inside_workspace(p, 0.02)) continue;
    d.traj.start = {start[0], start[1]};
    d.traj.object = {object[0], object[1]};
    for (std::size_t k = 0; k < p.pos.size(); ++k) {
      d.traj.t.push_back(p.dt * static_cast<double>(k));
      d.traj.hand.push_back({p.pos[k][0], p.pos[k][1]});
      if (k + 1 == p.pos.size()) break;
      const auto x = ilogmr::arm::make_state(p.pos[k].data(), start.data(), object.data());
      d.xs.insert(d.xs.end(), x.begin(), x.end());
      d.ys.push_back((p.pos[k + 1][0] - p.pos[k][0]) / p.dt);
      d.ys.push_back((p.pos[k + 1][1] - p.pos[k][1]) / p.dt);
    }
    return d;
  }
}

struct Run {
  metrics::Trajectory traj;
  std::array<double, ilogmr::kMaxFramings> mean_weight{};
  double max_us = 0.0;
};

int g_trace_every = 0;  // print the framings every this many steps (0: never)
int g_only_framing = -1;  // >= 0: reproduce with this framing alone (an oracle of the framing choice)

Run rollout(Model& m, const scene::Vec2& start, const scene::Vec2& object, int steps, double dt, double max_speed) {
  Run r;
  r.traj.start = {start[0], start[1]};
  r.traj.object = {object[0], object[1]};
  m.reset_warm_start();
  double hand[2] = {start[0], start[1]};
  Prediction p;
  for (int k = 0; k < steps; ++k) {
    r.traj.t.push_back(dt * k);
    r.traj.hand.push_back({hand[0], hand[1]});
    const auto x = ilogmr::arm::make_state(hand, start.data(), object.data());
    double v[2] = {0.0, 0.0};
    const Status st = g_only_framing >= 0 ? m.predict_single_framing(x.data(), g_only_framing, p) : m.predict(x.data(), p);
    if (st == Status::kOk) {
      v[0] = p.mean[0];
      v[1] = p.mean[1];
      for (int f = 0; f < p.num_framings; ++f)
        r.mean_weight[static_cast<std::size_t>(f)] += p.framings[static_cast<std::size_t>(f)].weight / steps;
      if (g_trace_every > 0 && k % g_trace_every == 0) {
        std::printf("  step %3d hand-obj %+.3f,%+.3f v %+.3f,%+.3f |", k, hand[0] - object[0], hand[1] - object[1], v[0], v[1]);
        for (int f = 0; f < p.num_framings; ++f) {
          const auto& fr = p.framings[static_cast<std::size_t>(f)];
          std::printf(" F%d %+.3f,%+.3f E %.3f ld %+.1f w %.2f |", f + 1, fr.prediction[0], fr.prediction[1], fr.error,
                      fr.log_density, fr.weight);
        }
        std::printf("\n");
      }
    }
    r.max_us = std::max(r.max_us, p.compute_us);
    const double s = std::hypot(v[0], v[1]);
    if (s > max_speed) {
      v[0] *= max_speed / s;
      v[1] *= max_speed / s;
    }
    hand[0] = std::clamp(hand[0] + dt * v[0], scene::kWorkspaceMin[0], scene::kWorkspaceMax[0]);
    hand[1] = std::clamp(hand[1] + dt * v[1], scene::kWorkspaceMin[1], scene::kWorkspaceMax[1]);
  }
  return r;
}

struct Tally {
  int runs = 0, ok = 0;
  double err = 0.0;
  std::array<double, ilogmr::kMaxFramings> w{};
  void add(const metrics::Evaluation& e, const Run& r) {
    ++runs;
    ok += e.success;
    err += e.error;
    for (std::size_t f = 0; f < w.size(); ++f) w[f] += r.mean_weight[f];
  }
  double rate() const { return runs ? 100.0 * ok / runs : 0.0; }
  double mean_err() const { return runs ? err / runs : 0.0; }
};

void print_run(const char* condition, int task, const metrics::Evaluation& e, const Run& r) {
  std::printf("%s task %d: %s error %.3f final %.3f m swept %.0f deg radius %.2f weights %.2f/%.2f/%.2f start %.3f,%.3f\n",
              condition, task, e.success ? "ok  " : "FAIL", e.error, e.final_distance, e.swept_deg, e.radius_ratio,
              r.mean_weight[0], r.mean_weight[1], r.mean_weight[2], r.traj.start[0], r.traj.start[1]);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"In-process rollout of the paper's four tasks: teach from the scripted teacher's paths, reproduce "
               "by Euler integration of the model's prediction, score with the experiment's metrics."};
  Options o;
  o.framings = ilogmr::arm::paper_framings();
  std::uint64_t seed = 1;
  int demos_per_task = 5, in_runs = 20, out_runs = 10, deg_runs = 10;
  double duration_factor = 1.25, rate_hz = 100.0, max_speed = scene::kMaxHandSpeed;
  std::string conditioning = o.conditioning == ilogmr::Conditioning::kFramingDims ? "framing"
                             : o.conditioning == ilogmr::Conditioning::kAllDims   ? "all"
                                                                                  : "own";
  std::string framings = "paper";
  bool no_degradation = false, diagnose = false, verbose = false;
  app.add_flag("--verbose", verbose, "Print every reproduction's evaluation (error, success, final distance, swept angle, "
               "radius ratio, mean weights)");
  app.add_flag("--diagnose", diagnose, "Print per task, at the demonstrated states: the framings' mean E_f, how many "
               "demonstrations their neighbours come from, and the share from the same task");
  app.add_option("--seed", seed, "Seed of the scenes and the demonstrations")->capture_default_str();
  app.add_option("--demos-per-task", demos_per_task, "Demonstrations per task")->capture_default_str();
  app.add_option("--in-runs", in_runs, "In-area reproductions per task")->capture_default_str();
  app.add_option("--out-runs", out_runs, "Reproductions per task from outside the start square")->capture_default_str();
  app.add_option("--deg-runs", deg_runs, "Reproductions per task with only its own demonstrations")->capture_default_str();
  app.add_flag("--no-degradation", no_degradation, "Skip the single-task runs (degradation ratio)");
  app.add_option("--duration-factor", duration_factor, "Reproduction duration / mean demonstration duration")
      ->capture_default_str();
  app.add_option("--rate", rate_hz, "Integration and prediction rate [Hz]")->capture_default_str();
  app.add_option("--max-speed", max_speed, "Hand speed limit [m/s]")->capture_default_str();
  app.add_option("--covariance-regularization", o.covariance_regularization,
                 "Added to covariance diagonals [standardized units]")->capture_default_str();
  app.add_option("--conditioning", conditioning,
                 "framing: each GMR conditions on its framing's dims; all: on all dims; own: on its framing's dims "
                 "not shared by every framing")
      ->check(CLI::IsMember({"framing", "all", "own"}))->capture_default_str();
  app.add_option("--framings", framings, "paper: F1, F2, F3; all: one 8-D framing")
      ->check(CLI::IsMember({"paper", "all"}))->capture_default_str();
  app.add_option("--weight-power", o.framing_weight_power, "w_f = (1 / (floor + E_f))^power (paper: 1)")
      ->capture_default_str();
  app.add_option("--error-memory", o.framing_error_memory, "Weights from the running mean of E_f over this many "
                 "predictions (Options::framing_error_memory; 0: this prediction's)")->capture_default_str();
  app.add_option("--neighbors", o.num_neighbors, "N, local points per framing")->capture_default_str();
  app.add_option("--components", o.num_components, "M, Gaussians per local mixture")->capture_default_str();
  app.add_option("--em-iterations", o.em_max_iterations, "EM iteration cap from k-means++")->capture_default_str();
  app.add_option("--em-iterations-warm", o.em_max_iterations_warm, "EM iteration cap from a warm start")
      ->capture_default_str();
  int trace_task = 0, trace_run = 0;
  app.add_option("--trace-run", trace_run, "Index of the in-area run --trace-task traces")->capture_default_str();
  app.add_option("--trace-task", trace_task, "Print the framings (prediction, E_f, weight) every 10 steps along an "
                 "in-area run of this task (0: none)")->capture_default_str();
  app.add_option("--only-framing", g_only_framing, "Reproduce with this framing index alone (0..2; an oracle of "
                 "the framing choice)")->capture_default_str();
  app.add_option("--onset", g_task_options.onset, "Teacher: share of the speed profile present from the first sample")
      ->capture_default_str();
  app.add_option("--start-scale", g_start_scale, "Scene: the start square and the outside starts scaled about the "
                 "centre by this factor (1: the experiment's scene)")->check(CLI::Range(0.1, scene::kMaxSceneScale))->capture_default_str();
  app.add_option("--object-scale", g_object_scale, "Scene: each object square scaled about its corner's centre by "
                 "this factor (1: the experiment's scene)")->check(CLI::Range(0.1, scene::kMaxSceneScale))->capture_default_str();
  std::string density = "off";
  app.add_option("--density", density, "Density factor of the framing weights (Options::density_weighting): off, "
                 "absolute (p(x_q | lambda_f)^power) or relative (min(1, p(x_q) / p_typ)^power)")
      ->check(CLI::IsMember({"off", "absolute", "relative"}))->capture_default_str();
  app.add_option("--density-power", o.density_weight_power, "Exponent of the density factor")->capture_default_str();
  app.add_option("--density-log-cap", o.density_log_cap, "Cap of log p(x_q | lambda_f) (Options::density_log_cap)")
      ->capture_default_str();
  bool no_warm = false;
  app.add_flag("--no-warm-start", no_warm, "Start EM from k-means++ on every prediction");
  CLI11_PARSE(app, argc, argv);
  o.warm_start = !no_warm;
  o.conditioning = conditioning == "framing" ? ilogmr::Conditioning::kFramingDims
                  : conditioning == "all"   ? ilogmr::Conditioning::kAllDims
                                            : ilogmr::Conditioning::kFramingOwnDims;
  o.density_weighting = density == "absolute"   ? ilogmr::DensityWeighting::kAbsolute
                        : density == "relative" ? ilogmr::DensityWeighting::kRelative
                                                : ilogmr::DensityWeighting::kOff;
  if (framings == "all") o.framings = ilogmr::arm::all_dims_framing();
  const auto t0 = std::chrono::steady_clock::now();

  teacher::Rng rng(seed);
  std::vector<Demo> demos;
  for (int d = 0; d < demos_per_task; ++d)
    for (int task = 1; task <= 4; ++task) demos.push_back(make_demo(task, rng));
  std::map<int, metrics::TaskReference> refs;
  std::map<int, int> steps;
  for (int task = 1; task <= 4; ++task) {
    std::vector<metrics::Trajectory> tr;
    double dur = 0.0;
    for (const auto& d : demos)
      if (d.task == task) {
        tr.push_back(d.traj);
        dur += d.traj.t.back();
      }
    refs.emplace(task, metrics::make_reference(task, tr));
    steps[task] = std::max(10, static_cast<int>(std::lround(duration_factor * dur / static_cast<double>(tr.size()) * rate_hz)));
  }
  auto teach = [&](Model& m, int only_task) {
    for (const auto& d : demos)
      if (only_task == 0 || d.task == only_task) m.insert_batch(d.xs.data(), d.ys.data(), d.ys.size() / 2);
  };
  const double dt = 1.0 / rate_hz;
  Model all(o);
  teach(all, 0);
  std::printf("store %zu samples; N=%d M=%d reg=%g conditioning=%s framings=%s density=%s^%g error-memory=%d\n",
              all.size(), o.num_neighbors, o.num_components, o.covariance_regularization, conditioning.c_str(),
              framings.c_str(), density.c_str(), o.density_weight_power, o.framing_error_memory);

  if (diagnose) {  // E_f per framing at the demonstrated states (every 10th), per task
    Prediction p;
    std::vector<int> demo_of;  // stored row -> demonstration
    for (std::size_t i = 0; i < demos.size(); ++i)
      demo_of.insert(demo_of.end(), demos[i].ys.size() / 2, static_cast<int>(i));
    std::vector<std::size_t> nb(static_cast<std::size_t>(o.num_neighbors));
    for (int task = 1; task <= 4; ++task) {
      std::array<double, 3> e{}, ndemo{}, nsame{};
      int cnt = 0;
      for (const auto& d : demos) {
        if (d.task != task) continue;
        for (std::size_t k = 0; k + 1 < d.ys.size() / 2; k += 10) {
          if (all.predict(d.xs.data() + 8 * k, p) != Status::kOk) continue;
          for (int f = 0; f < 3; ++f) {
            const auto fu = static_cast<std::size_t>(f);
            e[fu] += p.framings[fu].error;
            const int n = all.neighbors(d.xs.data() + 8 * k, f, nb.data(), nullptr, o.num_neighbors, nullptr);
            std::vector<int> seen;
            int same = 0;
            for (int j = 0; j < n; ++j) {
              const int dm = demo_of[nb[static_cast<std::size_t>(j)]];
              if (std::find(seen.begin(), seen.end(), dm) == seen.end()) seen.push_back(dm);
              same += demos[static_cast<std::size_t>(dm)].task == task;
            }
            ndemo[fu] += static_cast<double>(seen.size());
            nsame[fu] += n > 0 ? static_cast<double>(same) / n : 0.0;
          }
          ++cnt;
        }
      }
      std::printf("task %d: mean E_f at demonstrated states [rad] %.3f / %.3f / %.3f; demonstrations among the "
                  "neighbours %.1f / %.1f / %.1f; share of the same task %.2f / %.2f / %.2f\n",
                  task, e[0] / cnt, e[1] / cnt, e[2] / cnt, ndemo[0] / cnt, ndemo[1] / cnt, ndemo[2] / cnt,
                  nsame[0] / cnt, nsame[1] / cnt, nsame[2] / cnt);
    }
  }
  std::map<int, Tally> in_area, outside, alone, same_scenes;
  double worst_us = 0.0;
  for (int task = 1; task <= 4; ++task) {
    const auto corner = teacher::corner_from_int(task);
    teacher::Rng srng(seed * 1000 + static_cast<std::uint64_t>(task));
    std::vector<std::pair<scene::Vec2, scene::Vec2>> scenes;
    for (int i = 0; i < in_runs; ++i) {
      const scene::Vec2 s = teacher::random_start(srng, g_start_scale);
      scenes.push_back({s, teacher::random_object(corner, srng, g_object_scale)});
    }
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      g_trace_every = (static_cast<int>(i) == trace_run && task == trace_task) ? 10 : 0;
      const Run r = rollout(all, scenes[i].first, scenes[i].second, steps[task], dt, max_speed);
      g_trace_every = 0;
      worst_us = std::max(worst_us, r.max_us);
      const auto e = metrics::evaluate(refs.at(task), r.traj);
      if (verbose) print_run("in_area", task, e, r);
      in_area[task].add(e, r);
      if (static_cast<int>(i) < deg_runs) same_scenes[task].add(e, r);
    }
    for (int i = 0; i < out_runs; ++i) {
      const scene::Vec2 s = teacher::random_outside_start(srng, g_start_scale);
      const Run r = rollout(all, s, teacher::random_object(corner, srng, g_object_scale), steps[task], dt, max_speed);
      const auto e = metrics::evaluate(refs.at(task), r.traj);
      if (verbose) print_run("outside", task, e, r);
      outside[task].add(e, r);
    }
    if (!no_degradation) {
      Model one(o);
      teach(one, task);
      for (int i = 0; i < deg_runs && i < in_runs; ++i) {
        const Run r = rollout(one, scenes[static_cast<std::size_t>(i)].first, scenes[static_cast<std::size_t>(i)].second,
                              steps[task], dt, max_speed);
        alone[task].add(metrics::evaluate(refs.at(task), r.traj), r);
      }
    }
    std::fprintf(stderr, "task %d done (%.0f s)\n", task,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("| task | in-area success | in-area error | outside success | outside error | alone error | "
              "degradation ratio | mean weights in-area (F1 start / F2 robot / F3 object) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int task = 1; task <= 4; ++task) {
    const Tally& a = in_area[task];
    const Tally& b = outside[task];
    const double ratio = alone[task].runs ? same_scenes[task].mean_err() / alone[task].mean_err() : 0.0;
    std::printf("| %d %s | %.0f %% (%d) | %.3f | %.0f %% (%d) | %.3f | %.3f | %.2f | %.2f / %.2f / %.2f |\n", task,
                metrics::task_name(task), a.rate(), a.runs, a.mean_err(), b.rate(), b.runs, b.mean_err(),
                alone[task].mean_err(), ratio, a.w[0] / a.runs, a.w[1] / a.runs, a.w[2] / a.runs);
  }
  std::printf("steps per task: %d %d %d %d; worst predict %.0f us; wall %.0f s\n", steps[1], steps[2], steps[3],
              steps[4], worst_us, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}
