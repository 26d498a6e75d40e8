// Results of an ilogmr-sarcos run and their JSON / markdown forms.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "sarcos_bench.hpp"

namespace ilogmr::sarcos {

//! One peer method's row, read from tools/py/sarcos_peers.py's peers.tsv.
struct PeerRow {
  std::string method, params, note;
  double ms_single = 0;                 //!< [ms] median predict() of one row
  double ms_batch = 0;                  //!< [ms] whole-fold predict time per row
  double fit_s = 0;                     //!< [s] total fit time over the folds
  std::array<double, kOutputs> nmse{};  //!< [-] per joint, mean over folds
};
//! Parses peers.tsv; throws std::runtime_error on a malformed line.
std::vector<PeerRow> read_peers_tsv(const std::string& path);

//! Reads a CSV of kOutputs columns (the Python local GMR's predictions).
std::vector<double> read_prediction_csv(const std::string& path);

//! One cell of the N x M grid on the tuning fold.
struct GridCell {
  int num_neighbors = 0, num_components = 0;
  std::array<double, kOutputs> nmse{};  //!< [-] on the tuning fold
  double predict_us_p50 = 0;            //!< [us]
};

//! ilogmr vs the Python local GMR at the same N, M on the same queries.
struct Agreement {
  int num_neighbors = 0, num_components = 0;
  std::array<double, kOutputs> nmse_ilogmr{}, nmse_python{};
  std::array<double, kOutputs> rms_diff{};  //!< [-] RMS(ilogmr - python) / std of the targets
  double ms_ilogmr = 0, ms_python = 0;      //!< [ms] median per predict
  double speed_ratio = 0;                   //!< [-] ms_python / ms_ilogmr
  double mean_rel_nmse_diff = 0;            //!< [-] |mean nMSE ilogmr - python| / python
  bool agree = false;                       //!< mean_rel_nmse_diff <= kAgreeTolerance
};
inline constexpr double kAgreeTolerance = 0.10;  //!< [-] relative, on the 7-joint mean nMSE

//! Store-size window with timing percentiles.
struct Checkpoint {
  std::size_t stored = 0;             //!< [-] nominal store size
  TimingStats predict, insert, pair;  //!< wall time
  TimingStats pair_cpu;               //!< thread CPU time of predict + insert
};

struct Report {
  std::string data_path, command;
  unsigned cores = 0;                //!< [-] hardware threads
  std::string load_start, load_end;  //!< /proc/loadavg (1, 5, 15 min) at start and end
  std::size_t rows = 0;
  bool quick = false;
  Options
      model;  //!< the model of the fixed N, M runs; its EM settings are every ilogmr run's (and the Python local GMR's)
  int n_folds = 10;
  std::vector<int> folds;
  std::size_t max_queries = 0;
  int tuning_fold = 0;
  std::vector<GridCell> grid;
  int tuned_n = 0, tuned_m = 0;
  std::vector<GridCell> group_grid;  //!< the same grid with the input groups' framings
  int group_n = 0, group_m = 0;      //!< the input groups' tuned N, M (the fixed pair without a grid)
  std::vector<CvResult> cv;          //!< paper (N=200, M=2); tuned, when different; input groups
  bool have_online = false;
  std::size_t online_rows = 0, online_start = 0, online_failures = 0;
  int online_n = 0, online_m = 0;
  std::array<double, kOutputs> online_nmse{};
  std::vector<Checkpoint> online_bins;
  bool have_scale = false;
  int scale_replicas = 0;
  double scale_jitter = 0;
  std::size_t scale_samples = 0, scale_failures = 0;
  std::vector<Checkpoint> scale_checkpoints, scale_bins;
  std::size_t group_scale_failures = 0;
  std::vector<Checkpoint> group_scale_checkpoints;  //!< protocol C with the input groups' framings
  bool have_peers = false;
  std::string peers_json;  //!< peers.json text, embedded as is
  std::vector<PeerRow> peers;
  std::vector<Agreement> agreement;
};

void write_json(const Report& r, const std::string& path);
void write_markdown(const Report& r, const std::string& path);

}  // namespace ilogmr::sarcos
