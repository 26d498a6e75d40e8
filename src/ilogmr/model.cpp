#include "ilogmr/model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "ilogmr/demonstrations.hpp"
#include "ilogmr/gmm.hpp"
#include "ilogmr/gmr.hpp"
#include "ilogmr/kernels.hpp"
#include "ilogmr/local_model.hpp"
#include "ilogmr/neighbor_index.hpp"
#include "ilogmr/sample_store.hpp"
#include "ilogmr/standardizer.hpp"
#include "ilogmr/workspace.hpp"

namespace ilogmr {

const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kEmptyStore: return "empty store";
    case Status::kInvalidInput: return "invalid input";
    case Status::kStoreFull: return "store full";
    case Status::kNumericalFailure: return "numerical failure";
  }
  return "unknown status";
}

namespace {

// An int that is a dimension, a count or an index (never negative here) as a container index.
constexpr std::size_t ix(int i) { return static_cast<std::size_t>(i); }

}  // namespace

Workspace::Workspace(const Options& o, int num_framings)
    : joint_dim(o.state_dim + o.output_dim),
      max_neighbors(o.num_neighbors),
      knn_index(ix(num_framings) * ix(o.num_neighbors)),
      knn_dist(ix(num_framings) * ix(o.num_neighbors)),
      local(ix(joint_dim) * ix(o.num_neighbors)),
      predicted(ix(o.output_dim) * ix(o.num_neighbors)),
      target(ix(o.output_dim) * ix(o.num_neighbors)),
      em(joint_dim, o.num_neighbors, o.num_components),
      gmr(joint_dim, o.num_neighbors, o.num_components),
      framing(ix(num_framings)),
      local_demos(ix(num_framings) * ix(o.num_neighbors)) {
  for (auto& f : framing) f.gmm.resize(joint_dim, o.num_components);
}

namespace {

const Options& validated(const Options& o) {
  o.validate();
  return o;
}

bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// Re-expresses a standardized mixture fitted under `from` in the standardization `to`. The
// mixture's dimension i is the joint (x, y) dimension perm[i] (the framing's row order).
void restandardize(Gmm& g, const StatisticsSnapshot& from, const StatisticsSnapshot& to, const int* perm) {
  if (from.count == to.count) return;  // statistics only move when samples arrive
  g.factors_current = false;
  const int d = g.dim;
  std::array<double, kMaxJointDim> r{}, o{};
  for (int i = 0; i < d; ++i) {
    const std::size_t p = ix(perm[i]);
    r[ix(i)] = from.scale[p] / to.scale[p];
    o[ix(i)] = (from.mean[p] - to.mean[p]) / to.scale[p];
  }
  for (int c = 0; c < g.components; ++c) {
    const std::size_t k = ix(c);
    if (!g.active[k]) continue;
    for (int i = 0; i < d; ++i) g.mean[k][i] = g.mean[k][i] * r[ix(i)] + o[ix(i)];
    for (int j = 0; j < d; ++j)
      for (int i = 0; i < d; ++i) g.cov[k](i, j) *= r[ix(i)] * r[ix(j)];
  }
}

bool in_every(int d, const std::vector<std::vector<int>>& framings) {
  for (const auto& g : framings)
    if (std::find(g.begin(), g.end(), d) == g.end()) return false;
  return true;
}

}  // namespace

struct Model::Impl {
  explicit Impl(const Options& o)
      : opt(validated(o)),
        framings(opt.effective_framings()),
        nf(static_cast<int>(framings.size())),
        sd(opt.state_dim),
        od(opt.output_dim),
        jd(opt.state_dim + opt.output_dim),
        store(jd, opt.capacity),
        demos(opt.capacity),
        welford(jd),
        published(jd),
        index(store, framings),
        ws(opt, nf) {
    welford.set_units(sd, opt.state_unit, opt.output_unit);
    em.max_iterations = opt.em_max_iterations;
    em.max_iterations_warm = opt.em_max_iterations_warm;
    em.tolerance = opt.em_tolerance;
    em.kmeans_iterations = opt.kmeans_iterations;
    em.regularization = opt.covariance_regularization;
    em.seed = opt.seed;
    perm.resize(framings.size());
    dx.resize(framings.size());
    for (std::size_t f = 0; f < framings.size(); ++f) dx[f] = row_order(framings[f], perm[f]);
    gate.store = &store;
    gate.r2 = opt.context_radius * opt.context_radius;
    for (int d = 0; d < sd && opt.context_radius > 0.0 && framings.size() > 1; ++d)
      if (in_every(d, framings)) {
        gate.dims[ix(gate.nd++)] = d;
        gated[ix(d)] = true;
      }
  }

