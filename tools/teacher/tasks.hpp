// The tasks as timed reference paths for the scripted demonstrator, in two styles written apart.
//
// A task follows from the object's region only (scene::Region). Each generator takes the hand's
// start, the object and a random generator, and returns the hand path sampled every `dt`, with
// human-like variability: random duration and speed profile, slightly different shapes, small
// smooth noise. All positions are in the robot frame [m].
//   1 upper-left  reach:    a slightly curved move from the start to the object with a bell
//                           (minimum-jerk) speed profile, ending at rest on the object.
//   2 upper-right S:        an S of two arcs drawn from the start (down and to the left of it);
//                           its shape relative to the start does not depend on the start.
//   3 lower-left  encircle: spirals in to a radius of ~0.1 m around the object, then circles it
//                           counter-clockwise for 380-430 degrees.
//   4 lower-right square:   from the start onto a rounded square (superellipse) centred on
//                           scene::kCenter, side ~0.32-0.38 m, then 1.05-1.3 counter-clockwise cycles.
//   5 upper-middle loop:    out of the start on a short arc that heads upward (like a reach), onto a
//                           clockwise circle of radius ~0.07 m centred on the start, 1.1-1.3 cycles.
//   6 lower-middle around:  down along the line that touches a circle of radius ~0.1 m around the
//                           object, then clockwise on it past its right side, at rest below it.
// Those are style A (tasks.cpp). Style B (style_b.cpp) is a second demonstrator of the same six
// tasks, written on its own: other path details, sizes, curvature sides and speed profiles.
// Tasks 3, 4 and 5 are cyclic: they end while the hand still moves along the cycle, so the
// demonstrated velocity field has no stop on the cycle (a reproduction keeps cycling). Tasks 1 and
// 2 end with a short hold at rest. Every path starts already moving at a share of its speed
// (TaskOptions::onset), like a hand that starts at once.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "protocol/scene.hpp"

namespace ilogmr::teacher {

using scene::Region;
using scene::Vec2;

//! Deterministic random numbers: the same sequence for a seed on every platform (splitmix64).
class Rng {
 public:
  //! Seeds the generator.
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  //! Next 64 random bits.
  std::uint64_t next();
  //! Uniform in [0, 1).
  double uniform();
  //! Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  //! Standard normal (Box-Muller).
  double normal();
  //! Uniform integer in [0, n).
  int below(int n);

 private:
  std::uint64_t state_;
};

//! A timed reference path: pos[k] is the hand's desired position at t = k * dt after BEGIN.
struct RefPath {
  Region region = Region::kUpperLeft;  //!< the task (for logs and evaluation only)
  double dt = 0.01;                    //!< [s] sample period
  std::vector<Vec2> pos;               //!< [m] robot frame; pos[0] is the start
  std::vector<Vec2> vel;               //!< [m/s] vel[k] = (pos[k+1] - pos[k]) / dt
  bool cyclic = false;                 //!< ends while moving along a cycle (no final stop)
  std::size_t cycle_start = 0;         //!< [-] cyclic paths: first sample on the cycle (after the approach)

  //! [s] time of the last sample.
  double duration() const { return pos.empty() ? 0.0 : dt * static_cast<double>(pos.size() - 1); }
  //! [m] linear interpolation; clamped to the first/last sample.
  Vec2 position_at(double t) const;
  //! [m/s] the velocity that moves position_at(t) along the path (piecewise constant); after the
  //! end: zero, or the last velocity for a cyclic path.
  Vec2 velocity_at(double t) const;
  //! [m/s] largest speed along the path.
  double max_speed() const;
};

//! Which demonstrator writes the paths.
enum class Style : int { kA = 0, kB = 1 };
//! "A" or "B".
const char* style_name(Style style);
//! From "A" / "B" (or "a" / "b"); throws std::invalid_argument otherwise.
Style style_from_string(const std::string& name);

//! Options of the generators.
struct TaskOptions {
  Style style = Style::kA;   //!< the demonstrator
  double dt = 0.01;          //!< [s] sample period of the path
  double max_speed = 0.5;    //!< [m/s] no path is faster (below scene::kMaxHandSpeed)
  double variability = 1.0;  //!< [-] 0: nominal shape, no noise; 1: human-like variation
  //! [-] Share of the speed profile present from the first sample (0: every path starts at
  //! rest): the demonstrator starts moving at once. Demonstrations that start at rest teach a
  //! velocity field that falls to zero where they start, and GMR's linear extrapolation makes it
  //! reverse beyond (a reproduction starting farther than the demonstrations stalls there).
  //! Measured on the arm: tools/runner/EXPERIMENTS.md, "The teacher's onset".
  double onset = 0.3;
};

//! Throws std::invalid_argument naming the field unless dt is in (0, 0.1] s, max_speed in (0,
//! scene::kMaxHandSpeed], onset in [0, 1) and variability in [0, 2]. Every generator calls it.
void check_options(const TaskOptions& options);

//! "reach", "S", "encircle", "square", "loop", "around" for regions 1..6.
const char* task_name(Region region);
//! Region from its number 1..scene::kNumRegions; throws std::invalid_argument otherwise.
Region region_from_int(int task);

//! Uniform in the central start square, its half-size scene::kStartHalf x scale.
Vec2 random_start(Rng& rng, double scale = 1.0);
//! Uniform in the region's square, its half-size scene::kRegionHalf x scale.
Vec2 random_object(Region region, Rng& rng, double scale = 1.0);
//! Uniform in the ring between the start square and the square of half-size kOutsideHalf, both
//! half-sizes x scale. Every draw throws std::invalid_argument unless 0 < scale <=
//! scene::kMaxSceneScale.
Vec2 random_outside_start(Rng& rng, double scale = 1.0);

//! The task's reference path from `start` with the object at `object`, in options.style.
RefPath make_task(Region region, const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& options = {});
//! Style A, one generator per task.
RefPath make_reach(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& options = {});
RefPath make_s_shape(const Vec2& start, Rng& rng, const TaskOptions& options = {});
RefPath make_encircle(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& options = {});
RefPath make_square(const Vec2& start, Rng& rng, const TaskOptions& options = {});
RefPath make_start_loop(const Vec2& start, Rng& rng, const TaskOptions& options = {});
RefPath make_go_around(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& options = {});
//! Style B (style_b.cpp): every task.
RefPath make_task_style_b(Region region, const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& options);

//! A path through recorded positions at times t [s] (strictly increasing, t[0] the start),
//! resampled every dt by linear interpolation. Throws std::invalid_argument on bad input.
RefPath track_path(const std::vector<double>& t, const std::vector<Vec2>& pos, double dt);

//! True if every position lies in the workspace box shrunk by margin [m].
bool inside_workspace(const RefPath& path, double margin = 0.0);

}  // namespace ilogmr::teacher
