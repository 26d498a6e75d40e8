// tools/sarcos: data loading, folds, nMSE, and ilogmr vs the Python reference local GMR
// (tools/py/local_gmr.py: sklearn GaussianMixture + scipy cKDTree) on a slice of SARCOS.
//
// M = 1: a one-component "mixture" is the neighbours' mean and covariance (plus the same
// 1e-4 diagonal), with no EM start to differ, so both must give the same predictions to
// rounding. M = 2: sklearn starts EM from k-means (its own seeding), ilogmr from k-means++
// with warm start, so the fitted local mixtures differ; only the aggregate accuracy (nMSE on
// the slice) must agree. Both tests skip when the SARCOS data folder is absent.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>

#include "sarcos_bench.hpp"
#include "sarcos_data.hpp"
#include "sarcos_report.hpp"

namespace fs = std::filesystem;
using namespace ilogmr::sarcos;

namespace {

std::string data_file() {
  const char* env = std::getenv("ILOGMR_SARCOS_DIR");
  const std::string dir = env != nullptr && *env != '\0' ? env : ILOGMR_SARCOS_DIR;
  return dir + "/sarcos_inv_test.csv.gz";
}

#define SKIP_WITHOUT_DATA()                                                                               \
  do {                                                                                                    \
    if (!fs::exists(data_file())) {                                                                       \
      GTEST_SKIP() << "SARCOS data not found at " << data_file() << " (set ILOGMR_SARCOS_DIR); skipping"; \
    }                                                                                                     \
  } while (0)

const Dataset& sarcos() {
  static const Dataset d = load_csv(data_file());
  return d;
}

fs::path temp_dir() {
  const fs::path p = fs::temp_directory_path() / ("ilogmr_sarcos_test_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

// Runs tools/py/local_gmr.py on one fold slice; returns its predictions (raw units).
std::vector<double> python_local_gmr(int fold, std::size_t queries, int n, int m, const std::string& init = "kmeans") {
  const fs::path out = temp_dir() / ("py_f" + std::to_string(fold) + "_M" + std::to_string(m) + init + ".csv");
  const std::string cmd =
      quote(ILOGMR_PYTHON) + " " + quote(std::string(ILOGMR_SOURCE_DIR) + "/tools/py/local_gmr.py") + " --data " +
      quote(data_file()) + " --fold " + std::to_string(fold) + " --max-queries " + std::to_string(queries) + " --N " +
      std::to_string(n) + " --M " + std::to_string(m) + " --init " + init + " --out " + quote(out.string());
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << "python reference failed: " << cmd;
  if (rc != 0) return {};
  return read_prediction_csv(out.string());
}

CvConfig slice_config(int n, int m, int fold, std::size_t queries) {
  CvConfig c;  // EM settings: benchmark_options(), the same as local_gmr.py's
  c.model.num_neighbors = n;
  c.model.num_components = m;
  c.folds = {fold};
  c.max_queries = queries;
  return c;
}

double target_std(const Dataset& d, Range r, int j) {
  double mean = 0, var = 0;
  for (std::size_t i = r.begin; i < r.end; ++i) mean += d.row(i)[kInputs + j];
  mean /= static_cast<double>(r.size());
  for (std::size_t i = r.begin; i < r.end; ++i) var += std::pow(d.row(i)[kInputs + j] - mean, 2);
  return std::sqrt(var / static_cast<double>(r.size()));
}

}  // namespace

TEST(SarcosData, FoldsAreContiguousAndCoverEveryRow) {
  std::size_t next = 0;
  for (int k = 0; k < 10; ++k) {
    const Range r = fold_range(4449, k, 10);
    EXPECT_EQ(r.begin, next) << "fold " << k;
    EXPECT_GE(r.size(), 444u);
    EXPECT_LE(r.size(), 445u);
    next = r.end;
  }
  EXPECT_EQ(next, 4449u);
  EXPECT_EQ(fold_range(4449, 3, 10).begin, 1334u);  // 3 * 4449 / 10, integer division
  EXPECT_THROW(fold_range(4449, 10, 10), std::invalid_argument);
}

TEST(SarcosData, ParsesCsvAndRejectsMalformedRows) {
  const fs::path p = temp_dir() / "rows.csv";
  {
    std::ofstream o(p);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < kColumns; ++c) o << (c ? "," : "") << r * 100 + c << ".5";
      o << "\n";
    }
  }
  const Dataset d = load_csv(p.string());
  ASSERT_EQ(d.rows(), 3u);
  EXPECT_DOUBLE_EQ(d.row(2)[27], 227.5);
  {
    std::ofstream o(p);
    for (int c = 0; c < kColumns - 1; ++c) o << (c ? "," : "") << c;
    o << "\n";
  }
  EXPECT_THROW(load_csv(p.string()), std::runtime_error);
  {
    std::ofstream o(p);
    for (int c = 0; c < kColumns; ++c) o << (c ? "," : "") << (c == 5 ? "nan" : "1");
    o << "\n";
  }
  EXPECT_THROW(load_csv(p.string()), std::runtime_error);
  EXPECT_THROW(load_csv((temp_dir() / "missing.csv").string()), std::runtime_error);
}

