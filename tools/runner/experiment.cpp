#include "experiment.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>

#include "analysis.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "pipeline.hpp"
#include "process.hpp"
#include "protocol/scene.hpp"
#include "report.hpp"
#include "results.hpp"
#include "store/demo_csv.hpp"
#include "store/demo_store.hpp"

namespace ilogmr::runner {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace mt = ilogmr::metrics;

void Config::apply_quick() {
  if (!quick) return;
  in_area_runs = 3;
  outside_runs = 2;
  degradation_runs = 2;
  framing_runs = 2;
  fig12_runs = 2;
}

namespace {

// ---- Data of the experiment (the rest is in analysis.hpp) ------------------------------------------

// One pipeline (sim + controller on a store) and the runs it reproduces.
struct JobSpec {
  std::string name;
  std::string store;
  std::string framings;   // "" or "all"
  std::vector<int> runs;  // indices into the run table
};

// ---- Progress line ----------------------------------------------------------------------------------

class Progress {
 public:
  explicit Progress(Clock::time_point t0) : t0_(t0), tty_(isatty(2) != 0) {}
  void set_total(int total) {
    std::lock_guard<std::mutex> l(mu_);
    total_ = total;
    runs_t0_ = Clock::now();
  }
  //! A new phase (always printed) or, with force false, an update of the current one.
  void phase(const std::string& text, bool force = true) {
    std::lock_guard<std::mutex> l(mu_);
    phase_ = text;
    print_locked(force);
  }
  void run_done(const std::string& condition) {
    std::lock_guard<std::mutex> l(mu_);
    ++done_;
    last_ = condition;
    print_locked(done_ == total_);
  }
  void finish() {
    std::lock_guard<std::mutex> l(mu_);
    if (tty_) std::fputc('\n', stderr);
  }

 private:
  void print_locked(bool force) {
    const auto now = Clock::now();
    if (!force && now - last_print_ < (tty_ ? 200ms : 5s)) return;
    last_print_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    char line[256];
    if (total_ > 0 && done_ > 0) {
      const double eta = std::chrono::duration<double>(now - runs_t0_).count() / done_ * (total_ - done_);
      std::snprintf(line, sizeof line,
                    "ilogmr-experiment: %s: reproductions %d/%d (last: %s), %.0f s elapsed, ~%.0f s left",
                    phase_.c_str(), done_, total_, last_.c_str(), el, eta);
    } else {
      std::snprintf(line, sizeof line, "ilogmr-experiment: %s, %.0f s elapsed", phase_.c_str(), el);
    }
    if (tty_) {
      std::fprintf(stderr, "\r\033[K%s", line);
    } else {
      std::fprintf(stderr, "%s\n", line);
    }
    std::fflush(stderr);
  }

