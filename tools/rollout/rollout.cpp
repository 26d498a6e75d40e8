#include "rollout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "protocol/arm_features.hpp"

namespace ilogmr::rollout {

Demo make_demo(int task, teacher::Rng& rng, const SceneScales& scales, teacher::Style style) {
  teacher::TaskOptions options;
  options.style = style;
  const auto region = teacher::region_from_int(task);
  Demo d;
  d.task = task;
  for (;;) {  // the teacher redraws scenes whose path leaves the workspace
    const scene::Vec2 start = teacher::random_start(rng, scales.start);
    const scene::Vec2 object = teacher::random_object(region, rng, scales.object);
    const teacher::RefPath p = teacher::make_task(region, start, object, rng, options);
    if (!teacher::inside_workspace(p, 0.02)) continue;
    d.traj.start = {start[0], start[1]};
    d.traj.object = {object[0], object[1]};
    for (std::size_t k = 0; k < p.pos.size(); ++k) {
      d.traj.t.push_back(p.dt * static_cast<double>(k));
      d.traj.hand.push_back({p.pos[k][0], p.pos[k][1]});
      if (k + 1 == p.pos.size()) break;
      const auto x = arm::make_state(p.pos[k].data(), start.data(), object.data());
      d.xs.insert(d.xs.end(), x.begin(), x.end());
      d.ys.push_back((p.pos[k + 1][0] - p.pos[k][0]) / p.dt);
      d.ys.push_back((p.pos[k + 1][1] - p.pos[k][1]) / p.dt);
    }
    return d;
  }
}

namespace {

void print_trace(int k, const double hand[2], const scene::Vec2& object, const double v[2], const Prediction& p) {
  std::printf("  step %3d hand-obj %+.3f,%+.3f v %+.3f,%+.3f |", k, hand[0] - object[0], hand[1] - object[1], v[0],
              v[1]);
  for (int f = 0; f < p.num_framings; ++f) {
    const auto& fr = p.framings[static_cast<std::size_t>(f)];
    std::printf(" F%d %+.3f,%+.3f E %.3f s %.3f w %.2f |", f + 1, fr.prediction[0], fr.prediction[1], fr.error,
                fr.goal_spread, fr.weight);
  }
  std::printf("\n");
}

}  // namespace

namespace {

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace

Run rollout(Model& m, const scene::Vec2& start, const scene::Vec2& object, const RolloutSpec& spec) {
  Run r;
  r.cpu_us.reserve(static_cast<std::size_t>(std::max(spec.steps, 0)));
  r.cold.reserve(static_cast<std::size_t>(std::max(spec.steps, 0)));
  r.traj.start = {start[0], start[1]};
  r.traj.object = {object[0], object[1]};
  m.reset_warm_start();
  double hand[2] = {start[0], start[1]};
  Prediction p;
  for (int k = 0; k < spec.steps; ++k) {
    r.traj.t.push_back(spec.dt * k);
    r.traj.hand.push_back({hand[0], hand[1]});
    const auto x = arm::make_state(hand, start.data(), object.data());
    double v[2] = {0.0, 0.0};
    const double cpu0 = thread_cpu_us();
    const Status st =
        spec.only_framing >= 0 ? m.predict_single_framing(x.data(), spec.only_framing, p) : m.predict(x.data(), p);
    r.cpu_us.push_back(thread_cpu_us() - cpu0);
    int cold = 0;
    for (int f = 0; f < p.num_framings; ++f) {
      const auto& fr = p.framings[static_cast<std::size_t>(f)];
      cold += fr.neighbors > 0 && !fr.warm_started ? 1 : 0;
    }
    r.cold.push_back(cold);
    if (st == Status::kOk) {
      v[0] = p.mean[0];
      v[1] = p.mean[1];
      for (int f = 0; f < p.num_framings; ++f)
        r.mean_weight[static_cast<std::size_t>(f)] += p.framings[static_cast<std::size_t>(f)].weight / spec.steps;
      if (spec.trace_every > 0 && k % spec.trace_every == 0) print_trace(k, hand, object, v, p);
    }
    r.max_us = std::max(r.max_us, p.compute_us);
    const double s = std::hypot(v[0], v[1]);
    if (s > spec.max_speed) {
      v[0] *= spec.max_speed / s;
      v[1] *= spec.max_speed / s;
    }
    hand[0] = std::clamp(hand[0] + spec.dt * v[0], scene::kWorkspaceMin[0], scene::kWorkspaceMax[0]);
    hand[1] = std::clamp(hand[1] + spec.dt * v[1], scene::kWorkspaceMin[1], scene::kWorkspaceMax[1]);
  }
  return r;
}

void Tally::add(const metrics::Evaluation& e, const Run& r) {
  ++runs;
  ok += e.success;
  buzzing += e.reversals >= metrics::kBuzzingReversals;
  err += e.error;
  for (std::size_t f = 0; f < w.size(); ++f) w[f] += r.mean_weight[f];
}

void print_run(const char* condition, int task, const metrics::Evaluation& e, const Run& r) {
  std::printf(
      "%s task %d: %s error %.3f final %.3f m swept %.0f deg radius %.2f weights %.2f/%.2f/%.2f start %.3f,%.3f "
      "reversals %d\n",
      condition, task, e.success ? "ok  " : "FAIL", e.error, e.final_distance, e.swept_deg, e.radius_ratio,
      r.mean_weight[0], r.mean_weight[1], r.mean_weight[2], r.traj.start[0], r.traj.start[1], e.reversals);
}

namespace {

struct Diagnosis {
  std::array<double, 3> error{}, demos{}, same{};
  int count = 0;
};

// Adds one demonstrated state's E_f and neighbour provenance per framing.
void diagnose_state(Model& m, const double* x, int task, const std::vector<Demo>& demos,
                    const std::vector<int>& demo_of, std::vector<std::size_t>& nb, Prediction& p, Diagnosis& d) {
  if (m.predict(x, p) != Status::kOk) return;
  for (int f = 0; f < 3; ++f) {
    const auto fu = static_cast<std::size_t>(f);
    d.error[fu] += p.framings[fu].error;
    const int n = m.neighbors(x, f, nb.data(), nullptr, static_cast<int>(nb.size()), nullptr);
    std::vector<int> seen;
    int same = 0;
    for (int j = 0; j < n; ++j) {
      const int dm = demo_of[nb[static_cast<std::size_t>(j)]];
      if (std::find(seen.begin(), seen.end(), dm) == seen.end()) seen.push_back(dm);
      same += demos[static_cast<std::size_t>(dm)].task == task;
    }
    d.demos[fu] += static_cast<double>(seen.size());
    d.same[fu] += n > 0 ? static_cast<double>(same) / n : 0.0;
  }
  ++d.count;
}

}  // namespace

void print_diagnosis(Model& m, const std::vector<Demo>& demos, int num_neighbors) {
  Prediction p;
  std::vector<int> demo_of;  // stored row -> demonstration
  for (std::size_t i = 0; i < demos.size(); ++i)
    demo_of.insert(demo_of.end(), demos[i].ys.size() / 2, static_cast<int>(i));
  std::vector<std::size_t> nb(static_cast<std::size_t>(num_neighbors));
  for (int task = 1; task <= scene::kNumRegions; ++task) {
    Diagnosis d;
    for (const auto& demo : demos) {
      if (demo.task != task) continue;
      for (std::size_t k = 0; k + 1 < demo.ys.size() / 2; k += 10)
        diagnose_state(m, demo.xs.data() + arm::kStateDim * k, task, demos, demo_of, nb, p, d);
    }
    if (d.count == 0) continue;  // a task not taught (--tasks)
    const double c = d.count;
    std::printf(
        "task %d: mean E_f at demonstrated states [rad] %.3f / %.3f / %.3f; demonstrations among the "
        "neighbours %.1f / %.1f / %.1f; share of the same task %.2f / %.2f / %.2f\n",
        task, d.error[0] / c, d.error[1] / c, d.error[2] / c, d.demos[0] / c, d.demos[1] / c, d.demos[2] / c,
        d.same[0] / c, d.same[1] / c, d.same[2] / c);
  }
}

}  // namespace ilogmr::rollout
