// Floating-point work of one Model::predict call, counted from the sizes that call actually used
// (its FramingResult: local points, EM iterations, warm or cold start) and the operation counts of
// the code in src/ilogmr (gmm.cpp, gmr.cpp, local_model.cpp, model.cpp). One add, multiply,
// divide, compare-max, sqrt, exp or log counts as one flop; index work and copies count zero.
//
// Not counted (so the efficiency derived from this is a lower bound):
//  - the kd-tree search: its distance evaluations are counted by the search scratch
//    (SearchScratch::visited, src/ilogmr/neighbor_index.hpp), which Model keeps internal and
//    Prediction does not report;
//  - a warm start that falls back to k-means++ (a starved component): Prediction reports the
//    cold start, not the discarded first E-step.
// The k-means++ Lloyd passes are those the call ran (FramingResult::kmeans_updates: that many
// centre updates, one assignment more; kmeans_init stops early when no assignment changes).
#pragma once

namespace ilogmr::bench {

//! Sizes of one framing's fit: joint dimension d (x and y), dx conditioned dims, dy outputs,
//! M components and the EM caps.
struct FitShape {
  int d = 0, dx = 0, dy = 0, m = 0;
  int em_cap = 10, em_cap_warm = 2;
};

//! The E-step's whitening: u_k = L_k^-1 z - L_k^-1 mu_k for n points (kernels::whiten_rows, the
//! lower triangle of L_k^-1 only).
inline double whiten_flops(const FitShape& s, double n) {
  const double d = s.d, m = s.m;
  return m * d * (d + 1) * n  // lower-triangular (d x d) x (d x n): d (d + 1) / 2 multiply-adds per point
         + m * d * (d + 1)    // offsets L_k^-1 mu_k
         + m * d * n;         // subtracting them
}

//! e_step(): whiten, then per component squared norms, log densities, log-sum-exp, normalise.
inline double e_step_flops(const FitShape& s, double n) {
  const double d = s.d, m = s.m;
  return whiten_flops(s, n)  //
         + m * 2.0 * d * n   // |u_k|^2 per point
         + m * 2.0 * n       // base - 0.5 |u|^2
         + m * n             // running max over components
         + m * 3.0 * n       // (logp - lse), max(-700), exp
         + m * n             // sum of exponentials
         + m * n             // responsibilities /= sum
         + 2.0 * n           // lse += log(sum)
         + n;                // mean log-likelihood
}

//! m_step(): per component N_k, mean, sqrt-weighted centring, lower rank update, ridge.
inline double m_step_flops(const FitShape& s, double n) {
  const double d = s.d, m = s.m;
  return m * (n                  // N_k = sum of responsibilities
              + 2.0 * d * n + d  // mean = data * r / N_k
              + n                // sqrt(r)
              + 2.0 * d * n      // (z - mu) * sqrt(r)
              + d * (d + 1) * n  // lower triangle of centred centred^T (mult + add)
              + d * (d + 1) / 2  // scale 1/N_k (folded into the rank update)
              + d)               // ridge on the diagonal
         + m;                    // weights / total
}

//! factorize_all(): Cholesky (d^3/3), triangular inverse of the identity (d^3/3), log det.
inline double factorize_flops(const FitShape& s) {
  const double d = s.d;
  return s.m * (2.0 * d * d * d / 3.0 + d) + s.m;
}

//! kmeans_init(): k-means++ seeding, `updates` Lloyd updates and one assignment more, a hard
//! M-step, factorization.
inline double cold_start_flops(const FitShape& s, double n, int updates) {
  const double d = s.d, m = s.m;
  return m * 3.0 * d * n                                // seeding: squared distance to each chosen centre
         + m * n                                        // running minimum / cumulative sum
         + (updates + 1.0) * (m * 3.0 * d * n + m * n)  // assignments: distances to every centre, argmin
         + updates * (d * n + d * m)                    // updates: sums and means
         + m_step_flops(s, n) + factorize_flops(s);
}

//! gmr_predict() at the query: per component a dx triangular solve, the log marginal, the
//! conditional mean and its share of the conditional covariance; then the blend.
inline double gmr_query_flops(const FitShape& s) {
  const double dx = s.dx, dy = s.dy, m = s.m, b = s.d - s.dx - s.dy;
  return m * (dx                                 // x - mu_x
              + dx * dx                          // triangular solve
              + dx + 2.0 * dx + 3.0              // log diag, |u|^2, log weight and sums
              + 2.0 * dy * dx + dy               // mu_y + L_yx u
              + 2.0                              // exp, sum
              + 3.0 * dy                         // h_k / s, h_k E_k accumulated
              + dy * (dy + 1) * (b + dy + 3.0))  // covariance lower triangle: L_y. L_y.^T + E E^T
         + dy * (dy + 1);                        // minus E E^T
}

//! framing_error(): GMR at the framing's own n points (whitening only the dx conditioning rows, the
//! top-left block of L_k^-1), back to raw units, and the mean angle error (Kahan's form) on them.
inline double framing_error_flops(const FitShape& s, double n) {
  const double dx = s.dx, dy = s.dy, m = s.m;
  return m * (dx * (dx + 1) * n + dx * (dx + 1) + dx * n)  // u_x = L_xx^-1 x - (L^-1 mu)_x
         + m * (2.0 * dx * n + 2.0 * n)                    // log h_k: |u_x|^2, constants
         + m * n                                           // running max
         + m * 4.0 * n                                     // subtract, clamp, exp, sum
         + m * (2.0 * dy * dx * n + dy * n)                // mu_y + L_yx u_x
         + m * (n + 2.0 * dy * n)                          // normalise h_k, accumulate
         + 2.0 * dy * n                                    // raw units
         + n * (4.0 * dy + 4.0 + 8.0 * dy + 4.0);          // norms, 1/sqrt, per-dim (u-v)^2 (u+v)^2, atan2, mean
}

//! One framing of one predict call: standardize its local set, EM (cold or warm), the GMR at the
//! query, E_f when computed. em_iterations: M-steps run (FramingResult::em_iterations). EM runs
//! iterations + 1 E-steps when it stopped on the tolerance (iterations below the cap) and
//! `iterations` when it stopped on the cap, where the last check comes after an M-step.
//! kmeans_updates: FramingResult::kmeans_updates of a cold start.
inline double framing_flops(const FitShape& s, int neighbors, int em_iterations, bool warm_started, int kmeans_updates,
                            bool with_error) {
  const double n = neighbors;
  const int cap = warm_started ? s.em_cap_warm : s.em_cap;
  const bool capped = em_iterations >= cap;
  const double e_steps = capped ? em_iterations : em_iterations + 1;
  double f = 2.0 * s.d * n;  // load_local_set: (row - mean) / scale
  f += warm_started ? factorize_flops(s) : cold_start_flops(s, n, kmeans_updates);
  f += e_steps * e_step_flops(s, n) + em_iterations * (m_step_flops(s, n) + factorize_flops(s));
  f += gmr_query_flops(s) + 2.0 * s.dy;                  // and back to raw units
  if (with_error) f += framing_error_flops(s, n) + 8.0;  // + the weight w_f and its memory
  return f;
}

}  // namespace ilogmr::bench