  // Row order of a framing's local matrix and the number of dimensions its GMR conditions on
  // (returned). kFramingOwnDims: [the framing's own dims, other state dims, y], conditioning on
  // the first rows (a lone framing: all its dims); the mixture is still fitted on all rows (the
  // paper: "the GMR is presented the full dataset in all the dimensions"), the regression uses
  // its marginal over [x_f', y]. kAllDims: the identity order, all state dimensions.
  int row_order(const std::vector<int>& framing, std::array<int, kMaxJointDim>& p) const {
    std::size_t r = 0;
    int conditioned = sd;
    if (opt.conditioning == Conditioning::kAllDims) {
      for (int d = 0; d < sd; ++d) p[r++] = d;
    } else {
      std::array<bool, kMaxStateDim> used{};
      for (int d : framing) {
        if (framings.size() > 1 && in_every(d, framings)) continue;  // shared by every framing: no input
        p[r++] = d;
        used[ix(d)] = true;
      }
      conditioned = static_cast<int>(r);
      for (int d = 0; d < sd; ++d)
        if (!used[ix(d)]) p[r++] = d;
    }
    for (int i = 0; i < od; ++i) p[r++] = sd + i;
    return conditioned;
  }

  Status insert_one(const double* x, const double* y, std::int64_t demonstration) {
    if (x == nullptr || y == nullptr || !all_finite(x, sd) || !all_finite(y, od)) return Status::kInvalidInput;
    std::array<double, kMaxJointDim> row{};
    std::copy(x, x + sd, row.begin());
    std::copy(y, y + od, row.begin() + sd);
    if (!store.append_unpublished(row.data())) return Status::kStoreFull;
    demos.append(store.written() - 1, demonstration);
    index.append(row.data());
    welford.add(row.data());
    published.publish(welford);  // the reader's visible prefix is the statistics' count
    store.publish();
    return Status::kOk;
  }

  void maybe_rebuild() {
    const std::size_t n = store.written();
    if (n - index.indexed() <= ix(opt.brute_force_tail)) return;
    std::array<double, kMaxStateDim> scale{};
    for (int d = 0; d < sd; ++d) scale[ix(d)] = welford.scale(d);
    index.rebuild(n, scale.data());
  }

  // What every framing's steps share at one query.
  struct Query {
    bool want_error;  // E_f is computed (several weighted framings, or Options::compute_single_framing_error)
    double min_norm;  // demonstrated outputs at most this long have no direction (skipped by E_f)
  };

  Status predict(const double* xq, int only, Prediction& out);
  void set_framing_query(int f, const double* xq);
  void set_framing_weights(int f, bool with_context);
  std::size_t find_local_sets(const double* xq, int only);
  const ContextGate* set_gate(const double* xq);
  int search_local(int slot, int f, std::size_t n, int k, std::uint32_t* rows, double* dists, double seed,
                   const ContextGate* gate, bool sorted);
  Query prepare_query(const double* xq, int only);
  void load_local_set(int f, int cnt);
  bool fit_and_regress(int f, FramingResult& fr);
  bool framing_error(int f, const Query& q, FramingResult& fr);
  void weigh(int f, const Query& q, FramingResult& fr);
  void stable_end(int f, const double* xq, FramingResult& fr) const;
  bool nearest_path_point(int f, const double* xq, const double* y, double* point, double& spread) const;
  void path_attraction(int f, const double* xq, FramingResult& fr) const;
  int pool_local_demos(const Prediction& out);
  void speed_cap(int f, FramingResult& fr) const;
  double goal_unit() const;
  double goal_spread(int f, int num_demos, double unit) const;
  void apply_goal_consistency(Prediction& out);
  Status blend(Prediction& out) const;

  Options opt;
  std::vector<std::vector<int>> framings;
  int nf;  // framings
  int sd, od, jd;
  std::vector<std::array<int, kMaxJointDim>> perm;  // per framing: local row r holds joint dim perm[r]
  std::vector<int> dx;                              // per framing: dimensions its GMR conditions on
  EmOptions em;
  SampleStore store;
  DemoIndex demos;
  Standardizer welford;
  PublishedStatistics published;
  NeighborIndex index;
  Workspace ws;
  ContextGate gate;                        // Options::context_radius: the dims in every framing (gate.nd = 0: off)
  std::array<bool, kMaxStateDim> gated{};  // per state dim: one of gate.dims (out of the gated search metric)
};

