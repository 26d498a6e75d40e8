// Rendering of the experiment's results (analysis.hpp): results.json, results.md, the CSVs and
// the PNG figures. Nothing here computes a result or compares with a target.
#pragma once

#include <string>

#include "analysis.hpp"
#include "experiment.hpp"
#include "results.hpp"

namespace ilogmr::runner {

//! The content of results.json.
Json results_json(const ExperimentRecord& record, const Results& results);

//! The content of results.md.
std::string results_markdown(const ExperimentRecord& record, const Results& results);

//! Writes demonstrations.csv, reproductions.csv, runs.csv and weights.csv into `dir`. Throws
//! std::runtime_error if a file cannot be written.
void write_csvs(const std::string& dir, const ExperimentRecord& record);

//! The PNG figures: runs config.plot_script with config.python over the outputs in
//! config.out_dir (its log in `log_dir`/plots.log). Returns false, after a message on stderr, if
//! the figures could not be made; true without plotting if config.python is empty.
bool write_figures(const Config& config, const std::string& log_dir);

}  // namespace ilogmr::runner
