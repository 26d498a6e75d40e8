#include "ilogmr/neighbor_index.hpp"

#include "ilogmr/kernels.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <thread>
#include <utility>

namespace ilogmr {

void CanonicalKnnResult::swap_at(int a, int b) {
  const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
  std::swap(dist_[ua], dist_[ub]);
  std::swap(idx_[ua], idx_[ub]);
}

void CanonicalKnnResult::sift_down(int i, int n) {
  // Moves a hole down instead of swapping: the pair at i sinks to its place.
  const double d = dist_[static_cast<std::size_t>(i)];
  const std::uint32_t x = idx_[static_cast<std::size_t>(i)];
  for (;;) {
    const int l = 2 * i + 1;
    if (l >= n) break;
    int c = l;
    const int r = l + 1;
    if (r < n && less(l, r)) c = r;
    const auto uc = static_cast<std::size_t>(c);
    if (!(d < dist_[uc] || (d == dist_[uc] && x < idx_[uc]))) break;
    dist_[static_cast<std::size_t>(i)] = dist_[uc];
    idx_[static_cast<std::size_t>(i)] = idx_[uc];
    i = c;
  }
  dist_[static_cast<std::size_t>(i)] = d;
  idx_[static_cast<std::size_t>(i)] = x;
}

bool CanonicalKnnResult::addPoint(double dist, std::uint32_t index) {
  if (cap_ <= 0) return true;
  if (count_ < cap_) {
    // Until full the pairs are only appended (the bound does not move yet); the heap is built
    // once, when the last one arrives (Floyd's bottom-up construction, O(k)).
    dist_[static_cast<std::size_t>(count_)] = dist;
    idx_[static_cast<std::size_t>(count_)] = index;
    if (++count_ < cap_) return true;
    for (int i = count_ / 2 - 1; i >= 0; --i) sift_down(i, count_);
  } else {
    const double wd = dist_[0];
    if (!(dist < wd || (dist == wd && index < idx_[0]))) return true;
    dist_[0] = dist;
    idx_[0] = index;
    sift_down(0, count_);
  }
  if (count_ == cap_) bound_ = std::min(bound_, inclusive(dist_[0]));
  return true;
}

void CanonicalKnnResult::finish() {
  // heapify (never full: the pairs are only appended), then heap-sort
  for (int i = count_ / 2 - 1; i >= 0; --i) sift_down(i, count_);
  for (int n = count_ - 1; n > 0; --n) {
    swap_at(0, n);
    sift_down(0, n);
  }
}

void sort_rows(std::uint32_t* rows, int n, std::uint32_t max_key, std::uint32_t* tmp) {
  if (n < 2) return;
  int passes = 1;
  while (passes < 4 && (max_key >> (8 * passes)) != 0) ++passes;
  std::array<std::array<int, 256>, 4> count;  // only the passes' histograms are cleared
  for (int p = 0; p < passes; ++p) count[static_cast<std::size_t>(p)].fill(0);
  for (int i = 0; i < n; ++i)
    for (int p = 0; p < passes; ++p) ++count[static_cast<std::size_t>(p)][(rows[i] >> (8 * p)) & 255u];
  std::uint32_t* src = rows;
  std::uint32_t* dst = tmp;
  for (int p = 0; p < passes; ++p) {
    auto& c = count[static_cast<std::size_t>(p)];
    int offset = 0;
    for (int& v : c) {
      const int k = v;
      v = offset;
      offset += k;
    }
    for (int i = 0; i < n; ++i) dst[c[(src[i] >> (8 * p)) & 255u]++] = src[i];
    std::swap(src, dst);
  }
  if (src != rows) std::copy(src, src + n, rows);
}

PackedRows::PackedRows(std::vector<int> dims, std::size_t capacity)
    : dims_(std::move(dims)), k_(static_cast<int>(dims_.size())), chunks_((capacity + kChunkRows - 1) / kChunkRows) {}

void PackedRows::append(const double* row) {
  const std::size_t c = written_ >> kChunkShift;
  if (c >= chunks_.size()) return;  // beyond capacity: the store refuses the row too
  const std::size_t per_chunk = kChunkRows * static_cast<std::size_t>(k_);
  if (!chunks_[c]) {
    chunks_[c].reset(new double[per_chunk]);
    std::fill(chunks_[c].get(), chunks_[c].get() + per_chunk, 0.0);
  }
  double* b = chunks_[c].get() + ((written_ & (kChunkRows - 1)) / kLanes) * static_cast<std::size_t>(k_) * kLanes;
  const std::size_t lane = written_ % kLanes;
  for (int d = 0; d < k_; ++d) b[static_cast<std::size_t>(d) * kLanes + lane] = row[dims_[static_cast<std::size_t>(d)]];
  ++written_;
}

NeighborIndex::NeighborIndex(const SampleStore& store, const std::vector<std::vector<int>>& framings, int leaf_size)
    : store_(store), framings_(framings), leaf_size_(leaf_size) {
  for (const auto& f : framings_) packed_.emplace_back(f, store.capacity());
  for (auto& slot : slots_) {
    slot.trees.resize(framings_.size());
    for (std::size_t f = 0; f < framings_.size(); ++f) {
      Tree& t = slot.trees[f];
      t.scaled.k = static_cast<int>(framings_[f].size());
      t.kd.reset(new KdTree(
          t.scaled.k, t.scaled,
          nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(leaf_size_),
                                                    nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)));
    }
  }
  in_use_[0].store(0);
  in_use_[1].store(0);
}

