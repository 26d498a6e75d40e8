// Evaluation metrics of the paper's experiment (section III): trajectories in the three frames,
// dynamic time warping, demonstration size, swept angle and the per-task success criteria.
// Evaluation only: the controller never sees any of this (in particular not the task).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace ilogmr::metrics {

using Point = std::array<double, 2>;  //!< [m] a planar position
using Path = std::vector<Point>;      //!< [m] positions in time order

//! Frames of reference of the paper (fig. 3); all share the robot frame's orientation.
enum class Frame : int {
  kStart = 0,   //!< hand - episode start
  kRobot = 1,   //!< hand in the robot frame
  kObject = 2,  //!< hand - object
};
const char* to_string(Frame f);

//! One episode: the hand's path with the episode's (fixed) start and object, robot frame.
struct Trajectory {
  std::vector<double> t;  //!< [s] time since the episode's first sample
  Path hand;              //!< [m] hand positions, same length as t
  Point start{};          //!< [m] the episode's starting position
  Point object{};         //!< [m] the object position
};

//! The hand's path in frame f.
Path to_frame(const Trajectory& tr, Frame f);

//! Dynamic time warping with steps (1,0), (0,1), (1,1) and Euclidean point cost. Returns the
//! mean point distance along the optimal warping path: total cost / path length [m].
//! Identical paths give 0; a path shifted by d (perpendicular to a straight-line path) gives |d|.
//! Throws std::invalid_argument if either path is empty.
double dtw_mean_distance(const Path& a, const Path& b);

//! At most max_points samples of p, evenly spaced in index (always keeps first and last).
Path decimate(const Path& p, std::size_t max_points);

//! Diagonal of the axis-aligned bounding box of p [m] (0 for fewer than two points).
double extent(const Path& p);

//! Net signed angle swept by p around the origin [rad] (sum of wrapped angle steps; counter-
//! clockwise positive). Points closer than min_radius to the origin are skipped.
double swept_angle(const Path& p, double min_radius = 1e-6);

//! Median distance of the points of p from the origin [m] (0 for an empty path).
double median_radius(const Path& p);

//! The four tasks of the paper, by the object's task (scene::Region values).
enum class Task : int { kReach = 1, kDrawS = 2, kEncircle = 3, kSquare = 4 };
//! The frame in which the task is defined (paper section III): object for 1 and 3, start for
//! 2, robot for 4.
Frame relevant_frame(int task);
const char* task_name(int task);
//! Whether the task repeats a cycle until the episode ends (3 encircle, 4 square, 5 loop). Its
//! demonstrations are continued by their own last cycle before they are compared with a
//! reproduction that runs longer than they do (see evaluate).
bool is_cyclic(int task);

//! Index where p's last full turn around its centroid begins: walking back from the end, the
//! first index at which the angle swept around the centroid reaches 2 pi. p.size() when p makes
//! no full turn.
std::size_t last_cycle_start(const Path& p);
//! p followed by copies of its last cycle p[cycle_start..] (each copy starting where the path
//! so far ends) up to `points` points; p itself when it has that many or cycle_start is not a
//! cycle's start (>= p.size() - 1).
Path continue_cycle(const Path& p, std::size_t cycle_start, std::size_t points);

//! Thresholds of the success criteria (all relative to the demonstrations' size).
struct Criteria {
  //! Task 1: success if the final hand-object distance <= reach_tolerance x reach size (the
  //! demonstrations' mean initial hand-object distance). Task 6: the same bound on the distance
  //! from the final hand-object offset to the demonstrations' mean final offset.
  double reach_tolerance = 0.15;
  //! Tasks 2, 4 and 5: success if the normalised DTW error <= shape_tolerance.
  double shape_tolerance = 0.12;
  //! Task 3: success if the net angle swept around the object >= encircle_min_angle [rad] ...
  double encircle_min_angle = 300.0 * 3.14159265358979323846 / 180.0;
  //! ... and the median hand-object distance is within this fraction of the demonstrated one.
  double encircle_radius_tolerance = 0.35;
  //! Points per path kept for DTW (decimated evenly; bounds the cost at O(points^2)).
  std::size_t dtw_points = 200;
  //! [m/s] A reversal (Evaluation::reversals) counts steps at least this fast: 5 % of the
  //! controller's 0.6 m/s limit, above the sim's resting jitter.
  double reversal_min_speed = 0.03;
};

