// The simulated arm: a Box2D 2.4.1 world (zero gravity) with a static base at the origin and three
// links on revolute motor joints with limits. A Cartesian hand-velocity command is resolved into
// joint speeds (damped least squares, arm_kinematics.hpp), set as the motors' target speeds, and
// the world is stepped with a fixed dt. The object and the episode's start are scene data only
// (not bodies): the hand passes through them.
//
// Not thread-safe: one thread owns an ArmSim.
#pragma once

#include <memory>

#include "sim/arm_kinematics.hpp"

class b2World;
class b2Body;
class b2RevoluteJoint;

namespace ilogmr::sim {

//! Configuration of the simulated arm.
struct ArmSimOptions {
  double dt = 0.01;                 //!< [s] fixed physics step
  int velocity_iterations = 300;    //!< [-] Box2D velocity solver iterations per step (the
                                    //!< motor chain converges slowly: 30 leaves ~20 % speed error)
  int position_iterations = 10;     //!< [-] Box2D position solver iterations per step
  double max_motor_torque = 1.0e4;  //!< [N m] high, so the motors track their speeds
  double link_width = 0.04;         //!< [m] width of each link box
  double link_density = 5.0;        //!< [kg/m^2] density of the link boxes
  double max_hand_speed = 2.0;      //!< [m/s] faster commands are scaled down (reported)
  JointLimits limits;               //!< joint limits and preferred posture
  DlsOptions dls;                   //!< velocity resolution
  //! Throws std::invalid_argument naming the field and the broken constraint.
  void validate() const;
};

//! What happened in one step.
struct StepReport {
  bool command_rejected = false;    //!< the command was not finite: treated as zero
  bool hand_speed_clamped = false;  //!< the command exceeded max_hand_speed and was scaled down
  int limited_joints = 0;           //!< [-] joints stopped at a limit during the step
  bool joint_speed_scaled = false;  //!< joint speeds were scaled down to max_joint_speed
  double sigma_min = 0.0;           //!< [m] smallest singular value of the Jacobian
  double damping = 0.0;             //!< [m] DLS damping used
};

//! What a reset did.
struct ResetReport {
  bool ok = false;       //!< a posture within the limits was found and applied
  bool clamped = false;  //!< start was out of reach: the hand went to the nearest reachable point
  Vec2 hand{};           //!< [m] hand position after the reset
};

//! A Box2D planar three-link arm driven by Cartesian hand-velocity commands.
class ArmSim {
 public:
  //! Builds the world with the hand at scene::kCenter. Throws if options are invalid.
  explicit ArmSim(const ArmSimOptions& options = {});
  ~ArmSim();
  ArmSim(const ArmSim&) = delete;
  ArmSim& operator=(const ArmSim&) = delete;

  //! Rebuilds the world with the hand at `start` (posture from inverse_kinematics, zero
  //! velocities) and stores object and start. An unreachable start is clamped (reported); with
  //! no reachable posture at all (non-finite input) the arm stays put and ok is false.
  ResetReport reset(const Vec2& object, const Vec2& start);
  //! Advances the world by dt [s] while moving the hand at hand_velocity [m/s].
  StepReport step(const Vec2& hand_velocity);

  //! Hand position [m], from the Box2D pose of the last link.
  Vec2 hand() const;
  //! Hand velocity [m/s], from the Box2D velocity of the last link at the hand.
  Vec2 hand_velocity() const;
  //! Joint angles [rad] (base absolute, others relative), from the Box2D joints.
  Joints joint_angles() const;
  //! Joint speeds [rad/s], from the Box2D joints.
  Joints joint_velocities() const;
  //! Object position of the current scene [m].
  const Vec2& object() const { return object_; }
  //! The episode's start as requested by the last reset [m].
  const Vec2& start() const { return start_; }
  //! Simulated time since construction [s] (steps * dt).
  double time() const { return static_cast<double>(steps_) * options_.dt; }
  //! Physics steps taken since construction [-].
  long long steps() const { return steps_; }
  //! The options in use.
  const ArmSimOptions& options() const { return options_; }

 private:
  void build(const Joints& q);

  ArmSimOptions options_;
  std::unique_ptr<b2World> world_;
  b2Body* base_ = nullptr;
  b2Body* links_[kNumJoints] = {};
  b2RevoluteJoint* joints_[kNumJoints] = {};
  Vec2 object_{};
  Vec2 start_{};
  long long steps_ = 0;
};

}  // namespace ilogmr::sim
