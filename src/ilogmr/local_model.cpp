#include "ilogmr/local_model.hpp"

#include <algorithm>
#include <cmath>

#include "ilogmr/kernels.hpp"

namespace ilogmr {

double mean_angle_error(ConstMatrixMap predicted, ConstMatrixMap target, double min_norm, int* counted) {
  constexpr double kHalfPi = 1.5707963267948966192313216916398;
  constexpr int kChunk = 64;  // points per call of the atan2 kernel
  const Eigen::Index n = target.cols();
  const double min2 = min_norm * min_norm;
  double num[kChunk], den[kChunk];
  bool zero[kChunk];
  double sum = 0.0;
  int used = 0;
  for (Eigen::Index j0 = 0; j0 < n; j0 += kChunk) {
    int c = 0;
    for (Eigen::Index j = j0; j < std::min<Eigen::Index>(n, j0 + kChunk); ++j) {
      const double tt = target.col(j).squaredNorm();
      if (!(tt > min2)) continue;
      const double pp = predicted.col(j).squaredNorm();
      zero[c] = !(pp > 0.0);
      // Kahan's stable form: angle = 2 atan2(|u - v|, |u + v|) for unit vectors u, v.
      double dm = 0.0, dp = 1.0;
      if (pp > 0.0) {
        const double ip = 1.0 / std::sqrt(pp);
        const double it = 1.0 / std::sqrt(tt);
        dp = 0.0;
        for (Eigen::Index i = 0; i < target.rows(); ++i) {
          const double u = predicted(i, j) * ip;
          const double v = target(i, j) * it;
          dm += (u - v) * (u - v);
          dp += (u + v) * (u + v);
        }
      }
      num[c] = std::sqrt(dm);
      den[c] = std::sqrt(dp);
      ++c;
    }
    kernels::atan2_nonneg(num, den, c, num);
    for (int i = 0; i < c; ++i) sum += zero[i] ? kHalfPi : 2.0 * num[i];
    used += c;
  }
  if (counted != nullptr) *counted = used;
  return used > 0 ? sum / used : kHalfPi;
}

}  // namespace ilogmr
