// Small kernels over Structure-of-Arrays point sets: a d x n set is stored row-major, row t
// holding dimension t of every point (contiguous), so that one operation covers a block of
// points (SIMD across points). A point's arithmetic is the same whether it falls in a block or in
// the remainder, and no kernel sums across points inside a block: results do not depend on the
// block width or the vector instructions.
#pragma once

#include <Eigen/Core>

namespace ilogmr::kernels {

inline constexpr int kBlock = 8;  //!< [-] points per kernel block

//! d x n, row-major: row t is dimension t of the n points.
using SoaMap = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using ConstSoaMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

//! For B points at z (row stride ldz): w_i = sum_{t<=i} P(i,t) z_t - off_i for i < rows (P lower
//! triangular, column-major with leading dimension ldp), sq = sum_i w_i^2; the w_i into rows of u
//! (row stride ldu) when u is not null.
template <int B>
inline void whiten_block(const double* z, Eigen::Index ldz, int rows, const double* P, Eigen::Index ldp,
                         const double* off, double* sq, double* u, Eigen::Index ldu) {
  using Block = Eigen::Array<double, B, 1>;
  using In = Eigen::Map<const Block>;
  using Out = Eigen::Map<Block>;
  Block acc = Block::Zero();
  for (int i = 0; i < rows; ++i) {
    Block w = P[i] * In(z);
    for (int t = 1; t <= i; ++t) w += P[i + t * ldp] * In(z + t * ldz);
    w -= off[i];
    acc += w * w;
    if (u != nullptr) Out(u + i * ldu) = w;
  }
  Out out(sq);
  out = acc;
}

//! whiten_block over all n points of the SoA set z (rows x n at least, row stride ldz): squared
//! norms into sq (n), the whitened rows into u (rows x n, row stride ldu) when not null.
inline void whiten_rows(const double* z, Eigen::Index ldz, Eigen::Index n, int rows, const double* P, Eigen::Index ldp,
                        const double* off, double* sq, double* u, Eigen::Index ldu) {
  Eigen::Index j = 0;
  for (; j + kBlock <= n; j += kBlock)
    whiten_block<kBlock>(z + j, ldz, rows, P, ldp, off, sq + j, u == nullptr ? nullptr : u + j, ldu);
  for (; j < n; ++j) whiten_block<1>(z + j, ldz, rows, P, ldp, off, sq + j, u == nullptr ? nullptr : u + j, ldu);
}

}  // namespace ilogmr::kernels
