#include "sarcos_bench.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <stdexcept>

#include "ilogmr/model.hpp"

namespace ilogmr::sarcos {

Options benchmark_options() {
  Options o;
  o.state_dim = kInputs;
  o.output_dim = kOutputs;
  o.num_neighbors = 200;
  o.num_components = 2;
  o.em_max_iterations = 50;
  return o;  // framings empty: one framing over all 21 inputs
}

std::vector<std::vector<int>> input_group_framings() {
  std::vector<std::vector<int>> out;
  for (unsigned mask : {1u, 2u, 4u, 3u, 5u, 6u, 7u}) {  // singles, pairs, all: the order of the docs
    std::vector<int> f;
    for (int g = 0; g < 3; ++g) {
      if ((mask >> g & 1u) == 0) continue;
      for (int j = 0; j < 7; ++j) f.push_back(7 * g + j);
    }
    out.push_back(f);
  }
  return out;
}

Options input_group_options(Options o) {
  o.framings = input_group_framings();
  o.conditioning = Conditioning::kAllDims;
  o.framing_weight_power = 0.0;
  return o;
}

namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

Options with_capacity(Options o, std::size_t capacity) {
  o.capacity = capacity;
  return o;
}

// Thread CPU time [us]: unaffected by time spent descheduled on a loaded machine.
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

float elapsed_us(std::chrono::steady_clock::time_point t0, std::chrono::steady_clock::time_point t1) {
  return std::chrono::duration<float, std::micro>(t1 - t0).count();
}

}  // namespace

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total), start_s_(now_s()), tty_(isatty(STDERR_FILENO) != 0) {}

void Progress::update(std::size_t done) {
  const double t = now_s();
  if (tty_) {
    if (t - last_s_ < 0.2 && done < total_) return;
    last_s_ = t;
    std::fprintf(stderr, "\r%s: %zu/%zu (%.0f%%, %.1f s)   ", label_.c_str(), done, total_,
                 total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0, t - start_s_);
  } else {
    const int decile = total_ ? static_cast<int>(10 * done / total_) : 10;
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %zu/%zu (%.1f s)\n", label_.c_str(), done, total_, t - start_s_);
  }
  std::fflush(stderr);
}

void Progress::finish() {
  std::fprintf(stderr, "%s%s: done, %zu in %.1f s\n", tty_ ? "\r" : "", label_.c_str(), total_, now_s() - start_s_);
  std::fflush(stderr);
}

double CvResult::mean_nmse() const { return std::accumulate(nmse.begin(), nmse.end(), 0.0) / kOutputs; }

CvResult run_cv(const Dataset& data, const CvConfig& config, const std::string& label) {
  CvResult res;
  res.config = config;
  res.folds = config.folds;
  if (res.folds.empty()) {
    for (int k = 0; k < config.n_folds; ++k) res.folds.push_back(k);
  }
  const std::size_t n = data.rows();
  std::size_t total = 0;
  for (int k : res.folds) {
    Range test = fold_range(n, k, config.n_folds);
    if (config.max_queries > 0) test.end = std::min(test.end, test.begin + config.max_queries);
    res.test_rows.push_back(test);
    total += test.size();
  }
  Progress progress(label, total);
  std::size_t done = 0;
  std::array<double, kColumns> z{};
  for (std::size_t f = 0; f < res.folds.size(); ++f) {
    const Range fold = fold_range(n, res.folds[f], config.n_folds);
    const Range test = res.test_rows[f];
    const FoldScaler scaler = FoldScaler::fit(data, fold);
    Model model(with_capacity(config.model, n - fold.size() + 16));
    for (std::size_t i = 0; i < n; ++i) {
      if (i >= fold.begin && i < fold.end) continue;
      scaler.standardize(data.row(i), z.data());
      const Status s = model.insert(z.data(), z.data() + kInputs);
      if (s != Status::kOk) {
        throw std::runtime_error(std::string("insert failed: ") + to_string(s));
      }
    }
    const std::size_t first = res.predictions.size() / kOutputs;
    res.predictions.resize(res.predictions.size() + test.size() * kOutputs);
    Prediction pred;
    for (std::size_t i = test.begin; i < test.end; ++i) {
      scaler.standardize(data.row(i), z.data());
      const auto t0 = std::chrono::steady_clock::now();
      const Status s = model.predict(z.data(), pred);
      const auto t1 = std::chrono::steady_clock::now();
      res.predict_us.push_back(elapsed_us(t0, t1));
      double* out = res.predictions.data() + (first + i - test.begin) * kOutputs;
      for (int j = 0; j < kOutputs; ++j) {
        // A failed prediction counts as the training mean (standardized 0).
        out[j] = scaler.output_raw(j, s == Status::kOk ? pred.mean[static_cast<std::size_t>(j)] : 0.0);
      }
      if (s != Status::kOk) ++res.failures;
      progress.update(++done);
    }
    res.fold_nmse.push_back(nmse(res.predictions.data() + first * kOutputs, data, test.begin, test.size()));
  }
  for (int j = 0; j < kOutputs; ++j) {
    double s = 0.0;
    for (const auto& fn : res.fold_nmse) s += fn[static_cast<std::size_t>(j)];
    res.nmse[static_cast<std::size_t>(j)] = s / static_cast<double>(res.fold_nmse.size());
  }
  progress.finish();
  return res;
}

