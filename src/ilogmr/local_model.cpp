#include "ilogmr/local_model.hpp"

#include <cmath>

namespace ilogmr {

double mean_angle_error(ConstMatrixMap predicted, ConstMatrixMap target, double min_norm, int* counted) {
  constexpr double kHalfPi = 1.5707963267948966192313216916398;
  const Eigen::Index n = target.cols();
  const double min2 = min_norm * min_norm;
  double sum = 0.0;
  int used = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double tt = target.col(j).squaredNorm();
    if (!(tt > min2)) continue;
    const double pp = predicted.col(j).squaredNorm();
    double a = kHalfPi;
    if (pp > 0.0) {
      // Kahan's stable form: angle = 2 atan2(|u - v|, |u + v|) for unit vectors u, v.
      const double ip = 1.0 / std::sqrt(pp);
      const double it = 1.0 / std::sqrt(tt);
      double dm = 0.0, dp = 0.0;
      for (Eigen::Index i = 0; i < target.rows(); ++i) {
        const double u = predicted(i, j) * ip;
        const double v = target(i, j) * it;
        dm += (u - v) * (u - v);
        dp += (u + v) * (u + v);
      }
      a = 2.0 * std::atan2(std::sqrt(dm), std::sqrt(dp));
    }
    sum += a;
    ++used;
  }
  if (counted != nullptr) *counted = used;
  return used > 0 ? sum / used : kHalfPi;
}

}  // namespace ilogmr