TEST(SarcosData, NmseIsZeroForTruthAndOneForTheMean) {
  Dataset d;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < kColumns; ++c) d.values.push_back(r * (c + 1.0));
  }
  std::vector<double> truth, mean;
  for (int r = 0; r < 4; ++r) {
    for (int j = 0; j < kOutputs; ++j) {
      truth.push_back(d.row(static_cast<std::size_t>(r))[kInputs + j]);
      mean.push_back(1.5 * (kInputs + j + 1.0));
    }
  }
  for (double v : nmse(truth.data(), d, 0, 4)) EXPECT_NEAR(v, 0.0, 1e-15);
  for (double v : nmse(mean.data(), d, 0, 4)) EXPECT_NEAR(v, 1.0, 1e-12);
}

TEST(SarcosData, ReadsTheGpmlTestFile) {
  SKIP_WITHOUT_DATA();
  const Dataset& d = sarcos();
  ASSERT_EQ(d.rows(), 4449u);
  // Torque 1 statistics quoted in the data folder's README.
  const FoldScaler s = FoldScaler::fit(d, Range{0, 0});
  EXPECT_NEAR(s.mean[kInputs], 13.6921, 1e-4);
  EXPECT_NEAR(s.stddev[kInputs], 20.3514, 1e-4);
}

// The input groups' framings: the seven non-empty unions of the three groups of seven inputs
// (positions, velocities, accelerations), each listed once, in ascending order.
TEST(SarcosInputGroups, AreTheSevenUnionsOfPositionsVelocitiesAccelerations) {
  const auto f = input_group_framings();
  ASSERT_EQ(f.size(), 7u);
  std::vector<unsigned> masks;
  for (const auto& dims : f) {
    unsigned mask = 0;
    for (int g = 0; g < 3; ++g) {
      const auto in = std::count_if(dims.begin(), dims.end(), [g](int d) { return d / 7 == g; });
      EXPECT_TRUE(in == 0 || in == 7) << "a framing holds part of group " << g;
      if (in == 7) mask |= 1u << g;
    }
    EXPECT_TRUE(std::is_sorted(dims.begin(), dims.end()));
    EXPECT_EQ(dims.size(), 7u * static_cast<unsigned>(__builtin_popcount(mask)));
    masks.push_back(mask);
  }
  std::sort(masks.begin(), masks.end());
  EXPECT_EQ(masks, (std::vector<unsigned>{1, 2, 3, 4, 5, 6, 7}));
  const ilogmr::Options o = input_group_options(benchmark_options());
  EXPECT_EQ(o.conditioning, ilogmr::Conditioning::kAllDims);
  EXPECT_EQ(o.framing_weight_power, 0.0);
  EXPECT_NO_THROW(o.validate());
}