// Algorithm 1 at x_q: i) the local sets, then per framing ii-v) fit and regress, vi) the
// framing's error and weight, and vii) the blend.
Status Model::Impl::predict(const double* xq, int only, Prediction& out) {
  const auto t0 = std::chrono::steady_clock::now();
  out.mean.fill(0.0);
  out.covariance.fill(0.0);
  for (auto& fr : out.framings) fr = FramingResult{};
  out.num_framings = nf;
  out.store_size = 0;
  Status s = Status::kInvalidInput;
  if (xq != nullptr && all_finite(xq, sd)) {
    out.store_size = find_local_sets(xq, only);
    s = out.store_size == 0 ? Status::kEmptyStore : Status::kOk;
  }
  if (s == Status::kOk) {
    const Query q = prepare_query(xq, only);
    for (int f = 0; f < nf; ++f) {
      if (only >= 0 && f != only) continue;
      FramingResult& fr = out.framings[ix(f)];
      if (!fit_and_regress(f, fr)) continue;
      if (opt.path_attraction) path_attraction(f, xq, fr);
      if (opt.stable_end) stable_end(f, xq, fr);
      if (opt.local_speed_cap) speed_cap(f, fr);
      if (!q.want_error)
        fr.error = -1.0;
      else if (!framing_error(f, q, fr))
        continue;
      weigh(f, q, fr);
    }
    if (q.want_error && opt.goal_consistency) apply_goal_consistency(out);
    s = blend(out);
  }
  out.compute_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

// The context gate at x_q (its context dimensions' values), or nullptr when gating is off.
const ContextGate* Model::Impl::set_gate(const double* xq) {
  for (int j = 0; j < gate.nd; ++j) gate.q[ix(j)] = xq[gate.dims[ix(j)]];
  return gate.nd > 0 ? &gate : nullptr;
}

// Framing f's k nearest rows (Options::context_radius): those the gate admits, searched from the
// seed bound and, if that finds fewer than k, without it; ungated when fewer than k are admitted.
// The result is the same whatever the seed: it only prunes.
int Model::Impl::search_local(int slot, int f, std::size_t n, int k, std::uint32_t* rows, double* dists, double seed,
                              const ContextGate* g, bool sorted) {
  constexpr double kNone = std::numeric_limits<double>::max();
  const double* q = ws.query.data();
  const double* w = ws.weights.data();
  int cnt = index.search(slot, f, q, w, n, k, rows, dists, ws.search, sorted, seed, g);
  if (g != nullptr && cnt < k && seed < kNone)
    cnt = index.search(slot, f, q, w, n, k, rows, dists, ws.search, sorted, kNone, g);
  if (g != nullptr && cnt < k) {  // ungated: the context back in the metric, so no seed of the gated one
    set_framing_weights(f, /*with_context=*/true);
    cnt = index.search(slot, f, q, w, n, k, rows, dists, ws.search, sorted, kNone);
  }
  return cnt;
}

// Framing f's coordinates of x_q and its metric weights into ws (set_framing_weights, the gated
// search's: without the context).
void Model::Impl::set_framing_query(int f, const double* xq) {
  const auto& dims = framings[ix(f)];
  for (std::size_t j = 0; j < dims.size(); ++j) ws.query[j] = xq[dims[j]];
  set_framing_weights(f, /*with_context=*/false);
}

// Framing f's metric weights: 1 / scale^2 of the snapshot; 0 for the context dimensions while the
// gate is on and they are not wanted (Options::context_radius: the gate matches the context).
void Model::Impl::set_framing_weights(int f, bool with_context) {
  const auto& dims = framings[ix(f)];
  for (std::size_t j = 0; j < dims.size(); ++j) {
    const std::size_t d = ix(dims[j]);
    ws.weights[j] = !with_context && gated[d] ? 0.0 : 1.0 / (ws.stats.scale[d] * ws.stats.scale[d]);
  }
}

// Step i: the local set of every framing (all, or only `only`), with one pinned set of trees and
// one statistics snapshot (ws.stats). Returns the samples visible to the search.
std::size_t Model::Impl::find_local_sets(const double* xq, int only) {
  const int slot = index.acquire();
  published.read(ws.stats);
  const std::size_t n = ws.stats.count;
  const std::size_t N = ix(opt.num_neighbors);
  const int k = static_cast<int>(std::min(N, n));
  const ContextGate* g = set_gate(xq);
  for (int f = 0; f < nf && n > 0; ++f) {
    if (only >= 0 && f != only) continue;
    const std::size_t fu = ix(f);
    const auto& dims = framings[fu];
    set_framing_query(f, xq);
    std::uint32_t* rows = ws.knn_index.data() + fu * N;
    // The previous call's k neighbours of this framing (distinct stored rows) bound the new
    // k-th distance: the search then offers far fewer candidates (exact either way). With the
    // same statistics (the same metric), by the triangle inequality from the previous query q'
    // and its k-th distance D' (the root of the result's heap): (sqrt D' + |q - q'|)^2; else
    // the largest distance from q to those rows.
    const int nd = static_cast<int>(dims.size());
    double seed = std::numeric_limits<double>::max();
    if (ws.knn_valid[fu] == k && ws.knn_stats_count[fu] == n) {
      const double step = weighted_sq_distance_packed(ws.query.data(), ws.knn_query[fu].data(), ws.weights.data(), nd);
      const double r = std::sqrt(ws.knn_dist[fu * N]) + std::sqrt(step);
      seed = r * r;
    } else if (ws.knn_valid[fu] == k) {
      seed = 0.0;
      for (int j = 0; j < k; ++j)
        seed = std::max(seed,
                        weighted_sq_distance(ws.query.data(), store.row(rows[j]), dims.data(), ws.weights.data(), nd));
    }
    ws.knn_count[fu] = search_local(slot, f, n, k, rows, ws.knn_dist.data() + fu * N, seed, g, /*sorted=*/false);
    ws.knn_valid[fu] = ws.knn_count[fu];
    ws.knn_stats_count[fu] = n;
    std::copy(ws.query.begin(), ws.query.begin() + nd, ws.knn_query[fu].begin());
  }
  index.release(slot);
  return n;
}

// The standardized x_q (ws.zquery) and what the framings' steps share.
Model::Impl::Query Model::Impl::prepare_query(const double* xq, int only) {
  for (int d = 0; d < sd; ++d) ws.zquery[ix(d)] = (xq[d] - ws.stats.mean[ix(d)]) / ws.stats.scale[ix(d)];
  // The RMS output norm of the store: outputs 1000x smaller have no usable direction.
  double rms2 = 0.0;
  for (int i = 0; i < od; ++i) {
    const std::size_t u = ix(sd + i);
    rms2 += ws.stats.scale[u] * ws.stats.scale[u] + ws.stats.mean[u] * ws.stats.mean[u];
  }
  const int active_framings = only >= 0 ? 1 : nf;
  // With framing_weight_power 0 every weight is 1 whatever E_f is, so it is not computed.
  const bool want = (active_framings > 1 && opt.framing_weight_power > 0.0) || opt.compute_single_framing_error;
  return Query{want, 1e-3 * std::sqrt(rms2)};
}

// Framing f's cnt local points, in canonical (row) order so that EM does not depend on distance
// ties or tree shape (a radix sort: the rows are distinct), standardized and in the framing's row
// order straight into EM's Structure-of-Arrays points (jd x cnt, row r at r * cnt).
void Model::Impl::load_local_set(int f, int cnt) {
  std::uint32_t* rows = ws.knn_index.data() + ix(f) * ix(opt.num_neighbors);
  // ws.em.assign (k-means labels, max_points ints) is free until EM: the sort's scratch.
  sort_rows(rows, cnt, static_cast<std::uint32_t>(ws.stats.count - 1),
            reinterpret_cast<std::uint32_t*>(ws.em.assign.data()));
  const int* pf = perm[ix(f)].data();
  std::array<double, kMaxJointDim> mean{}, scale{};
  for (int r = 0; r < jd; ++r) {
    mean[ix(r)] = ws.stats.mean[ix(pf[r])];
    scale[ix(r)] = ws.stats.scale[ix(pf[r])];
  }
  double* z = begin_points(jd, cnt, ws.em);
  constexpr int kRun = 64;  // rows per run: their pointers stay in registers / L1
  std::array<const double*, kRun> src{};
  for (int j0 = 0; j0 < cnt; j0 += kRun) {
    const int len = std::min(kRun, cnt - j0);
    for (int j = 0; j < len; ++j) src[ix(j)] = store.row(rows[j0 + j]);
    for (int r = 0; r < jd; ++r) {
      const int c = pf[r];
      double* out = z + ix(r) * ix(cnt) + ix(j0);
      for (int j = 0; j < len; ++j) out[j] = src[ix(j)][c];
    }
  }
  kernels::standardize_rows(z, cnt, jd, cnt, mean.data(), scale.data());  // the raw values, in place
}

// Steps ii-v for framing f: EM on all dimensions of its local set (warm-started from this
// framing's previous mixture, kept in its row order, when allowed), then the GMR at x_q
// conditioned on the first dx[f] rows, back in raw units into fr.prediction and, standardized,
// ws.framing_cov[f]. False when the framing has no usable mixture or regression.
bool Model::Impl::fit_and_regress(int f, FramingResult& fr) {
  const std::size_t fu = ix(f);
  const int cnt = ws.knn_count[fu];
  fr.neighbors = cnt;
  if (cnt < 1) return false;
  load_local_set(f, cnt);
  const int* pf = perm[fu].data();
  FramingState& st = ws.framing[fu];
  if (opt.warm_start && st.gmm.valid) restandardize(st.gmm, st.fitted_in, ws.stats, pf);
  const EmStats es = fit_gmm_loaded(opt.num_components, em, opt.warm_start, st.gmm, ws.em, ws.local.data());
  st.fitted_in = ws.stats;
  fr.em_iterations = es.iterations;
  fr.warm_started = es.warm_started;
  fr.kmeans_updates = es.kmeans_updates;
  if (!es.ok) return false;
  std::array<double, kMaxStateDim> zq{};
  for (int r = 0; r < dx[fu]; ++r) zq[ix(r)] = ws.zquery[ix(pf[r])];
  std::array<double, kMaxOutputDim> ym{};
  const double cap = opt.bounded_extrapolation ? chi_radius_95(dx[fu]) : 0.0;
  if (!gmr_predict(st.gmm, dx[fu], od, zq.data(), ym.data(), ws.framing_cov[fu].data(), cap)) return false;
  for (int i = 0; i < od; ++i) {
    const std::size_t u = ix(sd + i);
    fr.prediction[ix(i)] = ws.stats.mean[u] + ws.stats.scale[u] * ym[ix(i)];
  }
  return true;
}

// Options::local_speed_cap: framing f's prediction scaled down, where needed, to the largest
// output norm of its local samples (raw units).
void Model::Impl::speed_cap(int f, FramingResult& fr) const {
  const std::size_t fu = ix(f);
  const int cnt = ws.knn_count[fu];
  const std::uint32_t* rows = ws.knn_index.data() + fu * ix(opt.num_neighbors);
  double mx = 0.0;
  for (int j = 0; j < cnt; ++j) {
    const double* row = store.row(rows[j]);
    double s2 = 0.0;
    for (int i = 0; i < od; ++i) s2 += row[sd + i] * row[sd + i];
    mx = std::max(mx, s2);
  }
  double p2 = 0.0;
  for (int i = 0; i < od; ++i) p2 += fr.prediction[ix(i)] * fr.prediction[ix(i)];
  if (p2 > mx && p2 > 0.0) {
    const double k = std::sqrt(mx / p2);
    for (int i = 0; i < od; ++i) fr.prediction[ix(i)] *= k;
  }
}

// Step vi, E_f: the mean training angle error of framing f's GMR on its own local set, with the
// same conditioning as its prediction (how well y follows from the framing's dimensions there),
// at every Options::framing_error_every-th local point in store order.
bool Model::Impl::framing_error(int f, const Query& q, FramingResult& fr) {
  const int every = opt.framing_error_every;
  const std::size_t fu = ix(f);
  const int cnt = ws.knn_count[fu];
  const int used = (cnt + every - 1) / every;
  const Gmm& gmm = ws.framing[fu].gmm;
  MatrixMap pred(ws.predicted.data(), od, used);
  MatrixMap targ(ws.target.data(), od, used);
  if (!gmr_predict_fitted(gmm, dx[fu], od, cnt, every, ws.em, pred, ws.gmr)) return false;
  const std::uint32_t* rows = ws.knn_index.data() + fu * ix(opt.num_neighbors);
  for (int j = 0; j < used; ++j) {
    const double* row = store.row(rows[j * every]);
    for (int i = 0; i < od; ++i) {
      const std::size_t u = ix(sd + i);
      pred(i, j) = ws.stats.mean[u] + ws.stats.scale[u] * pred(i, j);
      targ(i, j) = row[sd + i];
    }
  }
  fr.error = mean_angle_error(ConstMatrixMap(ws.predicted.data(), od, used), ConstMatrixMap(ws.target.data(), od, used),
                              q.min_norm, nullptr);
  return true;
}

// Step vi, w_f = (1 / (floor + E_f))^power, E_f from the framing's running mean when
// Options::framing_error_memory > 0; 1 when E_f is not computed; 0 when not finite.
void Model::Impl::weigh(int f, const Query& q, FramingResult& fr) {
  FramingState& st = ws.framing[ix(f)];
  double e = fr.error;
  if (q.want_error && opt.framing_error_memory > 0 && std::isfinite(e)) {
    st.error_count = std::min(st.error_count + 1, opt.framing_error_memory);
    st.error_memory += (e - st.error_memory) / st.error_count;
    e = st.error_memory;
  }
  fr.weight = q.want_error ? framing_weight(e, opt.framing_error_floor, opt.framing_weight_power) : 1.0;
  fr.ok = std::isfinite(fr.weight) && std::isfinite(fr.prediction[0]);
  if (!fr.ok) fr.weight = 0.0;
}

namespace {

// The goal (the newest visible sample of the demonstration) of a run of local rows: the local
// rows are in store order, so consecutive rows mostly share a demonstration and its goal is looked
// up once per run.
class GoalCursor {
 public:
  GoalCursor(const SampleStore& store, const DemoIndex& demos, std::size_t visible)
      : store_(store), demos_(demos), visible_(visible) {}
  //! The goal row of `row`'s demonstration; `changed` tells whether it differs from the last call's.
  const double* goal(std::uint32_t row, bool& changed) {
    const std::uint32_t slot = demos_.slot(row);
    changed = slot != slot_;
    if (changed) {
      slot_ = slot;
      goal_ = store_.row(demos_.last_row(row, visible_));
    }
    return goal_;
  }

 private:
  const SampleStore& store_;
  const DemoIndex& demos_;
  std::size_t visible_;
  std::uint32_t slot_ = 0xffffffffu;
  const double* goal_ = nullptr;
};

}  // namespace

// Framing f's demonstrated path near x_q along y (its prediction), in the framing's own dimensions
// (raw units): the mean of the kPathSamples local samples nearest x_q there among those moving with
// y (y_i . y > 0; the smallest (distance, row) pairs: the local rows are in row order), and the local
// set's RMS spread about its mean. False for a framing whose own dimensions are not the outputs'
// count, or fewer than kPathSamples local samples moving with y.
bool Model::Impl::nearest_path_point(int f, const double* xq, const double* y, double* point, double& spread) const {
  constexpr int kPathSamples = 8;
  const std::size_t fu = ix(f);
  const int cnt = ws.knn_count[fu];
  if (dx[fu] != od || cnt < kPathSamples) return false;
  const std::uint32_t* rows = ws.knn_index.data() + fu * ix(opt.num_neighbors);
  const int* pf = perm[fu].data();
  std::array<double, kPathSamples> best_d{};
  std::array<std::uint32_t, kPathSamples> best_row{};
  std::array<double, kMaxOutputDim> sum{}, sum2{};
  int worst = 0, held = 0;  // the slot of the farthest of the held samples; samples held
  for (int j = 0; j < cnt; ++j) {
    const double* row = store.row(rows[j]);
    double d = 0.0, along = 0.0;
    for (int r = 0; r < od; ++r) {
      const double v = row[pf[r]], t = v - xq[pf[r]];
      d += t * t;
      along += row[sd + r] * y[r];
      sum[ix(r)] += v;
      sum2[ix(r)] += v * v;
    }
    if (!(along > 0.0)) continue;  // a pass the other way (or at rest) is no path to follow here
    if (held < kPathSamples || d < best_d[ix(worst)]) {
      const int slot = held < kPathSamples ? held++ : worst;
      best_d[ix(slot)] = d;
      best_row[ix(slot)] = rows[j];
      if (held == kPathSamples)
        for (int i = 0; i < kPathSamples; ++i) {
          const bool later = best_d[ix(i)] == best_d[ix(worst)] && best_row[ix(i)] > best_row[ix(worst)];
          worst = best_d[ix(i)] > best_d[ix(worst)] || later ? i : worst;
        }
    }
  }
  if (held < kPathSamples) return false;
  double var = 0.0;
  for (int r = 0; r < od; ++r) {
    const double m = sum[ix(r)] / cnt;
    var += std::max(0.0, sum2[ix(r)] / cnt - m * m);
    point[r] = 0.0;
    for (int i = 0; i < kPathSamples; ++i) point[r] += store.row(best_row[ix(i)])[pf[r]] / kPathSamples;
  }
  spread = std::sqrt(var);
  return spread > 0.0 && std::isfinite(spread);
}

// Options::path_attraction on framing f's prediction.
void Model::Impl::path_attraction(int f, const double* xq, FramingResult& fr) const {
  std::array<double, kMaxOutputDim> p{};
  double spread = 0.0;
  if (!nearest_path_point(f, xq, fr.prediction.data(), p.data(), spread)) return;
  const int* pf = perm[ix(f)].data();
  std::array<double, kMaxOutputDim> e{};
  double yy = 0.0, ey = 0.0;
  for (int r = 0; r < od; ++r) {
    e[ix(r)] = xq[pf[r]] - p[ix(r)];
    yy += fr.prediction[ix(r)] * fr.prediction[ix(r)];
    ey += e[ix(r)] * fr.prediction[ix(r)];
  }
  if (!(yy > 0.0) || !std::isfinite(yy)) return;
  double across = 0.0;  // |e - (e . u) u|
  for (int r = 0; r < od; ++r) {
    e[ix(r)] -= ey / yy * fr.prediction[ix(r)];
    across += e[ix(r)] * e[ix(r)];
  }
  across = std::sqrt(across);
  // (|y| / s) per unit offset, up to an offset of one spread: beyond the local set's extent the
  // pull stays |y| (the framing's local model is not beside this path any more).
  const double rate = std::sqrt(yy) / std::max(spread, across);
  for (int r = 0; r < od; ++r) fr.prediction[ix(r)] -= rate * e[ix(r)];
  fr.path_attraction_rate = rate;
}

// The stable end of framing f (Options::stable_end): over its local set, e_i = x_i - g_i in its
// conditioning dimensions (g_i the newest visible sample of row i's demonstration) and y_i; where
// the approach -e_i . y_i makes at least 90 % of sum |e_i . y_i|, rate = sum(-e_i . y_i) /
// sum |e_i|^2, and the prediction y_f at x_q, with e = x_q - g_f (g_f the mean of the g_i), is
// held to e . y_f <= -rate |e|^2: where y_f approaches already (e . y_f < 0) but too slowly, by
// speeding it up in its own direction (the path attraction's kept) to rate |e|, the speed at which
// the local demonstrations approach from |e| (no faster than the fastest local sample); where it
// does not approach, by moving it along e just enough.
void Model::Impl::stable_end(int f, const double* xq, FramingResult& fr) const {
  const std::size_t fu = ix(f);
  const int cnt = ws.knn_count[fu];
  if (dx[fu] != od || cnt < 2) return;
  const std::uint32_t* rows = ws.knn_index.data() + fu * ix(opt.num_neighbors);
  const int* pf = perm[fu].data();
  const std::size_t visible = ws.stats.count;
  std::array<double, kMaxOutputDim> goal{};
  double approach = 0.0, net = 0.0, total = 0.0, ee_sum = 0.0, vmax2 = 0.0;
  GoalCursor goals(store, demos, visible);
  bool changed = false;
  for (int j = 0; j < cnt; ++j) {
    const double* row = store.row(rows[j]);
    const double* g = goals.goal(rows[j], changed);
    double ey = 0.0, ee = 0.0, yy = 0.0;
    for (int r = 0; r < od; ++r) {
      const double e = row[pf[r]] - g[pf[r]];
      ey += e * row[sd + r];
      ee += e * e;
      yy += row[sd + r] * row[sd + r];
      goal[ix(r)] += g[pf[r]];
    }
    vmax2 = std::max(vmax2, yy);
    approach += std::max(0.0, -ey);
    net -= ey;
    total += std::abs(ey);
    ee_sum += ee;
  }
  constexpr double kApproachShare = 0.9;  // "all approach": the resting samples' noise allowed
  if (!(total > 0.0) || approach < kApproachShare * total || !(net > 0.0) || !(ee_sum > 0.0)) return;
  const double rate = net / ee_sum;
  double ey = 0.0, ee = 0.0, yy = 0.0;
  std::array<double, kMaxOutputDim> e{};
  for (int r = 0; r < od; ++r) {
    e[ix(r)] = xq[pf[r]] - goal[ix(r)] / cnt;
    ey += e[ix(r)] * fr.prediction[ix(r)];
    ee += e[ix(r)] * e[ix(r)];
    yy += fr.prediction[ix(r)] * fr.prediction[ix(r)];
  }
  const double excess = ey + rate * ee;
  if (!(ee > 0.0) || !(excess > 0.0) || !std::isfinite(excess)) return;
  if (ey < 0.0) {  // approaching too slowly: along y_f at the demonstrated approach speed rate |e|
    const double k = std::sqrt(std::max(1.0, std::min(vmax2, rate * rate * ee) / yy));
    for (int r = 0; r < od; ++r) fr.prediction[ix(r)] *= k;
  } else {
    for (int r = 0; r < od; ++r) fr.prediction[ix(r)] -= excess / ee * e[ix(r)];
  }
  fr.stable_end_rate = rate;
}

// The demonstrations that the usable framings' local sets draw from, pooled: into the first
// entries of ws.local_demos, each distinct demonstration once with its goal row (the newest sample
// of it that this prediction sees) and its local points summed over the framings. Returns how
// many. Each local set is in store order, so its rows come in runs of one demonstration: the runs
// are sorted by slot (no allocation) and merged.
int Model::Impl::pool_local_demos(const Prediction& out) {
  auto* e = ws.local_demos.data();
  std::size_t n = 0;
  for (int f = 0; f < nf; ++f) {
    if (!out.framings[ix(f)].ok) continue;
    const std::uint32_t* rows = ws.knn_index.data() + ix(f) * ix(opt.num_neighbors);
    for (int j = 0; j < ws.knn_count[ix(f)]; ++j) {
      const std::uint32_t slot = demos.slot(rows[j]);
      if (n > 0 && e[n - 1].slot == slot)
        ++e[n - 1].count;
      else
        e[n++] = {slot, rows[j], 1};
    }
  }
  std::sort(e, e + n, [](const Workspace::LocalDemo& a, const Workspace::LocalDemo& b) { return a.slot < b.slot; });
  std::size_t d = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (d > 0 && e[d - 1].slot == e[j].slot)
      e[d - 1].count += e[j].count;
    else
      e[d++] = e[j];
  }
  for (std::size_t k = 0; k < d; ++k) e[k].row = static_cast<std::uint32_t>(demos.last_row(e[k].row, ws.stats.count));
  return static_cast<int>(d);
}

