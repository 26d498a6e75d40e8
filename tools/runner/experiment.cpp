#include "experiment.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ilogmr/controller_mode_t.hpp"
#include "pipeline.hpp"
#include "process.hpp"
#include "protocol/scene.hpp"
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

// ---- Data of the experiment ---------------------------------------------------------------------

struct Demo {
  std::int64_t id = 0;       // store id
  int task = 0;              // corner of the object (evaluation only)
  int index_in_task = 0;     // 1-based, in store order
  mt::Trajectory traj;
  std::vector<store::Sample> samples;
};

struct RunSpec {
  int run = 0;                // global id, row index into the results
  std::string condition;      // in_area, outside, degradation, framings, no_framings, fig12_alike, fig12_distinct
  int task = 0;               // corner (evaluation only)
  int level = 0;              // tasks stored (degradation); 0 otherwise
  std::string job;            // pipeline that ran it
  Scene scene;
  int steps = 0;
};

struct JobSpec {
  std::string name;
  std::string store;
  std::string framings;       // "" or "all"
  std::vector<int> runs;      // indices into the run table
};

struct RunResult {
  RunSpec spec;
  EpisodeData data;
  mt::Evaluation eval;
  bool done = false;
};

const char* kConditionsDoc =
    "in_area: start in the demonstrated start square; outside: start outside it; degradation: only some "
    "tasks' demonstrations stored; framings / no_framings: task 2 from a fixed start with the paper's three "
    "framings / one framing over all 8 dimensions; fig12_alike / fig12_distinct: task 2 taught with two "
    "demonstrations that look alike in a wrong framing / that do not";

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
      std::snprintf(line, sizeof line, "ilogmr-experiment: %s: reproductions %d/%d (last: %s), %.0f s elapsed, ~%.0f s left",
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

void remove_store_files(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::remove((path + suffix).c_str());
}

std::vector<Demo> load_demos(const std::string& path) {
  store::DemoStore db(path, /*read_only=*/true);
  std::vector<Demo> demos;
  std::map<int, int> per_task;
  for (auto& [info, samples] : db.load_all()) {
    if (samples.size() < 2) continue;
    const store::CsvDemo c = store::csv_demo_from_samples(std::to_string(info.id), samples);
    Demo d;
    d.id = info.id;
    d.traj.t = c.t;
    for (const auto& h : c.hand) d.traj.hand.push_back({h[0], h[1]});
    d.traj.start = {c.start[0], c.start[1]};
    d.traj.object = {c.object.front()[0], c.object.front()[1]};
    d.task = static_cast<int>(scene::corner_of({d.traj.object[0], d.traj.object[1]}));
    d.index_in_task = ++per_task[d.task];
    d.samples = std::move(samples);
    demos.push_back(std::move(d));
  }
  return demos;
}

void build_store(const std::string& path, const std::vector<const Demo*>& demos) {
  remove_store_files(path);
  store::DemoStore db(path);
  for (const Demo* d : demos) db.commit(d->samples, "experiment: copy of demonstration " + std::to_string(d->id));
}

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
  return {scene::kStartHalf * c.start_scale, scene::kOutsideHalf * c.start_scale, scene::kCornerHalf * c.object_scale};
}

Scene in_area_scene(std::mt19937_64& rng, int task, const SceneSquares& q) {
  Scene s;
  s.start = uniform_in(rng, scene::kCenter, q.start_half);
  s.object = uniform_in(rng, scene::corner_center(static_cast<scene::Corner>(task)), q.object_half);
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
  s.object = uniform_in(rng, scene::corner_center(static_cast<scene::Corner>(task)), q.object_half);
  return s;
}