NeighborIndex::~NeighborIndex() = default;

void NeighborIndex::append(const double* row) {
  for (auto& p : packed_) p.append(row);
}

struct NeighborIndex::GateView {
  GateView(const ContextGate& g, const std::vector<int>& dims) : gate(g) {
    for (int j = 0; j < g.nd; ++j) {
      const auto it = std::find(dims.begin(), dims.end(), g.dims[static_cast<std::size_t>(j)]);
      pos[static_cast<std::size_t>(j)] = it == dims.end() ? -1 : static_cast<int>(it - dims.begin());
      all_in = all_in && it != dims.end();
    }
  }
  //! ContextGate::admits(row) from the row's framing coordinates x (the same values and sums).
  bool admits(const double* x, std::uint32_t row) const {
    if (!all_in) return gate.admits(row);
    return gate.admits_values([this, x](int j) { return x[pos[static_cast<std::size_t>(j)]]; });
  }
  //! No row inside the box [lo, hi] (framing coordinates) is admitted: the gate's sum at the box
  //! point nearest its centre exceeds r2. Each term is at most a contained row's (the clamp lies
  //! between the centre and the row; rounding is monotone), so is their sum in the same order.
  bool excludes_box(const double* lo, const double* hi) const {
    double s = 0.0;
    for (int j = 0; j < gate.nd; ++j) {
      const int p = pos[static_cast<std::size_t>(j)];
      if (p < 0) continue;  // a dimension the framing lacks bounds nothing (a term >= 0 omitted)
      const double c = gate.q[static_cast<std::size_t>(j)];
      const double d = std::min(std::max(c, lo[p]), hi[p]) - c;
      s += d * d;
    }
    return s > gate.r2;
  }
  const ContextGate& gate;
  std::array<int, kMaxStateDim> pos{};  // gate dimension j's position in the framing (-1: absent)
  bool all_in = true;
};

