// k-nearest-neighbour search per framing in standardized units, over raw coordinates.
//
// Each framing has a nanoflann kd-tree over the prefix [0, K) of the store plus a
// brute-force scan of the tail [K, n). The metric is a per-dimension weighted L2, weight
// 1/scale_d^2 given per query, so standardization can move without rebuilding any tree:
// a kd-tree's pruning bound accumulates one dimension at a time, which stays an exact lower
// bound for any positive weights.
//
// Layout (for speed): nanoflann builds the tree over the framing's coordinates divided by
// the scales current at build time (so splits follow the metric); its nodes are then copied
// into a flat array, each with the exact raw-coordinate bounding box of its points in every
// dimension, and the raw coordinates are copied in tree order so every leaf is contiguous.
// The search descends the flat tree, nearer child first, and skips a child whose box is
// farther than the current k-th distance. Boxes over all dimensions, rather than nanoflann's
// incremental bound on the split dimensions, are what make the tree prune in high dimension:
// a tree of 44k points has ~11 levels, so in 21-D at most 11 dimensions are ever split, but
// data on a low-dimensional manifold (a trajectory) gives small boxes in all 21.
//
// Results are canonical: the k smallest (distance, row) pairs, with distances computed by
// the one function weighted_sq_distance() on raw coordinates. The kd-tree, the tail and a
// brute-force scan therefore agree exactly, whatever the tree's shape or build time.
//
// Concurrency: one writer (rebuild) and one reader (acquire/search/release). Trees live in
// two slots; the reader marks the slot it uses, the writer rebuilds only the other slot and
// waits for a reader still marking it (at most one search); the reader never waits.
#pragma once

#include <Eigen/Core>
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

//! sum_d w[d] (q[d] - p(d))^2 in a fixed summation order (four interleaved partial sums),
//! shared by every search path so that their distances are bit-identical.
template <class Coord>
inline double weighted_sq_distance_impl(const double* q, const double* w, int k, Coord p) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int d = 0;
  for (; d + 4 <= k; d += 4) {
    const double t0 = q[d] - p(d), t1 = q[d + 1] - p(d + 1), t2 = q[d + 2] - p(d + 2), t3 = q[d + 3] - p(d + 3);
    s0 += w[d] * t0 * t0;
    s1 += w[d + 1] * t1 * t1;
    s2 += w[d + 2] * t2 * t2;
    s3 += w[d + 3] * t3 * t3;
  }
  if (d < k) {
    const double t = q[d] - p(d);
    s0 += w[d] * t * t;
  }
  if (d + 1 < k) {
    const double t = q[d + 1] - p(d + 1);
    s1 += w[d + 1] * t * t;
  }
  if (d + 2 < k) {
    const double t = q[d + 2] - p(d + 2);
    s2 += w[d + 2] * t * t;
  }
  return (s0 + s1) + (s2 + s3);
}

//! weighted_sq_distance_impl() that may stop early: returns the exact distance when it is
//! below `bound`, otherwise some value >= bound (partial sums of non-negative terms only
//! grow, and IEEE addition is monotone, so the full sum would be >= the partial one).
template <class Coord>
inline double weighted_sq_distance_bounded_impl(const double* q, const double* w, int k, Coord p, double bound) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int d = 0;
  for (; d + 4 <= k; d += 4) {
    const double t0 = q[d] - p(d), t1 = q[d + 1] - p(d + 1), t2 = q[d + 2] - p(d + 2), t3 = q[d + 3] - p(d + 3);
    s0 += w[d] * t0 * t0;
    s1 += w[d + 1] * t1 * t1;
    s2 += w[d + 2] * t2 * t2;
    s3 += w[d + 3] * t3 * t3;
    const double partial = (s0 + s1) + (s2 + s3);
    if (partial >= bound) return partial;
  }
  if (d < k) {
    const double t = q[d] - p(d);
    s0 += w[d] * t * t;
  }
  if (d + 1 < k) {
    const double t = q[d + 1] - p(d + 1);
    s1 += w[d + 1] * t * t;
  }
  if (d + 2 < k) {
    const double t = q[d + 2] - p(d + 2);
    s2 += w[d + 2] * t * t;
  }
  return (s0 + s1) + (s2 + s3);
}

