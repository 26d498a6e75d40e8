// Full-covariance Gaussian mixture fitted by EM: deterministic k-means++ initialisation,
// log-space responsibilities, Cholesky factors, covariance regularisation, a tolerance and an
// iteration cap, and an optional warm start. Works on caller-preallocated buffers only.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "ilogmr/options.hpp"
#include "ilogmr/standardizer.hpp"

namespace ilogmr {

//! Dynamic-size matrices with a compile-time ceiling: resizing never allocates.
using MatrixMax = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJointDim, kMaxJointDim>;
using VectorMax = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJointDim, 1>;
using MatrixMap = Eigen::Map<Eigen::MatrixXd>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXd>;

//! A mixture of `components` Gaussians in `dim` dimensions.
struct Gmm {
  int dim = 0;                                        //!< [-]
  int components = 0;                                 //!< [-]
  bool valid = false;                                 //!< parameters and factors are set and finite
  std::array<double, kMaxComponents> weight{};        //!< alpha_k (sum 1 over active components)
  std::array<bool, kMaxComponents> active{};          //!< false: component carries no mass, ignored
  std::array<VectorMax, kMaxComponents> mean;         //!< mu_k (dim)
  std::array<MatrixMax, kMaxComponents> cov;          //!< Sigma_k (dim x dim, symmetric)
  std::array<MatrixMax, kMaxComponents> chol;         //!< lower L_k, Sigma_k = L_k L_k^T
  std::array<MatrixMax, kMaxComponents> chol_inv;     //!< lower L_k^-1 (whitens: u = L^-1 (z - mu))
  std::array<double, kMaxComponents> half_log_det{};  //!< 0.5 log|Sigma_k| = sum log diag L_k
  std::uint64_t fitted_points = 0;  //!< EmWorkspace::points_serial of the fit that gave it (gmr_predict_fitted)
  //! chol, chol_inv, half_log_det and the weights' normalization belong to the current mean, cov
  //! and weight: set by a fit's last factorization; whoever changes a parameter clears it (a warm
  //! start then factorizes again).
  bool factors_current = false;

  //! Sizes every member (no allocation: fixed ceilings); marks the mixture invalid.
  void resize(int d, int m);
  //! Cholesky of cov[k] into chol[k] and its inverse into chol_inv[k]. If not positive
  //! definite, adds growing multiples of max(reg, 1e-10) to the diagonal (at most 8 tries).
  //! False if it still fails.
  bool factorize(int k, double reg);
  //! All weights, means and covariances finite, weights positive on active components.
  bool finite() const;
};

//! EM settings (from Options).
struct EmOptions {
  int max_iterations = 10;            //!< [-] M-steps at most from k-means++
  int max_iterations_warm = 2;        //!< [-] M-steps at most from a warm start
  double tolerance = 1e-3;            //!< [-] stop when the mean log-likelihood gains less
  int kmeans_iterations = 5;          //!< [-] Lloyd iterations after k-means++ seeding
  double regularization = 1e-4;       //!< [-] added to covariance diagonals
  std::uint64_t seed = 0x1105eedULL;  //!< k-means++ seed (re-seeded on every fit)
};

//! What a fit did.
struct EmStats {
  bool ok = false;                   //!< the mixture is valid
  int iterations = 0;                //!< [-] M-steps run
  bool warm_started = false;         //!< started from the given mixture
  int kmeans_updates = 0;            //!< [-] Lloyd updates of the (last) k-means++ start; 0 if warm
  double mean_log_likelihood = 0.0;  //!< [-] per point, of the last E-step
};

//! Buffers for one fit, sized once for dim <= max_dim, n <= max_points, M <= max_components.
struct EmWorkspace {
  EmWorkspace(int max_dim, int max_points, int max_components);
  int max_dim, max_points, max_components;
  //! The points of the last fit (or load_points), Structure of Arrays: points_dim x points_n,
  //! row-major (row t: dimension t of every point, contiguous).
  std::vector<double> points;
  int points_dim = 0;               //!< [-] rows in `points`
  int points_n = 0;                 //!< [-] points in `points`
  std::uint64_t points_serial = 0;  //!< [-] loads of `points` so far (a mixture's fit records it)
  std::vector<double> centered;     //!< max_dim x max_points, row-major (M-step: sqrt(r) (z - mu))
  std::vector<double> sums;         //!< max_dim x max_components (k-means)
  std::vector<double> logp;         //!< max_points x max_components
  std::vector<double> resp;         //!< max_points x max_components
  std::vector<double> lse;          //!< max_points
  std::vector<double> scratch;      //!< max_points
  std::vector<double> centers;      //!< max_dim x max_components (k-means)
  std::vector<int> assign;          //!< max_points (k-means)
  std::vector<int> label;           //!< max_points (k-means: each point's nearest centre in a pass)
};

//! Fits gmm to the columns of data (dim x n). With warm_start and a valid gmm of the same
//! shape, EM starts from it (falling back to k-means++ when any component explains less
//! than one point of the new data); otherwise from k-means++. Leaves data in ws.points
//! (load_points) for gmr_predict_fitted. Never allocates.
EmStats fit_gmm(ConstMatrixMap data, int components, const EmOptions& options, bool warm_start, Gmm& gmm,
                EmWorkspace& ws);

//! fit_gmm on the d x n points already in ws.points (begin_points, or load_points): the same
//! fit. A k-means++ start needs them column-major too: it copies them into `colmajor` (room for
//! max_dim x max_points) first. Never allocates.
EmStats fit_gmm_loaded(int components, const EmOptions& options, bool warm_start, Gmm& gmm, EmWorkspace& ws,
                       double* colmajor);

//! Makes ws.points a d x n set for the caller to fill (returned: row t at t * n, as load_points
//! lays it out) and counts it as a new load (points_serial). Null when d or n exceed ws's
//! capacity (then ws is unchanged).
double* begin_points(int d, int n, EmWorkspace& ws);

//! k-means++ seeding (deterministic for a seed) + Lloyd iterations + one hard M-step. Loads
//! data into ws.points (load_points).
void kmeans_init(ConstMatrixMap data, int components, const EmOptions& options, Gmm& gmm, EmWorkspace& ws);

//! Copies the columns of data (dim x n) into ws.points (Structure of Arrays), as fit_gmm does.
void load_points(ConstMatrixMap data, EmWorkspace& ws);

//! E-step on a factorized mixture: responsibilities into ws.resp (n x M), returns the mean
//! log-likelihood per point. Loads data into ws.points (load_points).
double e_step(ConstMatrixMap data, const Gmm& gmm, EmWorkspace& ws);

//! M-step from ws.resp; components whose mass falls below 1e-8 n points are deactivated. Loads
//! data into ws.points (load_points).
void m_step(ConstMatrixMap data, double regularization, Gmm& gmm, EmWorkspace& ws);

//! Deterministic 64-bit generator (SplitMix64).
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  //!< [0, 1)

 private:
  std::uint64_t s_;
};

}  // namespace ilogmr
