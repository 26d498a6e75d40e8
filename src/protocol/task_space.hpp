// A task space declared in configuration: the dimension (2 or 3), named points, the state as
// vectors between points, and the framings as lists of those vectors. The paper's planar arm
// is one such space (arm_task_space(), the file task_spaces/arm.json); another robot declares
// its own (task_spaces/hand3d.json: a 3-D hand). Parsed from JSON; every error names the file
// and the key (a JSON pointer such as /framings/1/vectors/0) or the file's line and column.
#pragma once

#include <string>
#include <vector>

#include "ilogmr/options.hpp"

namespace ilogmr::task {

//! One state block: the vector from point `to` to point `from` (positions[from] - positions[to]).
struct Vector {
  std::string name;  //!< as written, normalised: "hand - start"
  int from = -1;     //!< index into TaskSpace::points
  int to = -1;       //!< index into TaskSpace::points
};

//! One framing: the state vectors whose dimensions select its neighbours.
struct Framing {
  std::string name;
  std::vector<int> vectors;  //!< indices into TaskSpace::state, as listed
};

struct TaskSpace {
  int dim = 0;                      //!< [-] 2 or 3: coordinates per point
  std::vector<std::string> points;  //!< names; positions arrive in this order
  int controlled = -1;              //!< the point the velocity command moves (index into points)
  std::vector<Vector> state;        //!< x = [state[0] (dim values), state[1], ...]
  std::vector<Framing> framings;

  int state_dim() const { return dim * static_cast<int>(state.size()); }  //!< [-]
  int output_dim() const { return dim; }                                  //!< [-] the controlled point's velocity
  //! Index of a point by name, -1 if none.
  int point_index(const std::string& name) const;
  //! Each framing's state-dimension indices (its vectors' dims, in the listed order).
  std::vector<std::vector<int>> framing_dims() const;
  //! x (state_dim values) from the points' positions (points.size() x dim, row per point).
  void make_state(const double* positions, double* x) const;
  //! The library options for this space (state/output dims, framings; the rest at the defaults).
  Options model_options() const;
};

//! What a stored demonstration depends on: "dim 2; points hand, start, base, object; controlled
//! hand" (the state vectors and framings are built from the points, so they may differ). Two
//! spaces with the same signature can share a store.
std::string signature(const TaskSpace& ts);
//! The space as canonical JSON (keys dim, points, controlled, state, framings; one line): what a
//! store records. parse_task_space() of it gives the same space.
std::string canonical_json(const TaskSpace& ts);

//! Parses a task space from JSON text; `source` names it in errors (a path). Throws
//! std::invalid_argument "source: /key: what is wrong" or "source:LINE:COL: ..." for bad JSON.
TaskSpace parse_task_space(const std::string& text, const std::string& source);
//! Reads and parses a file; an unreadable file is an error naming it.
TaskSpace load_task_space(const std::string& path);
//! The paper's planar arm: points hand, start, base (the robot's origin), object; the state
//! [hand - start, hand - base, hand - object, object - base] of arm::make_state and the three
//! framings of arm::paper_framings(). The same as the file task_spaces/arm.json.
TaskSpace arm_task_space();
//! The arm space's JSON text (what task_spaces/arm.json holds).
const char* arm_task_space_json();

}  // namespace ilogmr::task