// The unit of every framing's s_f: the RMS standard deviation over all framings' conditioning
// dimensions. The spreads of different framings are compared, so they are measured in one unit;
// each dimension's own scale would shrink the goals' spread in a framing whose coordinates vary
// more over the store (on the arm, hand - object: 1.5x hand - start's) and favour it for that alone.
double Model::Impl::goal_unit() const {
  double ss = 0.0;
  int n = 0;
  for (int f = 0; f < nf; ++f)
    for (int r = 0; r < dx[ix(f)]; ++r) {
      const double sc = ws.stats.scale[ix(perm[ix(f)][ix(r)])];
      ss += sc * sc;
      ++n;
    }
  return std::sqrt(ss / n);
}

// s_f of framing f: the RMS spread, in its conditioning dimensions (raw / unit, goal_unit), of the
// goals of the pooled local demonstrations (pool_local_demos), each weighed by its local points.
// Every framing is judged on the same demonstrations: a framing whose own local set leaves out the
// demonstrations that disagree in it cannot look consistent by that.
double Model::Impl::goal_spread(int f, int num_demos, double unit) const {
  const int* pf = perm[ix(f)].data();
  const int nd = dx[ix(f)];
  const auto* e = ws.local_demos.data();
  std::array<double, kMaxStateDim> mean{};
  double total = 0.0;
  for (int k = 0; k < num_demos; ++k) {
    const double* g = store.row(e[k].row);
    const double c = e[k].count;
    for (int r = 0; r < nd; ++r) mean[ix(r)] += c * g[pf[r]] / unit;
    total += c;
  }
  for (int r = 0; r < nd; ++r) mean[ix(r)] /= total;
  double ss = 0.0;
  for (int k = 0; k < num_demos; ++k) {
    const double* g = store.row(e[k].row);
    for (int r = 0; r < nd; ++r) {
      const double d = g[pf[r]] / unit - mean[ix(r)];
      ss += e[k].count * d * d;
    }
  }
  return std::sqrt(ss / total);
}