StreamResult run_stream(const Dataset& data, const Options& options, const std::string& label) {
  StreamResult res;
  res.num_neighbors = options.num_neighbors;
  res.num_components = options.num_components;
  res.samples = data.rows();
  Model model(with_capacity(options, data.rows() + 16));
  res.predictions.assign(data.rows() * kOutputs, 0.0);
  res.predict_us.resize(data.rows());
  res.insert_us.resize(data.rows());
  res.pair_cpu_us.resize(data.rows());
  Progress progress(label, data.rows());
  Prediction pred;
  for (std::size_t i = 0; i < data.rows(); ++i) {
    const double* r = data.row(i);
    const double c0 = thread_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = model.predict(r, pred);
    const auto t1 = std::chrono::steady_clock::now();
    const Status si = model.insert(r, r + kInputs);
    const auto t2 = std::chrono::steady_clock::now();
    res.pair_cpu_us[i] = static_cast<float>(thread_cpu_us() - c0);
    if (si != Status::kOk) throw std::runtime_error(std::string("insert failed: ") + to_string(si));
    res.predict_us[i] = elapsed_us(t0, t1);
    res.insert_us[i] = elapsed_us(t1, t2);
    if (s == Status::kOk) {
      for (int j = 0; j < kOutputs; ++j) {
        res.predictions[i * kOutputs + static_cast<std::size_t>(j)] = pred.mean[static_cast<std::size_t>(j)];
      }
    } else {
      ++res.failures;  // the empty store (row 0) at least; prediction left at 0
    }
    progress.update(i + 1);
  }
  progress.finish();
  return res;
}

Dataset replicate_with_jitter(const Dataset& data, int replicas, double jitter, std::uint64_t seed) {
  const FoldScaler stats = FoldScaler::fit(data, Range{0, 0});
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Dataset out;
  out.values.reserve(data.values.size() * static_cast<std::size_t>(replicas));
  for (int r = 0; r < replicas; ++r) {
    for (std::size_t i = 0; i < data.rows(); ++i) {
      for (int c = 0; c < kColumns; ++c) {
        out.values.push_back(data.row(i)[c] + jitter * stats.stddev[static_cast<std::size_t>(c)] * gauss(rng));
      }
    }
  }
  return out;
}

namespace {
TimingStats stats_of(std::vector<float> v, std::size_t begin, std::size_t end) {
  TimingStats s;
  s.begin = begin;
  s.end = end;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto pct = [&](double q) {
    const auto idx = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return static_cast<double>(v[std::min(v.size() - 1, idx == 0 ? 0 : idx - 1)]);
  };
  s.p50 = pct(0.50);
  s.p99 = pct(0.99);
  s.max = v.back();
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  return s;
}
}  // namespace

TimingStats timing_stats(const std::vector<float>& us, std::size_t begin, std::size_t end) {
  end = std::min(end, us.size());
  begin = std::min(begin, end);
  return stats_of(std::vector<float>(us.begin() + static_cast<long>(begin), us.begin() + static_cast<long>(end)), begin,
                  end);
}

TimingStats pair_stats(const std::vector<float>& a, const std::vector<float>& b, std::size_t begin, std::size_t end) {
  end = std::min({end, a.size(), b.size()});
  begin = std::min(begin, end);
  std::vector<float> v;
  v.reserve(end - begin);
  for (std::size_t i = begin; i < end; ++i) v.push_back(a[i] + b[i]);
  return stats_of(std::move(v), begin, end);
}

}  // namespace ilogmr::sarcos
