// Gaussian Mixture Regression (paper eqs. 2-4) on a factorized Gmm whose first dx
// dimensions are the input x and the remaining dy the output y.
//
// With Sigma_k = L_k L_k^T partitioned [x; y], L_xx = chol(Sigma_xx), and
//   u_k = L_xx^-1 (x - mu_x):   E_k[y|x] = mu_y + L_yx u_k,   Cov_k[y|x] = L_yy L_yy^T,
//   log h_k(x) = log alpha_k - sum log diag L_xx - |u_k|^2 / 2   (normalised by log-sum-exp),
//   E[y|x] = sum h_k E_k,   Cov[y|x] = sum h_k (Cov_k + E_k E_k^T) - E E^T.
#pragma once

#include <vector>

#include "ilogmr/gmm.hpp"

namespace ilogmr {

//! GMR at one input x (dx values). mean: dy values; cov (nullable): dy x dy, column-major
//! (symmetric). Returns false if the mixture has no active component. Never allocates.
bool gmr_predict(const Gmm& gmm, int dx, const double* x, double* mean, double* cov);

//! Buffers for gmr_predict_batch, sized once.
struct GmrWorkspace {
  GmrWorkspace(int max_dim, int max_points, int max_components);
  int max_points, max_components;
  std::vector<double> u;      //!< max_dim x max_points
  std::vector<double> logh;   //!< max_points x max_components
  std::vector<double> pk;     //!< max_dim x max_points x max_components
  std::vector<double> lse;    //!< max_points
};

//! E[y|x] at each column of inputs (the first dx rows of a dim x n matrix) into out (dy x n).
bool gmr_predict_batch(const Gmm& gmm, int dx, const Eigen::Ref<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>& inputs,
                       MatrixMap out, GmrWorkspace& ws);

//! E[y|x] at the n points an EM fit was run on, into out (dy x n), reusing its whitened
//! points (ews.whitened must be current for gmm: call whiten() otherwise). Since L_k^-1 is
//! lower triangular, the first dx whitened coordinates are L_xx^-1 (x - mu_x).
bool gmr_predict_fitted(const Gmm& gmm, int dx, int n, const EmWorkspace& ews, MatrixMap out, GmrWorkspace& ws);

}  // namespace ilogmr
