#include "sarcos_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace ilogmr::sarcos {

namespace {

std::string num(double v, const char* fmt = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

template <typename C>
std::string arr(const C& c) {
  std::string o = "[";
  bool first = true;
  for (const auto& v : c) {
    if (!first) o += ", ";
    first = false;
    o += num(static_cast<double>(v));
  }
  return o + "]";
}

double mean7(const std::array<double, kOutputs>& a) { return std::accumulate(a.begin(), a.end(), 0.0) / kOutputs; }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

double parse_double(const std::string& s, const std::string& where) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw std::runtime_error(where + ": not a number: '" + s + "'");
  }
}

std::string timing_json(const TimingStats& t) {
  return "{\"begin\": " + std::to_string(t.begin) + ", \"end\": " + std::to_string(t.end) +
         ", \"p50_us\": " + num(t.p50) + ", \"p99_us\": " + num(t.p99) + ", \"max_us\": " + num(t.max) +
         ", \"mean_us\": " + num(t.mean) + "}";
}

std::string checkpoints_json(const std::vector<Checkpoint>& cs) {
  std::string o = "[";
  for (std::size_t i = 0; i < cs.size(); ++i) {
    if (i) o += ",\n    ";
    o += "{\"stored\": " + std::to_string(cs[i].stored) + ", \"predict\": " + timing_json(cs[i].predict) +
         ", \"insert\": " + timing_json(cs[i].insert) + ", \"predict_insert\": " + timing_json(cs[i].pair) +
         ", \"predict_insert_cpu\": " + timing_json(cs[i].pair_cpu) + "}";
  }
  return o + "]";
}

std::string grid_json(const std::vector<GridCell>& grid) {
  std::string o = "[";
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const auto& g = grid[i];
    o += std::string(i ? ",\n  " : "\n  ") + "{\"N\": " + std::to_string(g.num_neighbors) +
         ", \"M\": " + std::to_string(g.num_components) + ", \"nmse\": " + arr(g.nmse) +
         ", \"mean_nmse\": " + num(mean7(g.nmse)) + ", \"predict_p50_us\": " + num(g.predict_us_p50) + "}";
  }
  return o + "]";
}

double p50_ms(const std::vector<float>& us) {
  if (us.empty()) return NAN;
  std::vector<float> v = us;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return 1e-3 * static_cast<double>(v[v.size() / 2]);
}

}  // namespace

std::vector<PeerRow> read_peers_tsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<PeerRow> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    const auto f = split(line, '\t');
    const std::string where = path + ":" + std::to_string(line_no);
    if (f.size() != 6 + kOutputs) {
      throw std::runtime_error(where + ": expected " + std::to_string(6 + kOutputs) + " fields, got " +
                               std::to_string(f.size()));
    }
    PeerRow r;
    r.method = f[0];
    r.params = f[1];
    r.note = f[2];
    r.ms_single = parse_double(f[3], where);
    r.ms_batch = parse_double(f[4], where);
    r.fit_s = parse_double(f[5], where);
    for (int j = 0; j < kOutputs; ++j)
      r.nmse[static_cast<std::size_t>(j)] = parse_double(f[6 + static_cast<std::size_t>(j)], where);
    rows.push_back(r);
  }
  return rows;
}

std::vector<double> read_prediction_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<double> v;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto f = split(line, ',');
    if (f.size() != static_cast<std::size_t>(kOutputs)) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected 7 columns");
    }
    for (const auto& s : f) v.push_back(parse_double(s, path + ":" + std::to_string(line_no)));
  }
  return v;
}

