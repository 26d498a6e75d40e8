// k-nearest-neighbour search per framing in standardized units, over raw coordinates.
//
// Each framing has a nanoflann kd-tree over the raw coordinates of its dimensions for the
// prefix [0, K) of the store, plus a brute-force scan of the tail [K, n). Distances are a
// per-dimension weighted L2 (weight 1/scale_d^2, given per query), so standardization can
// move without rebuilding any tree: nanoflann's pruning accumulates the metric one
// dimension at a time (accum_dist), which stays an exact lower bound for any weights.
//
// Results are canonical: the k smallest (distance, index) pairs, so the kd-tree, the tail
// and brute force agree exactly, whatever the tree's shape or when it was rebuilt.
//
// Concurrency: one writer (rebuild) and one reader (acquire/search/release). Trees live in
// two slots; the reader marks the slot it uses, the writer rebuilds only the other slot and
// waits for a reader still marking it (at most one search); the reader never waits.
#pragma once

#include <nanoflann.hpp>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "ilogmr/options.hpp"
#include "ilogmr/sample_store.hpp"

namespace ilogmr {

//! sum_d w[d] * (q[d] - row[dims[d]])^2 : the single definition every search path uses.
inline double weighted_sq_distance(const double* q, const double* row, const int* dims, const double* w,
                                   int k) {
  double s = 0.0;
  for (int d = 0; d < k; ++d) {
    const double t = q[d] - row[dims[d]];
    s += w[d] * t * t;
  }
  return s;
}

//! The k smallest (distance, index) pairs seen, sorted, in caller-owned arrays (never allocates).
class CanonicalKnnResult {
 public:
  using DistanceType = double;
  using IndexType = std::uint32_t;
  CanonicalKnnResult(int capacity, std::uint32_t* indices, double* dists)
      : cap_(capacity), idx_(indices), dist_(dists) {}
  int size() const { return count_; }                 //!< [-] pairs held
  bool full() const { return count_ == cap_; }        //!< capacity reached
  //! A bound slightly above the k-th distance: nanoflann only offers points strictly below
  //! it, and ties (and rounding of its incremental cell bounds) must still reach addPoint.
  double worstDist() const { return bound_; }
  //! Offers a pair; keeps it if it beats the current k-th in (distance, index) order.
  bool addPoint(double dist, std::uint32_t index);

 private:
  int cap_;
  int count_ = 0;
  std::uint32_t* idx_;
  double* dist_;
  double bound_ = std::numeric_limits<double>::max();
};

//! nanoflann dataset adaptor: one framing's dimensions of the rows [0, count).
struct FramingDataset {
  const SampleStore* store = nullptr;  //!< rows
  const int* dims = nullptr;           //!< framing's state indices
  int k = 0;                           //!< [-] framing dimension
  std::size_t count = 0;               //!< [-] rows indexed (set by the writer before a build)
  const double* weights = nullptr;     //!< reader-owned per-query metric weights (k values)
  std::size_t kdtree_get_point_count() const { return count; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return store->row(i)[dims[d]]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

//! nanoflann distance functor: weighted squared L2 with per-dimension accumulation.
struct WeightedL2 {
  using ElementType = double;
  using DistanceType = double;
  const FramingDataset& data;
  explicit WeightedL2(const FramingDataset& d) : data(d) {}
  double evalMetric(const double* a, std::uint32_t b, std::size_t) const {
    return weighted_sq_distance(a, data.store->row(b), data.dims, data.weights, data.k);
  }
  template <typename U, typename V>
  double accum_dist(const U a, const V b, const std::size_t idx) const {
    const double t = static_cast<double>(a) - static_cast<double>(b);
    return data.weights[idx] * t * t;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<WeightedL2, FramingDataset, -1, std::uint32_t>;

//! Reader-owned scratch for one search (sized once).
struct SearchScratch {
  std::vector<double> cell_dists = std::vector<double>(kMaxStateDim, 0.0);  //!< nanoflann's per-dim bounds
};

class NeighborIndex {
 public:
  //! framings: state indices per framing (validated by Options). leaf_size: kd-tree leaf.
  NeighborIndex(const SampleStore& store, const std::vector<std::vector<int>>& framings,
                int leaf_size = 16);
  ~NeighborIndex();
  NeighborIndex(const NeighborIndex&) = delete;
  NeighborIndex& operator=(const NeighborIndex&) = delete;

  int num_framings() const { return static_cast<int>(framings_.size()); }  //!< [-]
  const std::vector<int>& framing(int f) const { return framings_[static_cast<std::size_t>(f)]; }

  //! Writer: rows covered by the newest published trees.
  std::size_t indexed() const { return writer_indexed_; }
  //! Writer: builds trees over rows [0, count) (count <= published store size) into the slot
  //! the reader is not using and publishes them. Allocates; may wait for one search.
  void rebuild(std::size_t count);

  //! Reader: pins the current trees (slot >= 0) or reports none (-1). Never blocks.
  int acquire() const;
  //! Reader: unpins a slot from acquire().
  void release(int slot) const;
  //! Rows covered by a pinned slot's trees (0 for -1).
  std::size_t slot_size(int slot) const;

  //! Reader: the k nearest rows among [0, n) in framing f (n >= slot_size(slot)).
  //! q: the query in the framing's dimensions (raw units); w: weights per framing dimension.
  //! Writes sorted (distance, index) into dists/indices; returns how many (min(k, n)).
  int search(int slot, int f, const double* q, const double* w, std::size_t n, int k,
             std::uint32_t* indices, double* dists, SearchScratch& scratch) const;

 private:
  struct Slot {
    std::size_t count = 0;
    std::vector<FramingDataset> data;
    std::vector<std::unique_ptr<KdTree>> trees;
  };
  const SampleStore& store_;
  std::vector<std::vector<int>> framings_;
  mutable std::vector<std::array<double, kMaxStateDim>> weights_;  // reader-written metric weights
  std::array<Slot, 2> slots_;
  std::atomic<int> current_{-1};
  mutable std::array<std::atomic<int>, 2> in_use_{};
  std::size_t writer_indexed_ = 0;
};

}  // namespace ilogmr