// The goal factor (Options::goal_consistency): w_f *= (1 / (framing_goal_floor + s_f))^2 for every
// usable framing, or for none when the local sets hold a single demonstration (s_f would be 0
// without evidence of agreement).
void Model::Impl::apply_goal_consistency(Prediction& out) {
  const int num_demos = pool_local_demos(out);
  if (num_demos < 2) return;
  const double unit = goal_unit();
  std::array<double, kMaxFramings> s{};
  for (int f = 0; f < nf; ++f) {
    if (!out.framings[ix(f)].ok) continue;
    s[ix(f)] = goal_spread(f, num_demos, unit);
    if (!std::isfinite(s[ix(f)])) return;
  }
  for (int f = 0; f < nf; ++f) {
    FramingResult& fr = out.framings[ix(f)];
    if (!fr.ok) continue;
    fr.goal_spread = s[ix(f)];
    const double g = opt.framing_goal_floor + s[ix(f)];
    fr.weight /= g * g;
  }
}

// Step vii: mean = sum(w_f y_f) / sum(w_f) over the usable framings, the covariance
// weight-averaged the same way (raw units); the weights normalised.
Status Model::Impl::blend(Prediction& out) const {
  double wsum = 0.0;
  for (std::size_t f = 0; f < framings.size(); ++f) {
    const FramingResult& fr = out.framings[f];
    if (!fr.ok) continue;
    for (int j = 0; j < od; ++j)  // out.covariance accumulates sum(w_f Cov_f), raw units
      for (int i = 0; i < od; ++i) {
        const double sij = ws.stats.scale[ix(sd + i)] * ws.stats.scale[ix(sd + j)];
        out.covariance[ix(i * od + j)] += fr.weight * sij * ws.framing_cov[f][ix(j * od + i)];
      }
    wsum += fr.weight;
  }
  if (!(wsum > 0.0)) {
    out.covariance.fill(0.0);
    for (auto& fr : out.framings) fr.weight = 0.0;
    return Status::kNumericalFailure;
  }
  for (std::size_t f = 0; f < framings.size(); ++f) {
    FramingResult& fr = out.framings[f];
    if (!fr.ok) continue;
    fr.weight /= wsum;
    for (int i = 0; i < od; ++i) out.mean[ix(i)] += fr.weight * fr.prediction[ix(i)];
  }
  for (int i = 0; i < od * od; ++i) out.covariance[ix(i)] /= wsum;
  return Status::kOk;
}