  std::mutex mu_;
  Clock::time_point t0_;
  Clock::time_point last_print_{};
  bool tty_;
  std::string phase_ = "starting";
  std::string last_;
  int total_ = 0, done_ = 0;
  Clock::time_point runs_t0_{};
};

// ---- Helpers ---------------------------------------------------------------------------------------

// The demonstrations' samples, by Demo::id (what a store copy is built from).
using SampleMap = std::map<std::int64_t, std::vector<store::Sample>>;

void remove_store_files(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::remove((path + suffix).c_str());
}

std::vector<Demo> load_demos(const std::string& path, SampleMap& samples) {
  store::DemoStore db(path, /*read_only=*/true);
  std::vector<Demo> demos;
  std::map<int, int> per_task;
  for (auto& [info, s] : db.load_all()) {
    if (s.size() < 2) continue;
    const store::CsvDemo c = store::csv_demo_from_samples(std::to_string(info.id), s);
    Demo d;
    d.id = info.id;
    d.traj.t = c.t;
    for (const auto& h : c.hand) d.traj.hand.push_back({h[0], h[1]});
    d.traj.start = {c.start[0], c.start[1]};
    d.traj.object = {c.object.front()[0], c.object.front()[1]};
    d.task = static_cast<int>(scene::region_of({d.traj.object[0], d.traj.object[1]}));
    d.index_in_task = ++per_task[d.task];
    samples[d.id] = std::move(s);
    demos.push_back(std::move(d));
  }
  return demos;
}

// A new store at `path` with the demonstrations that `keep` selects, in order.
void build_store(const std::string& path, const std::vector<Demo>& demos, const SampleMap& samples,
                 const std::function<bool(const Demo&)>& keep) {
  remove_store_files(path);
  store::DemoStore db(path);
  for (const Demo& d : demos)
    if (keep(d)) db.commit(samples.at(d.id), "experiment: copy of demonstration " + std::to_string(d.id));
}

bool keep_all(const Demo&) { return true; }

std::array<double, 2> uniform_in(std::mt19937_64& rng, const scene::Vec2& c, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  const double x = c[0] + u(rng);
  const double y = c[1] + u(rng);
  return {x, y};
}

// The scene's squares with Config::start_scale and Config::object_scale applied.
struct SceneSquares {
  double start_half, outside_half, object_half;  // [m]
};
SceneSquares scene_squares(const Config& c) {
  return {scene::kStartHalf * c.start_scale, scene::kOutsideHalf * c.start_scale, scene::kRegionHalf * c.object_scale};
}

Scene in_area_scene(std::mt19937_64& rng, int task, const SceneSquares& q) {
  Scene s;
  s.start = uniform_in(rng, scene::kCenter, q.start_half);
  s.object = uniform_in(rng, scene::region_center(static_cast<scene::Region>(task)), q.object_half);
  return s;
}

// Start uniform in the square of half-size outside_half around the centre, outside the start square.
Scene outside_scene(std::mt19937_64& rng, int task, const SceneSquares& q) {
  Scene s;
  for (;;) {
    s.start = uniform_in(rng, scene::kCenter, q.outside_half);
    if (std::fabs(s.start[0] - scene::kCenter[0]) > q.start_half ||
        std::fabs(s.start[1] - scene::kCenter[1]) > q.start_half)
      break;
  }
  s.object = uniform_in(rng, scene::region_center(static_cast<scene::Region>(task)), q.object_half);
  return s;
}

double mean_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// ---- The experiment --------------------------------------------------------------------------------

class Experiment {
 public:
  explicit Experiment(const Config& c) : cfg_(rec_.config), t0_(Clock::now()), progress_(t0_) { rec_.config = c; }
  int run();

 private:
  using InAreaScenes = std::map<int, std::vector<Scene>>;  // per task

  void prepare_dirs();
  void teach();
  void teach_from_store();
  void teach_live();
  void wait_recorded(std::size_t expected);
  void make_references();
  void plan();
  InAreaScenes plan_in_area_and_outside(std::mt19937_64& rng, const SceneSquares& squares);
  void plan_degradation(const InAreaScenes& in_area);
  void plan_framings_vs_none(std::mt19937_64& rng, const SceneSquares& squares);
  void plan_two_demos(const InAreaScenes& in_area);
  void run_jobs();
  void run_job(const JobSpec& job, Pipeline* pipeline);
  void evaluate();
  std::string write_outputs();
  std::string demos_source() const {
    if (!cfg_.store_in.empty()) return "store " + cfg_.store_in;
    return cfg_.demos_csv.empty() ? "the scripted teacher, style " + cfg_.style : "CSV " + cfg_.demos_csv;
  }
  JobSpec new_job(const std::string& name) const {
    JobSpec job;
    job.name = name;
    job.store = work_ + "/" + name + ".db";
    return job;
  }
  int add_run(const std::string& condition, int task, int level, const Scene& scene, JobSpec& job) {
    RunResult r;
    r.spec.run = static_cast<int>(rec_.runs.size());
    r.spec.condition = condition;
    r.spec.task = task;
    r.spec.level = level;
    r.spec.scene = scene;
    r.spec.steps = rec_.steps.at(task);
    r.spec.job = job.name;
    job.runs.push_back(r.spec.run);
    rec_.runs.push_back(std::move(r));
    return rec_.runs.back().spec.run;
  }