//! The reference metric on a stored row: framing dims of row against q (k values each).
inline double weighted_sq_distance(const double* q, const double* row, const int* dims, const double* w, int k) {
  return weighted_sq_distance_impl(q, w, k, [row, dims](int d) { return row[dims[d]]; });
}

//! The same metric on a contiguous point (k values).
inline double weighted_sq_distance_packed(const double* q, const double* p, const double* w, int k) {
  return weighted_sq_distance_impl(q, w, k, [p](int d) { return p[d]; });
}

//! Context gate of a search (Options::context_radius): only stored rows whose dimensions dims[0..nd)
//! lie within squared Euclidean distance r2 (raw units) of q are offered.
struct ContextGate {
  const SampleStore* store = nullptr;
  std::array<int, kMaxStateDim> dims{};
  std::array<double, kMaxStateDim> q{};
  int nd = 0;
  double r2 = 0.0;
  bool admits(std::uint32_t row) const {
    const double* r = store->row(row);
    return admits_values([this, r](int j) { return r[dims[static_cast<std::size_t>(j)]]; });
  }
  //! The same test on the values value(j) of the context dimensions dims[j] (the same sums).
  template <class Value>
  bool admits_values(Value value) const {
    double s = 0.0;
    for (int j = 0; j < nd; ++j) {
      const double d = value(j) - q[static_cast<std::size_t>(j)];
      s += d * d;
    }
    return s <= r2;
  }
};

//! The k smallest (distance, index) pairs seen, in caller-owned arrays (never allocates):
//! appended until `capacity` are held, then a max-heap on (distance, index), sorted ascending by
//! finish().
class CanonicalKnnResult {
 public:
  //! initial_bound: only pairs with distance <= initial_bound are kept; exact when at least
  //! `capacity` rows lie within it (e.g. the maximum distance of any `capacity` distinct rows).
  CanonicalKnnResult(int capacity, std::uint32_t* indices, double* dists,
                     double initial_bound = std::numeric_limits<double>::max())
      : cap_(capacity), idx_(indices), dist_(dists), bound_(inclusive(initial_bound)) {}
  //! The exclusive bound that still admits distances equal to b (and rounding around it).
  static double inclusive(double b) {
    return b >= std::numeric_limits<double>::max() / 2 ? std::numeric_limits<double>::max()
                                                       : b * (1.0 + 1e-12) + std::numeric_limits<double>::min();
  }
  int size() const { return count_; }           //!< [-] pairs held
  bool full() const { return count_ == cap_; }  //!< capacity reached
  //! A bound slightly above the k-th distance: candidates are offered when strictly below
  //! it, so ties (and rounding in the box bounds) still reach addPoint.
  double worstDist() const { return bound_; }
  //! Offers a pair; keeps it if it beats the current k-th in (distance, index) order.
  bool addPoint(double dist, std::uint32_t index);
  //! Sorts the held pairs ascending by (distance, index); call once, after the search.
  void finish();

 private:
  bool less(int a, int b) const {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    return dist_[ua] < dist_[ub] || (dist_[ua] == dist_[ub] && idx_[ua] < idx_[ub]);
  }
  void swap_at(int a, int b);
  void sift_down(int i, int n);
  int cap_;
  int count_ = 0;
  std::uint32_t* idx_;
  double* dist_;
  double bound_;
};

