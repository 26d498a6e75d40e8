// Everything predict() touches, sized once from the Options at construction.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "ilogmr/gmm.hpp"
#include "ilogmr/gmr.hpp"
#include "ilogmr/neighbor_index.hpp"
#include "ilogmr/options.hpp"
#include "ilogmr/standardizer.hpp"

namespace ilogmr {

//! Per-framing state kept between predictions (the warm start).
struct FramingState {
  Gmm gmm;                       //!< last mixture, standardized with `mean`/`scale` below
  StatisticsSnapshot fitted_in;  //!< the standardization the mixture is expressed in
  double error_memory = 0.0;     //!< [rad] running mean of E_f (Options::framing_error_memory)
  int error_count = 0;           //!< [-] predictions in error_memory (capped at the memory)
};

//! Reader-side buffers of a Model. Never resized after construction.
struct Workspace {
  explicit Workspace(const Options& o, int num_framings);
  int joint_dim;                              //!< [-] state_dim + output_dim
  int max_neighbors;                          //!< [-] N
  std::vector<std::uint32_t> knn_index;       //!< F x N neighbour rows
  std::vector<double> knn_dist;               //!< F x N squared standardized distances
  std::array<int, kMaxFramings> knn_count{};  //!< neighbours found per framing (this call)
  std::array<int, kMaxFramings> knn_valid{};  //!< rows in knn_index usable as a bound seed
  //! per framing: the query (framing dims, raw) and the visible sample count of the search that
  //! left knn_index / knn_dist (its weights are those of that count's statistics)
  std::array<std::array<double, kMaxStateDim>, kMaxFramings> knn_query{};
  std::array<std::size_t, kMaxFramings> knn_stats_count{};
  std::vector<double> local;      //!< joint_dim x N: the local set column-major for a k-means++ start
  std::vector<double> predicted;  //!< output_dim x N, raw training predictions
  std::vector<double> target;     //!< output_dim x N, raw demonstrated outputs
  EmWorkspace em;
  GmrWorkspace gmr;
  SearchScratch search;
  StatisticsSnapshot stats;                    //!< standardization of this prediction
  std::array<double, kMaxStateDim> query{};    //!< framing dims of x_q, raw
  std::array<double, kMaxStateDim> weights{};  //!< metric weights of the framing dims
  std::array<double, kMaxJointDim> zquery{};   //!< standardized x_q
  //! per framing Cov[y | x_q] of this prediction, standardized, output_dim x output_dim column-major
  std::array<std::array<double, kMaxOutputDim * kMaxOutputDim>, kMaxFramings> framing_cov{};
  std::vector<FramingState> framing;  //!< per framing warm-start state
  //! The demonstrations of the usable framings' local sets, pooled (Options::goal_consistency):
  //! up to F x N entries, {slot, a row of it, its local points over all framings}; the first
  //! entries then hold each distinct demonstration once, with its goal row.
  struct LocalDemo {
    std::uint32_t slot, row, count;
  };
  std::vector<LocalDemo> local_demos;
};

}  // namespace ilogmr