double mean_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::string tasks_label(const std::vector<int>& tasks) {
  std::string s;
  for (int t : tasks) s += (s.empty() ? "" : ",") + std::to_string(t);
  return s;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Aggregate of a set of runs.
struct Agg {
  int runs = 0;
  double success_rate = 0.0;
  mt::Summary error;
  std::array<double, 4> mean_weight{};
  int num_framings = 0;
};

Agg aggregate(const std::vector<const RunResult*>& rs) {
  Agg a;
  std::vector<double> err;
  int ok = 0;
  std::array<double, 4> wsum{};
  int wn = 0;
  for (const RunResult* r : rs) {
    err.push_back(r->eval.error);
    ok += r->eval.success ? 1 : 0;
    for (const auto& w : r->data.weights) {
      for (int f = 0; f < 4; ++f) wsum[static_cast<std::size_t>(f)] += w[static_cast<std::size_t>(f)];
      ++wn;
    }
    a.num_framings = std::max(a.num_framings, r->data.num_framings);
  }
  a.runs = static_cast<int>(rs.size());
  a.success_rate = rs.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(rs.size());
  a.error = mt::summarize(err);
  if (wn > 0)
    for (int f = 0; f < 4; ++f) a.mean_weight[static_cast<std::size_t>(f)] = wsum[static_cast<std::size_t>(f)] / wn;
  return a;
}

Json agg_json(const Agg& a) {
  Json w = Json::array();
  for (int f = 0; f < a.num_framings; ++f) w.push(a.mean_weight[static_cast<std::size_t>(f)]);
  return Json::object()
      .set("runs", a.runs)
      .set("success_rate", a.success_rate)
      .set("mean_error", a.error.mean)
      .set("median_error", a.error.median)
      .set("error", to_json(a.error))
      .set("mean_framing_weights", w);
}

// ---- The experiment --------------------------------------------------------------------------------

class Experiment {
 public:
  explicit Experiment(const Config& c) : cfg_(c), t0_(Clock::now()), progress_(t0_) {}
  int run();

 private:
  void prepare_dirs();
  void teach();
  void plan();
  void run_jobs();
  void run_job(const JobSpec& job, Pipeline* pipeline);
  void evaluate();
  void write_outputs();
  std::string demos_source() const {
    if (!cfg_.store_in.empty()) return "store " + cfg_.store_in;
    return cfg_.demos_csv.empty() ? std::string("the scripted teacher") : "CSV " + cfg_.demos_csv;
  }
  bool plots();

  std::vector<const RunResult*> select(const std::string& condition, int task, int level = -1) const {
    std::vector<const RunResult*> out;
    for (const RunResult& r : results_)
      if (r.done && r.spec.condition == condition && (task == 0 || r.spec.task == task) &&
          (level < 0 || r.spec.level == level))
        out.push_back(&r);
    return out;
  }
  int add_run(const std::string& condition, int task, int level, const Scene& scene, JobSpec& job) {
    RunResult r;
    r.spec.run = static_cast<int>(results_.size());
    r.spec.condition = condition;
    r.spec.task = task;
    r.spec.level = level;
    r.spec.scene = scene;
    r.spec.steps = steps_.at(task);
    r.spec.job = job.name;
    job.runs.push_back(r.spec.run);
    results_.push_back(std::move(r));
    return results_.back().spec.run;
  }

  Config cfg_;
  Clock::time_point t0_;
  Progress progress_;
  Programs programs_;
  std::string logs_, work_, all_store_;
  std::unique_ptr<Pipeline> main_;
  std::vector<Demo> demos_;
  std::vector<int> tasks_;                      // tasks present in the demonstrations
  std::map<int, mt::TaskReference> refs_;
  std::map<int, double> demo_duration_;         // [s] mean per task
  std::map<int, int> steps_;                    // reproduction steps per task
  std::vector<RunResult> results_;
  JobSpec main_job_;
  std::vector<JobSpec> jobs_;
  std::map<int, std::vector<int>> degradation_sets_;  // key task*10+level -> tasks stored
  Json fig12_ = Json::object();
  double teach_s_ = 0.0, reproduce_s_ = 0.0;
  std::mutex error_mu_;
  std::string first_error_;
  Json results_json_;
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
      if (ext == ".log" || ext == ".db" || tail == ".db-wal" || tail == ".db-shm")
        fs::remove(e.path());
    }
  all_store_ = work_ + "/all.db";
}

void Experiment::teach() {
  progress_.phase("teaching");
  remove_store_files(all_store_);
  PipelineOptions po;
  po.name = "main";
  po.store = all_store_;
  po.log_dir = logs_;
  const auto t = Clock::now();
  if (!cfg_.store_in.empty()) {  // no teaching: the controller loads a copy of the given store
    const std::vector<Demo> given = load_demos(cfg_.store_in);
    std::vector<const Demo*> all;
    for (const Demo& d : given) all.push_back(&d);
    build_store(all_store_, all);
    main_ = std::make_unique<Pipeline>(programs_, po);
    main_->wait_controller_demos(static_cast<std::int64_t>(given.size()), 30s);
  } else {
    std::size_t expected = 0;
    if (!cfg_.demos_csv.empty()) {
      expected = store::read_demo_csv(cfg_.demos_csv).size();  // validates the file up front
      if (expected == 0) throw std::runtime_error(cfg_.demos_csv + ": no demonstrations");
    } else {
      expected = static_cast<std::size_t>(4 * cfg_.demos_per_task);
    }
    { store::DemoStore create(all_store_); }
    main_ = std::make_unique<Pipeline>(programs_, po);
    main_->set_mode(ilogmr::controller_mode_t::TEACH);
    main_->start_recorder(all_store_);
    main_->run_teacher("1,2,3,4", cfg_.demos_per_task, cfg_.seed, cfg_.demos_csv, 600s, [&](int n) {
      progress_.phase("teaching: demonstration " + std::to_string(n) + "/" + std::to_string(expected) + " recorded",
                      n == static_cast<int>(expected));
    });
    // Every demonstration committed by the recorder and learnt by the live controller.
    const auto deadline = Clock::now() + 30s;
    for (;;) {
      std::size_t n = 0;
      try {
        n = store::DemoStore(all_store_, true).list().size();
      } catch (const store::StoreError&) {
      }
      if (n >= expected) break;
      if (Clock::now() > deadline)
        throw std::runtime_error("the store holds " + std::to_string(n) + " demonstrations after teaching, expected " +
                                 std::to_string(expected) + " (see " + logs_ + "/main-recorder.log)");
      std::this_thread::sleep_for(50ms);
    }
    main_->wait_controller_demos(static_cast<std::int64_t>(expected), 30s);
    main_->stop_recorder();
  }
  teach_s_ = std::chrono::duration<double>(Clock::now() - t).count();

  demos_ = load_demos(all_store_);
  std::set<int> present;
  for (const Demo& d : demos_) present.insert(d.task);
  tasks_.assign(present.begin(), present.end());
  for (int task : tasks_) {
    std::vector<mt::Trajectory> trs;
    std::vector<double> dur;
    for (const Demo& d : demos_)
      if (d.task == task) {
        trs.push_back(d.traj);
        dur.push_back(d.traj.t.back());
      }
    refs_[task] = mt::make_reference(task, trs, cfg_.criteria);
    demo_duration_[task] = mean_of(dur);
    steps_[task] = std::max(10, static_cast<int>(std::lround(cfg_.duration_factor * mean_of(dur) * cfg_.rate_hz)));
  }
}

