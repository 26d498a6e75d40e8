// ilogmr-sarcos: the SARCOS inverse-dynamics benchmark of ILO-GMR (protocols A, B, C) and,
// with --peers, the Python peers on the same folds, merged into one JSON / markdown report.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/app.hpp"
#include "cli/model_flags.hpp"
#include "sarcos_bench.hpp"
#include "sarcos_data.hpp"
#include "sarcos_report.hpp"

namespace fs = std::filesystem;
using namespace ilogmr::sarcos;

namespace {

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string default_data_path() {
  const char* env = std::getenv("ILOGMR_SARCOS_DIR");
  const std::string dir = env != nullptr && *env != '\0' ? env : ILOGMR_DEFAULT_SARCOS_DIR;
  return dir + "/sarcos_inv_test.csv.gz";
}

std::string num_arg(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  if (!(in >> a >> b >> c)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f %.2f %.2f", a, b, c);
  return buf;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

GridCell grid_cell(const CvResult& c) {
  GridCell g;
  g.num_neighbors = c.config.model.num_neighbors;
  g.num_components = c.config.model.num_components;
  g.nmse = c.nmse;
  g.predict_us_p50 = timing_stats(c.predict_us, 0, c.predict_us.size()).p50;
  return g;
}

// The timings of calls b..e of a stream, reported at `stored` samples.
Checkpoint window(const StreamResult& s, std::size_t stored, std::size_t b, std::size_t e) {
  Checkpoint c;
  c.stored = stored;
  c.predict = timing_stats(s.predict_us, b, e);
  c.insert = timing_stats(s.insert_us, b, e);
  c.pair = pair_stats(s.predict_us, s.insert_us, b, e);
  c.pair_cpu = timing_stats(s.pair_cpu_us, b, e);
  return c;
}

std::vector<Checkpoint> bins(const StreamResult& s, std::size_t width) {
  std::vector<Checkpoint> out;
  for (std::size_t b = 0; b < s.samples; b += width) {
    const std::size_t e = std::min(s.samples, b + width);
    out.push_back(window(s, (b + e) / 2, b, e));
  }
  return out;
}

Agreement compare(const CvResult& c, const PeerRow& py, const std::vector<double>& py_pred, const Dataset& data) {
  if (py_pred.size() != c.predictions.size()) {
    throw std::runtime_error("python local GMR returned " + std::to_string(py_pred.size() / kOutputs) +
                             " predictions, ilogmr " + std::to_string(c.predictions.size() / kOutputs) +
                             ": the folds differ");
  }
  Agreement a;
  a.num_neighbors = c.config.model.num_neighbors;
  a.num_components = c.config.model.num_components;
  a.nmse_ilogmr = c.nmse;
  a.nmse_python = py.nmse;
  const std::size_t q = c.predictions.size() / kOutputs;
  for (int j = 0; j < kOutputs; ++j) {
    double mean = 0, var = 0, d2 = 0;
    std::size_t k = 0;
    for (const Range& r : c.test_rows) {
      for (std::size_t i = r.begin; i < r.end; ++i, ++k) {
        mean += data.row(i)[kInputs + j];
        const double d = c.predictions[k * kOutputs + static_cast<std::size_t>(j)] -
                         py_pred[k * kOutputs + static_cast<std::size_t>(j)];
        d2 += d * d;
      }
    }
    mean /= static_cast<double>(q);
    for (const Range& r : c.test_rows) {
      for (std::size_t i = r.begin; i < r.end; ++i) {
        const double t = data.row(i)[kInputs + j] - mean;
        var += t * t;
      }
    }
    a.rms_diff[static_cast<std::size_t>(j)] = std::sqrt(d2 / std::max(var, 1e-300));
  }
  a.ms_ilogmr = 1e-3 * timing_stats(c.predict_us, 0, c.predict_us.size()).p50;
  a.ms_python = py.ms_single;
  a.speed_ratio = a.ms_python / a.ms_ilogmr;
  double mi = 0, mp = 0;
  for (int j = 0; j < kOutputs; ++j) {
    mi += a.nmse_ilogmr[static_cast<std::size_t>(j)];
    mp += a.nmse_python[static_cast<std::size_t>(j)];
  }
  a.mean_rel_nmse_diff = std::abs(mi - mp) / mp;
  a.agree = a.mean_rel_nmse_diff <= kAgreeTolerance;
  return a;
}

CvConfig cv_config(const ilogmr::Options& model, int n, int m, int n_folds, std::vector<int> folds,
                   std::size_t max_queries) {
  CvConfig c;
  c.model = model;
  c.model.num_neighbors = n;
  c.model.num_components = m;
  c.n_folds = n_folds;
  c.folds = std::move(folds);
  c.max_queries = max_queries;
  return c;
}

struct Tuning {
  std::vector<GridCell> cells;
  int n = 0, m = 0;  // the cell with the least 7-joint mean nMSE
};

// Protocol A's N x M grid for `model` on the tuning fold.
Tuning tune(const Dataset& data, const ilogmr::Options& model, const Report& rep, const std::vector<int>& grid_n,
            const std::vector<int>& grid_m, const std::string& what) {
  Tuning t;
  double best = INFINITY;
  for (int n : grid_n) {
    for (int m : grid_m) {
      const CvConfig cfg = cv_config(model, n, m, rep.n_folds, {rep.tuning_fold}, rep.max_queries);
      const CvResult c = run_cv(
          data, cfg,
          what + " fold " + std::to_string(rep.tuning_fold) + " N=" + std::to_string(n) + " M=" + std::to_string(m));
      t.cells.push_back(grid_cell(c));
      if (c.mean_nmse() < best) {
        best = c.mean_nmse();
        t.n = n;
        t.m = m;
      }
    }
  }
  return t;
}

CvResult labelled(CvResult c, std::string label) {
  c.label = std::move(label);
  return c;
}

// Protocol A: the grids on the tuning fold (one framing, then the input groups' framings), then
// the fixed pair, the tuned pair when it differs, and the input groups at their tuned pair.
void run_protocol_a(const Dataset& data, const ilogmr::Options& model, bool no_grid, Report& rep) {
  const int fixed_n = model.num_neighbors, fixed_m = model.num_components;
  const ilogmr::Options groups = ilogmr::sarcos::input_group_options(model);
  const std::vector<int> grid_n = rep.quick ? std::vector<int>{50, 200} : std::vector<int>{50, 100, 200, 400};
  const std::vector<int> grid_m = rep.quick ? std::vector<int>{1, 2} : std::vector<int>{1, 2, 3};
  if (!no_grid) {
    Tuning t = tune(data, model, rep, grid_n, grid_m, "A grid");
    rep.grid = std::move(t.cells);
    rep.tuned_n = t.n;
    rep.tuned_m = t.m;
    Tuning g = tune(data, groups, rep, grid_n, grid_m, "A input-group grid");
    rep.group_grid = std::move(g.cells);
    rep.group_n = g.n;
    rep.group_m = g.m;
  }
  auto pair = [](int n, int m) { return "N=" + std::to_string(n) + " M=" + std::to_string(m); };
  rep.cv.push_back(labelled(run_cv(data, cv_config(model, fixed_n, fixed_m, rep.n_folds, rep.folds, rep.max_queries),
                                   "A " + pair(fixed_n, fixed_m)),
                            fixed_n == 200 && fixed_m == 2 ? "paper" : "fixed"));
  if (rep.tuned_n != fixed_n || rep.tuned_m != fixed_m) {
    rep.cv.push_back(
        labelled(run_cv(data, cv_config(model, rep.tuned_n, rep.tuned_m, rep.n_folds, rep.folds, rep.max_queries),
                        "A tuned " + pair(rep.tuned_n, rep.tuned_m)),
                 "tuned"));
  }
  rep.cv.push_back(
      labelled(run_cv(data, cv_config(groups, rep.group_n, rep.group_m, rep.n_folds, rep.folds, rep.max_queries),
                      "A input groups " + pair(rep.group_n, rep.group_m)),
               "input groups"));
}

// Protocol C's windows of calls around each store size.
std::vector<Checkpoint> scale_checkpoints(const StreamResult& s, bool quick) {
  std::vector<std::size_t> marks = {4000, 11000, 22000, 44000};
  marks.erase(std::remove_if(marks.begin(), marks.end(), [&](std::size_t m) { return m >= s.samples; }), marks.end());
  if (quick) marks = {4000, std::min<std::size_t>(8000, s.samples - 1)};
  const std::size_t half = 250;
  std::vector<Checkpoint> out;
  for (std::size_t m : marks) {
    const std::size_t e = std::min(s.samples, m + half);
    out.push_back(window(s, m, e >= 2 * half ? e - 2 * half : 0, e));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "SARCOS inverse-dynamics benchmark of ILO-GMR.\n"
      "  A: 10-fold CV on contiguous folds (nMSE per joint), with an N x M grid tuned on fold 0, for one\n"
      "     framing over all 21 inputs and for the input groups' seven framings (every union of the\n"
      "     positions, velocities and accelerations, averaged);\n"
      "  B: online stream, predict then insert (nMSE after the first 10 %, time vs store size);\n"
      "  C: timing only, rows replicated 10x with 1 % jitter (time per predict and insert at 4k..44k),\n"
      "     for both models.\n"
      "Writes DIR/sarcos.json, DIR/sarcos.md and PNG plots (tools/py/sarcos_plots.py).\n"
      "--peers also runs tools/py/sarcos_peers.py (linear, k-NN, GPR, nu-SVR, global GMR, Python\n"
      "local GMR) on the same folds and merges them into the same table."};
  std::string data_path = default_data_path();
  std::string out_dir = "out/sarcos";
  std::string python = ILOGMR_DEFAULT_PYTHON;
  std::string py_dir = std::string(ILOGMR_SOURCE_DIR) + "/tools/py";
  std::string protocols = "ABC";
  std::string peers_from;
  bool quick = false, peers = false, no_plots = false, no_grid = false;
  int n_folds = 10, replicas = 10, jobs = 2;
  double jitter = 0.01;
  ilogmr::Options model = benchmark_options();
  unsigned long long seed = 1;
  app.add_option("--data", data_path, "SARCOS CSV, 28 columns, no header (.csv or .csv.gz)")->capture_default_str();
  app.add_option("--out", out_dir, "output folder")->capture_default_str();
  app.add_flag("--quick", quick,
               "small run for tests: folds 0 and 5, 100 queries each, 2x2 grid, "
               "B on 1500 rows, C with 2 replicas");
  app.add_flag("--peers", peers, "also run the Python peers on the same folds (about 10 min)");
  app.add_option("--peers-from", peers_from,
                 "merge the peers of an earlier --peers run (its DIR/peers folder) instead of running them; "
                 "the folds and --quick must match")
      ->check(CLI::ExistingDirectory);
  app.add_option("--protocols", protocols, "which protocols to run, any of A, B, C")->capture_default_str();
  app.add_flag("--no-grid", no_grid,
               "skip the N x M grid (A runs --num-neighbors, --num-components only: the paper's N=200, M=2)");
  app.add_flag("--no-plots", no_plots, "do not run tools/py/sarcos_plots.py");
  app.add_option("--folds", n_folds, "number of contiguous folds")->capture_default_str()->check(CLI::Range(2, 100));
  app.add_option("--replicas", replicas, "protocol C: copies of the data")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--jitter", jitter, "protocol C: noise sd as a fraction of each column's std")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  // N and M: the fixed pair of protocol A (beside the grid's tuned one) and of B and C; the ridge and
  // the EM tolerance also go to the Python local GMR.
  ilogmr::cli::add_model_flags(app, model);
  app.add_option("--seed", seed, "protocol C: jitter seed")->capture_default_str();
  app.add_option("--python", python, "Python of the project venv (peers and plots)")->capture_default_str();
  app.add_option("--py-dir", py_dir, "folder of sarcos_peers.py and sarcos_plots.py")->capture_default_str();
  app.add_option("--jobs", jobs, "peers: parallel per-joint fits")->capture_default_str()->check(CLI::Range(1, 64));
  ilogmr::cli::add_version_flag(app, "ilogmr-sarcos");
  ILOGMR_CLI_PARSE(app, argc, argv);

  std::string command = "ilogmr-sarcos";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];

  try {
    for (char c : protocols) {
      if (c != 'A' && c != 'B' && c != 'C')
        throw std::runtime_error("--protocols: unknown protocol '" + std::string(1, c) + "'");
    }
    const bool run_a = protocols.find('A') != std::string::npos;
    const bool run_b = protocols.find('B') != std::string::npos;
    const bool run_c = protocols.find('C') != std::string::npos;
    fs::create_directories(out_dir);
    const Dataset data = load_csv(data_path);
    std::fprintf(stderr, "ilogmr-sarcos: %zu rows from %s\n", data.rows(), data_path.c_str());

    Report rep;
    rep.data_path = fs::weakly_canonical(data_path).string();
    rep.command = command;
    rep.rows = data.rows();
    rep.cores = std::thread::hardware_concurrency();
    rep.load_start = load_average();
    rep.quick = quick;
    rep.model = model;
    rep.n_folds = n_folds;
    if (quick) {
      rep.folds = {0, n_folds / 2};
      rep.max_queries = 100;
      replicas = std::min(replicas, 2);
    } else {
      for (int k = 0; k < n_folds; ++k) rep.folds.push_back(k);
    }
    rep.tuning_fold = rep.folds.front();
    const int fixed_n = model.num_neighbors, fixed_m = model.num_components;
    rep.tuned_n = fixed_n;
    rep.tuned_m = fixed_m;

    // Without protocol A's grid (--no-grid, or C alone) the input groups run at --num-neighbors and
    // M = 1, their grid's pick on fold 0 (tools/runner/EXPERIMENTS.md, 2026-12-24 · input groups).
    rep.group_n = fixed_n;
    rep.group_m = 1;
    if (run_a) run_protocol_a(data, model, no_grid, rep);

    rep.online_n = fixed_n;
    rep.online_m = fixed_m;
    if (run_b) {
      Dataset stream = data;
      if (quick) stream.values.resize(std::min(stream.values.size(), std::size_t{1500} * kColumns));
      const StreamResult s = run_stream(stream, model, "B online");
      rep.have_online = true;
      rep.online_rows = s.samples;
      rep.online_start = s.samples / 10;
      rep.online_failures = s.failures;
      rep.online_nmse = nmse(s.predictions.data() + rep.online_start * kOutputs, stream, rep.online_start,
                             s.samples - rep.online_start);
      rep.online_bins = bins(s, std::max<std::size_t>(1, (s.samples + 9) / 10));
    }

    if (run_c) {
      const Dataset big = replicate_with_jitter(data, replicas, jitter, seed);
      const StreamResult s = run_stream(big, model, "C scale (timing only)");
      rep.have_scale = true;
      rep.scale_replicas = replicas;
      rep.scale_jitter = jitter;
      rep.scale_samples = s.samples;
      rep.scale_failures = s.failures;
      rep.scale_checkpoints = scale_checkpoints(s, quick);
      rep.scale_bins = bins(s, 1000);
      ilogmr::Options groups = ilogmr::sarcos::input_group_options(model);
      groups.num_neighbors = rep.group_n;
      groups.num_components = rep.group_m;
      const StreamResult g = run_stream(big, groups, "C scale, input groups (timing only)");
      rep.group_scale_failures = g.failures;
      rep.group_scale_checkpoints = scale_checkpoints(g, quick);
    }

    if (peers && !peers_from.empty()) throw std::runtime_error("--peers and --peers-from exclude each other");
    if (peers || !peers_from.empty()) {
      const std::string peers_dir = peers_from.empty() ? out_dir + "/peers" : peers_from;
      fs::create_directories(peers_dir);
      std::string folds_arg;
      for (std::size_t i = 0; i < rep.folds.size(); ++i) folds_arg += (i ? "," : "") + std::to_string(rep.folds[i]);
      std::string local = std::to_string(fixed_n) + ":" + std::to_string(fixed_m);
      if (rep.tuned_n != fixed_n || rep.tuned_m != fixed_m) {
        local += "," + std::to_string(rep.tuned_n) + ":" + std::to_string(rep.tuned_m);
      }
      const std::string cmd =
          shell_quote(python) + " " + shell_quote(py_dir + "/sarcos_peers.py") + " --data " + shell_quote(data_path) +
          " --out " + shell_quote(peers_dir) + " --n-folds " + std::to_string(n_folds) + " --folds " + folds_arg +
          " --max-queries " + std::to_string(rep.max_queries) + " --local " + local + " --reg-covar " +
          num_arg(model.covariance_regularization) + " --tol " + num_arg(model.em_tolerance) + " --em-max-iterations " +
          std::to_string(model.em_max_iterations) + " --jobs " + std::to_string(jobs) + (quick ? " --quick" : "");
      if (peers_from.empty()) {
        std::fprintf(stderr, "ilogmr-sarcos: running peers: %s\n", cmd.c_str());
        const int rc = std::system(cmd.c_str());
        if (rc != 0) throw std::runtime_error("peers script failed (exit status " + std::to_string(rc) + ")");
      } else {
        std::fprintf(stderr, "ilogmr-sarcos: merging the peers of %s\n", peers_dir.c_str());
      }
      rep.have_peers = true;
      rep.peers = read_peers_tsv(peers_dir + "/peers.tsv");
      rep.peers_json = read_text(peers_dir + "/peers.json");
      for (const auto& p : rep.peers) {
        if (p.method != "local-gmr") continue;
        int n = 0, m = 0;
        if (std::sscanf(p.params.c_str(), "N=%d M=%d", &n, &m) != 2) continue;
        for (const auto& c : rep.cv) {
          if (!c.config.model.framings.empty()) continue;  // the Python local GMR has one framing
          if (c.config.model.num_neighbors != n || c.config.model.num_components != m) continue;
          const auto py_pred =
              read_prediction_csv(peers_dir + "/local_gmr_N" + std::to_string(n) + "_M" + std::to_string(m) + ".csv");
          rep.agreement.push_back(compare(c, p, py_pred, data));
        }
      }
    }

    rep.load_end = load_average();
    const std::string json_path = out_dir + "/sarcos.json";
    const std::string md_path = out_dir + "/sarcos.md";
    write_json(rep, json_path);
    write_markdown(rep, md_path);
    std::fprintf(stderr, "ilogmr-sarcos: wrote %s and %s\n", json_path.c_str(), md_path.c_str());
    if (!no_plots) {
      const std::string cmd = shell_quote(python) + " " + shell_quote(py_dir + "/sarcos_plots.py") + " --json " +
                              shell_quote(json_path) + " --out " + shell_quote(out_dir);
      if (std::system(cmd.c_str()) != 0) {
        std::fprintf(stderr, "ilogmr-sarcos: warning: plots failed (%s); the JSON and markdown are complete\n",
                     cmd.c_str());
      }
    }
    std::fputs(read_text(md_path).c_str(), stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ilogmr-sarcos: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
