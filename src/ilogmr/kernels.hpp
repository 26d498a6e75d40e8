// Small kernels over Structure-of-Arrays point sets: a d x n set is stored row-major, row t
// holding dimension t of every point (contiguous), so that one operation covers a block of
// points (SIMD across points).
//
// Results do not depend on where a point falls: a point's arithmetic is the same whether it falls
// in a block or in the remainder, and sums over points use kBlock fixed partial sums combined in a
// fixed order. On x86-64 Linux with GCC each kernel is compiled twice and the loader picks one at
// start-up (target_clones): the search's distances (block_sq_distances, sq_distances) and the
// elementwise scalings for the baseline and AVX2, the same additions and multiplications in both
// (bit-identical); the E- and M-step kernels (whiten_rows, dot, lower_gram, log_density,
// affine_rows, divide_accumulate, exp_shifted, atan2_nonneg) for the baseline and x86-64-v3, where
// a product and a sum contract into one fused multiply-add (one rounding instead of two: the last
// bits differ from the baseline's, fused() says which one runs). Elsewhere nothing is contracted
// (-ffp-contract=off), and Clang 14 builds the baseline only. So a run is bit-identical to any
// other on a machine of the same kind (with or without FMA), within rounding of the other kind.
#pragma once

#include <Eigen/Core>

#include "ilogmr/standardizer.hpp"

namespace ilogmr::kernels {

inline constexpr int kBlock = 8;               //!< [-] points per kernel block, and partial sums of a dot product
inline constexpr int kMaxRows = kMaxJointDim;  //!< [-] rows whiten_rows accepts

//! d x n, row-major: row t is dimension t of the n points.
using SoaMap = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using ConstSoaMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

//! For each of the n points of the SoA set z (row stride ldz): w_i = sum_{t<=i} P(i,t) z_t - off_i
//! for i < rows (P lower triangular, column-major, leading dimension ldp; summed in the order of
//! t), sq = sum_i w_i^2 (in the order of i) into sq (n); the w_i into row i of u (row stride ldu)
//! when u is not null. rows <= kMaxRows.
void whiten_rows(const double* z, Eigen::Index ldz, Eigen::Index n, int rows, const double* P, Eigen::Index ldp,
                 const double* off, double* sq, double* u, Eigen::Index ldu);

//! sum_j a_j b_j over n values: kBlock partial sums (j mod kBlock over whole blocks) added
//! pairwise in a fixed order, then the remainder in order.
double dot(const double* a, const double* b, Eigen::Index n);

//! out(i, j) = scale * dot(row i, row j) of the d x n SoA set c (row stride ldc) for j <= i (the
//! lower triangle of scale c c^T; out column-major, leading dimension ldo).
void lower_gram(const double* c, Eigen::Index ldc, int d, Eigen::Index n, double scale, double* out, Eigen::Index ldo);

//! c_t = (z_t - mean_t) * s for the d rows of the SoA set z (n points, row stride ld, as c).
void center_scale(const double* z, Eigen::Index ld, int d, Eigen::Index n, const double* mean, const double* s,
                  double* c);

//! out_j = sum_t (z_t,j - c_t)^2 (in the order of t) for the n points of the d x n SoA set z (row
//! stride ld); with `min`, out_j = min(out_j, that).
void sq_distances(const double* z, Eigen::Index ld, int d, Eigen::Index n, const double* c, double* out, bool min);

//! Weighted squared distances to q (k dims, weights w) of the 4 nb rows of nb consecutive blocks
//! of 4 rows (block b at blocks + 4 k b: dimension-major, 4 values per dimension), into out
//! (4 nb): per row the partial sums s_{d mod 4} += (w_d t) t, t = q_d - x_d, then
//! (s0 + s1) + (s2 + s3), i.e. weighted_sq_distance_impl() (neighbor_index.hpp) bit for bit.
//! A block whose four partial distances all reach `bound` after a whole group of four
//! dimensions stops there: its four values are then those partial distances (>= bound).
//! Returns the smallest value written.
double block_sq_distances(const double* blocks, Eigen::Index nb, int k, const double* q, const double* w, double bound,
                          double* out);

//! z_t = (z_t - mean_t) / scale_t in place for the d rows of the SoA set z (n points, row stride ld).
void standardize_rows(double* z, Eigen::Index ld, int d, Eigen::Index n, const double* mean, const double* scale);

//! out_j = base - 0.5 sq_j (n values; out may be sq): a log density from squared whitened norms.
void log_density(double base, const double* sq, Eigen::Index n, double* out);

//! p(i, j) = ((a(i, 0) u(0, j) + a(i, 1) u(1, j)) + ... + a(i, dx - 1) u(dx - 1, j)) + b_i for the
//! dy x n SoA set p (row stride ldp) from the dx x n SoA set u (row stride ldu); a is dy x dx,
//! column-major with leading dimension lda.
void affine_rows(const double* u, Eigen::Index ldu, int dx, Eigen::Index n, const double* a, Eigen::Index lda,
                 const double* b, int dy, double* p, Eigen::Index ldp);

//! h_j /= s_j, then acc(i, j) += p(i, j) h_j for the dy x n SoA sets p and acc (row strides ldp,
//! ldacc); dy = 0: the division only.
void divide_accumulate(double* h, const double* s, Eigen::Index n, const double* p, Eigen::Index ldp, int dy,
                       double* acc, Eigen::Index ldacc);

//! out_j = exp(max(a_j - m_j, -700)), sum_j += out_j (n values; out may be a). The operations of
//! Eigen 3.4's packet exp (within ~1 ulp of std::exp), for every point.
void exp_shifted(const double* a, const double* m, Eigen::Index n, double* out, double* sum);

//! out_j = atan2(y_j, x_j) for y_j, x_j >= 0, not both 0 (n values; out may be y): Cephes' atan,
//! within ~2 ulp of std::atan2.
void atan2_nonneg(const double* y, const double* x, Eigen::Index n, double* out);

//! True when the kernels in use fuse a product and a sum (the x86-64-v3 clones on a machine with
//! FMA), false for the baseline kernels.
bool fused();

}  // namespace ilogmr::kernels
