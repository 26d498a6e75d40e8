#include "report.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "process.hpp"

namespace ilogmr::runner {

namespace mt = ilogmr::metrics;

namespace {

const char* kConditionsDoc =
    "in_area: start in the demonstrated start square; outside: start outside it; degradation: only some "
    "tasks' demonstrations stored; framings / no_framings: task 2 from a fixed start with the paper's three "
    "framings / one framing over all 8 dimensions; fig12_alike / fig12_distinct: task 2 taught with two "
    "demonstrations that look alike in a wrong framing / that do not";

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double degrees(double rad) { return rad * 180 / M_PI; }

std::string winning_framing_name(const Aggregate& a) {
  const int f = a.winning_framing();
  return f < 0 ? "?" : mt::to_string(static_cast<mt::Frame>(f));
}

// ---- results.json -----------------------------------------------------------------------------

Json aggregate_json(const Aggregate& a) {
  Json w = Json::array();
  for (int f = 0; f < a.num_framings; ++f) w.push(a.mean_weight[static_cast<std::size_t>(f)]);
  return Json::object()
      .set("runs", a.runs)
      .set("success_rate", a.success_rate)
      .set("mean_error", a.error.mean)
      .set("median_error", a.error.median)
      .set("error", to_json(a.error))
      .set("runs_buzzing", a.buzzing)
      .set("mean_framing_weights", w);
}

Json config_json(const ExperimentRecord& rec) {
  const Config& c = rec.config;
  Json args = Json::array();
  for (const std::string& x : c.controller_args) args.push(x);
  return Json::object()
      .set("seed", static_cast<std::int64_t>(c.seed))
      .set("quick", c.quick)
      .set("demonstrations_from", rec.demos_source)
      .set("pipelines", c.jobs)
      .set("sim_rate_hz", c.rate_hz)
      .set("duration_factor", c.duration_factor)
      .set("start_scale", c.start_scale)
      .set("object_scale", c.object_scale)
      .set("controller_args", args)
      .set("conditions", kConditionsDoc);
}

Json criteria_json(const mt::Criteria& c) {
  return Json::object()
      .set("error",
           "DTW mean point distance to the nearest demonstration of the task, in the task's frame, / "
           "the demonstrations' mean bounding-box diagonal in that frame; a cyclic task's (3, 4, 5) "
           "demonstrations continued by their own last cycle to the reproduction's duration")
      .set("task1", "final hand-object distance <= " + fmt("%.2f", c.reach_tolerance) +
                        " x mean initial hand-object distance of the demonstrations")
      .set("task2_task4", "error <= " + fmt("%.2f", c.shape_tolerance))
      .set("task3", "net angle around the object >= " + fmt("%.0f", degrees(c.encircle_min_angle)) +
                        " deg and median hand-object distance within " +
                        fmt("%.0f", c.encircle_radius_tolerance * 100) + " % of the demonstrations'")
      .set("reach_tolerance", c.reach_tolerance)
      .set("shape_tolerance", c.shape_tolerance)
      .set("encircle_min_angle_deg", degrees(c.encircle_min_angle))
      .set("encircle_radius_tolerance", c.encircle_radius_tolerance)
      .set("reversal_min_speed", c.reversal_min_speed);
}

Json demonstrations_json(const ExperimentRecord& rec, const Results& r) {
  Json per_task = Json::object();
  for (int task : rec.tasks) {
    const mt::TaskReference& ref = rec.refs.at(task);
    const TaskDemos& d = r.demos.at(task);
    per_task.set(std::to_string(task), Json::object()
                                           .set("name", mt::task_name(task))
                                           .set("frame", mt::to_string(ref.frame))
                                           .set("count", d.count)
                                           .set("mean_duration_s", rec.demo_duration.at(task))
                                           .set("reproduction_steps", rec.steps.at(task))
                                           .set("size_m", ref.size)
                                           .set("reach_size_m", ref.reach_size)
                                           .set("radius_m", ref.demo_radius)
                                           .set("swept_deg", degrees(ref.demo_swept))
                                           .set("leave_one_out_error", to_json(d.leave_one_out_error)));
  }
  return Json::object().set("count", rec.demos.size()).set("per_task", per_task);
}

Json per_task_json(const std::map<int, Aggregate>& per_task) {
  Json c = Json::object();
  for (const auto& [task, a] : per_task)
    if (a.runs > 0) c.set(std::to_string(task), aggregate_json(a));
  return c;
}

Json degradation_json(const Results& r) {
  Json deg = Json::object();
  for (const auto& [task, d] : r.degradation) {
    Json levels = Json::array();
    for (const DegradationLevel& l : d.levels)
      if (l.runs.runs > 0)
        levels.push(aggregate_json(l.runs).set("tasks_stored", l.tasks_stored).set("level", l.level));
    Json j = Json::object().set("levels", levels);
    if (d.ratio) j.set("ratio_all_over_only", *d.ratio);
    deg.set(std::to_string(task), j);
  }
  return deg;
}

Json framings_vs_none_json(const ExperimentRecord& rec, const FramingsVsNone& f) {
  return Json::object()
      .set("task", 2)
      .set("start", Json::array().push(rec.fig11_start[0]).push(rec.fig11_start[1]))
      .set("framings", aggregate_json(f.framings))
      .set("no_framings", aggregate_json(f.no_framings))
      .set("error_ratio_framings_over_none", f.error_ratio);
}

Json fig12_json(const Results& r) {
  Json out = Json::object();
  for (const Fig12& e : r.fig12) {
    const DemoPair& p = *e.pair;
    Json dist = Json::object();
    for (int f = 0; f < 3; ++f)
      dist.set(mt::to_string(static_cast<mt::Frame>(f)), p.distance[static_cast<std::size_t>(f)]);
    Json j = Json::object()
                 .set("demos", Json::array().push(p.demos[0]).push(p.demos[1]))
                 .set("store_ids", Json::array().push(p.store_ids[0]).push(p.store_ids[1]))
                 .set("pair_distance", dist);
    if (e.reproduction.runs > 0)
      j.set("reproduction", aggregate_json(e.reproduction))
          .set("winning_framing", winning_framing_name(e.reproduction));
    out.set(p.key, j);
  }
  return out;
}

Json timing_json(const Timing& t) {
  return Json::object()
      .set("note",
           "controller_tick_us: the controller's self-reported compute per tick (3 framings), "
           "sampled by its 10 Hz status: p50 of the sampled last-tick values, p99 = median of its "
           "per-window p99, max = max of its per-window max, cpu_episode_max = the longest prediction of any "
           "episode in the controller's thread CPU time (its status). bus_round_trip_us: state published "
           "-> command received, measured by the experiment on every step.")
      .set("controller_tick_us", Json::object()
                                     .set("samples", t.tick_samples)
                                     .set("p50", t.tick_p50_us)
                                     .set("p99", t.tick_p99_us)
                                     .set("p99_worst_window", t.tick_p99_worst_window_us)
                                     .set("max", t.tick_max_us)
                                     .set("cpu_episode_max", t.tick_cpu_episode_max_us))
      .set("bus_round_trip_us", Json::object()
                                    .set("samples", t.bus_samples)
                                    .set("p50", t.bus_p50_us)
                                    .set("p99", t.bus_p99_us)
                                    .set("max", t.bus_max_us))
      .set("reproduction_steps", t.reproduction_steps)
      .set("commands", t.commands)
      .set("commands_valid", t.commands_valid)
      .set("commands_clamped", t.commands_clamped);
}

Json target_value(const TargetCheck& t) {
  if (t.value.size() == 1) return t.value.front();
  Json a = Json::array();
  for (double v : t.value) a.push(v);
  return a;
}

//! A target's values for the Markdown: "[0.05, 0.15]" (%.6g each).
std::string target_list(const TargetCheck& t) {
  std::string out = "[";
  for (std::size_t i = 0; i < t.value.size(); ++i) out += (i ? ", " : "") + fmt("%.6g", t.value[i]);
  return out + "]";
}

Json targets_json(const Results& r) {
  Json out = Json::object();
  for (const TargetCheck& t : r.targets)
    out.set(t.key, Json::object().set("target", t.target).set("value", target_value(t)).set("met", t.met));
  return out;
}

// ---- results.md -------------------------------------------------------------------------------

void md_header(std::ostream& md, const ExperimentRecord& rec) {
  const Config& c = rec.config;
  md << "# ilogmr experiment results\n\n";
  md << "Seed " << c.seed << (c.quick ? " (--quick)" : "") << ", demonstrations from " << rec.demos_source << " ("
     << rec.demos.size() << "), " << c.jobs << " pipelines, wall time " << fmt("%.0f", rec.wall_s) << " s (teaching "
     << fmt("%.0f", rec.teach_s) << " s, reproductions " << fmt("%.0f", rec.reproduce_s) << " s).";
  if (c.start_scale != 1.0 || c.object_scale != 1.0)
    md << " Scene squares scaled: start x " << fmt("%.2f", c.start_scale) << ", objects x "
       << fmt("%.2f", c.object_scale) << " (--start-scale, --object-scale).";
  md << "\n\n";
  const mt::Criteria& k = c.criteria;
  md << "Error: DTW distance to the nearest demonstration in the task's frame, normalised by the demonstrations' size "
        "(bounding-box diagonal); the demonstrations of tasks 3, 4 and 5 continued by their own last cycle to the "
        "reproduction's duration. Success: task 1 final hand-object distance <= "
     << fmt("%.2f", k.reach_tolerance)
     << " x demonstrated reach; tasks 2, 4 error <= " << fmt("%.2f", k.shape_tolerance)
     << "; task 3 >= " << fmt("%.0f", degrees(k.encircle_min_angle)) << " deg around the object at a radius within "
     << fmt("%.0f", k.encircle_radius_tolerance * 100) << " % of the demonstrated.\n\n";
}

void md_tasks(std::ostream& md, const ExperimentRecord& rec, const Results& r) {
  md << "| task | frame | in-area success | in-area error (mean / median) | outside success | outside error (mean) "
        "| degradation ratio | runs buzzing |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (int task : rec.tasks) {
    const Aggregate &ia = r.in_area.at(task), &os = r.outside.at(task);
    const std::optional<double>& ratio = r.degradation.at(task).ratio;
    md << "| " << task << " " << mt::task_name(task) << " | " << mt::to_string(rec.refs.at(task).frame) << " | "
       << fmt("%.0f", ia.success_rate * 100) << " % (" << ia.runs << ") | " << fmt("%.3f", ia.error.mean) << " / "
       << fmt("%.3f", ia.error.median) << " | "
       << (os.runs ? fmt("%.0f", os.success_rate * 100) + " % (" + std::to_string(os.runs) + ")" : "-") << " | "
       << (os.runs ? fmt("%.3f", os.error.mean) : "-") << " | " << (ratio ? fmt("%.2f", *ratio) : "-") << " | "
       << ia.buzzing + os.buzzing << " |\n";
  }
  md << "\nRuns buzzing: reproductions whose hand turned back on its previous step (cos < -0.5, both steps "
        "at least "
     << fmt("%.2f", rec.config.criteria.reversal_min_speed) << " m/s) on " << mt::kBuzzingReversals
     << " or more ticks (runs.csv: reversals): a command that flips tick by tick. Not a success criterion.\n";
}

void md_degradation(std::ostream& md, const ExperimentRecord& rec, const Results& r) {
  const int n = static_cast<int>(rec.tasks.size());
  md << "\nDegradation (mean error with the tasks stored; the last column is the in-area run on the same scenes):\n\n";
  md << "| task | ";
  for (int level = 1; level <= n; ++level) md << level << " task" << (level > 1 ? "s" : "") << " | ";
  md << "\n|---|";
  for (int level = 1; level <= n; ++level) md << "---|";
  md << "\n";
  for (const auto& [task, d] : r.degradation) {
    md << "| " << task << " | ";
    for (const DegradationLevel& l : d.levels) {
      if (l.runs.runs == 0)
        md << "- | ";
      else
        md << fmt("%.3f", l.runs.error.mean) << " [" << l.tasks_stored << "] | ";
    }
    md << "\n";
  }
}

void md_framings(std::ostream& md, const Results& r) {
  if (r.framings_vs_none) {
    const Aggregate &a = r.framings_vs_none->framings, &b = r.framings_vs_none->no_framings;
    md << "\nFramings vs none (task 2, fixed start, " << a.runs << " runs each): mean error "
       << fmt("%.3f", a.error.mean) << " with the three framings vs " << fmt("%.3f", b.error.mean)
       << " with one framing over all 8 dimensions; success " << fmt("%.0f", a.success_rate * 100) << " % vs "
       << fmt("%.0f", b.success_rate * 100) << " %.\n";
  }
  if (r.fig12.empty()) return;
  md << "\nTwo demonstrations of task 2 (fig. 12):\n\n| pair | DTW hand-start / hand-robot / hand-object | winning "
        "framing "
        "(mean weights) | error (mean) | success |\n|---|---|---|---|---|\n";
  for (const Fig12& e : r.fig12) {
    const Aggregate& a = e.reproduction;
    if (a.runs == 0) continue;
    const std::array<double, 3>& d = e.pair->distance;
    md << "| " << e.pair->key << " | " << fmt("%.3f", d[0]) << " / " << fmt("%.3f", d[1]) << " / " << fmt("%.3f", d[2])
       << " | " << winning_framing_name(a) << " (";
    for (int f = 0; f < a.num_framings; ++f)
      md << (f ? " / " : "") << fmt("%.2f", a.mean_weight[static_cast<std::size_t>(f)]);
    md << ") | " << fmt("%.3f", a.error.mean) << " | " << fmt("%.0f", a.success_rate * 100) << " % |\n";
  }
}

void md_timing_and_targets(std::ostream& md, const Results& r) {
  const Timing& t = r.timing;
  md << "\nController tick compute (its status): p50 " << fmt("%.0f", t.tick_p50_us) << " us, p99 "
     << fmt("%.0f", t.tick_p99_us) << " us (worst window " << fmt("%.0f", t.tick_p99_worst_window_us) << " us), max "
     << fmt("%.0f", t.tick_max_us) << " us; longest prediction of an episode (thread CPU time) "
     << fmt("%.0f", t.tick_cpu_episode_max_us) << " us. State -> command round trip on the bus: p50 "
     << fmt("%.0f", t.bus_p50_us) << " us, p99 " << fmt("%.0f", t.bus_p99_us) << " us, max "
     << fmt("%.0f", t.bus_max_us) << " us over " << static_cast<long long>(t.reproduction_steps) << " steps.\n";
  md << "\nTargets:\n\n";
  for (const TargetCheck& c : r.targets)
    md << "- " << c.key << ": " << (c.met ? "met" : "**missed**") << " ("
       << (c.value.size() == 1 ? fmt("%.3f", c.value.front()) : target_list(c)) << ")\n";
}

// ---- CSVs -------------------------------------------------------------------------------------

std::FILE* open_csv(const std::string& dir, const std::string& name, const char* header) {
  std::FILE* f = std::fopen((dir + "/" + name).c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + dir + "/" + name + ": " + std::strerror(errno));
  std::fprintf(f, "%s\n", header);
  return f;
}

void write_runs_csv(const std::string& dir, const ExperimentRecord& rec) {
  std::FILE* f = open_csv(dir, "runs.csv",
                          "run,condition,task,level,job,steps,start_x,start_y,object_x,object_y,error,success,"
                          "final_distance,swept_deg,radius_ratio,nearest_demo,num_framings,w1,w2,w3,w4,commands_valid,"
                          "tick_us_p50,tick_cpu_max_us,round_trip_us_p50,wall_s,reversals");
  for (const RunResult& r : rec.runs) {
    if (!r.done) continue;
    const Aggregate a = aggregate({&r});
    const EpisodeData& d = r.data;
    std::fprintf(f,
                 "%d,%s,%d,%d,%s,%zu,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.6f,%.2f,%.4f,%d,%d,%.4f,%.4f,%.4f,%.4f,%d,%.0f,%.0f,"
                 "%.0f,%.3f,%d\n",
                 r.spec.run, r.spec.condition.c_str(), r.spec.task, r.spec.level, r.spec.job.c_str(),
                 d.traj.hand.size(), d.traj.start[0], d.traj.start[1], d.traj.object[0], d.traj.object[1], r.eval.error,
                 r.eval.success ? 1 : 0, r.eval.final_distance, r.eval.swept_deg, r.eval.radius_ratio,
                 r.eval.nearest_demo, d.num_framings, a.mean_weight[0], a.mean_weight[1], a.mean_weight[2],
                 a.mean_weight[3], d.commands_valid, mt::quantile(d.tick_us, 0.5), d.tick_cpu_max_us(),
                 mt::quantile(d.latency_us, 0.5), d.wall_s, r.eval.reversals);
  }
  std::fclose(f);
}

void write_weights_csv(const std::string& dir, const ExperimentRecord& rec) {
  std::FILE* f = open_csv(dir, "weights.csv", "run,condition,task,step,t,num_framings,w1,w2,w3,w4");
  for (const RunResult& r : rec.runs) {
    if (!r.done) continue;
    for (std::size_t k = 0; k < r.data.weights.size(); ++k) {
      const int step = r.data.weight_step[k];
      const auto& w = r.data.weights[k];
      const double t =
          step < static_cast<int>(r.data.traj.t.size()) ? r.data.traj.t[static_cast<std::size_t>(step)] : 0.0;
      std::fprintf(f, "%d,%s,%d,%d,%.4f,%d,%.4f,%.4f,%.4f,%.4f\n", r.spec.run, r.spec.condition.c_str(), r.spec.task,
                   step, t, r.data.num_framings, w[0], w[1], w[2], w[3]);
    }
  }
  std::fclose(f);
}

}  // namespace