void write_json(const Report& r, const std::string& path) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error("cannot write " + path);
  o << "{\n \"data\": " << quote(r.data_path) << ",\n \"rows\": " << r.rows << ",\n \"command\": " << quote(r.command)
    << ",\n \"quick\": " << (r.quick ? "true" : "false") << ",\n \"n_folds\": " << r.n_folds
    << ",\n \"folds\": " << arr(r.folds) << ",\n \"max_queries\": " << r.max_queries
    << ",\n \"covariance_regularization\": " << num(r.model.covariance_regularization)
    << ",\n \"em_tolerance\": " << num(r.model.em_tolerance)
    << ",\n \"em_max_iterations\": " << r.model.em_max_iterations << ",\n \"cores\": " << r.cores
    << ",\n \"loadavg_start\": " << quote(r.load_start) << ",\n \"loadavg_end\": " << quote(r.load_end)
    << ",\n \"standardization\": "
    << quote(
           "protocol A: inputs and outputs standardized with the training fold's mean and population std "
           "before insertion, predictions un-standardized; protocols B and C: raw values, the model "
           "standardizes incrementally (Welford)")
    << ",\n \"tuning_fold\": " << r.tuning_fold << ",\n \"grid\": " << grid_json(r.grid)
    << ",\n \"tuned\": {\"N\": " << r.tuned_n << ", \"M\": " << r.tuned_m
    << "},\n \"input_group_grid\": " << grid_json(r.group_grid) << ",\n \"input_group_tuned\": {\"N\": " << r.group_n
    << ", \"M\": " << r.group_m << "},\n \"ilogmr_cv\": [";
  for (std::size_t i = 0; i < r.cv.size(); ++i) {
    const auto& c = r.cv[i];
    const TimingStats t = timing_stats(c.predict_us, 0, c.predict_us.size());
    o << (i ? ",\n  " : "\n  ") << "{\"label\": " << quote(c.label)
      << ", \"framings\": " << std::max<std::size_t>(1, c.config.model.framings.size())
      << ", \"N\": " << c.config.model.num_neighbors << ", \"M\": " << c.config.model.num_components
      << ", \"nmse\": " << arr(c.nmse) << ", \"mean_nmse\": " << num(c.mean_nmse()) << ", \"nmse_per_fold\": [";
    for (std::size_t k = 0; k < c.fold_nmse.size(); ++k) o << (k ? ", " : "") << arr(c.fold_nmse[k]);
    o << "], \"queries\": " << c.predict_us.size() << ", \"failures\": " << c.failures
      << ", \"predict\": " << timing_json(t) << "}";
  }
  o << "],\n";
  if (r.have_online) {
    o << " \"online\": {\"N\": " << r.online_n << ", \"M\": " << r.online_m << ", \"rows\": " << r.online_rows
      << ", \"scored_from_row\": " << r.online_start << ", \"failures\": " << r.online_failures
      << ", \"nmse\": " << arr(r.online_nmse) << ", \"mean_nmse\": " << num(mean7(r.online_nmse))
      << ",\n   \"bins\": " << checkpoints_json(r.online_bins) << "},\n";
  }
  if (r.have_scale) {
    o << " \"scale\": {\"timing_only\": true, \"N\": " << r.online_n << ", \"M\": " << r.online_m
      << ", \"replicas\": " << r.scale_replicas << ", \"jitter\": " << num(r.scale_jitter)
      << ", \"samples\": " << r.scale_samples << ", \"failures\": " << r.scale_failures
      << ",\n   \"checkpoints\": " << checkpoints_json(r.scale_checkpoints)
      << ",\n   \"bins\": " << checkpoints_json(r.scale_bins) << "},\n";
    o << " \"scale_input_groups\": {\"timing_only\": true, \"N\": " << r.group_n << ", \"M\": " << r.group_m
      << ", \"framings\": " << input_group_framings().size() << ", \"failures\": " << r.group_scale_failures
      << ",\n   \"checkpoints\": " << checkpoints_json(r.group_scale_checkpoints) << "},\n";
  }
  o << " \"agreement\": [";
  for (std::size_t i = 0; i < r.agreement.size(); ++i) {
    const auto& a = r.agreement[i];
    o << (i ? ",\n  " : "\n  ") << "{\"N\": " << a.num_neighbors << ", \"M\": " << a.num_components
      << ", \"nmse_ilogmr\": " << arr(a.nmse_ilogmr) << ", \"nmse_python\": " << arr(a.nmse_python)
      << ", \"rms_diff_over_target_std\": " << arr(a.rms_diff) << ", \"ms_ilogmr\": " << num(a.ms_ilogmr)
      << ", \"ms_python\": " << num(a.ms_python) << ", \"speed_ratio\": " << num(a.speed_ratio)
      << ", \"mean_rel_nmse_diff\": " << num(a.mean_rel_nmse_diff) << ", \"tolerance\": " << num(kAgreeTolerance)
      << ", \"agree\": " << (a.agree ? "true" : "false") << "}";
  }
  o << "],\n \"peers\": " << (r.have_peers && !r.peers_json.empty() ? r.peers_json : std::string("null")) << "\n}\n";
  if (!o) throw std::runtime_error("write failed: " + path);
}