void Experiment::plan() {
  std::mt19937_64 rng(cfg_.seed * 0x9E3779B97F4A7C15ULL + 0x1105ULL);
  const SceneSquares squares = scene_squares(cfg_);
  main_job_.name = "main";
  main_job_.store = all_store_;
  // In-area and outside on the controller that learnt the demonstrations live.
  std::map<int, std::vector<Scene>> in_area;
  for (int task : tasks_) {
    for (int i = 0; i < cfg_.in_area_runs; ++i) in_area[task].push_back(in_area_scene(rng, task, squares));
    for (const Scene& s : in_area[task]) add_run("in_area", task, static_cast<int>(tasks_.size()), s, main_job_);
  }
  for (int task : tasks_)
    for (int i = 0; i < cfg_.outside_runs; ++i) add_run("outside", task, 0, outside_scene(rng, task, squares), main_job_);

  // Degradation: task t with t's demonstrations only, then with the next tasks (cyclic) added; the
  // level with every task is the in-area run on the same scenes.
  const int n = static_cast<int>(tasks_.size());
  const int max_level = cfg_.quick ? std::min(1, n - 1) : n - 1;
  for (int ti = 0; ti < n; ++ti) {
    const int task = tasks_[static_cast<std::size_t>(ti)];
    for (int level = 1; level <= max_level; ++level) {
      std::vector<int> stored;
      for (int k = 0; k < level; ++k) stored.push_back(tasks_[static_cast<std::size_t>((ti + k) % n)]);
      degradation_sets_[task * 10 + level] = stored;
      JobSpec job;
      job.name = "deg-t" + std::to_string(task) + "-k" + std::to_string(level);
      job.store = work_ + "/" + job.name + ".db";
      std::vector<const Demo*> subset;
      for (const Demo& d : demos_)
        if (std::find(stored.begin(), stored.end(), d.task) != stored.end()) subset.push_back(&d);
      build_store(job.store, subset);
      const int runs = std::min(cfg_.degradation_runs, cfg_.in_area_runs);
      for (int i = 0; i < runs; ++i) add_run("degradation", task, level, in_area[task][static_cast<std::size_t>(i)], job);
      jobs_.push_back(std::move(job));
    }
    degradation_sets_[task * 10 + n] = tasks_;
  }

  const bool have2 = std::find(tasks_.begin(), tasks_.end(), 2) != tasks_.end();
  std::vector<const Demo*> all;
  for (const Demo& d : demos_) all.push_back(&d);
  // Fig. 11: task 2 from one fixed start (the centre of the start square), objects at random.
  if (have2 && cfg_.framing_runs > 0) {
    std::vector<Scene> scenes;
    for (int i = 0; i < cfg_.framing_runs; ++i) {
      Scene s = in_area_scene(rng, 2, squares);
      s.start = {scene::kCenter[0], scene::kCenter[1]};
      scenes.push_back(s);
    }
    for (const auto& [cond, framings] : {std::pair<std::string, std::string>{"framings", ""}, {"no_framings", "all"}}) {
      JobSpec job;
      job.name = "fig11-" + cond;
      job.store = work_ + "/" + job.name + ".db";
      job.framings = framings;
      build_store(job.store, all);
      for (const Scene& s : scenes) add_run(cond, 2, 0, s, job);
      jobs_.push_back(std::move(job));
    }
  }
  // Fig. 12: task 2 taught with two demonstrations only (plus every other task's). The pair that
  // looks most alike in a wrong framing (hand-robot or hand-object) vs the pair that looks least
  // alike in both.
  std::vector<const Demo*> d2;
  for (const Demo& d : demos_)
    if (d.task == 2) d2.push_back(&d);
  if (d2.size() >= 3 && cfg_.fig12_runs > 0) {
    const double size = refs_.at(2).size;
    struct Pair {
      std::size_t i, j;
      double d[3];
      double wrong;
    };
    std::vector<Pair> pairs;
    for (std::size_t i = 0; i < d2.size(); ++i)
      for (std::size_t j = i + 1; j < d2.size(); ++j) {
        Pair p{i, j, {}, 0.0};
        for (int f = 0; f < 3; ++f)
          p.d[f] = mt::pair_distance(d2[i]->traj, d2[j]->traj, static_cast<mt::Frame>(f), size, cfg_.criteria.dtw_points);
        p.wrong = std::min(p.d[1], p.d[2]);
        pairs.push_back(p);
      }
    const auto alike = *std::min_element(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.wrong < b.wrong; });
    const auto distinct = *std::max_element(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.wrong < b.wrong; });
    for (const auto& [cond, pair] : {std::pair<std::string, Pair>{"fig12_alike", alike}, {"fig12_distinct", distinct}}) {
      JobSpec job;
      job.name = cond == "fig12_alike" ? "fig12-alike" : "fig12-distinct";
      job.store = work_ + "/" + job.name + ".db";
      std::vector<const Demo*> subset;
      for (const Demo& d : demos_)
        if (d.task != 2 || &d == d2[pair.i] || &d == d2[pair.j]) subset.push_back(&d);
      build_store(job.store, subset);
      for (int i = 0; i < std::min(cfg_.fig12_runs, cfg_.in_area_runs); ++i)
        add_run(cond, 2, 0, in_area[2][static_cast<std::size_t>(i)], job);
      jobs_.push_back(std::move(job));
      Json dist = Json::object();
      for (int f = 0; f < 3; ++f) dist.set(mt::to_string(static_cast<mt::Frame>(f)), pair.d[f]);
      fig12_.set(cond == "fig12_alike" ? "alike" : "distinct",
                 Json::object()
                     .set("demos", Json::array().push(d2[pair.i]->index_in_task).push(d2[pair.j]->index_in_task))
                     .set("store_ids", Json::array().push(d2[pair.i]->id).push(d2[pair.j]->id))
                     .set("pair_distance", dist));
    }
  }
  progress_.set_total(static_cast<int>(results_.size()));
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
    RunResult& r = results_[static_cast<std::size_t>(idx)];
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
  reproduce_s_ = std::chrono::duration<double>(Clock::now() - t).count();
  if (!first_error_.empty()) throw std::runtime_error(first_error_);
  throw_if_interrupted();
}