Json results_json(const ExperimentRecord& rec, const Results& r) {
  Json root = Json::object()
                  .set("config", config_json(rec))
                  .set("criteria", criteria_json(rec.config.criteria))
                  .set("wall_time_s", rec.wall_s)
                  .set("teach_time_s", rec.teach_s)
                  .set("reproduce_time_s", rec.reproduce_s)
                  .set("demonstrations", demonstrations_json(rec, r))
                  .set("in_area", per_task_json(r.in_area))
                  .set("outside", per_task_json(r.outside))
                  .set("degradation", degradation_json(r));
  if (r.framings_vs_none) root.set("framings_vs_none", framings_vs_none_json(rec, *r.framings_vs_none));
  if (!r.fig12.empty()) root.set("fig12", fig12_json(r));
  return root.set("timing", timing_json(r.timing)).set("targets", targets_json(r));
}

std::string results_markdown(const ExperimentRecord& rec, const Results& r) {
  std::ostringstream md;
  md_header(md, rec);
  md_tasks(md, rec, r);
  md_degradation(md, rec, r);
  md_framings(md, r);
  md_timing_and_targets(md, r);
  return md.str();
}

void write_csvs(const std::string& dir, const ExperimentRecord& rec) {
  std::FILE* f = open_csv(dir, "demonstrations.csv", kTrajectoryCsvHeader);
  for (const Demo& d : rec.demos) write_trajectory_rows(f, d.id, "demo", d.task, d.traj);
  std::fclose(f);
  f = open_csv(dir, "reproductions.csv", kTrajectoryCsvHeader);
  for (const RunResult& r : rec.runs)
    if (r.done) write_trajectory_rows(f, r.spec.run, r.spec.condition, r.spec.task, r.data.traj);
  std::fclose(f);
  write_runs_csv(dir, rec);
  write_weights_csv(dir, rec);
}

bool write_figures(const Config& config, const std::string& log_dir) {
  using namespace std::chrono_literals;
  if (config.python.empty() || config.plot_script.empty()) return true;
  if (access(config.python.c_str(), X_OK) != 0 || access(config.plot_script.c_str(), R_OK) != 0) {
    std::fprintf(stderr, "ilogmr-experiment: warning: no plots (%s or %s missing; run tools/setup)\n",
                 config.python.c_str(), config.plot_script.c_str());
    return false;
  }
  Process p("plots", {config.python, config.plot_script, "--out", config.out_dir}, log_dir + "/plots.log");
  const auto rc = p.wait_for(300s);
  if (!rc || *rc != 0) {
    std::fprintf(stderr, "\nilogmr-experiment: plotting failed (%s):\n%s\n",
                 rc ? ("status " + std::to_string(*rc)).c_str() : "timeout", p.log_tail(2000).c_str());
    return false;
  }
  return true;
}

}  // namespace ilogmr::runner
