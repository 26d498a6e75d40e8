#include "analysis.hpp"

#include <algorithm>
#include <cstdio>

namespace ilogmr::runner {

namespace mt = ilogmr::metrics;

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string tasks_label(const std::vector<int>& tasks) {
  std::string s;
  for (int t : tasks) s += (s.empty() ? "" : ",") + std::to_string(t);
  return s;
}

double max_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

// Leave-one-out: each demonstration of `task` against the nearest other one, normalised by the
// size of the task's reference (all its demonstrations).
mt::Summary leave_one_out(const ExperimentRecord& rec, int task, int count) {
  std::vector<double> loo;
  for (const Demo& d : rec.demos) {
    if (d.task != task || count < 2) continue;
    std::vector<mt::Trajectory> others;
    for (const Demo& e : rec.demos)
      if (e.task == task && &e != &d) others.push_back(e.traj);
    mt::TaskReference r = mt::make_reference(task, others, rec.config.criteria);
    r.size = rec.refs.at(task).size;
    loo.push_back(mt::evaluate(r, d.traj, rec.config.criteria).error);
  }
  return mt::summarize(loo);
}

Degradation degradation(const ExperimentRecord& rec, int task) {
  const int n = static_cast<int>(rec.tasks.size());
  const std::size_t paired = rec.select("degradation", task, 1).size();
  Degradation d;
  for (int level = 1; level <= n; ++level) {
    std::vector<const RunResult*> rs =
        level == n ? rec.select("in_area", task) : rec.select("degradation", task, level);
    if (level == n && paired > 0 && rs.size() > paired) rs.resize(paired);  // the same scenes as the other levels
    const auto set = rec.degradation_sets.find({task, level});
    d.levels.push_back({level, set == rec.degradation_sets.end() ? "" : tasks_label(set->second), aggregate(rs)});
  }
  if (n > 1 && d.levels.front().runs.runs > 0 && d.levels.back().runs.runs > 0) {
    const double e1 = d.levels.front().runs.error.mean, en = d.levels.back().runs.error.mean;
    if (e1 > 0.0 && en >= 0.0) d.ratio = en / e1;
  }
  return d;
}

Timing timing(const ExperimentRecord& rec) {
  std::vector<double> tick, p99, mx, lat;
  Timing t;
  for (const RunResult& r : rec.runs) {
    t.reproduction_steps += static_cast<std::int64_t>(r.data.traj.hand.size());
    t.commands += r.data.commands;
    t.commands_valid += r.data.commands_valid;
    t.commands_clamped += r.data.commands_clamped;
    if (!r.done || r.spec.condition == "no_framings") continue;  // the paper's three framings only
    tick.insert(tick.end(), r.data.tick_us.begin(), r.data.tick_us.end());
    p99.insert(p99.end(), r.data.tick_p99_us.begin(), r.data.tick_p99_us.end());
    mx.insert(mx.end(), r.data.tick_max_us.begin(), r.data.tick_max_us.end());
    t.tick_cpu_episode_max_us = std::max(t.tick_cpu_episode_max_us, r.data.tick_cpu_max_us());
    lat.insert(lat.end(), r.data.latency_us.begin(), r.data.latency_us.end());
  }
  t.tick_samples = tick.size();
  t.tick_p50_us = mt::quantile(tick, 0.5);
  t.tick_p99_us = mt::quantile(p99, 0.5);
  t.tick_p99_worst_window_us = max_of(p99);
  t.tick_max_us = max_of(mx);
  t.bus_samples = lat.size();
  t.bus_p50_us = mt::quantile(lat, 0.5);
  t.bus_p99_us = mt::quantile(lat, 0.99);
  t.bus_max_us = max_of(lat);
  return t;
}

std::vector<TargetCheck> check_targets(const ExperimentRecord& rec, const Results& r, const Targets& want) {
  std::vector<TargetCheck> out;
  const auto success = [&](const std::string& condition, const std::map<int, Aggregate>& per_task, double min_rate) {
    for (const auto& [task, a] : per_task)
      if (a.runs > 0)
        out.push_back({condition + "_success_task" + std::to_string(task),
                       ">= " + fmt("%.2f", min_rate),
                       {a.success_rate},
                       a.success_rate >= min_rate});
  };
  success("in_area", r.in_area, want.in_area_success);
  success("outside", r.outside, want.outside_success);
  for (int task : rec.tasks) {
    const std::optional<double>& ratio = r.degradation.at(task).ratio;
    if (ratio)
      out.push_back({"degradation_ratio_task" + std::to_string(task),
                     "<= " + fmt("%.2f", want.degradation_ratio),
                     {*ratio},
                     *ratio <= want.degradation_ratio});
  }
  if (r.framings_vs_none) {
    const double with = r.framings_vs_none->framings.error.mean, without = r.framings_vs_none->no_framings.error.mean;
    out.push_back({"framings_beat_none_task2", "mean error with framings < without", {with, without}, with < without});
  }
  return out;
}

}  // namespace

