// ilogmr-bench: latency of Model::predict on the paper's two configurations, and the machine's
// single-core throughput measured in the same run (a reference kernel, before the cases).
// Prints one reference line (two with --jitter-reps), then exactly one line per case:
//   reference gemm256 gflops=<best> p50_gflops=<x> reps=<n>
//   reference jitter gemm96 reps=<n> p50_us=<x> p99_us=<x> max_us=<x> max_over_p99=<x>
//   case=<name> p50_us=<x> p99_us=<x> max_us=<x> allocs_per_call=<n> flops_per_call=<x> gflops=<x> efficiency=<x>
// flops_per_call: the counted floating-point work of one call (flops.hpp), mean over the timed
// calls; gflops: the case's total counted flops over its total timed time; efficiency: that
// over the reference's best GFLOP/s. Details (set-up, accuracy) go to stderr.
#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "cli/app.hpp"
#include "controller/alloc_counter.hpp"
#include "flops.hpp"
#include "ilogmr/model.hpp"
#include "protocol/arm_features.hpp"
#include "synthetic.hpp"

namespace {

using ilogmr::Model;
using ilogmr::Options;
using ilogmr::Prediction;
using ilogmr::Status;
namespace bench = ilogmr::bench;
namespace alloc = ilogmr::controller::alloc;

double g_tol = -1.0;
double g_reg = -1.0;
int g_iters = -1;
int g_iters_warm = -1;
int g_components = -1;
void apply_overrides(Options& o) {
  if (g_components > 0) o.num_components = g_components;
  if (g_tol >= 0.0) o.em_tolerance = g_tol;
  if (g_reg >= 0.0) o.covariance_regularization = g_reg;
  if (g_iters > 0) o.em_max_iterations = g_iters;
  if (g_iters_warm > 0) o.em_max_iterations_warm = g_iters_warm;
}

struct Timing {
  std::vector<double> us;
  std::size_t allocs = 0;
  std::size_t failures = 0;
  std::vector<int> iterations;
  std::vector<double> cold_us;  // calls in which some framing started EM from k-means++
  double flops = 0.0;           // counted flops of the timed calls (flops.hpp)
  int iterations_p99() {
    std::sort(iterations.begin(), iterations.end());
    return iterations.empty() ? 0 : iterations[static_cast<std::size_t>(0.99 * static_cast<double>(iterations.size()))];
  }
};

double g_reference_gflops = 0.0;  // best GFLOP/s of the reference kernel in this run

void report(const char* name, Timing& t) {
  const double total_us = std::accumulate(t.us.begin(), t.us.end(), 0.0);
  std::sort(t.us.begin(), t.us.end());
  const std::size_t n = t.us.size();
  const double p50 = t.us[n / 2];
  const double p99 = t.us[std::min(n - 1, static_cast<std::size_t>(0.99 * static_cast<double>(n)))];
  const double mx = t.us.back();
  const double gflops = t.flops / (total_us * 1e3);
  std::printf(
      "case=%s p50_us=%.1f p99_us=%.1f max_us=%.1f allocs_per_call=%g flops_per_call=%.0f gflops=%.3f "
      "efficiency=%.4f\n",
      name, p50, p99, mx, static_cast<double>(t.allocs) / static_cast<double>(n), t.flops / static_cast<double>(n),
      gflops, gflops / g_reference_gflops);
  std::fflush(stdout);
}

bool g_cpu_clock = false;
double now_us() {
  if (g_cpu_clock) {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
  }
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Each demonstration with its own id (the goal-consistency factor then does its daemon work).
void load(Model& m, const bench::Dataset& d) {
  const std::size_t per = d.demo_samples > 0 ? d.demo_samples : d.size();
  for (std::size_t b = 0; b < d.size(); b += per) {
    const std::size_t n = std::min(per, d.size() - b), sd = static_cast<std::size_t>(d.state_dim);
    std::size_t ins = 0;
    if (m.insert_batch(d.x.data() + b * sd, d.y.data() + b * static_cast<std::size_t>(d.output_dim), n, &ins,
                       static_cast<std::int64_t>(b / per)) != Status::kOk ||
        ins != n) {
      std::fprintf(stderr, "ilogmr-bench: loading failed (%zu of %zu stored)\n", b + ins, d.size());
      std::exit(1);
    }
  }
}

// C = A B with n x n random Eigen matrices, `reps` timed products after `untimed` ones, with the
// cases' clock: the microseconds of each, sorted; `checksum` uses every result (none is dropped).
std::vector<double> time_gemm(int n, int reps, int untimed, double& checksum) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n), b = Eigen::MatrixXd::Random(n, n);
  Eigen::MatrixXd c(n, n);
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(reps));
  for (int r = -untimed; r < reps; ++r) {
    const double t0 = now_us();
    c.noalias() = a * b;
    const double t1 = now_us();
    checksum += c(r & (n - 1), 7);
    if (r >= 0) us.push_back(t1 - t0);
  }
  std::sort(us.begin(), us.end());
  return us;
}