void NeighborIndex::scan(const PackedRows& rows, std::size_t begin, std::size_t end, const double* q, const double* w,
                         const GateView* gate, CanonicalKnnResult& result) const {
  // Runs of up to kRun blocks of four rows (contiguous inside a chunk) through
  // kernels::block_sq_distances with the bound at the run's start, then (when any is below it)
  // the rows below the current bound offered in row order: the same offers as block by block
  // (a block stopped early has all four partial distances >= a bound that only decreases).
  constexpr std::size_t kLanes = PackedRows::kLanes;
  constexpr std::size_t kRun = 16;
  constexpr std::size_t kChunkBlocks = PackedRows::kChunkRows / kLanes;
  static_assert(kLanes == 4, "block_sq_distances reads four rows per block");
  const int k = rows.k();
  std::array<double, kRun * kLanes> part{};
  std::size_t blk = begin / kLanes;
  const std::size_t full_end = end / kLanes;  // blocks [blk, full_end) are fully published
  while (blk < full_end) {
    const std::size_t len = std::min({kRun, full_end - blk, kChunkBlocks - blk % kChunkBlocks});
    const double bound = result.worstDist();
    if (kernels::block_sq_distances(rows.block(blk), static_cast<Eigen::Index>(len), k, q, w, bound, part.data()) <
        bound)
      offer(part.data(), blk * kLanes, len * kLanes, begin, end, gate, result);
    blk += len;
  }
  if (blk * kLanes < end) {
    // The writer may be filling the lanes of the last block beyond `end`: that block is read
    // lane by lane (published rows only) into a local copy, unpublished lanes set to zero.
    std::array<double, kMaxStateDim * kLanes> tail_block{};
    const double* b = rows.block(blk);
    const std::size_t valid = end - blk * kLanes;
    for (std::size_t d = 0; d < static_cast<std::size_t>(k); ++d)
      for (std::size_t j = 0; j < kLanes; ++j) tail_block[d * kLanes + j] = j < valid ? b[d * kLanes + j] : 0.0;
    kernels::block_sq_distances(tail_block.data(), 1, k, q, w, result.worstDist(), part.data());
    offer(part.data(), blk * kLanes, kLanes, begin, end, gate, result);
  }
}

void NeighborIndex::offer(const double* part, std::size_t first, std::size_t count, std::size_t begin, std::size_t end,
                          const GateView* gate, CanonicalKnnResult& result) {
  double bound = result.worstDist();
  for (std::size_t j = 0; j < count; ++j) {
    const std::size_t r = first + j;
    if (part[j] < bound && r >= begin && r < end &&
        (gate == nullptr || gate->gate.admits(static_cast<std::uint32_t>(r)))) {
      result.addPoint(part[j], static_cast<std::uint32_t>(r));
      bound = result.worstDist();
    }
  }
}

std::uint32_t NeighborIndex::flatten(Tree& t, const Node* node, int k) const {
  const auto id = static_cast<std::uint32_t>(t.nodes.size());
  const auto ku = static_cast<std::size_t>(k);
  t.nodes.emplace_back();
  t.box_lo.resize(t.nodes.size() * ku);
  t.box_hi.resize(t.nodes.size() * ku);
  std::array<double, kMaxStateDim> lo{}, hi{};
  if (node->child1 == nullptr && node->child2 == nullptr) {
    const std::size_t l = node->node_type.lr.left, r = node->node_type.lr.right;
    t.nodes[id].left = static_cast<std::uint32_t>(l);
    t.nodes[id].right = static_cast<std::uint32_t>(r);
    for (int d = 0; d < k; ++d) {
      lo[static_cast<std::size_t>(d)] = std::numeric_limits<double>::infinity();
      hi[static_cast<std::size_t>(d)] = -std::numeric_limits<double>::infinity();
    }
    for (std::size_t p = l; p < r; ++p) {
      const double* x = t.ordered.data() + p * ku;
      for (std::size_t d = 0; d < ku; ++d) {
        lo[d] = std::min(lo[d], x[d]);
        hi[d] = std::max(hi[d], x[d]);
      }
    }
  } else {
    const std::uint32_t c1 = flatten(t, node->child1, k);
    const std::uint32_t c2 = flatten(t, node->child2, k);
    t.nodes[id].child1 = c1;
    t.nodes[id].child2 = c2;
    for (std::size_t d = 0; d < ku; ++d) {
      lo[d] = std::min(t.box_lo[c1 * ku + d], t.box_lo[c2 * ku + d]);
      hi[d] = std::max(t.box_hi[c1 * ku + d], t.box_hi[c2 * ku + d]);
    }
  }
  std::copy(lo.begin(), lo.begin() + k, t.box_lo.begin() + static_cast<std::ptrdiff_t>(id * ku));
  std::copy(hi.begin(), hi.begin() + k, t.box_hi.begin() + static_cast<std::ptrdiff_t>(id * ku));
  return id;
}