namespace {

// "N=200 M=2 (paper)", "N=200 M=1 (tuned on fold 0)", "7 input-group framings, N=200 M=1 (tuned ...)".
std::string row_parameters(const CvResult& c, int tuning_fold) {
  const std::string nm =
      "N=" + std::to_string(c.config.model.num_neighbors) + " M=" + std::to_string(c.config.model.num_components);
  if (c.label == "input groups") {
    return std::to_string(c.config.model.framings.size()) + " input-group framings, equal weights, " + nm +
           " (tuned on fold " + std::to_string(tuning_fold) + ")";
  }
  if (c.label == "tuned") return nm + " (tuned on fold " + std::to_string(tuning_fold) + ")";
  return nm + " (" + c.label + ")";
}

void write_grid(std::ostream& o, const std::string& title, const std::vector<GridCell>& grid, int tuned_n, int tuned_m,
                int tuning_fold) {
  if (grid.empty()) return;
  o << "## " << title << " on fold " << tuning_fold << " (7-joint mean nMSE; joint 1 in brackets)\n\n| N |";
  std::vector<int> ns, ms;
  for (const auto& g : grid) {
    if (std::find(ns.begin(), ns.end(), g.num_neighbors) == ns.end()) ns.push_back(g.num_neighbors);
    if (std::find(ms.begin(), ms.end(), g.num_components) == ms.end()) ms.push_back(g.num_components);
  }
  for (int m : ms) o << " M=" << m << " |";
  o << "\n|---|";
  for (std::size_t i = 0; i < ms.size(); ++i) o << "---|";
  o << "\n";
  for (int n : ns) {
    o << "| " << n << " |";
    for (int m : ms) {
      auto it = std::find_if(grid.begin(), grid.end(),
                             [&](const GridCell& g) { return g.num_neighbors == n && g.num_components == m; });
      if (it == grid.end()) {
        o << " |";
        continue;
      }
      const bool best = n == tuned_n && m == tuned_m;
      o << " " << (best ? "**" : "") << fixed(mean7(it->nmse), 4) << " (" << fixed(it->nmse[0], 4) << ")"
        << (best ? "**" : "") << " |";
    }
    o << "\n";
  }
  o << "\nTuned: N=" << tuned_n << ", M=" << tuned_m << ".\n\n";
}

void write_scale_table(std::ostream& o, const std::vector<Checkpoint>& checkpoints) {
  o << "| stored | window | predict p50 | predict p99 | insert p50 | insert p99 | insert max "
       "| predict+insert p50 | predict+insert p99 | predict+insert CPU p50 "
       "|\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : checkpoints) {
    o << "| " << c.stored << " | " << c.predict.begin << "-" << c.predict.end << " | " << fixed(c.predict.p50, 1)
      << " | " << fixed(c.predict.p99, 1) << " | " << fixed(c.insert.p50, 1) << " | " << fixed(c.insert.p99, 1) << " | "
      << fixed(c.insert.max, 1) << " | " << fixed(c.pair.p50, 1) << " | " << fixed(c.pair.p99, 1) << " | "
      << fixed(c.pair_cpu.p50, 1) << " |\n";
  }
  o << "\n";
}

// Protocol C's targets for one model's checkpoints.
void write_scale_targets(std::ostream& o, const std::vector<Checkpoint>& cs, const std::string& model) {
  if (cs.empty()) return;
  const auto& first = cs.front();
  const auto& last = cs.back();
  o << "| " << model << ": predict+insert p50 <= 1 ms at " << last.stored << " stored (C) | "
    << fixed(last.pair.p50 / 1e3, 3) << " ms | " << (last.pair.p50 <= 1000.0 ? "yes" : "**no**") << " |\n";
  const double ratio = last.pair.p50 / first.pair.p50;
  o << "| " << model << ": predict+insert p50 at " << last.stored << " / at " << first.stored << " <= 2 (C) | "
    << fixed(ratio, 2) << " | " << (ratio <= 2.0 ? "yes" : "**no**") << " |\n";
  o << "| " << model << ": the same, thread CPU time (insensitive to other load) | "
    << fixed(last.pair_cpu.p50 / 1e3, 3) << " ms; ratio " << fixed(last.pair_cpu.p50 / first.pair_cpu.p50, 2) << " | "
    << (last.pair_cpu.p50 <= 1000.0 && last.pair_cpu.p50 / first.pair_cpu.p50 <= 2.0 ? "yes" : "**no**")
    << " (both) |\n";
}