//! What the demonstrations of one task define: its frame, its demonstrations in that frame and
//! the sizes used to normalise. Built from the task's demonstrations only.
struct TaskReference {
  int task = 0;                 //!< [-] 1..6
  Frame frame = Frame::kStart;  //!< [-] relevant frame
  std::vector<Path> demos;      //!< [m] demonstrations in `frame`, decimated
  //! Cyclic tasks only: each demonstration in `frame` at full rate, its duration [s] and the
  //! start of its last cycle (last_cycle_start), to continue it as long as a reproduction.
  std::vector<Path> full_demos;
  std::vector<double> demo_durations;
  std::vector<std::size_t> cycle_starts;
  double size = 0.0;                 //!< [m] mean bounding-box diagonal of the demos in `frame`
  double reach_size = 0.0;           //!< [m] mean initial hand-object distance (task 1)
  double demo_final_distance = 0.0;  //!< [m] mean final hand-object distance of the demos
  Point demo_final_offset{};         //!< [m] mean final hand - object of the demos (task 6)
  double demo_radius = 0.0;          //!< [m] mean median hand-object distance of the demos (task 3)
  double demo_swept = 0.0;           //!< [rad] mean |swept angle| around the object of the demos
};

//! Builds the reference of `task` from its demonstrations. Throws std::invalid_argument if
//! there are none or if they have zero size.
TaskReference make_reference(int task, const std::vector<Trajectory>& demos, const Criteria& criteria = {});

//! The evaluation of one reproduction.
struct Evaluation {
  //! [-] normalised DTW distance to the nearest demonstration in the relevant frame:
  //! dtw_mean_distance / reference size. The error used for all ratios and comparisons. For a
  //! cyclic task (is_cyclic) each demonstration shorter than the reproduction is first continued
  //! by its own last cycle to the reproduction's duration: the reproduction's part past the
  //! demonstration's end meets more of the demonstrated cycle, not the demonstration's end point.
  double error = 0.0;
  bool success = false;             //!< the task's success criterion (see Criteria)
  double final_distance = 0.0;      //!< [m] final hand-object distance
  double final_offset_error = 0.0;  //!< [m] final hand-object offset - the demonstrations' mean one
  double swept_deg = 0.0;           //!< [deg] |net angle| swept around the object
  double radius_ratio = 0.0;        //!< [-] median hand-object distance / demonstrated one
  int nearest_demo = -1;            //!< [-] index of the nearest demonstration (DTW)
  //! [-] ticks at which the hand turns back on its previous step (cos < -0.5, both steps at least
  //! Criteria::reversal_min_speed): a command that flips sign tick by tick (the hand buzzing in
  //! place) counts about one per tick, a smooth path none. Not a success criterion.
  int reversals = 0;
};

//! A run buzzes when it has this many Evaluation::reversals or more.
inline constexpr int kBuzzingReversals = 10;

//! Evaluation::reversals of a path sampled at times t (same length; shorter paths: 0).
int count_reversals(const std::vector<double>& t, const Path& hand, double min_speed);

//! Evaluates a reproduction against the task's reference. Throws on an empty trajectory.
Evaluation evaluate(const TaskReference& ref, const Trajectory& repro, const Criteria& criteria = {});

//! Normalised DTW between two trajectories in frame f (used for demonstration pairs).
double pair_distance(const Trajectory& a, const Trajectory& b, Frame f, double size, std::size_t dtw_points = 200);

//! Summary statistics of a list of values (empty: all zero, count 0).
struct Summary {
  std::size_t count = 0;
  double mean = 0.0;
  double median = 0.0;
  double p90 = 0.0;
  double min = 0.0;
  double max = 0.0;
};
Summary summarize(std::vector<double> values);
//! Linear-interpolated quantile q in [0, 1] of values (0 for an empty list).
double quantile(std::vector<double> values, double q);

}  // namespace ilogmr::metrics
