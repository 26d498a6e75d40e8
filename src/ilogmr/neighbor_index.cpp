#include "ilogmr/neighbor_index.hpp"

#include <algorithm>
#include <thread>

namespace ilogmr {

bool CanonicalKnnResult::addPoint(double dist, std::uint32_t index) {
  int i = count_;
  if (count_ == cap_) {
    if (cap_ == 0) return true;
    const double wd = dist_[cap_ - 1];
    if (!(dist < wd || (dist == wd && index < idx_[cap_ - 1]))) return true;
    i = cap_ - 1;  // drop the current worst
  } else {
    ++count_;
  }
  for (; i > 0; --i) {
    const double pd = dist_[i - 1];
    if (pd > dist || (pd == dist && idx_[i - 1] > index)) {
      dist_[i] = pd;
      idx_[i] = idx_[i - 1];
    } else {
      break;
    }
  }
  dist_[i] = dist;
  idx_[i] = index;
  if (count_ == cap_) bound_ = dist_[cap_ - 1] * (1.0 + 1e-12) + std::numeric_limits<double>::min();
  return true;
}

NeighborIndex::NeighborIndex(const SampleStore& store, const std::vector<std::vector<int>>& framings, int leaf_size)
    : store_(store), framings_(framings), leaf_size_(leaf_size) {
  for (auto& slot : slots_) {
    slot.trees.resize(framings_.size());
    for (std::size_t f = 0; f < framings_.size(); ++f) {
      Tree& t = slot.trees[f];
      t.scaled.k = static_cast<int>(framings_[f].size());
      t.kd.reset(new KdTree(t.scaled.k, t.scaled,
                            nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(leaf_size_),
                                                                      nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)));
    }
  }
  in_use_[0].store(0);
  in_use_[1].store(0);
}

NeighborIndex::~NeighborIndex() = default;

void NeighborIndex::fix_bounds(const Tree& t, Node* node, int k, double* lo, double* hi) const {
  if (node->child1 == nullptr && node->child2 == nullptr) {
    const std::size_t l = node->node_type.lr.left, r = node->node_type.lr.right;
    for (int d = 0; d < k; ++d) {
      lo[d] = std::numeric_limits<double>::infinity();
      hi[d] = -std::numeric_limits<double>::infinity();
    }
    for (std::size_t p = l; p < r; ++p) {
      const double* x = t.ordered.data() + p * static_cast<std::size_t>(k);
      for (int d = 0; d < k; ++d) {
        lo[d] = std::min(lo[d], x[d]);
        hi[d] = std::max(hi[d], x[d]);
      }
    }
    return;
  }
  std::array<double, kMaxStateDim> lo2{}, hi2{};
  fix_bounds(t, node->child1, k, lo, hi);
  fix_bounds(t, node->child2, k, lo2.data(), hi2.data());
  const int cut = static_cast<int>(node->node_type.sub.divfeat);
  node->node_type.sub.divlow = hi[cut];      // largest raw coordinate on the left
  node->node_type.sub.divhigh = lo2[static_cast<std::size_t>(cut)];  // smallest on the right
  for (int d = 0; d < k; ++d) {
    lo[d] = std::min(lo[d], lo2[static_cast<std::size_t>(d)]);
    hi[d] = std::max(hi[d], hi2[static_cast<std::size_t>(d)]);
  }
}

void NeighborIndex::rebuild(std::size_t count, const double* state_scale) {
  const int cur = current_.load(std::memory_order_seq_cst);
  const int s = cur < 0 ? 0 : 1 - cur;
  // A reader may still hold this slot from before the previous swap: wait for its search.
  while (in_use_[static_cast<std::size_t>(s)].load(std::memory_order_seq_cst) != 0) std::this_thread::yield();
  Slot& slot = slots_[static_cast<std::size_t>(s)];
  slot.count = count;
  for (std::size_t f = 0; f < framings_.size(); ++f) {
    Tree& t = slot.trees[f];
    const std::vector<int>& dims = framings_[f];
    const int k = static_cast<int>(dims.size());
    const auto ku = static_cast<std::size_t>(k);
    t.scaled_pts.resize(count * ku);
    for (std::size_t i = 0; i < count; ++i) {
      const double* row = store_.row(i);
      for (int d = 0; d < k; ++d) {
        const double sc = state_scale != nullptr ? state_scale[dims[static_cast<std::size_t>(d)]] : 1.0;
        t.scaled_pts[i * ku + static_cast<std::size_t>(d)] = row[dims[static_cast<std::size_t>(d)]] / sc;
      }
    }
    t.scaled.pts = t.scaled_pts.data();
    t.scaled.count = count;
    t.kd->buildIndex();
    t.ordered.resize(count * ku);
    for (std::size_t p = 0; p < count; ++p) {
      const double* row = store_.row(t.kd->vAcc[p]);
      for (int d = 0; d < k; ++d) t.ordered[p * ku + static_cast<std::size_t>(d)] = row[dims[static_cast<std::size_t>(d)]];
    }
    if (t.kd->root_node != nullptr) fix_bounds(t, t.kd->root_node, k, t.lo.data(), t.hi.data());
  }
  current_.store(s, std::memory_order_seq_cst);
  writer_indexed_ = count;
}