// The machine's single-core double-precision throughput: a 256 x 256 product (2 * 256^3 flops),
// `reps` times after two untimed runs. Prints the best and the median GFLOP/s; returns the best.
double reference_gemm(int reps) {
  constexpr int n = 256;
  double sink = 0.0;
  const std::vector<double> us = time_gemm(n, reps, 2, sink);
  const double flop = 2.0 * n * n * n;
  const double best = flop / (us.front() * 1e3), median = flop / (us[us.size() - 1 - us.size() / 2] * 1e3);
  std::printf("reference gemm256 gflops=%.3f p50_gflops=%.3f reps=%d\n", best, median, reps);
  std::fprintf(stderr, "reference: Eigen %dx%d double GEMM, best of %d (checksum %.3g)\n", n, n, reps, sink);
  std::fflush(stdout);
  return best;
}

// Counted flops of one predict call (flops.hpp) from what each framing reports, and the blend.
double predict_flops(const bench::FitShape& s, const Prediction& p, bool with_error) {
  double f = 0.0;
  for (int i = 0; i < p.num_framings; ++i) {
    const ilogmr::FramingResult& fr = p.framings[static_cast<std::size_t>(i)];
    if (fr.neighbors < 1) continue;
    f += bench::framing_flops(s, fr.neighbors, fr.em_iterations, fr.warm_started, fr.kmeans_updates,
                              with_error && fr.ok);
    f += 3.0 * s.dy * s.dy + 3.0 * s.dy + 1.0;  // blend: weighted covariance and mean, weight sum
  }
  return f;
}

bench::FitShape fit_shape(const Options& o, int dx) {
  bench::FitShape s;
  s.d = o.state_dim + o.output_dim;
  s.dx = dx;
  s.dy = o.output_dim;
  s.m = o.num_components;
  s.em_cap = o.em_max_iterations;
  s.em_cap_warm = o.em_max_iterations_warm;
  return s;
}

// --export DIR: the case's stored samples, the timed queries and ilogmr's predictions at them as
// CSV (full precision), and its settings, for tools/bench-peers.
std::string g_export;
struct Export {
  std::vector<double> queries, predictions;
  void reserve(int calls, const Options& o) {
    if (g_export.empty()) return;
    queries.reserve(static_cast<std::size_t>(calls) * static_cast<std::size_t>(o.state_dim));
    predictions.reserve(static_cast<std::size_t>(calls) * static_cast<std::size_t>(o.output_dim));
  }
  void add(const double* x, const Prediction& p, const Options& o) {
    if (g_export.empty()) return;
    queries.insert(queries.end(), x, x + o.state_dim);
    predictions.insert(predictions.end(), p.mean.begin(), p.mean.begin() + o.output_dim);
  }
};

