#include "ilogmr/model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "ilogmr/gmm.hpp"
#include "ilogmr/gmr.hpp"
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

Workspace::Workspace(const Options& o, int num_framings)
    : joint_dim(o.state_dim + o.output_dim),
      max_neighbors(o.num_neighbors),
      knn_index(static_cast<std::size_t>(num_framings) * static_cast<std::size_t>(o.num_neighbors)),
      knn_dist(static_cast<std::size_t>(num_framings) * static_cast<std::size_t>(o.num_neighbors)),
      local(static_cast<std::size_t>(joint_dim) * static_cast<std::size_t>(o.num_neighbors)),
      predicted(static_cast<std::size_t>(o.output_dim) * static_cast<std::size_t>(o.num_neighbors)),
      target(static_cast<std::size_t>(o.output_dim) * static_cast<std::size_t>(o.num_neighbors)),
      em(joint_dim, o.num_neighbors, o.num_components),
      gmr(joint_dim, o.num_neighbors, o.num_components),
      framing(static_cast<std::size_t>(num_framings)) {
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
  const int d = g.dim;
  std::array<double, kMaxJointDim> r{}, o{};
  for (int i = 0; i < d; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const auto p = static_cast<std::size_t>(perm[i]);
    r[u] = from.scale[p] / to.scale[p];
    o[u] = (from.mean[p] - to.mean[p]) / to.scale[p];
  }
  for (int c = 0; c < g.components; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (!g.active[k]) continue;
    for (int i = 0; i < d; ++i) g.mean[k][i] = g.mean[k][i] * r[static_cast<std::size_t>(i)] + o[static_cast<std::size_t>(i)];
    for (int j = 0; j < d; ++j)
      for (int i = 0; i < d; ++i) g.cov[k](i, j) *= r[static_cast<std::size_t>(i)] * r[static_cast<std::size_t>(j)];
  }
}

}  // namespace

struct Model::Impl {
  explicit Impl(const Options& o)
      : opt(validated(o)),
        framings(opt.effective_framings()),
        sd(opt.state_dim),
        od(opt.output_dim),
        jd(opt.state_dim + opt.output_dim),
        store(jd, opt.capacity),
        welford(jd),
        published(jd),
        index(store, framings),
        ws(opt, static_cast<int>(framings.size())) {
    em.max_iterations = opt.em_max_iterations;
    em.max_iterations_warm = opt.em_max_iterations_warm;
    em.tolerance = opt.em_tolerance;
    em.kmeans_iterations = opt.kmeans_iterations;
    em.regularization = opt.covariance_regularization;
    em.seed = opt.seed;
    // Row order of each framing's local matrix and the number of dimensions its GMR
    // conditions on. kFramingOwnDims: [the framing's own dims, other state dims, y], conditioning
    // on the first rows (a lone framing: all its dims); the mixture is still fitted on all rows
    // (the paper: "the GMR is presented the full dataset in all the dimensions"), the regression
    // uses its marginal over [x_f', y]. kAllDims: the identity order, all state dimensions.
    perm.resize(framings.size());
    dx.resize(framings.size());
    for (std::size_t f = 0; f < framings.size(); ++f) {
      auto& p = perm[f];
      int r = 0;
      if (opt.conditioning != Conditioning::kAllDims) {
        std::array<bool, kMaxStateDim> used{};
        for (int d : framings[f]) {
          // kFramingOwnDims: a dimension of every framing (with more than one) is not an input.
          bool shared = opt.conditioning == Conditioning::kFramingOwnDims && framings.size() > 1;
          for (const auto& g : framings) shared = shared && std::find(g.begin(), g.end(), d) != g.end();
          if (shared) continue;
          p[static_cast<std::size_t>(r++)] = d;
          used[static_cast<std::size_t>(d)] = true;
        }
        dx[f] = r;
        for (int d = 0; d < sd; ++d)
          if (!used[static_cast<std::size_t>(d)]) p[static_cast<std::size_t>(r++)] = d;
      } else {
        for (int d = 0; d < sd; ++d) p[static_cast<std::size_t>(r++)] = d;
        dx[f] = sd;
      }
      for (int i = 0; i < od; ++i) p[static_cast<std::size_t>(r++)] = sd + i;
    }
  }