int NeighborIndex::acquire() const {
  for (;;) {
    const int c = current_.load(std::memory_order_seq_cst);
    if (c < 0) return -1;
    in_use_[static_cast<std::size_t>(c)].store(1, std::memory_order_seq_cst);
    if (current_.load(std::memory_order_seq_cst) == c) return c;
    in_use_[static_cast<std::size_t>(c)].store(0, std::memory_order_seq_cst);
  }
}

void NeighborIndex::release(int slot) const {
  if (slot >= 0) in_use_[static_cast<std::size_t>(slot)].store(0, std::memory_order_seq_cst);
}

std::size_t NeighborIndex::slot_size(int slot) const {
  return slot < 0 ? 0 : slots_[static_cast<std::size_t>(slot)].count;
}

void NeighborIndex::descend(const Tree& t, const Node* node, const double* q, const double* w, int k, double mind,
                            CanonicalKnnResult& result, SearchScratch& scratch) const {
  if (node->child1 == nullptr && node->child2 == nullptr) {
    const std::size_t l = node->node_type.lr.left, r = node->node_type.lr.right;
    const auto ku = static_cast<std::size_t>(k);
    double bound = result.worstDist();
    const double* pts = t.ordered.data();
    const std::uint32_t* orig = t.kd->vAcc.data();
    for (std::size_t p = l; p < r; ++p) {
      const double* x = pts + p * ku;
      const double d = weighted_sq_distance_bounded_impl(q, w, k, [x](int j) { return x[j]; }, bound);
      if (d < bound) {
        result.addPoint(d, orig[p]);
        bound = result.worstDist();
      }
    }
    return;
  }
  const auto cut = static_cast<std::size_t>(node->node_type.sub.divfeat);
  const double val = q[cut];
  const double lo = node->node_type.sub.divlow;   // max raw coordinate of child1
  const double hi = node->node_type.sub.divhigh;  // min raw coordinate of child2
  const Node* best;
  const Node* other;
  double gap;
  if ((val - lo) + (val - hi) < 0) {
    best = node->child1;
    other = node->child2;
    gap = std::max(0.0, hi - val);
  } else {
    best = node->child2;
    other = node->child1;
    gap = std::max(0.0, val - lo);
  }
  descend(t, best, q, w, k, mind, result, scratch);
  const double old = scratch.cell[cut];
  const double c = std::max(old, w[cut] * gap * gap);
  const double m2 = mind + (c - old);
  if (m2 <= result.worstDist()) {
    scratch.cell[cut] = c;
    descend(t, other, q, w, k, m2, result, scratch);
    scratch.cell[cut] = old;
  }
}

int NeighborIndex::search(int slot, int f, const double* q, const double* w, std::size_t n, int k,
                          std::uint32_t* indices, double* dists, SearchScratch& scratch) const {
  const auto fi = static_cast<std::size_t>(f);
  const std::vector<int>& dims = framings_[fi];
  const int kd = static_cast<int>(dims.size());
  CanonicalKnnResult result(k, indices, dists);
  std::size_t tree_n = 0;
  if (slot >= 0) {
    const Slot& s = slots_[static_cast<std::size_t>(slot)];
    const Tree& t = s.trees[fi];
    if (s.count > 0 && s.count <= n && t.kd->root_node != nullptr) {
      tree_n = s.count;
      double mind = 0.0;
      for (int d = 0; d < kd; ++d) {
        const auto u = static_cast<std::size_t>(d);
        const double gap = q[d] < t.lo[u] ? t.lo[u] - q[d] : (q[d] > t.hi[u] ? q[d] - t.hi[u] : 0.0);
        scratch.cell[u] = w[d] * gap * gap;
        mind += scratch.cell[u];
      }
      descend(t, t.kd->root_node, q, w, kd, mind, result, scratch);
    }
  }
  const int* dp = dims.data();
  double bound = result.worstDist();
  for (std::size_t i = tree_n; i < n; ++i) {
    const double* row = store_.row(i);
    const double d = weighted_sq_distance_bounded_impl(q, w, kd, [row, dp](int j) { return row[dp[j]]; }, bound);
    if (d < bound) {
      result.addPoint(d, static_cast<std::uint32_t>(i));
      bound = result.worstDist();
    }
  }
  return result.size();
}

}  // namespace ilogmr