// Issue targets: every ilogmr row's joint 1 and 7-joint mean against the best peer's (A), and
// protocol C's time per call for both models.
void write_targets(std::ostream& o, const Report& r) {
  o << "## Targets\n\n| target | measured | met |\n|---|---|---|\n";
  if (!r.cv.empty() && r.have_peers) {
    double best_j1 = INFINITY, best_mean = INFINITY;
    std::string name_j1, name_mean;
    for (const auto& p : r.peers) {
      if (p.method == "local-gmr" || p.method == "bindings") continue;  // the same algorithm, not a peer
      if (p.nmse[0] < best_j1) {
        best_j1 = p.nmse[0];
        name_j1 = p.method;
      }
      if (mean7(p.nmse) < best_mean) {
        best_mean = mean7(p.nmse);
        name_mean = p.method;
      }
    }
    for (const auto& c : r.cv) {
      const double j1 = c.nmse[0], mean = c.mean_nmse();
      o << "| joint-1 nMSE of ilogmr (" << c.label << ") below every peer's (A) | " << fixed(j1, 4) << " vs best peer "
        << name_j1 << " " << fixed(best_j1, 4) << " | " << (j1 < best_j1 ? "yes" : "**no**") << " |\n";
      o << "| 7-joint mean nMSE of ilogmr (" << c.label << ") below every peer's (A) | " << fixed(mean, 4)
        << " vs best peer " << name_mean << " " << fixed(best_mean, 4) << " | " << (mean < best_mean ? "yes" : "**no**")
        << " |\n";
    }
  }
  if (r.have_scale) {
    write_scale_targets(o, r.scale_checkpoints, "one framing");
    write_scale_targets(o, r.group_scale_checkpoints, "input groups");
  }
}

}  // namespace