void Experiment::evaluate() {
  progress_.phase("evaluating");
  for (RunResult& r : results_)
    if (r.done) r.eval = mt::evaluate(refs_.at(r.spec.task), r.data.traj, cfg_.criteria);
}

void Experiment::write_outputs() {
  const double wall = std::chrono::duration<double>(Clock::now() - t0_).count();
  const int n = static_cast<int>(tasks_.size());
  Json targets = Json::object();
  Json root = Json::object();
  Json conf = Json::object()
                  .set("seed", static_cast<std::int64_t>(cfg_.seed))
                  .set("quick", cfg_.quick)
                  .set("demonstrations_from", demos_source())
                  .set("pipelines", cfg_.jobs)
                  .set("sim_rate_hz", cfg_.rate_hz)
                  .set("duration_factor", cfg_.duration_factor)
                  .set("start_scale", cfg_.start_scale)
                  .set("object_scale", cfg_.object_scale)
                  .set("controller_args", [&] {
                    Json a = Json::array();
                    for (const std::string& x : cfg_.controller_args) a.push(x);
                    return a;
                  }())
                  .set("conditions", kConditionsDoc);
  Json crit = Json::object()
                  .set("error", "DTW mean point distance to the nearest demonstration of the task, in the task's frame, / "
                                "the demonstrations' mean bounding-box diagonal in that frame")
                  .set("task1", "final hand-object distance <= " + fmt("%.2f", cfg_.criteria.reach_tolerance) +
                                    " x mean initial hand-object distance of the demonstrations")
                  .set("task2_task4", "error <= " + fmt("%.2f", cfg_.criteria.shape_tolerance))
                  .set("task3", "net angle around the object >= " + fmt("%.0f", cfg_.criteria.encircle_min_angle * 180 / M_PI) +
                                    " deg and median hand-object distance within " +
                                    fmt("%.0f", cfg_.criteria.encircle_radius_tolerance * 100) + " % of the demonstrations'")
                  .set("reach_tolerance", cfg_.criteria.reach_tolerance)
                  .set("shape_tolerance", cfg_.criteria.shape_tolerance)
                  .set("encircle_min_angle_deg", cfg_.criteria.encircle_min_angle * 180 / M_PI)
                  .set("encircle_radius_tolerance", cfg_.criteria.encircle_radius_tolerance);
  root.set("config", conf).set("criteria", crit);
  root.set("wall_time_s", wall).set("teach_time_s", teach_s_).set("reproduce_time_s", reproduce_s_);

  Json demos = Json::object().set("count", demos_.size());
  Json per_task = Json::object();
  for (int task : tasks_) {
    const mt::TaskReference& ref = refs_.at(task);
    int count = 0;
    for (const Demo& d : demos_) count += d.task == task ? 1 : 0;
    // Leave-one-out: each demonstration against the nearest other one (the demonstrator's own spread).
    std::vector<double> loo;
    for (const Demo& d : demos_) {
      if (d.task != task || count < 2) continue;
      std::vector<mt::Trajectory> others;
      for (const Demo& e : demos_)
        if (e.task == task && &e != &d) others.push_back(e.traj);
      const mt::TaskReference r = mt::make_reference(task, others, cfg_.criteria);
      mt::TaskReference scaled = r;
      scaled.size = ref.size;
      loo.push_back(mt::evaluate(scaled, d.traj, cfg_.criteria).error);
    }
    per_task.set(std::to_string(task),
                 Json::object()
                     .set("name", mt::task_name(task))
                     .set("frame", mt::to_string(ref.frame))
                     .set("count", count)
                     .set("mean_duration_s", demo_duration_.at(task))
                     .set("reproduction_steps", steps_.at(task))
                     .set("size_m", ref.size)
                     .set("reach_size_m", ref.reach_size)
                     .set("radius_m", ref.demo_radius)
                     .set("swept_deg", ref.demo_swept * 180 / M_PI)
                     .set("leave_one_out_error", to_json(mt::summarize(loo))));
  }
  demos.set("per_task", per_task);
  root.set("demonstrations", demos);

  // In-area and outside.
  for (const char* cond : {"in_area", "outside"}) {
    Json c = Json::object();
    for (int task : tasks_) {
      const auto rs = select(cond, task);
      if (rs.empty()) continue;
      const Agg a = aggregate(rs);
      c.set(std::to_string(task), agg_json(a));
      const double want = std::string(cond) == "in_area" ? 0.95 : 0.80;
      targets.set(std::string(cond) + "_success_task" + std::to_string(task),
                  Json::object().set("target", ">= " + fmt("%.2f", want)).set("value", a.success_rate).set("met", a.success_rate >= want));
    }
    root.set(cond, c);
  }

  // Degradation.
  Json deg = Json::object();
  for (int task : tasks_) {
    Json levels = Json::array();
    double e1 = -1.0, en = -1.0;
    const auto base = select("degradation", task, 1);
    const std::size_t paired = base.size();
    for (int level = 1; level <= n; ++level) {
      std::vector<const RunResult*> rs = level == n ? select("in_area", task) : select("degradation", task, level);
      if (level == n && rs.size() > paired) rs.resize(paired);  // the same scenes as the other levels
      if (rs.empty()) continue;
      const Agg a = aggregate(rs);
      Json l = agg_json(a);
      l.set("tasks_stored", tasks_label(degradation_sets_[task * 10 + level])).set("level", level);
      levels.push(l);
      if (level == 1) e1 = a.error.mean;
      if (level == n) en = a.error.mean;
    }
    Json d = Json::object().set("levels", levels);
    if (e1 > 0.0 && en >= 0.0 && n > 1) {
      const double ratio = en / e1;
      d.set("ratio_all_over_only", ratio);
      targets.set("degradation_ratio_task" + std::to_string(task),
                  Json::object().set("target", "<= 1.10").set("value", ratio).set("met", ratio <= 1.10));
    }
    deg.set(std::to_string(task), d);
  }
  root.set("degradation", deg);

  // Framings vs none.
  const auto fr = select("framings", 2), nf = select("no_framings", 2);
  if (!fr.empty() && !nf.empty()) {
    const Agg a = aggregate(fr), b = aggregate(nf);
    root.set("framings_vs_none", Json::object()
                                     .set("task", 2)
                                     .set("start", Json::array().push(scene::kCenter[0]).push(scene::kCenter[1]))
                                     .set("framings", agg_json(a))
                                     .set("no_framings", agg_json(b))
                                     .set("error_ratio_framings_over_none", b.error.mean > 0 ? a.error.mean / b.error.mean : 0.0));
    targets.set("framings_beat_none_task2", Json::object()
                                                .set("target", "mean error with framings < without")
                                                .set("value", Json::array().push(a.error.mean).push(b.error.mean))
                                                .set("met", a.error.mean < b.error.mean));
  }

  // Fig. 12.
  for (const char* cond : {"fig12_alike", "fig12_distinct"}) {
    const auto rs = select(cond, 2);
    if (rs.empty()) continue;
    const Agg a = aggregate(rs);
    const std::string key = std::string(cond) == "fig12_alike" ? "alike" : "distinct";
    Json entry = *fig12_.find(key);
    entry.set("reproduction", agg_json(a));
    int best = 0;
    for (int f = 1; f < a.num_framings; ++f)
      if (a.mean_weight[static_cast<std::size_t>(f)] > a.mean_weight[static_cast<std::size_t>(best)]) best = f;
    entry.set("winning_framing", a.num_framings > 0 ? mt::to_string(static_cast<mt::Frame>(best)) : "?");
    fig12_.set(key, entry);
  }
  if (fig12_.find("alike")) root.set("fig12", fig12_);

  // Timing: the controller's own figures (from its status) and the bus round trip.
  std::vector<double> tick, p99, mx, lat;
  for (const RunResult& r : results_) {
    if (!r.done || r.spec.condition == "no_framings") continue;
    tick.insert(tick.end(), r.data.tick_us.begin(), r.data.tick_us.end());
    p99.insert(p99.end(), r.data.tick_p99_us.begin(), r.data.tick_p99_us.end());
    mx.insert(mx.end(), r.data.tick_max_us.begin(), r.data.tick_max_us.end());
    lat.insert(lat.end(), r.data.latency_us.begin(), r.data.latency_us.end());
  }
  long long steps = 0, valid = 0, commands = 0, clamped = 0;
  for (const RunResult& r : results_) {
    steps += static_cast<long long>(r.data.traj.hand.size());
    commands += r.data.commands;
    valid += r.data.commands_valid;
    clamped += r.data.commands_clamped;
  }
  root.set("timing",
           Json::object()
               .set("note", "controller_tick_us: the controller's self-reported compute per tick (3 framings), "
                            "sampled by its 10 Hz status: p50 of the sampled last-tick values, p99 = median of its "
                            "per-window p99, max = max of its per-window max. bus_round_trip_us: state published "
                            "-> command received, measured by the experiment on every step.")
               .set("controller_tick_us", Json::object()
                                              .set("samples", tick.size())
                                              .set("p50", mt::quantile(tick, 0.5))
                                              .set("p99", mt::quantile(p99, 0.5))
                                              .set("p99_worst_window", p99.empty() ? 0.0 : *std::max_element(p99.begin(), p99.end()))
                                              .set("max", mx.empty() ? 0.0 : *std::max_element(mx.begin(), mx.end())))
               .set("bus_round_trip_us", Json::object()
                                             .set("samples", lat.size())
                                             .set("p50", mt::quantile(lat, 0.5))
                                             .set("p99", mt::quantile(lat, 0.99))
                                             .set("max", lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end())))
               .set("reproduction_steps", static_cast<std::int64_t>(steps))
               .set("commands", static_cast<std::int64_t>(commands))
               .set("commands_valid", static_cast<std::int64_t>(valid))
               .set("commands_clamped", static_cast<std::int64_t>(clamped)));
  root.set("targets", targets);
  results_json_ = root;
  write_file(cfg_.out_dir + "/results.json", root.dump(2) + "\n");

  // CSVs.
  auto open = [&](const std::string& name) {
    std::FILE* f = std::fopen((cfg_.out_dir + "/" + name).c_str(), "w");
    if (f == nullptr) throw std::runtime_error("cannot write " + cfg_.out_dir + "/" + name + ": " + std::strerror(errno));
    return f;
  };
  std::FILE* f = open("demonstrations.csv");
  std::fprintf(f, "%s\n", kTrajectoryCsvHeader);
  for (const Demo& d : demos_) write_trajectory_rows(f, d.id, "demo", d.task, d.traj);
  std::fclose(f);
  f = open("reproductions.csv");
  std::fprintf(f, "%s\n", kTrajectoryCsvHeader);
  for (const RunResult& r : results_)
    if (r.done) write_trajectory_rows(f, r.spec.run, r.spec.condition, r.spec.task, r.data.traj);
  std::fclose(f);
  f = open("runs.csv");
  std::fprintf(f, "run,condition,corner,level,job,steps,start_x,start_y,object_x,object_y,error,success,final_distance,"
                  "swept_deg,radius_ratio,nearest_demo,num_framings,w1,w2,w3,w4,commands_valid,tick_us_p50,round_trip_us_p50,wall_s\n");
  for (const RunResult& r : results_) {
    if (!r.done) continue;
    const Agg a = aggregate({&r});
    std::fprintf(f, "%d,%s,%d,%d,%s,%zu,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.6f,%.2f,%.4f,%d,%d,%.4f,%.4f,%.4f,%.4f,%d,%.0f,%.0f,%.3f\n",
                 r.spec.run, r.spec.condition.c_str(), r.spec.task, r.spec.level, r.spec.job.c_str(), r.data.traj.hand.size(),
                 r.data.traj.start[0], r.data.traj.start[1], r.data.traj.object[0], r.data.traj.object[1], r.eval.error,
                 r.eval.success ? 1 : 0, r.eval.final_distance, r.eval.swept_deg, r.eval.radius_ratio, r.eval.nearest_demo,
                 r.data.num_framings, a.mean_weight[0], a.mean_weight[1], a.mean_weight[2], a.mean_weight[3],
                 r.data.commands_valid, mt::quantile(r.data.tick_us, 0.5), mt::quantile(r.data.latency_us, 0.5), r.data.wall_s);
  }
  std::fclose(f);
  f = open("weights.csv");
  std::fprintf(f, "run,condition,corner,step,t,num_framings,w1,w2,w3,w4\n");
  for (const RunResult& r : results_) {
    if (!r.done) continue;
    for (std::size_t k = 0; k < r.data.weights.size(); ++k) {
      const int step = r.data.weight_step[k];
      const auto& w = r.data.weights[k];
      const double t = step < static_cast<int>(r.data.traj.t.size()) ? r.data.traj.t[static_cast<std::size_t>(step)] : 0.0;
      std::fprintf(f, "%d,%s,%d,%d,%.4f,%d,%.4f,%.4f,%.4f,%.4f\n", r.spec.run, r.spec.condition.c_str(), r.spec.task, step, t,
                   r.data.num_framings, w[0], w[1], w[2], w[3]);
    }
  }
  std::fclose(f);

  // results.md
  std::ostringstream md;
  md << "# ilogmr experiment results\n\n";
  md << "Seed " << cfg_.seed << (cfg_.quick ? " (--quick)" : "") << ", demonstrations from "
     << demos_source() << " (" << demos_.size() << "), "
     << cfg_.jobs << " pipelines, wall time " << fmt("%.0f", wall) << " s (teaching " << fmt("%.0f", teach_s_)
     << " s, reproductions " << fmt("%.0f", reproduce_s_) << " s).";
  if (cfg_.start_scale != 1.0 || cfg_.object_scale != 1.0)
    md << " Scene squares scaled: start x " << fmt("%.2f", cfg_.start_scale) << ", objects x "
       << fmt("%.2f", cfg_.object_scale) << " (--start-scale, --object-scale).";
  md << "\n\n";
  md << "Error: DTW distance to the nearest demonstration in the task's frame, normalised by the demonstrations' size "
        "(bounding-box diagonal). Success: task 1 final hand-object distance <= "
     << fmt("%.2f", cfg_.criteria.reach_tolerance) << " x demonstrated reach; tasks 2, 4 error <= "
     << fmt("%.2f", cfg_.criteria.shape_tolerance) << "; task 3 >= " << fmt("%.0f", cfg_.criteria.encircle_min_angle * 180 / M_PI)
     << " deg around the object at a radius within " << fmt("%.0f", cfg_.criteria.encircle_radius_tolerance * 100)
     << " % of the demonstrated.\n\n";
  md << "| task | frame | in-area success | in-area error (mean / median) | outside success | outside error (mean) | degradation ratio |\n";
  md << "|---|---|---|---|---|---|---|\n";
  for (int task : tasks_) {
    const Agg ia = aggregate(select("in_area", task)), os = aggregate(select("outside", task));
    const Json* d = root.find("degradation")->find(std::to_string(task));
    const Json* ratio = d ? d->find("ratio_all_over_only") : nullptr;
    md << "| " << task << " " << mt::task_name(task) << " | " << mt::to_string(refs_.at(task).frame) << " | "
       << fmt("%.0f", ia.success_rate * 100) << " % (" << ia.runs << ") | " << fmt("%.3f", ia.error.mean) << " / "
       << fmt("%.3f", ia.error.median) << " | " << (os.runs ? fmt("%.0f", os.success_rate * 100) + " % (" + std::to_string(os.runs) + ")" : "-")
       << " | " << (os.runs ? fmt("%.3f", os.error.mean) : "-") << " | " << (ratio ? fmt("%.2f", ratio->number()) : "-") << " |\n";
  }
  md << "\nDegradation (mean error with the tasks stored; the last column is the in-area run on the same scenes):\n\n";
  md << "| task | ";
  for (int level = 1; level <= n; ++level) md << level << " task" << (level > 1 ? "s" : "") << " | ";
  md << "\n|---|";
  for (int level = 1; level <= n; ++level) md << "---|";
  md << "\n";
  for (int task : tasks_) {
    md << "| " << task << " | ";
    for (int level = 1; level <= n; ++level) {
      std::vector<const RunResult*> rs = level == n ? select("in_area", task) : select("degradation", task, level);
      const std::size_t paired = select("degradation", task, 1).size();
      if (level == n && paired > 0 && rs.size() > paired) rs.resize(paired);
      if (rs.empty()) {
        md << "- | ";
        continue;
      }
      const Agg a = aggregate(rs);
      md << fmt("%.3f", a.error.mean) << " [" << tasks_label(degradation_sets_[task * 10 + level]) << "] | ";
    }
    md << "\n";
  }
  if (!fr.empty() && !nf.empty()) {
    const Agg a = aggregate(fr), b = aggregate(nf);
    md << "\nFramings vs none (task 2, fixed start, " << a.runs << " runs each): mean error " << fmt("%.3f", a.error.mean)
       << " with the three framings vs " << fmt("%.3f", b.error.mean) << " with one framing over all 8 dimensions; success "
       << fmt("%.0f", a.success_rate * 100) << " % vs " << fmt("%.0f", b.success_rate * 100) << " %.\n";
  }
  if (fig12_.find("alike")) {
    md << "\nTwo demonstrations of task 2 (fig. 12):\n\n| pair | DTW hand-start / hand-robot / hand-object | winning framing (mean weights) | "
          "error (mean) | success |\n|---|---|---|---|---|\n";
    for (const char* key : {"alike", "distinct"}) {
      const Json* e = fig12_.find(key);
      if (!e || !e->find("reproduction")) continue;
      const Agg a = aggregate(select(std::string("fig12_") + key, 2));
      const Json* pd = e->find("pair_distance");
      md << "| " << key << " | " << fmt("%.3f", pd->find("hand-start")->number()) << " / "
         << fmt("%.3f", pd->find("hand-robot")->number()) << " / " << fmt("%.3f", pd->find("hand-object")->number()) << " | ";
      int best = 0;
      for (int fi = 1; fi < a.num_framings; ++fi)
        if (a.mean_weight[static_cast<std::size_t>(fi)] > a.mean_weight[static_cast<std::size_t>(best)]) best = fi;
      md << mt::to_string(static_cast<mt::Frame>(best)) << " (";
      for (int fi = 0; fi < a.num_framings; ++fi) md << (fi ? " / " : "") << fmt("%.2f", a.mean_weight[static_cast<std::size_t>(fi)]);
      md << ") | " << fmt("%.3f", a.error.mean) << " | " << fmt("%.0f", a.success_rate * 100) << " % |\n";
    }
  }
  const Json* tm = root.find("timing");
  const Json* ct = tm->find("controller_tick_us");
  const Json* bt = tm->find("bus_round_trip_us");
  md << "\nController tick compute (its status): p50 " << fmt("%.0f", ct->find("p50")->number()) << " us, p99 "
     << fmt("%.0f", ct->find("p99")->number()) << " us (worst window " << fmt("%.0f", ct->find("p99_worst_window")->number())
     << " us), max " << fmt("%.0f", ct->find("max")->number()) << " us. State -> command round trip on the bus: p50 "
     << fmt("%.0f", bt->find("p50")->number()) << " us, p99 " << fmt("%.0f", bt->find("p99")->number()) << " us, max "
     << fmt("%.0f", bt->find("max")->number()) << " us over " << static_cast<long long>(tm->find("reproduction_steps")->number())
     << " steps.\n";
  md << "\nTargets:\n\n";
  for (const char* key : {"in_area_success_task1", "in_area_success_task2", "in_area_success_task3", "in_area_success_task4",
                          "outside_success_task1", "outside_success_task2", "outside_success_task3", "outside_success_task4",
                          "degradation_ratio_task1", "degradation_ratio_task2", "degradation_ratio_task3",
                          "degradation_ratio_task4", "framings_beat_none_task2"}) {
    const Json* t = targets.find(key);
    if (!t) continue;
    const Json* v = t->find("value");
    md << "- " << key << ": " << (t->find("met")->boolean() ? "met" : "**missed**")
       << " (" << (v->kind() == Json::Kind::kNumber ? fmt("%.3f", v->number()) : v->dump(0)) << ")\n";
  }
  write_file(cfg_.out_dir + "/results.md", md.str());
}