// The input groups' model against its reference: the plain mean of seven separate one-framing
// models, each searching in one group union and regressing on all 21 inputs.
TEST(SarcosInputGroups, PredictTheMeanOfSevenOneFramingModels) {
  SKIP_WITHOUT_DATA();
  constexpr int kFold = 3, kN = 200;
  constexpr std::size_t kQueries = 40;
  CvConfig groups = slice_config(kN, 1, kFold, kQueries);
  groups.model = input_group_options(groups.model);
  const CvResult g = run_cv(sarcos(), groups, "test input groups");
  ASSERT_EQ(g.failures, 0u);
  std::vector<double> mean(g.predictions.size(), 0.0);
  for (const auto& dims : input_group_framings()) {
    CvConfig one = slice_config(kN, 1, kFold, kQueries);
    one.model.framings = {dims};
    one.model.conditioning = ilogmr::Conditioning::kAllDims;
    const CvResult c = run_cv(sarcos(), one, "test one group");
    ASSERT_EQ(c.predictions.size(), mean.size());
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i] += c.predictions[i] / 7.0;
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < mean.size(); ++i) {
    worst = std::max(worst, std::abs(g.predictions[i] - mean[i]) / std::max(1.0, std::abs(mean[i])));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(SarcosVsPython, OneComponentMatchesToRounding) {
  SKIP_WITHOUT_DATA();
  constexpr int kFold = 3, kN = 200;
  constexpr std::size_t kQueries = 60;
  const auto py = python_local_gmr(kFold, kQueries, kN, 1);
  const CvResult c = run_cv(sarcos(), slice_config(kN, 1, kFold, kQueries), "test M=1");
  ASSERT_EQ(py.size(), c.predictions.size());
  ASSERT_EQ(c.failures, 0u);
  const Range r = c.test_rows[0];
  for (int j = 0; j < kOutputs; ++j) {
    const double sd = target_std(sarcos(), r, j);
    double worst = 0;
    for (std::size_t q = 0; q < kQueries; ++q) {
      worst = std::max(worst, std::abs(c.predictions[q * kOutputs + j] - py[q * kOutputs + j]) / sd);
    }
    EXPECT_LT(worst, 1e-6) << "joint " << j + 1 << ": ilogmr and the Python local GMR differ by " << worst
                           << " target std";
  }
}

struct Aggregate {
  double mean_ilogmr = 0, mean_python = 0;
  std::array<double, kOutputs> ilogmr{}, python{};
};

Aggregate two_component_slice(bool warm_start, const std::string& init) {
  constexpr int kFold = 3, kN = 200;
  constexpr std::size_t kQueries = 150;
  Aggregate a;
  const auto py = python_local_gmr(kFold, kQueries, kN, 2, init);
  CvConfig cfg = slice_config(kN, 2, kFold, kQueries);
  cfg.model.warm_start = warm_start;
  const CvResult c = run_cv(sarcos(), cfg, "test M=2");
  EXPECT_EQ(py.size(), c.predictions.size());
  EXPECT_EQ(c.failures, 0u);
  if (py.size() != c.predictions.size()) return a;
  const Range r = c.test_rows[0];
  a.python = nmse(py.data(), sarcos(), r.begin, r.size());
  a.ilogmr = c.fold_nmse[0];
  a.mean_python = std::accumulate(a.python.begin(), a.python.end(), 0.0) / kOutputs;
  a.mean_ilogmr = std::accumulate(a.ilogmr.begin(), a.ilogmr.end(), 0.0) / kOutputs;
  return a;
}

// Like-for-like EM start: ilogmr without warm start (k-means++ seeding, 5 Lloyd iterations)
// against sklearn with k-means++ seeding.
TEST(SarcosVsPython, TwoComponentsAgreeInAggregateWithKmeansPlusPlusStarts) {
  SKIP_WITHOUT_DATA();
  const Aggregate a = two_component_slice(false, "k-means++");
  EXPECT_LT(std::abs(a.mean_ilogmr - a.mean_python) / a.mean_python, 0.10)
      << "7-joint mean nMSE: ilogmr " << a.mean_ilogmr << ", python " << a.mean_python;
  for (int j = 0; j < kOutputs; ++j) {
    EXPECT_LT(std::abs(a.ilogmr[j] - a.python[j]), 0.25 * a.python[j] + 0.002)
        << "joint " << j + 1 << ": nMSE ilogmr " << a.ilogmr[j] << ", python " << a.python[j];
  }
}

// The benchmark's settings (ilogmr warm start, sklearn's default k-means start): different
// local optima, so only a loose check; on this slice ilogmr's warm start is the more accurate.
TEST(SarcosVsPython, TwoComponentsAgreeLooselyWithDefaultStarts) {
  SKIP_WITHOUT_DATA();
  const Aggregate a = two_component_slice(true, "kmeans");
  EXPECT_LT(std::abs(a.mean_ilogmr - a.mean_python) / a.mean_python, 0.30)
      << "7-joint mean nMSE: ilogmr " << a.mean_ilogmr << ", python " << a.mean_python;
  std::printf("7-joint mean nMSE on the slice: ilogmr %.4f, python %.4f\n", a.mean_ilogmr, a.mean_python);
}
