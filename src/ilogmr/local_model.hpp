// Framing evaluation (Algorithm 1 step vi) and blending (step vii).
#pragma once

#include <cmath>

#include "ilogmr/gmm.hpp"

namespace ilogmr {

//! Mean angle [rad] between predicted and demonstrated outputs (columns of dy x n matrices,
//! raw units). Columns whose demonstrated output has norm <= min_norm are skipped: a (near)
//! zero velocity has no direction. A zero prediction for a non-zero target counts pi/2.
//! Returns pi/2 when every column is skipped (no directional evidence). counted: columns used.
double mean_angle_error(ConstMatrixMap predicted, ConstMatrixMap target, double min_norm, int* counted);

//! w_f = 1 / (floor + E_f), paper Algorithm 1 step vi.
inline double framing_weight(double error, double floor) { return 1.0 / (floor + error); }
//! w_f = (1 / (floor + E_f))^power.
inline double framing_weight(double error, double floor, double power) {
  return power == 1.0 ? 1.0 / (floor + error) : std::pow(floor + error, -power);
}

}  // namespace ilogmr
