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
  if (count_ == cap_) {
    const double w = dist_[cap_ - 1];
    bound_ = w * (1.0 + 1e-12) + std::numeric_limits<double>::min();
  }
  return true;
}

NeighborIndex::NeighborIndex(const SampleStore& store, const std::vector<std::vector<int>>& framings,
                             int leaf_size)
    : store_(store), framings_(framings), weights_(framings.size()) {
  for (auto& w : weights_) w.fill(1.0);
  for (auto& slot : slots_) {
    slot.data.resize(framings_.size());
    for (std::size_t f = 0; f < framings_.size(); ++f) {
      FramingDataset& d = slot.data[f];
      d.store = &store_;
      d.dims = framings_[f].data();
      d.k = static_cast<int>(framings_[f].size());
      d.count = 0;
      d.weights = weights_[f].data();
    }
    for (std::size_t f = 0; f < framings_.size(); ++f) {
      slot.trees.emplace_back(new KdTree(
          static_cast<int>(framings_[f].size()), slot.data[f],
          nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(leaf_size),
                                                    nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)));
    }
  }
  in_use_[0].store(0);
  in_use_[1].store(0);
}

NeighborIndex::~NeighborIndex() = default;

void NeighborIndex::rebuild(std::size_t count) {
  const int cur = current_.load(std::memory_order_seq_cst);
  const int s = cur < 0 ? 0 : 1 - cur;
  // A reader may still hold this slot from before the previous swap: wait for its search.
  while (in_use_[static_cast<std::size_t>(s)].load(std::memory_order_seq_cst) != 0) std::this_thread::yield();
  Slot& slot = slots_[static_cast<std::size_t>(s)];
  slot.count = count;
  for (std::size_t f = 0; f < framings_.size(); ++f) {
    slot.data[f].count = count;
    slot.trees[f]->buildIndex();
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

int NeighborIndex::search(int slot, int f, const double* q, const double* w, std::size_t n, int k,
                          std::uint32_t* indices, double* dists, SearchScratch& scratch) const {
  const auto fi = static_cast<std::size_t>(f);
  const std::vector<int>& dims = framings_[fi];
  const int kd = static_cast<int>(dims.size());
  // The trees' metric reads these weights (this array is written by the reader only).
  auto& wf = weights_[fi];
  std::copy(w, w + kd, wf.begin());

  CanonicalKnnResult result(k, indices, dists);
  std::size_t tree_n = 0;
  if (slot >= 0) {
    const Slot& s = slots_[static_cast<std::size_t>(slot)];
    tree_n = std::min(s.count, n);
    const KdTree& tree = *s.trees[fi];
    if (tree_n > 0 && tree.root_node != nullptr) {
      std::fill(scratch.cell_dists.begin(), scratch.cell_dists.begin() + kd, 0.0);
      const double d0 = tree.computeInitialDistances(tree, q, scratch.cell_dists);
      tree.searchLevel(result, q, tree.root_node, d0, scratch.cell_dists, 1.0f);
    } else {
      tree_n = 0;
    }
  }
  const int* dp = dims.data();
  const double* wp = wf.data();
  for (std::size_t i = tree_n; i < n; ++i) {
    const double d = weighted_sq_distance(q, store_.row(i), dp, wp, kd);
    if (d < result.worstDist()) result.addPoint(d, static_cast<std::uint32_t>(i));
  }
  return result.size();
}

}  // namespace ilogmr