Model::Model(const Options& options) : impl_(new Impl(options)) {}
Model::~Model() = default;

Status Model::insert(const double* x, const double* y, std::int64_t demonstration) {
  const Status s = impl_->insert_one(x, y, demonstration);
  if (s == Status::kOk) impl_->maybe_rebuild();
  return s;
}

Status Model::insert_batch(const double* xs, const double* ys, std::size_t count, std::size_t* inserted,
                           std::int64_t demonstration) {
  std::size_t ok = 0;
  Status result = Status::kOk;
  const std::size_t sd = ix(impl_->sd);
  const std::size_t od = ix(impl_->od);
  for (std::size_t i = 0; i < count; ++i) {
    const Status s = impl_->insert_one(xs + i * sd, ys + i * od, demonstration);
    if (s == Status::kOk) {
      ++ok;
    } else {
      if (result == Status::kOk) result = s;
      if (s == Status::kStoreFull) break;
    }
  }
  impl_->maybe_rebuild();
  if (inserted != nullptr) *inserted = ok;
  return result;
}

Status Model::predict(const double* x_query, Prediction& out) { return impl_->predict(x_query, -1, out); }

Status Model::predict_single_framing(const double* x_query, int framing, Prediction& out) {
  if (framing < 0 || framing >= impl_->nf) {
    out = Prediction{};
    out.num_framings = impl_->nf;
    return Status::kInvalidInput;
  }
  return impl_->predict(x_query, framing, out);
}