  ExperimentRecord rec_;  // what the analysis and the report see
  const Config& cfg_;     // rec_.config
  Clock::time_point t0_;
  Progress progress_;
  Programs programs_;
  std::string logs_, work_, all_store_;
  std::unique_ptr<Pipeline> main_;
  SampleMap samples_;  // of rec_.demos
  JobSpec main_job_;
  std::vector<JobSpec> jobs_;
  std::mutex error_mu_;
  std::string first_error_;
};

void Experiment::prepare_dirs() {
  namespace fs = std::filesystem;
  logs_ = cfg_.out_dir + "/logs";
  work_ = cfg_.out_dir + "/work";
  fs::create_directories(logs_);
  fs::create_directories(work_);
  // Fresh logs and stores for this run: only the experiment's own files in its own folders.
  for (const std::string& dir : {logs_, work_})
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string ext = e.path().extension().string();
      const std::string name = e.path().filename().string();
      const std::string tail = name.size() > 7 ? name.substr(name.size() - 7) : std::string();
      if (ext == ".log" || ext == ".db" || tail == ".db-wal" || tail == ".db-shm") fs::remove(e.path());
    }
  all_store_ = work_ + "/all.db";
}

// The main pipeline's controller learns the demonstrations: from a copy of --store, or live from
// the teacher (scripted or --demos) through the recorder. Then the evaluation's references.
void Experiment::teach() {
  progress_.phase("teaching");
  remove_store_files(all_store_);
  const auto t = Clock::now();
  if (!cfg_.store_in.empty()) {
    teach_from_store();
  } else {
    teach_live();
  }
  rec_.teach_s = std::chrono::duration<double>(Clock::now() - t).count();
  rec_.demos = load_demos(all_store_, samples_);
  make_references();
}

void Experiment::teach_from_store() {
  SampleMap given_samples;
  const std::vector<Demo> given = load_demos(cfg_.store_in, given_samples);
  build_store(all_store_, given, given_samples, keep_all);
  PipelineOptions po;
  po.name = "main";
  po.store = all_store_;
  po.log_dir = logs_;
  main_ = std::make_unique<Pipeline>(programs_, po);
  main_->wait_controller_demos(static_cast<std::int64_t>(given.size()), 30s);
}

void Experiment::teach_live() {
  std::size_t expected = 0;
  if (!cfg_.demos_csv.empty()) {
    expected = store::read_demo_csv(cfg_.demos_csv).size();  // validates the file up front
    if (expected == 0) throw std::runtime_error(cfg_.demos_csv + ": no demonstrations");
  } else {
    expected = cfg_.tasks.size() * static_cast<std::size_t>(cfg_.demos_per_task);
  }
  { store::DemoStore create(all_store_); }
  PipelineOptions po;
  po.name = "main";
  po.store = all_store_;
  po.log_dir = logs_;
  main_ = std::make_unique<Pipeline>(programs_, po);
  main_->set_mode(ilogmr::controller_mode_t::TEACH);
  main_->start_recorder(all_store_);
  std::string tasks;
  for (int t : cfg_.tasks) tasks += (tasks.empty() ? "" : ",") + std::to_string(t);
  main_->run_teacher(tasks, cfg_.demos_per_task, cfg_.seed, cfg_.demos_csv, 600s, [&](int n) {
    progress_.phase("teaching: demonstration " + std::to_string(n) + "/" + std::to_string(expected) + " recorded",
                    n == static_cast<int>(expected));
  });
  wait_recorded(expected);
  main_->wait_controller_demos(static_cast<std::int64_t>(expected), 30s);
  main_->stop_recorder();
}

// Every demonstration committed by the recorder (the live controller's count is waited for apart).
void Experiment::wait_recorded(std::size_t expected) {
  const auto deadline = Clock::now() + 30s;
  for (;;) {
    std::size_t n = 0;
    try {
      n = store::DemoStore(all_store_, true).list().size();
    } catch (const store::StoreError&) {
    }
    if (n >= expected) return;
    if (Clock::now() > deadline)
      throw std::runtime_error("the store holds " + std::to_string(n) + " demonstrations after teaching, expected " +
                               std::to_string(expected) + " (see " + logs_ + "/main-recorder.log)");
    std::this_thread::sleep_for(50ms);
  }
}

// Per task present: the evaluation's reference, the mean demonstration duration and the
// reproductions' length.
void Experiment::make_references() {
  std::set<int> present;
  for (const Demo& d : rec_.demos) present.insert(d.task);
  rec_.tasks.assign(present.begin(), present.end());
  for (int task : rec_.tasks) {
    std::vector<mt::Trajectory> trs;
    std::vector<double> dur;
    for (const Demo& d : rec_.demos)
      if (d.task == task) {
        trs.push_back(d.traj);
        dur.push_back(d.traj.t.back());
      }
    rec_.refs[task] = mt::make_reference(task, trs, cfg_.criteria);
    rec_.demo_duration[task] = mean_of(dur);
    rec_.steps[task] = std::max(10, static_cast<int>(std::lround(cfg_.duration_factor * mean_of(dur) * cfg_.rate_hz)));
  }
}

// The run table and the pipelines' stores. The scenes are drawn from one generator in a fixed
// order (in-area, outside, fig. 11), so a seed gives the same scenes whatever else changes.
void Experiment::plan() {
  std::mt19937_64 rng(cfg_.seed * 0x9E3779B97F4A7C15ULL + 0x1105ULL);
  const SceneSquares squares = scene_squares(cfg_);
  main_job_.name = "main";
  main_job_.store = all_store_;
  const InAreaScenes in_area = plan_in_area_and_outside(rng, squares);
  plan_degradation(in_area);
  plan_framings_vs_none(rng, squares);
  plan_two_demos(in_area);
  progress_.set_total(static_cast<int>(rec_.runs.size()));
}

// In-area and outside on the controller that learnt the demonstrations live.
Experiment::InAreaScenes Experiment::plan_in_area_and_outside(std::mt19937_64& rng, const SceneSquares& squares) {
  InAreaScenes in_area;
  const int n = static_cast<int>(rec_.tasks.size());
  for (int task : rec_.tasks) {
    for (int i = 0; i < cfg_.in_area_runs; ++i) in_area[task].push_back(in_area_scene(rng, task, squares));
    for (const Scene& s : in_area[task]) add_run("in_area", task, n, s, main_job_);
  }
  for (int task : rec_.tasks)
    for (int i = 0; i < cfg_.outside_runs; ++i)
      add_run("outside", task, 0, outside_scene(rng, task, squares), main_job_);
  return in_area;
}

// Degradation: task t with t's demonstrations only, then with the next tasks (cyclic) added; the
// level with every task is the in-area run on the same scenes.
void Experiment::plan_degradation(const InAreaScenes& in_area) {
  const std::vector<int>& tasks = rec_.tasks;
  const int n = static_cast<int>(tasks.size());
  const int max_level = cfg_.quick ? std::min(1, n - 1) : n - 1;
  for (int ti = 0; ti < n; ++ti) {
    const int task = tasks[static_cast<std::size_t>(ti)];
    for (int level = 1; level <= max_level; ++level) {
      std::vector<int> stored;
      for (int k = 0; k < level; ++k) stored.push_back(tasks[static_cast<std::size_t>((ti + k) % n)]);
      rec_.degradation_sets[{task, level}] = stored;
      JobSpec job = new_job("deg-t" + std::to_string(task) + "-k" + std::to_string(level));
      build_store(job.store, rec_.demos, samples_,
                  [&](const Demo& d) { return std::find(stored.begin(), stored.end(), d.task) != stored.end(); });
      const int runs = std::min(cfg_.degradation_runs, cfg_.in_area_runs);
      for (int i = 0; i < runs; ++i)
        add_run("degradation", task, level, in_area.at(task)[static_cast<std::size_t>(i)], job);
      jobs_.push_back(std::move(job));
    }
    rec_.degradation_sets[{task, n}] = tasks;
  }
}

// Fig. 11: task 2 from one fixed start (the centre of the start square), objects at random, with
// the paper's framings and with one framing over every dimension.
void Experiment::plan_framings_vs_none(std::mt19937_64& rng, const SceneSquares& squares) {
  rec_.fig11_start = {scene::kCenter[0], scene::kCenter[1]};
  const bool have2 = std::find(rec_.tasks.begin(), rec_.tasks.end(), 2) != rec_.tasks.end();
  if (!have2 || cfg_.framing_runs <= 0) return;
  std::vector<Scene> scenes;
  for (int i = 0; i < cfg_.framing_runs; ++i) {
    Scene s = in_area_scene(rng, 2, squares);
    s.start = rec_.fig11_start;
    scenes.push_back(s);
  }
  for (const auto& [cond, framings] : {std::pair<std::string, std::string>{"framings", ""}, {"no_framings", "all"}}) {
    JobSpec job = new_job("fig11-" + cond);
    job.framings = framings;
    build_store(job.store, rec_.demos, samples_, keep_all);
    for (const Scene& s : scenes) add_run(cond, 2, 0, s, job);
    jobs_.push_back(std::move(job));
  }
}

// Fig. 12: task 2 taught with two demonstrations only (plus every other task's). The pair that
// looks most alike in a wrong framing (hand-robot or hand-object) vs the pair that looks least
// alike in both.
void Experiment::plan_two_demos(const InAreaScenes& in_area) {
  std::vector<const Demo*> d2;
  for (const Demo& d : rec_.demos)
    if (d.task == 2) d2.push_back(&d);
  if (d2.size() < 3 || cfg_.fig12_runs <= 0) return;
  std::vector<DemoPair> pairs;
  std::vector<double> wrong;  // per pair: the smaller distance in a wrong framing
  for (std::size_t i = 0; i < d2.size(); ++i)
    for (std::size_t j = i + 1; j < d2.size(); ++j) {
      DemoPair p{"", {d2[i]->index_in_task, d2[j]->index_in_task}, {d2[i]->id, d2[j]->id}, {}};
      for (std::size_t f = 0; f < 3; ++f)
        p.distance[f] = mt::pair_distance(d2[i]->traj, d2[j]->traj, static_cast<mt::Frame>(f), rec_.refs.at(2).size,
                                          cfg_.criteria.dtw_points);
      wrong.push_back(std::min(p.distance[1], p.distance[2]));
      pairs.push_back(p);
    }
  const auto alike = std::min_element(wrong.begin(), wrong.end()) - wrong.begin();
  const auto distinct = std::max_element(wrong.begin(), wrong.end()) - wrong.begin();
  for (const auto& [key, k] : {std::pair<std::string, std::ptrdiff_t>{"alike", alike}, {"distinct", distinct}}) {
    DemoPair p = pairs[static_cast<std::size_t>(k)];
    p.key = key;
    JobSpec job = new_job("fig12-" + key);
    build_store(job.store, rec_.demos, samples_,
                [&](const Demo& d) { return d.task != 2 || d.id == p.store_ids[0] || d.id == p.store_ids[1]; });
    for (int i = 0; i < std::min(cfg_.fig12_runs, cfg_.in_area_runs); ++i)
      add_run("fig12_" + key, 2, 0, in_area.at(2)[static_cast<std::size_t>(i)], job);
    jobs_.push_back(std::move(job));
    rec_.fig12_pairs.push_back(p);
  }
}

void Experiment::run_job(const JobSpec& job, Pipeline* pipeline) {
  std::unique_ptr<Pipeline> own;
  if (pipeline == nullptr) {
    PipelineOptions po;
    po.name = job.name;
    po.store = job.store;
    po.framings = job.framings;
    po.log_dir = logs_;
    own = std::make_unique<Pipeline>(programs_, po);
    pipeline = own.get();
    const std::int64_t want = static_cast<std::int64_t>(store::DemoStore(job.store, true).list().size());
    pipeline->wait_controller_demos(want, 30s);
  }
  pipeline->set_mode(ilogmr::controller_mode_t::REPRODUCE);
  for (int idx : job.runs) {
    RunResult& r = rec_.runs[static_cast<std::size_t>(idx)];
    r.data = pipeline->run_episode(r.spec.scene, r.spec.steps);
    r.done = true;
    progress_.run_done(r.spec.condition + " task " + std::to_string(r.spec.task));
  }
  pipeline->set_mode(ilogmr::controller_mode_t::IDLE);
  if (own) own->stop();
}

void Experiment::run_jobs() {
  progress_.phase("reproducing (" + std::to_string(cfg_.jobs) + " pipelines)");
  const auto t = Clock::now();
  std::atomic<std::size_t> next{0};
  auto worker = [&](bool main_thread) {
    try {
      if (main_thread) run_job(main_job_, main_.get());
      for (;;) {
        if (g_interrupted.load()) return;
        const std::size_t k = next.fetch_add(1);
        if (k >= jobs_.size()) return;
        run_job(jobs_[k], nullptr);
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> l(error_mu_);
      if (first_error_.empty()) first_error_ = e.what();
      g_interrupted.store(true);  // stop the other workers
    }
  };
  std::vector<std::thread> threads;
  for (int i = 1; i < cfg_.jobs; ++i) threads.emplace_back(worker, false);
  worker(true);
  for (auto& th : threads) th.join();
  main_->stop();
  rec_.reproduce_s = std::chrono::duration<double>(Clock::now() - t).count();
  if (!first_error_.empty()) throw std::runtime_error(first_error_);
  throw_if_interrupted();
}

void Experiment::evaluate() {
  progress_.phase("evaluating");
  for (RunResult& r : rec_.runs)
    if (r.done) r.eval = mt::evaluate(rec_.refs.at(r.spec.task), r.data.traj, cfg_.criteria);
}

// results.json, the CSVs and results.md (returned).
std::string Experiment::write_outputs() {
  rec_.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
  const Results results = analyse(rec_);
  write_file(cfg_.out_dir + "/results.json", results_json(rec_, results).dump(2) + "\n");
  write_csvs(cfg_.out_dir, rec_);
  const std::string md = results_markdown(rec_, results);
  write_file(cfg_.out_dir + "/results.md", md);
  return md;
}

int Experiment::run() {
  programs_.bin_dir = cfg_.bin_dir;
  programs_.rate_hz = cfg_.rate_hz;
  programs_.controller_extra = cfg_.controller_args;
  programs_.teacher_extra = {"--start-scale",  fmt("%.17g", cfg_.start_scale),
                             "--object-scale", fmt("%.17g", cfg_.object_scale),
                             "--style",        cfg_.style};
  programs_.check(cfg_.store_in.empty());
  rec_.demos_source = demos_source();
  prepare_dirs();
  teach();
  if (rec_.tasks.empty()) throw std::runtime_error("no demonstrations were recorded");
  plan();
  run_jobs();
  evaluate();
  const std::string md = write_outputs();
  if (!cfg_.python.empty()) progress_.phase("plotting");
  const bool plotted = write_figures(cfg_, logs_);
  progress_.phase("done");
  progress_.finish();
  std::printf("%s\nOutputs in %s/ (results.json, results.md, *.csv, *.png, logs/)\n", md.c_str(), cfg_.out_dir.c_str());
  return plotted ? 0 : 1;
}

}  // namespace

int run_experiment(const Config& config) {
  Experiment e(config);
  try {
    return e.run();
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "\nilogmr-experiment: error: %s\n", ex.what());
    return 1;
  }
}

}  // namespace ilogmr::runner