//! nanoflann dataset adaptor: contiguous points of k coordinates (the build input).
struct PackedDataset {
  const double* pts = nullptr;  //!< count x k
  int k = 0;                    //!< [-]
  std::size_t count = 0;        //!< [-]
  std::size_t kdtree_get_point_count() const { return count; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i * static_cast<std::size_t>(k) + d]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

//! nanoflann distance functor for the build (the search uses weighted_sq_distance()).
struct PackedL2 {
  using ElementType = double;
  using DistanceType = double;
  const PackedDataset& data;
  explicit PackedL2(const PackedDataset& d) : data(d) {}
  double evalMetric(const double* a, std::uint32_t b, std::size_t k) const {
    const double* p = data.pts + static_cast<std::size_t>(b) * k;
    double s = 0.0;
    for (std::size_t d = 0; d < k; ++d) s += (a[d] - p[d]) * (a[d] - p[d]);
    return s;
  }
  template <typename U, typename V>
  double accum_dist(const U a, const V b, const std::size_t) const {
    const double t = static_cast<double>(a) - static_cast<double>(b);
    return t * t;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<PackedL2, PackedDataset, -1, std::uint32_t>;

//! One framing's coordinates of every stored row, in blocks of 4 rows x k dimensions
//! (dimension-major inside a block), appended by the writer with the rows. A scan reads
//! them sequentially, 4 rows per vector operation.
class PackedRows {
 public:
  static constexpr int kLanes = 4;
  static constexpr int kChunkShift = 12;  //!< 4096 rows per chunk
  static constexpr std::size_t kChunkRows = std::size_t{1} << kChunkShift;
  PackedRows(std::vector<int> dims, std::size_t capacity);
  const std::vector<int>& dims() const { return dims_; }
  //! Writer: row i (the next one) of the store, full stride; before it is published.
  void append(const double* row);
  //! Block b's values (k x 4, dimension-major) for rows 4b..4b+3 (rows below a published size).
  const double* block(std::size_t b) const {
    const std::size_t first = b * kLanes;
    return chunks_[first >> kChunkShift].get() +
           ((first & (kChunkRows - 1)) / kLanes) * static_cast<std::size_t>(k_) * kLanes;
  }
  int k() const { return k_; }  //!< [-] dimensions

 private:
  std::vector<int> dims_;
  int k_;
  std::vector<std::unique_ptr<double[]>> chunks_;
  std::size_t written_ = 0;
};

//! Sorts n distinct row indices, all <= max_key, ascending (least-significant-digit radix sort
//! on 8-bit digits, as many passes as max_key has bytes); tmp: n scratch values. The order is the
//! one std::sort gives (the keys are distinct), in O(n) instead of O(n log n).
void sort_rows(std::uint32_t* rows, int n, std::uint32_t max_key, std::uint32_t* tmp);

//! Reader-owned scratch for one search.
struct SearchScratch {
  std::size_t visited = 0;  //!< [-] tree points whose distance the last search computed
};

class NeighborIndex {
 public:
  //! framings: state indices per framing (validated by Options). leaf_size: kd-tree leaf.
  NeighborIndex(const SampleStore& store, const std::vector<std::vector<int>>& framings, int leaf_size = 32);
  //! Searches that take the tree: each one that visits more than a quarter of the tree's points
  //! switches the framing to a sequential scan for the next kScanPeriod searches.
  static constexpr int kScanPeriod = 256;
  ~NeighborIndex();
  NeighborIndex(const NeighborIndex&) = delete;
  NeighborIndex& operator=(const NeighborIndex&) = delete;

  int num_framings() const { return static_cast<int>(framings_.size()); }  //!< [-]
  const std::vector<int>& framing(int f) const { return framings_[static_cast<std::size_t>(f)]; }

  //! Writer: rows covered by the newest published trees.
  std::size_t indexed() const { return writer_indexed_; }
  //! Writer: builds trees over rows [0, count) (count <= published store size) into the slot
  //! the reader is not using and publishes them. state_scale (nullable, one per state
  //! dimension, > 0) shapes the splits only; results never depend on it. Allocates; may
  //! wait for one search.
  void rebuild(std::size_t count, const double* state_scale = nullptr);

  //! Reader: pins the current trees (slot >= 0) or reports none (-1). Never blocks.
  int acquire() const;
  //! Reader: unpins a slot from acquire().
  void release(int slot) const;
  //! Rows covered by a pinned slot's trees (0 for -1).
  std::size_t slot_size(int slot) const;

  //! Reader: the k nearest rows among [0, n) in framing f (n >= slot_size(slot)).
  //! q: the query in the framing's dimensions (raw units); w: weights per framing dimension.
  //! Writes the (distance, index) pairs into dists/indices, sorted ascending if `sorted`
  //! (else in heap order: the same set); returns how many (min(k, n)).
  //! initial_bound: an upper bound on the k-th distance (see CanonicalKnnResult), e.g. the
  //! largest distance from q to the previous query's k neighbours; it only speeds the search.
  //! gate (nullable): only the rows it admits (fewer than k when fewer are admitted within the bound);
  //! the tree never enters a node whose box lies outside it.
  int search(int slot, int f, const double* q, const double* w, std::size_t n, int k, std::uint32_t* indices,
             double* dists, SearchScratch& scratch, bool sorted = true,
             double initial_bound = std::numeric_limits<double>::max(), const ContextGate* gate = nullptr) const;

  //! Writer: adds the framing coordinates of the next stored row (call before publishing it).
  void append(const double* row);

 private:
  //! A node of the flat tree: a leaf holds tree-order points [left, right); an inner node
  //! has two children (child1 == 0 marks a leaf: the root is never a child).
  struct FlatNode {
    std::uint32_t child1 = 0, child2 = 0;
    std::uint32_t left = 0, right = 0;
  };
  struct Tree {
    PackedDataset scaled;  // build input (original order)
    std::vector<double> scaled_pts;
    std::unique_ptr<KdTree> kd;
    std::vector<double> ordered;         // raw coordinates in tree order (count x k)
    std::vector<FlatNode> nodes;         // nodes[0] is the root
    std::vector<double> box_lo, box_hi;  // per node, raw bounding box (nodes x k)
  };
  struct Slot {
    std::size_t count = 0;
    std::vector<Tree> trees;
  };
  using Node = KdTree::Node;
  //! Appends node (and its subtree) to t.nodes with its box; returns its index.
  std::uint32_t flatten(Tree& t, const Node* node, int k) const;
  //! Lower bound of the distance from q to any point in node's box (the metric on q clamped
  //! to the box, same summation order, so never above a contained point's distance).
  static double box_distance(const Tree& t, std::uint32_t node, const double* q, const double* w, int k);
  //! A ContextGate in one framing's coordinates (neighbor_index.cpp): tests rows on the coordinates
  //! a search reads anyway, and prunes nodes whose box lies outside it.
  struct GateView;
  //! The gate (nullable) admits no row in node's box.
  static bool gate_excludes(const Tree& t, std::uint32_t node, int k, const GateView* gate);
  void descend(const Tree& t, std::uint32_t node, const double* q, const double* w, int k, const GateView* gate,
               CanonicalKnnResult& result, SearchScratch& scratch) const;
  void scan(const PackedRows& rows, std::size_t begin, std::size_t end, const double* q, const double* w,
            const GateView* gate, CanonicalKnnResult& result) const;
  //! Offers rows first.. first + count - 1 that lie in [begin, end), with their distances part[]
  //! below the current bound and admitted by the gate (nullable), in order.
  static void offer(const double* part, std::size_t first, std::size_t count, std::size_t begin, std::size_t end,
                    const GateView* gate, CanonicalKnnResult& result);

  const SampleStore& store_;
  std::vector<std::vector<int>> framings_;
  int leaf_size_;
  std::vector<PackedRows> packed_;  // per framing, every row
  // Reader-side choice per framing: while > 0, scan instead of descending the tree (the
  // tree visited most of its points last time, as in high dimensions with large k).
  mutable std::array<int, kMaxFramings> scan_countdown_{};
  std::array<Slot, 2> slots_;
  std::atomic<int> current_{-1};
  mutable std::array<std::atomic<int>, 2> in_use_{};
  std::size_t writer_indexed_ = 0;
};

}  // namespace ilogmr