  Status insert_one(const double* x, const double* y) {
    if (x == nullptr || y == nullptr || !all_finite(x, sd) || !all_finite(y, od)) return Status::kInvalidInput;
    std::array<double, kMaxJointDim> row{};
    std::copy(x, x + sd, row.begin());
    std::copy(y, y + od, row.begin() + sd);
    if (!store.append_unpublished(row.data())) return Status::kStoreFull;
    index.append(row.data());
    welford.add(row.data());
    published.publish(welford);  // the reader's visible prefix is the statistics' count
    store.publish();
    return Status::kOk;
  }

  void maybe_rebuild() {
    const std::size_t n = store.written();
    if (n - index.indexed() <= static_cast<std::size_t>(opt.brute_force_tail)) return;
    std::array<double, kMaxStateDim> scale{};
    for (int d = 0; d < sd; ++d) scale[static_cast<std::size_t>(d)] = welford.scale(d);
    index.rebuild(n, scale.data());
  }

  Status predict(const double* xq, int only, Prediction& out);

  Options opt;
  std::vector<std::vector<int>> framings;
  int sd, od, jd;
  std::vector<std::array<int, kMaxJointDim>> perm;  // per framing: local row r holds joint dim perm[r]
  std::vector<int> dx;                              // per framing: dimensions its GMR conditions on
  EmOptions em;
  SampleStore store;
  Standardizer welford;
  PublishedStatistics published;
  NeighborIndex index;
  Workspace ws;
};

