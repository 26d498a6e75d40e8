// The paper's 8-D sensorimotor state (section III) and its three framings.
#pragma once

#include <array>
#include <vector>

namespace ilogmr::arm {

inline constexpr int kStateDim = 8;
inline constexpr int kOutputDim = 2;

//! x = [hand-start (2), hand-robot (2), hand-object (2), object-robot (2)], robot at the origin.
inline std::array<double, kStateDim> make_state(const double hand[2], const double start[2],
                                                const double object[2]) {
  return {hand[0] - start[0], hand[1] - start[1], hand[0], hand[1],
          hand[0] - object[0], hand[1] - object[1], object[0], object[1]};
}

//! F1 = {hand-start, object}, F2 = {hand-robot, object}, F3 = {hand-object, object}.
inline std::vector<std::vector<int>> paper_framings() {
  return {{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}};
}
//! The "no framing" baseline of the paper's fig. 11: one neighbourhood over all 8 dimensions.
inline std::vector<std::vector<int>> all_dims_framing() { return {{0, 1, 2, 3, 4, 5, 6, 7}}; }

}  // namespace ilogmr::arm
