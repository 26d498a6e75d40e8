// Kinematics of the planar three-link arm: forward kinematics, Jacobian, damped-least-squares
// velocity resolution with joint limits, and a posture-optimal inverse kinematics for resets.
// Pure functions, no Box2D; the simulator and its tests share them.
//
// Conventions: robot frame (origin at the base, x right, y up) [m]. Joint 0 is the absolute
// angle of the first link from +x [rad]; joints 1 and 2 are relative angles between
// consecutive links [rad], positive counter-clockwise. The default limits keep the elbow and the
// wrist bent clockwise (q1, q2 <= 0.05 rad), one consistent side over the whole workspace.
#pragma once

#include <array>
#include <cmath>

#include "protocol/scene.hpp"

namespace ilogmr::sim {

using Vec2 = scene::Vec2;
inline constexpr int kNumJoints = 3;                             //!< joints (= links) of the arm
using Joints = std::array<double, kNumJoints>;                   //!< one value per joint, base first
using Jacobian = std::array<std::array<double, kNumJoints>, 2>;  //!< d hand / d q, [m/rad], 2x3 row-major

inline constexpr double kPi = 3.14159265358979323846;

//! Sum of the link lengths [m]: the arm's reach.
inline constexpr double kReach = scene::kLinkLengths[0] + scene::kLinkLengths[1] + scene::kLinkLengths[2];

//! Joint limits [rad] and the preferred posture that resolves the arm's redundancy.
struct JointLimits {
  Joints lower{-1.2, -2.8, -2.8};               //!< [rad] lower limit per joint
  Joints upper{kPi + 1.2, 0.05, 0.05};          //!< [rad] upper limit per joint
  Joints preferred{kPi / 2 + 0.4, -1.0, -1.0};  //!< [rad] posture the redundancy is pulled toward
  //! Throws std::invalid_argument naming the broken constraint (lower < preferred < upper).
  void validate() const;
  //! Posture weight of joint i [-]: 1/range^2 normalised so the largest is 1.
  double posture_weight(int i) const;
};

//! Positions of the base, the two inner joints and the hand [m] for joint angles q [rad].
std::array<Vec2, kNumJoints + 1> joint_positions(const Joints& q);
//! Hand position [m] for joint angles q [rad].
Vec2 forward_kinematics(const Joints& q);
//! Hand Jacobian d(hand)/dq [m/rad] at q.
Jacobian jacobian(const Joints& q);
//! Smallest singular value of the Jacobian at q [m] (0 at a singular posture).
double min_singular_value(const Jacobian& j);

//! Options of the damped-least-squares resolution of a hand velocity into joint speeds.
struct DlsOptions {
  //! Adaptive damping: lambda^2 = (1 - (s/threshold)^2) * max_damping^2 when the smallest
  //! singular value s of J is below threshold, else 0 (exact pseudo-inverse away from
  //! singularities, bounded joint speeds near them).
  double singular_threshold = 0.05;  //!< [m] singular value below which damping starts
  double max_damping = 0.05;         //!< [m] damping factor lambda at a singular posture
  //! Null-space pull toward JointLimits::preferred, proportional to the commanded hand speed so
  //! a zero command holds every joint still: qdot0 = gain * |v| * w .* (preferred - q).
  double posture_gain = 3.0;     //!< [1/m] posture correction per metre travelled
  double max_joint_speed = 6.0;  //!< [rad/s] joint speeds are scaled down uniformly above this
  //! Throws std::invalid_argument naming the broken constraint.
  void validate() const;
};

//! Outcome of one velocity resolution.
struct DlsResult {
  Joints qdot{};              //!< [rad/s] joint speeds to command
  double sigma_min = 0.0;     //!< [m] smallest singular value of J at q
  double damping = 0.0;       //!< [m] damping lambda used (0 away from singularities)
  int limited_joints = 0;     //!< [-] joints held at a limit (removed from the solution)
  bool speed_scaled = false;  //!< joint speeds were scaled down to max_joint_speed
};

//! Joint speeds that move the hand at v [m/s] from q over one step of dt [s], never driving a
//! joint past its limit within the step: a joint that would cross its limit is set to stop at it
//! and the others are re-solved for the remaining hand velocity (up to kNumJoints passes).
//! Allocation-free; every output is finite for finite inputs.
DlsResult resolve_velocity(const Joints& q, const Vec2& v, double dt, const JointLimits& limits,
                           const DlsOptions& options);

//! Outcome of an inverse-kinematics query.
struct IkResult {
  bool ok = false;       //!< a posture within the limits was found
  bool clamped = false;  //!< the target was out of reach and was moved to the reachable boundary
  Joints q{};            //!< [rad] joint angles (valid when ok)
  Vec2 target{};         //!< [m] the point actually solved for (== the request unless clamped)
};

//! Posture within the limits that puts the hand at target and minimises the weighted distance
//! to JointLimits::preferred (the same cost the null-space pull of resolve_velocity descends), so
//! resets and motion agree on the elbow configuration. Targets beyond max_radius [m] from the base
//! are first moved radially onto it (clamped = true).
IkResult inverse_kinematics(const Vec2& target, const JointLimits& limits, double max_radius = kReach - 0.005);

}  // namespace ilogmr::sim