std::vector<const RunResult*> ExperimentRecord::select(const std::string& condition, int task, int level) const {
  std::vector<const RunResult*> out;
  for (const RunResult& r : runs)
    if (r.done && r.spec.condition == condition && (task == 0 || r.spec.task == task) &&
        (level < 0 || r.spec.level == level))
      out.push_back(&r);
  return out;
}

int Aggregate::winning_framing() const {
  if (num_framings <= 0) return -1;
  int best = 0;
  for (int f = 1; f < num_framings; ++f)
    if (mean_weight[static_cast<std::size_t>(f)] > mean_weight[static_cast<std::size_t>(best)]) best = f;
  return best;
}

Aggregate aggregate(const std::vector<const RunResult*>& rs) {
  Aggregate a;
  std::vector<double> err;
  int ok = 0;
  std::array<double, 4> wsum{};
  int wn = 0;
  for (const RunResult* r : rs) {
    err.push_back(r->eval.error);
    ok += r->eval.success ? 1 : 0;
    a.buzzing += r->eval.reversals >= mt::kBuzzingReversals ? 1 : 0;
    for (const auto& w : r->data.weights) {
      for (std::size_t f = 0; f < wsum.size(); ++f) wsum[f] += w[f];
      ++wn;
    }
    a.num_framings = std::max(a.num_framings, r->data.num_framings);
  }
  a.runs = static_cast<int>(rs.size());
  a.success_rate = rs.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(rs.size());
  a.error = mt::summarize(err);
  if (wn > 0)
    for (std::size_t f = 0; f < wsum.size(); ++f) a.mean_weight[f] = wsum[f] / wn;
  return a;
}

Results analyse(const ExperimentRecord& rec, const Targets& targets) {
  Results r;
  for (int task : rec.tasks) {
    const int count = static_cast<int>(
        std::count_if(rec.demos.begin(), rec.demos.end(), [&](const Demo& d) { return d.task == task; }));
    r.demos[task] = {count, leave_one_out(rec, task, count)};
    r.in_area[task] = aggregate(rec.select("in_area", task));
    r.outside[task] = aggregate(rec.select("outside", task));
    r.degradation[task] = degradation(rec, task);
  }
  const auto fr = rec.select("framings", 2), nf = rec.select("no_framings", 2);
  if (!fr.empty() && !nf.empty()) {
    FramingsVsNone f{aggregate(fr), aggregate(nf), 0.0};
    if (f.no_framings.error.mean > 0) f.error_ratio = f.framings.error.mean / f.no_framings.error.mean;
    r.framings_vs_none = f;
  }
  for (const DemoPair& p : rec.fig12_pairs) r.fig12.push_back({&p, aggregate(rec.select("fig12_" + p.key, 2))});
  r.timing = timing(rec);
  r.targets = check_targets(rec, r, targets);
  return r;
}

}  // namespace ilogmr::runner