double NeighborIndex::box_distance(const Tree& t, std::uint32_t node, const double* q, const double* w, int k) {
  const double* lo = t.box_lo.data() + static_cast<std::size_t>(node) * static_cast<std::size_t>(k);
  const double* hi = t.box_hi.data() + static_cast<std::size_t>(node) * static_cast<std::size_t>(k);
  return weighted_sq_distance_impl(q, w, k, [q, lo, hi](int d) { return std::min(std::max(q[d], lo[d]), hi[d]); });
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
      for (int d = 0; d < k; ++d)
        t.ordered[p * ku + static_cast<std::size_t>(d)] = row[dims[static_cast<std::size_t>(d)]];
    }
    t.nodes.clear();
    t.box_lo.clear();
    t.box_hi.clear();
    if (t.kd->root_node != nullptr) flatten(t, t.kd->root_node, k);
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

bool NeighborIndex::gate_excludes(const Tree& t, std::uint32_t node, int k, const GateView* gate) {
  const std::size_t off = static_cast<std::size_t>(node) * static_cast<std::size_t>(k);
  return gate != nullptr && gate->excludes_box(t.box_lo.data() + off, t.box_hi.data() + off);
}

void NeighborIndex::descend(const Tree& t, std::uint32_t node, const double* q, const double* w, int k,
                            const GateView* gate, CanonicalKnnResult& result, SearchScratch& scratch) const {
  const FlatNode& nd = t.nodes[node];
  if (nd.child1 == 0) {
    const auto ku = static_cast<std::size_t>(k);
    double bound = result.worstDist();
    const double* pts = t.ordered.data();
    const std::uint32_t* orig = t.kd->vAcc.data();
    for (std::size_t p = nd.left; p < nd.right; ++p) {
      const double* x = pts + p * ku;
      const double d = weighted_sq_distance_bounded_impl(
          q, w, k, [x](int j) { return x[j]; }, bound);
      if (d < bound && (gate == nullptr || gate->admits(x, orig[p]))) {
        result.addPoint(d, orig[p]);
        bound = result.worstDist();
      }
    }
    scratch.visited += nd.right - nd.left;
    return;
  }
  // A child outside the gate holds no admitted row: it is never entered.
  const double inf = std::numeric_limits<double>::infinity();
  const double d1 = gate_excludes(t, nd.child1, k, gate) ? inf : box_distance(t, nd.child1, q, w, k);
  const double d2 = gate_excludes(t, nd.child2, k, gate) ? inf : box_distance(t, nd.child2, q, w, k);
  const bool first_is_1 = d1 <= d2;
  const std::uint32_t near = first_is_1 ? nd.child1 : nd.child2, far = first_is_1 ? nd.child2 : nd.child1;
  const double dnear = first_is_1 ? d1 : d2, dfar = first_is_1 ? d2 : d1;
  if (dnear <= result.worstDist()) descend(t, near, q, w, k, gate, result, scratch);
  if (dfar <= result.worstDist()) descend(t, far, q, w, k, gate, result, scratch);
}

int NeighborIndex::search(int slot, int f, const double* q, const double* w, std::size_t n, int k,
                          std::uint32_t* indices, double* dists, SearchScratch& scratch, bool sorted,
                          double initial_bound, const ContextGate* gate) const {
  const auto fi = static_cast<std::size_t>(f);
  const int kd = static_cast<int>(framings_[fi].size());
  int& countdown = scan_countdown_[fi];
  // The pinned slot's tree, unless the framing scans for now (countdown > 0) or it has none.
  const Tree* tree = nullptr;
  if (slot >= 0 && countdown == 0) {
    const Slot& s = slots_[static_cast<std::size_t>(slot)];
    if (s.count > 0 && s.count <= n && !s.trees[fi].nodes.empty()) tree = &s.trees[fi];
  } else if (countdown > 0) {
    --countdown;
  }
  std::optional<GateView> view;
  if (gate != nullptr) view.emplace(*gate, framings_[fi]);
  const GateView* gv = view ? &*view : nullptr;
  CanonicalKnnResult result(k, indices, dists, initial_bound);
  std::size_t tree_n = 0;
  if (tree != nullptr) {
    tree_n = slots_[static_cast<std::size_t>(slot)].count;
    scratch.visited = 0;
    if (box_distance(*tree, 0, q, w, kd) <= result.worstDist()) descend(*tree, 0, q, w, kd, gv, result, scratch);
    if (4 * scratch.visited > tree_n) countdown = kScanPeriod;
  }
  if (tree_n < n) scan(packed_[fi], tree_n, n, q, w, gv, result);
  if (sorted) result.finish();
  return result.size();
}

}  // namespace ilogmr