Status Model::Impl::predict(const double* xq, int only, Prediction& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nf = static_cast<int>(framings.size());
  out.mean.fill(0.0);
  out.covariance.fill(0.0);
  for (auto& fr : out.framings) fr = FramingResult{};
  out.num_framings = nf;
  out.store_size = 0;
  auto finish = [&](Status s) {
    out.compute_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    return s;
  };
  if (xq == nullptr || !all_finite(xq, sd)) return finish(Status::kInvalidInput);

  // i) local sets, all framings, with one pinned set of trees and one statistics snapshot.
  const int slot = index.acquire();
  published.read(ws.stats);
  const std::size_t n = ws.stats.count;
  out.store_size = n;
  if (n == 0) {
    index.release(slot);
    return finish(Status::kEmptyStore);
  }
  const int N = opt.num_neighbors;
  const int k = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(N), n));
  for (int f = 0; f < nf; ++f) {
    if (only >= 0 && f != only) continue;
    const auto& dims = framings[static_cast<std::size_t>(f)];
    for (std::size_t j = 0; j < dims.size(); ++j) {
      const auto dj = static_cast<std::size_t>(dims[j]);
      ws.query[j] = xq[dims[j]];
      ws.weights[j] = 1.0 / (ws.stats.scale[dj] * ws.stats.scale[dj]);
    }
    const std::size_t off = static_cast<std::size_t>(f) * static_cast<std::size_t>(N);
    // The previous call's k neighbours of this framing (distinct stored rows) bound the new
    // k-th distance: the search then offers far fewer candidates (exact either way).
    const auto fu = static_cast<std::size_t>(f);
    double seed = std::numeric_limits<double>::max();
    if (ws.knn_valid[fu] == k) {
      seed = 0.0;
      const int kd = static_cast<int>(dims.size());
      for (int j = 0; j < k; ++j)
        seed = std::max(seed, weighted_sq_distance(ws.query.data(), store.row(ws.knn_index[off + static_cast<std::size_t>(j)]),
                                                   dims.data(), ws.weights.data(), kd));
    }
    ws.knn_count[fu] = index.search(slot, f, ws.query.data(), ws.weights.data(), n, k, ws.knn_index.data() + off,
                                    ws.knn_dist.data() + off, ws.search, /*sorted=*/false, seed);
    ws.knn_valid[fu] = ws.knn_count[fu];
  }
  index.release(slot);

  for (int d = 0; d < sd; ++d) {
    const auto u = static_cast<std::size_t>(d);
    ws.zquery[u] = (xq[d] - ws.stats.mean[u]) / ws.stats.scale[u];
  }
  // The RMS output norm of the store: outputs 1000x smaller have no usable direction.
  double rms2 = 0.0;
  for (int i = 0; i < od; ++i) {
    const auto u = static_cast<std::size_t>(sd + i);
    rms2 += ws.stats.scale[u] * ws.stats.scale[u] + ws.stats.mean[u] * ws.stats.mean[u];
  }
  const double min_norm = 1e-3 * std::sqrt(rms2);
  const int active_framings = only >= 0 ? 1 : nf;
  const bool want_error = active_framings > 1 || opt.compute_single_framing_error;

  std::array<std::array<double, kMaxOutputDim * kMaxOutputDim>, kMaxFramings> ycs{};  // per framing Cov[y|x_q]
  for (int f = 0; f < nf; ++f) {
    if (only >= 0 && f != only) continue;
    const auto fu = static_cast<std::size_t>(f);
    FramingResult& fr = out.framings[fu];
    const int cnt = ws.knn_count[fu];
    fr.neighbors = cnt;
    if (cnt < 1) continue;
    std::uint32_t* idx = ws.knn_index.data() + fu * static_cast<std::size_t>(N);
    // Canonical order (by row) so that EM does not depend on distance ties or tree shape.
    std::sort(idx, idx + cnt);
    const int* pf = perm[fu].data();
    const int dxf = dx[fu];
    MatrixMap local(ws.local.data(), jd, cnt);
    for (int j = 0; j < cnt; ++j) {
      const double* row = store.row(idx[j]);
      for (int r = 0; r < jd; ++r) {
        const auto u = static_cast<std::size_t>(pf[r]);
        local(r, j) = (row[pf[r]] - ws.stats.mean[u]) / ws.stats.scale[u];
      }
    }
    // ii-iii) EM on all dimensions, warm-started from this framing's previous mixture (kept in
    // this framing's row order) when allowed.
    FramingState& st = ws.framing[fu];
    if (opt.warm_start && st.gmm.valid) restandardize(st.gmm, st.fitted_in, ws.stats, pf);
    const EmStats es = fit_gmm(ConstMatrixMap(ws.local.data(), jd, cnt), opt.num_components, em, opt.warm_start,
                               st.gmm, ws.em);
    st.fitted_in = ws.stats;
    fr.em_iterations = es.iterations;
    fr.warm_started = es.warm_started;
    if (!es.ok) continue;
    // iv-v) GMR at x_q conditioned on the first dxf rows (Options::conditioning: the framing's
    // own dimensions, or all state dimensions), then back to raw units.
    std::array<double, kMaxStateDim> zq{};
    for (int r = 0; r < dxf; ++r) zq[static_cast<std::size_t>(r)] = ws.zquery[static_cast<std::size_t>(pf[r])];
    std::array<double, kMaxOutputDim> ym{};
    std::array<double, kMaxOutputDim * kMaxOutputDim>& yc = ycs[fu];
    if (!gmr_predict(st.gmm, dxf, od, zq.data(), ym.data(), yc.data())) continue;
    for (int i = 0; i < od; ++i) {
      const auto u = static_cast<std::size_t>(sd + i);
      fr.prediction[static_cast<std::size_t>(i)] = ws.stats.mean[u] + ws.stats.scale[u] * ym[static_cast<std::size_t>(i)];
    }
    // vi) training angle error of this framing's GMR on its own local set.
    if (want_error) {
      MatrixMap pred(ws.predicted.data(), od, cnt);
      MatrixMap targ(ws.target.data(), od, cnt);
      if (!ws.em.whitened_current) whiten(ConstMatrixMap(ws.local.data(), jd, cnt), st.gmm, ws.em);
      // The same conditioning as the prediction: E_f measures how well y follows from this
      // framing's own dimensions on its local set.
      if (!gmr_predict_fitted(st.gmm, dxf, od, cnt, ws.em, pred, ws.gmr)) continue;
      for (int j = 0; j < cnt; ++j) {
        const double* row = store.row(idx[j]);
        for (int i = 0; i < od; ++i) {
          const auto u = static_cast<std::size_t>(sd + i);
          pred(i, j) = ws.stats.mean[u] + ws.stats.scale[u] * pred(i, j);
          targ(i, j) = row[sd + i];
        }
      }
      fr.error = mean_angle_error(ConstMatrixMap(ws.predicted.data(), od, cnt),
                                  ConstMatrixMap(ws.target.data(), od, cnt), min_norm, nullptr);
    } else {
      fr.error = -1.0;
    }
    double e = fr.error;
    if (want_error && opt.framing_error_memory > 0 && std::isfinite(e)) {
      st.error_count = std::min(st.error_count + 1, opt.framing_error_memory);
      st.error_memory += (e - st.error_memory) / st.error_count;
      e = st.error_memory;
    }
    fr.weight = want_error ? framing_weight(e, opt.framing_error_floor, opt.framing_weight_power) : 1.0;
    fr.ok = std::isfinite(fr.weight) && std::isfinite(fr.prediction[0]);
    if (!fr.ok) fr.weight = 0.0;
  }
  double wsum = 0.0;
  for (int f = 0; f < nf; ++f) {
    const auto fu = static_cast<std::size_t>(f);
    FramingResult& fr = out.framings[fu];
    if (!fr.ok) continue;
    // Covariance of this framing in raw units (stored in out.covariance as an accumulator).
    for (int j = 0; j < od; ++j)
      for (int i = 0; i < od; ++i) {
        const double sij = ws.stats.scale[static_cast<std::size_t>(sd + i)] * ws.stats.scale[static_cast<std::size_t>(sd + j)];
        out.covariance[static_cast<std::size_t>(i * od + j)] +=
            fr.weight * sij * ycs[fu][static_cast<std::size_t>(j * od + i)];
      }
    wsum += fr.weight;
  }
  if (!(wsum > 0.0)) {
    out.covariance.fill(0.0);
    for (auto& fr : out.framings) fr.weight = 0.0;
    return finish(Status::kNumericalFailure);
  }
  // vii) blend: sum(w_f y_f) / sum(w_f); covariance weight-averaged the same way.
  for (int f = 0; f < nf; ++f) {
    FramingResult& fr = out.framings[static_cast<std::size_t>(f)];
    if (!fr.ok) continue;
    fr.weight /= wsum;
    for (int i = 0; i < od; ++i) out.mean[static_cast<std::size_t>(i)] += fr.weight * fr.prediction[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < od * od; ++i) out.covariance[static_cast<std::size_t>(i)] /= wsum;
  return finish(Status::kOk);
}

