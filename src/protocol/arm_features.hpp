// The paper's 8-D sensorimotor state (section III), its three framings and the arm's model options.
#pragma once

#include <array>
#include <vector>

#include "ilogmr/options.hpp"

namespace ilogmr::arm {

inline constexpr int kStateDim = 8;
inline constexpr int kOutputDim = 2;
//! The model's units (Options::state_unit, output_unit): the RMS standard deviation of the state
//! dimensions [m] and of the velocities [m/s] over the development stores' six tasks (style A,
//! seeds 1-3: 0.2218-0.2234 m, 0.1742-0.1798 m/s). Fixed, so that no task's model moves with the
//! others' data (src/ilogmr/README.md#units); also the task spaces' (metres, m/s).
inline constexpr double kStateUnit = 0.222;
inline constexpr double kOutputUnit = 0.177;

//! x = [hand-start (2), hand-robot (2), hand-object (2), object-robot (2)], robot at the origin.
inline std::array<double, kStateDim> make_state(const double hand[2], const double start[2], const double object[2]) {
  return {hand[0] - start[0],  hand[1] - start[1],  hand[0],   hand[1],
          hand[0] - object[0], hand[1] - object[1], object[0], object[1]};
}

//! F1 = {hand-start, object}, F2 = {hand-robot, object}, F3 = {hand-object, object}.
inline std::vector<std::vector<int>> paper_framings() { return {{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}}; }
//! The "no framing" baseline of the paper's fig. 11: one neighbourhood over all 8 dimensions.
inline std::vector<std::vector<int>> all_dims_framing() { return {{0, 1, 2, 3, 4, 5, 6, 7}}; }

//! The arm's model: state kStateDim, output kOutputDim, the paper's framings, local sets gated by
//! the object's position within 0.15 m (half scene::kCornerOffset, the spacing of the scene's
//! nearest object regions), M = 3 and the stable end (chosen together on the development split,
//! tools/runner/EXPERIMENTS.md 2026-12-23); every other field at the library's default (see
//! ilogmr/options.hpp).
inline Options model_options() {
  Options o;
  o.state_dim = kStateDim;
  o.output_dim = kOutputDim;
  o.framings = paper_framings();
  o.context_radius = 0.15;
  o.num_components = 3;
  o.stable_end = true;       // every framing conditions on hand - frame, whose rate is the hand velocity
  o.path_attraction = true;  // the same framings
  o.local_speed_cap = true;
  o.bounded_extrapolation = true;
  o.state_unit = kStateUnit;
  o.output_unit = kOutputUnit;
  return o;
}

}  // namespace ilogmr::arm