void write_csv(const std::string& path, const std::vector<double>& v, int cols) {
  std::ofstream f(path);
  char buf[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", v[i]);
    f << buf << ((i + 1) % static_cast<std::size_t>(cols) == 0 ? "\n" : ",");
  }
  if (!f) {
    std::fprintf(stderr, "ilogmr-bench: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

void write_export(const char* name, const bench::Dataset& train, const Export& e, const Options& o) {
  if (g_export.empty()) return;
  const std::string base = g_export + "/" + name;
  std::vector<double> joint;
  for (std::size_t i = 0; i < train.size(); ++i) {
    joint.insert(joint.end(), train.x.begin() + static_cast<std::ptrdiff_t>(i) * o.state_dim,
                 train.x.begin() + static_cast<std::ptrdiff_t>(i + 1) * o.state_dim);
    joint.insert(joint.end(), train.y.begin() + static_cast<std::ptrdiff_t>(i) * o.output_dim,
                 train.y.begin() + static_cast<std::ptrdiff_t>(i + 1) * o.output_dim);
  }
  write_csv(base + "_train.csv", joint, o.state_dim + o.output_dim);
  write_csv(base + "_queries.csv", e.queries, o.state_dim);
  write_csv(base + "_pred.csv", e.predictions, o.output_dim);
  std::ofstream c(base + "_config.txt");
  c << "state_dim=" << o.state_dim << "\noutput_dim=" << o.output_dim << "\nN=" << o.num_neighbors
    << "\nM=" << o.num_components << "\nem_max_iterations=" << o.em_max_iterations
    << "\nem_max_iterations_warm=" << o.em_max_iterations_warm << "\nem_tolerance=" << o.em_tolerance
    << "\ncovariance_regularization=" << o.covariance_regularization << "\nwarm_start=" << o.warm_start
    << "\nframing_error_memory=" << o.framing_error_memory << "\nframing_error_every=" << o.framing_error_every
    << "\nframing_error_floor=" << o.framing_error_floor << "\nframing_weight_power=" << o.framing_weight_power
    << "\nkmeans_iterations=" << o.kmeans_iterations << "\nseed=" << o.seed
    << "\nconditioning=" << (o.conditioning == ilogmr::Conditioning::kAllDims ? "all" : "own")
    << "\ncompute_single_framing_error=" << o.compute_single_framing_error
    << "\ngoal_consistency=" << o.goal_consistency << "\nframing_goal_floor=" << o.framing_goal_floor
    << "\nstable_end=" << o.stable_end << "\npath_attraction=" << o.path_attraction
    << "\nbounded_extrapolation=" << o.bounded_extrapolation << "\nlocal_speed_cap=" << o.local_speed_cap
    << "\nstate_unit=" << o.state_unit << "\noutput_unit=" << o.output_unit << "\ncontext_radius=" << o.context_radius
    << "\ndemo_samples=" << train.demo_samples << "\nframings=";
  const auto fr = o.effective_framings();
  for (std::size_t f = 0; f < fr.size(); ++f)
    for (std::size_t j = 0; j < fr[f].size(); ++j)
      c << fr[f][j] << (j + 1 < fr[f].size() ? "," : f + 1 < fr.size() ? ";" : "\n");
}

// arm: closed-loop reproductions (x_{t+1} from the predicted velocity), so consecutive queries
// lie along a trajectory as in the controller.
void run_arm(int calls, int warmup, bool warm_start) {
  const int steps = 300;
  const bench::Dataset data = bench::arm_dataset(steps, 1);
  Options o = ilogmr::arm::model_options();
  o.num_neighbors = 200;
  o.num_components = 3;
  o.warm_start = warm_start;
  apply_overrides(o);
  Model m(o);
  load(m, data);
  std::fprintf(stderr,
               "arm: %zu samples, 3 framings x 4 dims, N=200, M=%d, EM cap %d (warm %d) tol %g, warm start %s\n",
               m.size(), o.num_components, o.em_max_iterations, o.em_max_iterations_warm, o.em_tolerance,
               warm_start ? "on" : "off");
  {  // open-loop accuracy on 4 held-out demonstrations (one per task), in trajectory order
    const bench::Dataset held = bench::arm_heldout(steps, 99);
    Prediction p;
    double err = 0.0;
    for (std::size_t i = 0; i < held.size(); ++i) {
      m.predict(&held.x[i * 8], p);
      const double* v = &held.y[i * 2];
      const double c =
          (p.mean[0] * v[0] + p.mean[1] * v[1]) / (std::hypot(p.mean[0], p.mean[1]) * std::hypot(v[0], v[1]) + 1e-300);
      err += std::acos(std::max(-1.0, std::min(1.0, c)));
    }
    m.reset_warm_start();
    std::fprintf(stderr, "arm: held-out open-loop mean angle error %.4f rad over %zu states\n",
                 err / static_cast<double>(held.size()), held.size());
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  const double corner[4][2] = {{-0.6, 0.6}, {0.6, 0.6}, {-0.6, -0.6}, {0.6, -0.6}};
  const bench::FitShape shape = fit_shape(o, 2);  // each framing conditions on its 2 own dims (6, 7 are shared)
  Export ex;
  ex.reserve(calls, o);
  Timing t;
  t.us.reserve(static_cast<std::size_t>(calls));
  t.iterations.reserve(3 * static_cast<std::size_t>(calls));
  t.cold_us.reserve(static_cast<std::size_t>(calls));
  Prediction p;
  double hand[2] = {0, 0}, start[2] = {0, 0}, object[2] = {0, 0};
  int step = steps, rollout = 0;
  long iters = 0;
  for (int c = -warmup; c < calls; ++c) {
    if (step >= steps) {  // a new scene
      const int task = rollout++ % 4;
      start[0] = u(rng);
      start[1] = u(rng);
      object[0] = corner[task][0] + 0.5 * u(rng);
      object[1] = corner[task][1] + 0.5 * u(rng);
      hand[0] = start[0];
      hand[1] = start[1];
      step = 0;
    }
    const auto x = ilogmr::arm::make_state(hand, start, object);
    if (c == 0) alloc::set_in_tick(true);  // count the calls after the warm-up
    const double t0 = now_us();
    const Status s = m.predict(x.data(), p);
    const double t1 = now_us();
    if (c >= 0) {
      t.us.push_back(t1 - t0);
      t.flops += predict_flops(shape, p, true);
      ex.add(x.data(), p, o);
      if (s != Status::kOk) ++t.failures;
      if (!p.framings[0].warm_started || !p.framings[1].warm_started || !p.framings[2].warm_started)
        t.cold_us.push_back(t1 - t0);
      for (int f = 0; f < 3; ++f) {
        iters += p.framings[static_cast<std::size_t>(f)].em_iterations;
        t.iterations.push_back(p.framings[static_cast<std::size_t>(f)].em_iterations);
      }
    }
    const double vx = s == Status::kOk ? p.mean[0] : 0.0, vy = s == Status::kOk ? p.mean[1] : 0.0;
    hand[0] += vx / steps;
    hand[1] += vy / steps;
    ++step;
  }
  alloc::set_in_tick(false);
  t.allocs = static_cast<std::size_t>(alloc::thread_tick_allocations());
  double cold_mean = 0.0;
  for (double v : t.cold_us) cold_mean += v / static_cast<double>(std::max<std::size_t>(1, t.cold_us.size()));
  std::fprintf(stderr,
               "arm: %d calls, %zu failures, EM iterations per framing: mean %.2f, p99 %d; "
               "%zu calls with a k-means++ start (mean %.0f us)\n",
               calls, t.failures, static_cast<double>(iters) / (3.0 * calls), t.iterations_p99(), t.cold_us.size(),
               cold_mean);
  report("arm", t);
  write_export("arm", data, ex, o);
}

// sarcos44k: 44,000 training samples, held-out trajectories queried in shuffled order.
void run_sarcos(int calls, int warmup, bool warm_start) {
  const bench::Dataset train = bench::sarcos_like(44000, 1);
  const bench::Dataset test = bench::sarcos_like(4449, 2);
  Options o;
  o.state_dim = 21;
  o.output_dim = 7;
  o.num_neighbors = 200;
  o.num_components = 2;
  o.warm_start = warm_start;
  apply_overrides(o);
  Model m(o);
  const double tl = now_us();
  load(m, train);
  std::fprintf(
      stderr,
      "sarcos44k: %zu samples loaded in %.0f ms, 1 framing x 21 dims, N=200, M=%d, EM cap %d (warm %d) tol %g, "
      "warm start %s\n",
      m.size(), (now_us() - tl) / 1000.0, o.num_components, o.em_max_iterations, o.em_max_iterations_warm,
      o.em_tolerance, warm_start ? "on" : "off");
  std::vector<std::size_t> order(test.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(3);
  std::shuffle(order.begin(), order.end(), rng);
  // target variance per joint for the nMSE
  std::vector<double> mean(7, 0.0), var(7, 0.0), se(7, 0.0);
  for (std::size_t i = 0; i < test.size(); ++i)
    for (int j = 0; j < 7; ++j)
      mean[static_cast<std::size_t>(j)] +=
          test.y[i * 7 + static_cast<std::size_t>(j)] / static_cast<double>(test.size());
  for (std::size_t i = 0; i < test.size(); ++i)
    for (int j = 0; j < 7; ++j)
      var[static_cast<std::size_t>(j)] +=
          std::pow(test.y[i * 7 + static_cast<std::size_t>(j)] - mean[static_cast<std::size_t>(j)], 2) /
          static_cast<double>(test.size());
  const bench::FitShape shape = fit_shape(o, 21);
  Export ex;
  ex.reserve(calls, o);
  Timing t;
  t.us.reserve(static_cast<std::size_t>(calls));
  t.iterations.reserve(static_cast<std::size_t>(calls));
  Prediction p;
  std::size_t scored = 0;
  long iters = 0;
  for (int c = -warmup; c < calls; ++c) {
    const std::size_t q = order[static_cast<std::size_t>(c + warmup) % order.size()];
    if (c == 0) alloc::set_in_tick(true);  // count the calls after the warm-up
    const double t0 = now_us();
    const Status s = m.predict(&test.x[q * 21], p);
    const double t1 = now_us();
    if (c >= 0) {
      t.us.push_back(t1 - t0);
      t.flops += predict_flops(shape, p, o.compute_single_framing_error);
      ex.add(&test.x[q * 21], p, o);
      if (s != Status::kOk) ++t.failures;
      iters += p.framings[0].em_iterations;
      t.iterations.push_back(p.framings[0].em_iterations);
    }
    if (static_cast<std::size_t>(c + warmup) < order.size()) {
      for (int j = 0; j < 7; ++j)
        se[static_cast<std::size_t>(j)] +=
            std::pow(p.mean[static_cast<std::size_t>(j)] - test.y[q * 7 + static_cast<std::size_t>(j)], 2);
      ++scored;
    }
  }
  alloc::set_in_tick(false);
  t.allocs = static_cast<std::size_t>(alloc::thread_tick_allocations());
  double nmse = 0.0;
  for (int j = 0; j < 7; ++j)
    nmse += se[static_cast<std::size_t>(j)] / static_cast<double>(scored) / var[static_cast<std::size_t>(j)] / 7.0;
  std::fprintf(stderr,
               "sarcos44k: %d calls, %zu failures, EM iterations: mean %.2f, p99 %d; nMSE (mean of 7 joints, %zu test "
               "points) %.4f\n",
               calls, t.failures, static_cast<double>(iters) / calls, t.iterations_p99(), scored, nmse);
  report("sarcos44k", t);
  write_export("sarcos44k", train, ex, o);
}

// The machine's own tail on identical work of a tick's size: a 96 x 96 product (1.8 Mflop, the same
// instructions every time), `reps` times. With --cpu-time, max / p99 is what this machine adds to a
// worst tick whatever the code does (on a virtual machine a vCPU the host preempts keeps its
// thread's CPU clock running).
void reference_jitter(int reps) {
  constexpr int n = 96;
  double sink = 0.0;
  const std::vector<double> us = time_gemm(n, reps, 20, sink);
  const double p99 = us[std::min(us.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(us.size())))];
  std::printf("reference jitter gemm96 reps=%d p50_us=%.1f p99_us=%.1f max_us=%.1f max_over_p99=%.2f\n", reps,
              us[us.size() / 2], p99, us.back(), us.back() / p99);
  std::fprintf(stderr, "reference: Eigen %dx%d double GEMM, the same product %d times (checksum %.3g)\n", n, n, reps,
               sink);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ilogmr-bench: latency of Model::predict (p50/p99/max over many calls after warm-up, and heap "
      "allocations per call) for the paper's arm configuration and a SARCOS-sized regression. "
      "Prints a reference line (the machine's single-core GFLOP/s, an Eigen 256x256 double GEMM timed in the "
      "same run), then one line per case: case=<name> p50_us=<x> p99_us=<x> max_us=<x> allocs_per_call=<n> "
      "flops_per_call=<counted flops, src/bench/flops.hpp> gflops=<x> efficiency=<gflops / reference gflops>"};
  int calls = 10000;
  int warmup = 500;
  bool quick = false;
  bool no_warm = false;
  int reference_reps = 20;
  int jitter_reps = 0;
  std::vector<std::string> cases{"arm", "sarcos44k"};
  app.add_option("--calls", calls, "timed predict() calls per case")->check(CLI::Range(1, 100000000));
  app.add_option("--warmup", warmup, "untimed calls before timing")->check(CLI::Range(0, 100000000));
  app.add_flag("--quick", quick, "1,000 timed calls per case (a smoke run; figures are noisier)");
  app.add_flag("--no-warm-start", no_warm, "start every EM from k-means++");
  app.add_flag("--cpu-time", g_cpu_clock,
               "time with the thread's CPU clock instead of the wall clock (excludes waiting for a core on a "
               "loaded machine; the default wall clock is what a control loop sees)");
  app.add_option("--em-tolerance", g_tol, "override Options::em_tolerance");
  app.add_option("--covariance-regularization", g_reg, "override Options::covariance_regularization");
  app.add_option("--em-max-iterations", g_iters, "override Options::em_max_iterations");
  app.add_option("--em-max-iterations-warm", g_iters_warm, "override Options::em_max_iterations_warm");
  app.add_option("--num-components", g_components, "override each case's M (Options::num_components)")
      ->check(CLI::Range(1, ilogmr::kMaxComponents));
  app.add_option("--case", cases, "cases to run (arm, sarcos44k; none: the reference lines only)")
      ->check(CLI::IsMember({"arm", "sarcos44k", "none"}));
  app.add_option("--reference-reps", reference_reps,
                 "timed repetitions of the reference kernel (Eigen 256x256 double GEMM), run before the cases")
      ->check(CLI::Range(1, 100000));
  app.add_option("--jitter-reps", jitter_reps,
                 "also time one 96x96 GEMM (a tick's work, identical every time) this many times and print its "
                 "p50/p99/max: the machine's own worst-over-p99 on identical work (0: not run)")
      ->check(CLI::Range(0, 100000000));
  app.add_option("--export", g_export,
                 "write each case's stored samples, timed queries, ilogmr's predictions (CSV) and settings into "
                 "this existing folder (tools/bench-peers)")
      ->check(CLI::ExistingDirectory);
  ilogmr::cli::add_version_flag(app, "ilogmr-bench");
  ILOGMR_CLI_PARSE(app, argc, argv);
  if (quick) {
    calls = 1000;
    warmup = 100;
  }
  g_reference_gflops = reference_gemm(reference_reps);
  if (jitter_reps > 0) reference_jitter(jitter_reps);
  for (const auto& c : cases) {
    if (c == "arm") run_arm(calls, warmup, !no_warm);
    if (c == "sarcos44k") run_sarcos(calls, warmup, !no_warm);
  }
  return 0;
}