Model::Model(const Options& options) : impl_(new Impl(options)) {}
Model::~Model() = default;

Status Model::insert(const double* x, const double* y) {
  const Status s = impl_->insert_one(x, y);
  if (s == Status::kOk) impl_->maybe_rebuild();
  return s;
}

Status Model::insert_batch(const double* xs, const double* ys, std::size_t count, std::size_t* inserted) {
  std::size_t ok = 0;
  Status result = Status::kOk;
  const auto sd = static_cast<std::size_t>(impl_->sd);
  const auto od = static_cast<std::size_t>(impl_->od);
  for (std::size_t i = 0; i < count; ++i) {
    const Status s = impl_->insert_one(xs + i * sd, ys + i * od);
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
  if (framing < 0 || framing >= static_cast<int>(impl_->framings.size())) {
    out = Prediction{};
    out.num_framings = static_cast<int>(impl_->framings.size());
    return Status::kInvalidInput;
  }
  return impl_->predict(x_query, framing, out);
}

int Model::neighbors(const double* x_query, int framing, std::size_t* indices, double* sq_distances,
                     int capacity, std::size_t* visible) {
  Impl& m = *impl_;
  if (x_query == nullptr || !all_finite(x_query, m.sd) || framing < 0 ||
      framing >= static_cast<int>(m.framings.size()) || capacity < 0)
    return -1;
  const int slot = m.index.acquire();
  m.published.read(m.ws.stats);
  const std::size_t n = m.ws.stats.count;
  if (visible != nullptr) *visible = n;
  const auto& dims = m.framings[static_cast<std::size_t>(framing)];
  for (std::size_t j = 0; j < dims.size(); ++j) {
    const auto dj = static_cast<std::size_t>(dims[j]);
    m.ws.query[j] = x_query[dims[j]];
    m.ws.weights[j] = 1.0 / (m.ws.stats.scale[dj] * m.ws.stats.scale[dj]);
  }
  const int k = std::min(capacity, std::min(m.opt.num_neighbors, static_cast<int>(std::min<std::size_t>(n, 1u << 30))));
  const int cnt = n == 0 ? 0 : m.index.search(slot, framing, m.ws.query.data(), m.ws.weights.data(), n, k,
                                               m.ws.knn_index.data(), m.ws.knn_dist.data(), m.ws.search);
  m.index.release(slot);
  m.ws.knn_valid[0] = 0;  // framing 0's seed rows were overwritten
  for (int j = 0; j < cnt; ++j) {
    if (indices != nullptr) indices[j] = m.ws.knn_index[static_cast<std::size_t>(j)];
    if (sq_distances != nullptr) sq_distances[j] = m.ws.knn_dist[static_cast<std::size_t>(j)];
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