void write_markdown(const Report& r, const std::string& path) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error("cannot write " + path);
  const char* joints_hdr = "| j1 | j2 | j3 | j4 | j5 | j6 | j7 | mean |";
  auto nrow = [&](const std::array<double, kOutputs>& a) {
    std::string s;
    for (double v : a) s += " " + fixed(v, 4) + " |";
    return s + " " + fixed(mean7(a), 4) + " |";
  };
  std::string folds_desc = r.folds.size() == static_cast<std::size_t>(r.n_folds)
                               ? std::to_string(r.n_folds) + " contiguous folds"
                               : "folds " +
                                     [&] {
                                       std::string s;
                                       for (std::size_t i = 0; i < r.folds.size(); ++i)
                                         s += (i ? "," : "") + std::to_string(r.folds[i]);
                                       return s;
                                     }() +
                                     " of " + std::to_string(r.n_folds) + " contiguous folds";
  if (r.max_queries) folds_desc += ", first " + std::to_string(r.max_queries) + " test rows of each";

  o << "# SARCOS inverse dynamics: ILO-GMR and peers\n\n";
  if (r.quick) o << "**QUICK RUN (--quick): reduced folds, queries and grids; not the reported figures.**\n\n";
  o << "Command: `" << r.command << "`  \n"
    << "Data: `" << r.data_path << "`, " << r.rows
    << " rows (the GPML SARCOS *test* file only; the 44,484-row training file is not available), "
       "21 inputs, 7 torques.  \n"
    << "Machine: " << r.cores << " hardware threads, load average (1/5/15 min) " << r.load_start << " at start, "
    << r.load_end << " at end; timings on a shared machine are noisy (p99 especially).\n\n";

  o << "## Protocol A: accuracy, nMSE per joint (" << folds_desc << ")\n\n"
    << "nMSE = MSE / variance of the test fold's targets, averaged over folds. Inputs and outputs are "
       "standardized with the training fold's statistics (the model standardizes again internally: "
       "~identity). One ILO-GMR model predicts all 7 torques: one framing over all 21 inputs (paper, tuned), or the "
       "input groups' seven framings, every union of positions, velocities and accelerations, each "
       "regressing on all 21 inputs, averaged with equal weights. "
       "ms/predict: median wall time of one single-row prediction. Tuned choices (grid below and the "
       "peers' hyperparameters) minimise the 7-joint mean nMSE on fold "
    << r.tuning_fold << " and are then evaluated on every fold, fold " << r.tuning_fold << " included.\n\n";
  o << "| method | parameters " << joints_hdr << " ms/predict | notes |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.cv) {
    o << "| **ilogmr** | " << row_parameters(c, r.tuning_fold) << " |" << nrow(c.nmse) << " "
      << fixed(p50_ms(c.predict_us), 3) << " | C++, this repository"
      << (c.failures ? "; " + std::to_string(c.failures) + " failed predictions counted as the mean" : "") << " |\n";
  }
  for (const auto& p : r.peers) {
    const std::string name = p.method == "local-gmr"  ? "python local-gmr"
                             : p.method == "bindings" ? "**ilogmr** from Python (bindings)"
                                                      : p.method;
    o << "| " << name << " | " << p.params << " |" << nrow(p.nmse) << " " << fixed(p.ms_single, 3) << " | " << p.note
      << " |\n";
  }
  if (!r.have_peers) o << "\n(peers not run: add `--peers`)\n";
  o << "\n";

  if (!r.agreement.empty()) {
    o << "### ilogmr vs the Python local GMR (same algorithm, same N and M, same queries)\n\n"
      << "| N | M | mean nMSE ilogmr | mean nMSE python | relative difference | max RMS(diff)/std(target) "
         "| ms ilogmr | ms python | speed ratio | agree (<= "
      << fixed(100 * kAgreeTolerance, 0) << " %) |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& a : r.agreement) {
      o << "| " << a.num_neighbors << " | " << a.num_components << " | " << fixed(mean7(a.nmse_ilogmr), 4) << " | "
        << fixed(mean7(a.nmse_python), 4) << " | " << fixed(100 * a.mean_rel_nmse_diff, 1) << " % | "
        << fixed(*std::max_element(a.rms_diff.begin(), a.rms_diff.end()), 4) << " | " << fixed(a.ms_ilogmr, 3) << " | "
        << fixed(a.ms_python, 3) << " | " << fixed(a.speed_ratio, 1) << "x | " << (a.agree ? "yes" : "**no**")
        << " |\n";
    }
    o << "\nEM starts differ (sklearn k-means vs ilogmr k-means++ with warm start), so with M >= 2 the "
         "two fit different local mixtures and agree in aggregate only; with M = 1 they agree to rounding "
         "(tests/sarcos_test.cpp).\n\n";
  }

  write_grid(o, "ILO-GMR grid", r.grid, r.tuned_n, r.tuned_m, r.tuning_fold);
  write_grid(o, "ILO-GMR grid with the input groups' framings", r.group_grid, r.group_n, r.group_m, r.tuning_fold);

  if (r.have_online) {
    o << "## Protocol B: online stream (predict, then insert), N=" << r.online_n << " M=" << r.online_m << "\n\n"
      << r.online_rows
      << " rows in file order, raw values (the model standardizes incrementally). nMSE of "
         "the online predictions of rows "
      << r.online_start << ".." << r.online_rows - 1 << " (after the first 10 %):\n\n"
      << "| " << joints_hdr + 2 << "\n|---|---|---|---|---|---|---|---|\n|" << nrow(r.online_nmse) << "\n\n"
      << "Time per call against store size [us]:\n\n"
         "| stored | predict p50 | predict p99 | insert p50 | insert p99 | insert max |\n|---|---|---|---|---|---|\n";
    for (const auto& b : r.online_bins) {
      o << "| " << b.predict.begin << "-" << b.predict.end << " | " << fixed(b.predict.p50, 1) << " | "
        << fixed(b.predict.p99, 1) << " | " << fixed(b.insert.p50, 1) << " | " << fixed(b.insert.p99, 1) << " | "
        << fixed(b.insert.max, 1) << " |\n";
    }
    o << "\n";
  }

  if (r.have_scale) {
    o << "## Protocol C: scale (TIMING ONLY), N=" << r.online_n << " M=" << r.online_m << "\n\n"
      << "The " << r.rows << " rows replicated " << r.scale_replicas << " times with Gaussian jitter of "
      << fixed(100 * r.scale_jitter, 0) << " % of each column's std (" << r.scale_samples
      << " samples), streamed predict-then-insert. Replicas are not new data: no accuracy is claimed. "
         "Windows of calls around each store size [us]:\n\n";
    write_scale_table(o, r.scale_checkpoints);
    o << "The same stream through the input groups' model (" << input_group_framings().size()
      << " framings, N=" << r.group_n << " M=" << r.group_m << "):\n\n";
    write_scale_table(o, r.group_scale_checkpoints);
  }

  write_targets(o, r);
  o << "\nTargets are judged on wall time, as measured on this shared machine.\n";
  o << "\nCaveats: only the GPML test file exists here, so every method is trained and scored on disjoint "
       "contiguous blocks of those 4449 rows (not the paper's 44,484/4449 split); contiguous folds of a "
       "time-ordered trajectory make some folds extrapolate, and joints with small variance in a fold get "
       "large nMSE. Peer timings are Python (one BLAS thread), ilogmr's are C++.\n";
  if (!o) throw std::runtime_error("write failed: " + path);
}

}  // namespace ilogmr::sarcos
