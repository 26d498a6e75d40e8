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
  const Eigen::Index od = target.rows();
  for (Eigen::Index j0 = 0; j0 < n; j0 += kChunk) {
    int c = 0;
    const Eigen::Index j1 = std::min<Eigen::Index>(n, j0 + kChunk);
    for (Eigen::Index j = j0; j < j1; ++j) {
      const double* t = target.data() + j * od;  // both column-major, od x n
      const double* p = predicted.data() + j * od;
      double tt = 0.0, pp = 0.0;
      for (Eigen::Index i = 0; i < od; ++i) {
        tt += t[i] * t[i];
        pp += p[i] * p[i];
      }
      if (!(tt > min2)) continue;
      zero[c] = !(pp > 0.0);
      // Kahan's stable form: angle = 2 atan2(|u - v|, |u + v|) for unit vectors u, v.
      double dm = 0.0, dp = 1.0;
      if (pp > 0.0) {
        const double ip = 1.0 / std::sqrt(pp);
        const double it = 1.0 / std::sqrt(tt);
        dp = 0.0;
        for (Eigen::Index i = 0; i < od; ++i) {
          const double u = p[i] * ip;
          const double v = t[i] * it;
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