int Model::neighbors(const double* x_query, int framing, std::size_t* indices, double* sq_distances, int capacity,
                     std::size_t* visible) {
  Impl& m = *impl_;
  if (x_query == nullptr || !all_finite(x_query, m.sd) || framing < 0 || framing >= m.nf || capacity < 0) return -1;
  const int slot = m.index.acquire();
  m.published.read(m.ws.stats);
  const std::size_t n = m.ws.stats.count;
  if (visible != nullptr) *visible = n;
  m.set_framing_query(framing, x_query);
  // The local set predict() would use (the gate decides on N rows), sorted; its first `capacity`.
  const int k = std::min(m.opt.num_neighbors, static_cast<int>(std::min<std::size_t>(n, 1u << 30)));
  const int found = n == 0 ? 0
                           : m.search_local(slot, framing, n, k, m.ws.knn_index.data(), m.ws.knn_dist.data(),
                                            std::numeric_limits<double>::max(), m.set_gate(x_query), true);
  m.index.release(slot);
  m.ws.knn_valid[0] = 0;  // framing 0's seed rows were overwritten
  const int cnt = std::min(capacity, found);
  for (int j = 0; j < cnt; ++j) {
    if (indices != nullptr) indices[j] = m.ws.knn_index[ix(j)];
    if (sq_distances != nullptr) sq_distances[j] = m.ws.knn_dist[ix(j)];
  }
  return cnt;
}

bool Model::sample(std::size_t i, double* x, double* y) const {
  if (i >= impl_->store.size()) return false;
  const double* row = impl_->store.row(i);
  if (x != nullptr) std::copy(row, row + impl_->sd, x);
  if (y != nullptr) std::copy(row + impl_->sd, row + impl_->jd, y);
  return true;
}

std::size_t Model::size() const { return impl_->store.size(); }
const Options& Model::options() const { return impl_->opt; }
const std::vector<std::vector<int>>& Model::framings() const { return impl_->framings; }

void Model::statistics(double* mean, double* stddev) const {
  for (int d = 0; d < impl_->jd; ++d) {
    if (mean != nullptr) mean[d] = impl_->welford.mean(d);
    if (stddev != nullptr) stddev[d] = impl_->welford.stddev(d);
  }
}

void Model::reset_warm_start() {
  for (auto& f : impl_->ws.framing) {
    f.gmm.valid = false;
    f.error_memory = 0.0;
    f.error_count = 0;
  }
}

}  // namespace ilogmr
