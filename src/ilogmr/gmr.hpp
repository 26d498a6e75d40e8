// Gaussian Mixture Regression (paper eqs. 2-4) on a factorized Gmm whose dimensions are
// ordered [x (dx), b (dim - dx - dy), y (dy)]: the regression conditions on x, marginalises
// b out and predicts y (the last dy dimensions). b is empty for the plain GMR.
//
// With Sigma_k = L_k L_k^T partitioned [x; b; y] (lower L), Sigma_xx = L_xx L_xx^T and
// Sigma_yx = L_yx L_xx^T, so with u_k = L_xx^-1 (x - mu_x):
//   E_k[y|x] = mu_y + L_yx u_k,   Cov_k[y|x] = Sigma_yy - L_yx L_yx^T = L_yb L_yb^T + L_yy L_yy^T,
//   log h_k(x) = log alpha_k - sum log diag L_xx - |u_k|^2 / 2   (normalised by log-sum-exp),
//   E[y|x] = sum h_k E_k,   Cov[y|x] = sum h_k (Cov_k + E_k E_k^T) - E E^T.
// This is exactly the GMR of the mixture's marginal over [x, y] (a Gaussian's marginal keeps
// the blocks of mu and Sigma), without refactorizing.
#pragma once

#include <vector>

#include "ilogmr/gmm.hpp"

namespace ilogmr {

//! GMR at one input x (dx values) predicting the last dy dimensions (dx + dy <= dim).
//! mean: dy values; cov (nullable): dy x dy, column-major (symmetric). offset_cap > 0: each
//! component's E_k[y|x] is taken at its whitened offset u_k scaled down to at most that norm (the
//! responsibilities keep the whole offset; Options::bounded_extrapolation); 0: the plain GMR.
//! Returns false if the mixture has no active component or the sizes are wrong. Never allocates.
bool gmr_predict(const Gmm& gmm, int dx, int dy, const double* x, double* mean, double* cov, double offset_cap = 0.0);

//! The radius of a standard normal's central 95 % ball in dof dimensions: sqrt of the chi-square
//! 0.95 quantile (tabulated for 1 .. kMaxStateDim; NaN outside).
double chi_radius_95(int dof);

//! Buffers for gmr_predict_batch, sized once.
struct GmrWorkspace {
  GmrWorkspace(int max_dim, int max_points, int max_components);
  int max_points, max_components;
  std::vector<double> u;     //!< max_dim x max_points
  std::vector<double> logh;  //!< max_points x max_components
  std::vector<double> pk;    //!< max_dim x max_points x max_components
  std::vector<double> sub;   //!< max_dim x max_points: the inputs of a subsample (gmr_predict_fitted)
  std::vector<double> lse;   //!< max_points
};

//! E[y|x] at each column of inputs (the first dx rows of a matrix) into out (dy x n), y the
//! last dy dimensions of the mixture.
bool gmr_predict_batch(const Gmm& gmm, int dx, int dy,
                       const Eigen::Ref<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>& inputs, MatrixMap out,
                       GmrWorkspace& ws);

//! E[y|x] at the n points an EM fit was run on (ews.points: fit_gmm leaves them there, or
//! load_points), or at every `every`-th of them (points 0, every, 2 every, ...), into out (dy x
//! ceil(n / every)); y the last dy dimensions of the mixture. Since L_k^-1 is lower triangular,
//! only its top-left dx x dx block whitens the inputs: u = L_xx^-1 (x - mu_x), a block of points
//! at a time (Structure of Arrays). False when ews does not hold the n points the mixture was
//! fitted on (another fit or load_points came since: Gmm::fitted_points).
bool gmr_predict_fitted(const Gmm& gmm, int dx, int dy, int n, int every, const EmWorkspace& ews, MatrixMap out,
                        GmrWorkspace& ws);

}  // namespace ilogmr
