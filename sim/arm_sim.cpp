#include "sim/arm_sim.hpp"

#include <box2d/box2d.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ilogmr::sim {
namespace {

constexpr auto& kL = scene::kLinkLengths;
constexpr int16 kArmGroup = -1;  // negative group: arm fixtures never collide with each other

b2Vec2 to_b2(const Vec2& v) { return b2Vec2(static_cast<float>(v[0]), static_cast<float>(v[1])); }

}  // namespace

void ArmSimOptions::validate() const {
  if (!(dt > 0.0 && dt <= 0.1)) throw std::invalid_argument("ArmSimOptions::dt must be in (0, 0.1] [s]");
  if (velocity_iterations < 1 || velocity_iterations > 1000) {
    throw std::invalid_argument("ArmSimOptions::velocity_iterations must be in [1, 1000]");
  }
  if (position_iterations < 1 || position_iterations > 1000) {
    throw std::invalid_argument("ArmSimOptions::position_iterations must be in [1, 1000]");
  }
  if (!(max_motor_torque > 0.0) || !std::isfinite(max_motor_torque)) {
    throw std::invalid_argument("ArmSimOptions::max_motor_torque must be > 0 [N m]");
  }
  if (!(link_width > 0.0 && link_width < 0.2)) {
    throw std::invalid_argument("ArmSimOptions::link_width must be in (0, 0.2) [m]");
  }
  if (!(link_density > 0.0) || !std::isfinite(link_density)) {
    throw std::invalid_argument("ArmSimOptions::link_density must be > 0 [kg/m^2]");
  }
  if (!(max_hand_speed > 0.0) || !std::isfinite(max_hand_speed)) {
    throw std::invalid_argument("ArmSimOptions::max_hand_speed must be > 0 [m/s]");
  }
  limits.validate();
  dls.validate();
}

ArmSim::ArmSim(const ArmSimOptions& options) : options_(options) {
  options_.validate();
  start_ = scene::kCenter;
  object_ = scene::region_center(scene::Region::kUpperLeft);
  const IkResult ik = inverse_kinematics(start_, options_.limits);
  if (!ik.ok) throw std::invalid_argument("ArmSim: scene::kCenter is not reachable within the joint limits");
  build(ik.q);
}

ArmSim::~ArmSim() = default;

void ArmSim::build(const Joints& q) {
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  world_->SetAllowSleeping(false);  // a held arm must answer the next command at once

  b2BodyDef base_def;
  base_def.type = b2_staticBody;
  base_def.position.Set(0.0f, 0.0f);
  base_ = world_->CreateBody(&base_def);
  b2CircleShape base_shape;
  base_shape.m_radius = static_cast<float>(options_.link_width);
  b2FixtureDef base_fix;
  base_fix.shape = &base_shape;
  base_fix.filter.groupIndex = kArmGroup;
  base_->CreateFixture(&base_fix);

  const auto p = joint_positions(q);
  double angle = 0.0;
  b2Body* parent = base_;
  float parent_length = 0.0f;
  for (int i = 0; i < kNumJoints; ++i) {
    angle += q[i];
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position = to_b2(p[i]);  // body origin at the link's proximal joint
    def.angle = static_cast<float>(angle);
    b2Body* body = world_->CreateBody(&def);
    b2PolygonShape box;
    const float half = static_cast<float>(0.5 * kL[i]);
    box.SetAsBox(half, static_cast<float>(0.5 * options_.link_width), b2Vec2(half, 0.0f), 0.0f);
    b2FixtureDef fix;
    fix.shape = &box;
    fix.density = static_cast<float>(options_.link_density);
    fix.filter.groupIndex = kArmGroup;
    body->CreateFixture(&fix);
    links_[i] = body;

    b2RevoluteJointDef jd;
    jd.bodyA = parent;
    jd.bodyB = body;
    jd.localAnchorA.Set(parent_length, 0.0f);
    jd.localAnchorB.Set(0.0f, 0.0f);
    jd.referenceAngle = 0.0f;  // joint angle = body angle difference (base angle is 0)
    jd.collideConnected = false;
    jd.enableLimit = true;
    jd.lowerAngle = static_cast<float>(options_.limits.lower[i]);
    jd.upperAngle = static_cast<float>(options_.limits.upper[i]);
    jd.enableMotor = true;
    jd.maxMotorTorque = static_cast<float>(options_.max_motor_torque);
    jd.motorSpeed = 0.0f;
    joints_[i] = static_cast<b2RevoluteJoint*>(world_->CreateJoint(&jd));

    parent = body;
    parent_length = static_cast<float>(kL[i]);
  }
}

ResetReport ArmSim::reset(const Vec2& object, const Vec2& start) {
  ResetReport r;
  const IkResult ik = inverse_kinematics(start, options_.limits);
  if (!ik.ok || !std::isfinite(object[0]) || !std::isfinite(object[1])) {
    r.hand = hand();
    return r;
  }
  // A fresh world: no velocities, no warm-start impulses from the previous episode, so a reset
  // to the same scene always yields the same trajectory under the same commands.
  build(ik.q);
  object_ = object;
  start_ = start;
  r.ok = true;
  r.clamped = ik.clamped;
  r.hand = hand();
  return r;
}

StepReport ArmSim::step(const Vec2& hand_velocity) {
  StepReport r;
  Vec2 v = hand_velocity;
  if (!std::isfinite(v[0]) || !std::isfinite(v[1])) {
    v = {0.0, 0.0};
    r.command_rejected = true;
  }
  const double speed = std::hypot(v[0], v[1]);
  if (speed > options_.max_hand_speed) {
    const double k = options_.max_hand_speed / speed;
    v = {v[0] * k, v[1] * k};
    r.hand_speed_clamped = true;
  }
  const DlsResult d = resolve_velocity(joint_angles(), v, options_.dt, options_.limits, options_.dls);
  r.limited_joints = d.limited_joints;
  r.joint_speed_scaled = d.speed_scaled;
  r.sigma_min = d.sigma_min;
  r.damping = d.damping;
  for (int i = 0; i < kNumJoints; ++i) joints_[i]->SetMotorSpeed(static_cast<float>(d.qdot[i]));
  world_->Step(static_cast<float>(options_.dt), options_.velocity_iterations, options_.position_iterations);
  ++steps_;
  return r;
}

Vec2 ArmSim::hand() const {
  const b2Vec2 h = links_[kNumJoints - 1]->GetWorldPoint(b2Vec2(static_cast<float>(kL[kNumJoints - 1]), 0.0f));
  return {h.x, h.y};
}

Vec2 ArmSim::hand_velocity() const {
  const b2Vec2 v =
      links_[kNumJoints - 1]->GetLinearVelocityFromLocalPoint(b2Vec2(static_cast<float>(kL[kNumJoints - 1]), 0.0f));
  return {v.x, v.y};
}

Joints ArmSim::joint_angles() const {
  Joints q{};
  for (int i = 0; i < kNumJoints; ++i) q[i] = joints_[i]->GetJointAngle();
  return q;
}

Joints ArmSim::joint_velocities() const {
  Joints w{};
  for (int i = 0; i < kNumJoints; ++i) w[i] = joints_[i]->GetJointSpeed();
  return w;
}

}  // namespace ilogmr::sim