bool Experiment::plots() {
  if (cfg_.python.empty() || cfg_.plot_script.empty()) return true;
  if (access(cfg_.python.c_str(), X_OK) != 0 || access(cfg_.plot_script.c_str(), R_OK) != 0) {
    std::fprintf(stderr, "ilogmr-experiment: warning: no plots (%s or %s missing; run tools/setup)\n", cfg_.python.c_str(),
                 cfg_.plot_script.c_str());
    return false;
  }
  progress_.phase("plotting");
  Process p("plots", {cfg_.python, cfg_.plot_script, "--out", cfg_.out_dir}, logs_ + "/plots.log");
  const auto rc = p.wait_for(300s);
  if (!rc || *rc != 0) {
    std::fprintf(stderr, "\nilogmr-experiment: plotting failed (%s):\n%s\n", rc ? ("status " + std::to_string(*rc)).c_str() : "timeout",
                 p.log_tail(2000).c_str());
    return false;
  }
  return true;
}

int Experiment::run() {
  programs_.bin_dir = cfg_.bin_dir;
  programs_.rate_hz = cfg_.rate_hz;
  programs_.controller_extra = cfg_.controller_args;
  programs_.teacher_extra = {"--start-scale", fmt("%.17g", cfg_.start_scale), "--object-scale", fmt("%.17g", cfg_.object_scale)};
  programs_.check(cfg_.store_in.empty());
  prepare_dirs();
  teach();
  if (tasks_.empty()) throw std::runtime_error("no demonstrations were recorded");
  plan();
  run_jobs();
  evaluate();
  write_outputs();
  const bool plotted = plots();
  progress_.phase("done");
  progress_.finish();
  std::string md;
  {
    std::FILE* f = std::fopen((cfg_.out_dir + "/results.md").c_str(), "r");
    if (f) {
      char buf[4096];
      std::size_t k;
      while ((k = std::fread(buf, 1, sizeof buf, f)) > 0) md.append(buf, k);
      std::fclose(f);
    }
  }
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
