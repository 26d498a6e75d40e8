#include "sim/arm_kinematics.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace ilogmr::sim {
namespace {

constexpr auto& kL = scene::kLinkLengths;

bool finite(double x) { return std::isfinite(x); }

// Cost minimised by the inverse kinematics and descended by the null-space pull.
double posture_cost(const Joints& q, const JointLimits& limits) {
  double c = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    const double d = q[i] - limits.preferred[i];
    c += limits.posture_weight(i) * d * d;
  }
  return c;
}

bool within(const Joints& q, const JointLimits& limits) {
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q[i] >= limits.lower[i] && q[i] <= limits.upper[i])) return false;
  }
  return true;
}

// The exact posture with the last link at absolute angle phi and the elbow bent clockwise;
// false if the wrist is out of the two inner links' reach.
bool posture_for_phi(const Vec2& p, double phi, const JointLimits& limits, Joints& q) {
  const double wx = p[0] - kL[2] * std::cos(phi);
  const double wy = p[1] - kL[2] * std::sin(phi);
  const double c2 = (wx * wx + wy * wy - kL[0] * kL[0] - kL[1] * kL[1]) / (2.0 * kL[0] * kL[1]);
  if (!(c2 >= -1.0 && c2 <= 1.0)) return false;
  const double q1 = -std::acos(c2);  // clockwise elbow
  double q0 = std::atan2(wy, wx) - std::atan2(kL[1] * std::sin(q1), kL[0] + kL[1] * std::cos(q1));
  // The base range is narrower than a full turn: bring q0 into [lower, lower + 2 pi).
  q0 = limits.lower[0] + std::fmod(std::fmod(q0 - limits.lower[0], 2 * kPi) + 2 * kPi, 2 * kPi);
  double q2 = phi - q0 - q1;
  q2 = std::remainder(q2, 2 * kPi);  // (-pi, pi]
  q = {q0, q1, q2};
  return true;
}

// Cost of the posture at phi, +inf when infeasible.
double phi_cost(const Vec2& p, double phi, const JointLimits& limits, Joints& q) {
  if (!posture_for_phi(p, phi, limits, q) || !within(q, limits)) {
    return std::numeric_limits<double>::infinity();
  }
  return posture_cost(q, limits);
}

// Best posture for an exact target; false if none is within the limits.
bool solve_exact(const Vec2& p, const JointLimits& limits, Joints& best_q) {
  constexpr int kSamples = 1440;
  const double step = 2 * kPi / kSamples;
  double best = std::numeric_limits<double>::infinity();
  double best_phi = 0.0;
  Joints q{};
  for (int k = 0; k < kSamples; ++k) {
    const double phi = -kPi + k * step;
    const double c = phi_cost(p, phi, limits, q);
    if (c < best) {
      best = c;
      best_phi = phi;
      best_q = q;
    }
  }
  if (!finite(best)) return false;
  // Golden-section refinement around the best sample (infeasible points cost +inf).
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = best_phi - step, b = best_phi + step;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = phi_cost(p, x1, limits, q), f2 = phi_cost(p, x2, limits, q);
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = phi_cost(p, x1, limits, q);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = phi_cost(p, x2, limits, q);
    }
  }
  const double phi = 0.5 * (a + b);
  if (phi_cost(p, phi, limits, q) <= best) best_q = q;
  return true;
}

}  // namespace

void JointLimits::validate() const {
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string j = "JointLimits joint " + std::to_string(i) + ": ";
    if (!finite(lower[i]) || !finite(upper[i]) || !finite(preferred[i])) {
      throw std::invalid_argument(j + "limits must be finite");
    }
    if (!(lower[i] < preferred[i] && preferred[i] < upper[i])) {
      throw std::invalid_argument(j + "must satisfy lower < preferred < upper");
    }
    if (upper[i] - lower[i] >= 2 * kPi) {
      throw std::invalid_argument(j + "range (upper - lower) must be < 2 pi");
    }
  }
}

double JointLimits::posture_weight(int i) const {
  double min_range = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kNumJoints; ++k) min_range = std::min(min_range, upper[k] - lower[k]);
  const double r = (upper[i] - lower[i]) / min_range;
  return 1.0 / (r * r);
}

void DlsOptions::validate() const {
  if (!(singular_threshold > 0.0) || !finite(singular_threshold)) {
    throw std::invalid_argument("DlsOptions::singular_threshold must be > 0 [m]");
  }
  if (!(max_damping > 0.0) || !finite(max_damping)) {
    throw std::invalid_argument("DlsOptions::max_damping must be > 0 [m]");
  }
  if (!(posture_gain >= 0.0) || !finite(posture_gain)) {
    throw std::invalid_argument("DlsOptions::posture_gain must be >= 0 [1/m]");
  }
  if (!(max_joint_speed > 0.0) || !finite(max_joint_speed)) {
    throw std::invalid_argument("DlsOptions::max_joint_speed must be > 0 [rad/s]");
  }
}

std::array<Vec2, kNumJoints + 1> joint_positions(const Joints& q) {
  std::array<Vec2, kNumJoints + 1> p{};
  double a = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    a += q[i];
    p[i + 1] = {p[i][0] + kL[i] * std::cos(a), p[i][1] + kL[i] * std::sin(a)};
  }
  return p;
}

Vec2 forward_kinematics(const Joints& q) { return joint_positions(q)[kNumJoints]; }

Jacobian jacobian(const Joints& q) {
  // Column i: the hand's velocity per unit speed of joint i = z x (hand - joint_i).
  const auto p = joint_positions(q);
  const Vec2& h = p[kNumJoints];
  Jacobian j{};
  for (int i = 0; i < kNumJoints; ++i) {
    j[0][i] = -(h[1] - p[i][1]);
    j[1][i] = h[0] - p[i][0];
  }
  return j;
}

double min_singular_value(const Jacobian& j) {
  double a = 0, b = 0, c = 0;  // J J^T = [a b; b c]
  for (int i = 0; i < kNumJoints; ++i) {
    a += j[0][i] * j[0][i];
    b += j[0][i] * j[1][i];
    c += j[1][i] * j[1][i];
  }
  const double m = 0.5 * (a + c);
  const double d = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  return std::sqrt(std::max(0.0, m - d));
}

DlsResult resolve_velocity(const Joints& q, const Vec2& v, double dt, const JointLimits& limits,
                           const DlsOptions& options) {
  DlsResult r;
  const Jacobian j = jacobian(q);
  r.sigma_min = min_singular_value(j);
  const double speed = std::hypot(v[0], v[1]);

  // Per-step speed bounds that stop a joint exactly at its limit; 0 lies within each range.
  Joints lo{}, hi{}, q0{};
  for (int i = 0; i < kNumJoints; ++i) {
    const double qc = std::clamp(q[i], limits.lower[i], limits.upper[i]);
    lo[i] = (limits.lower[i] - qc) / dt;
    hi[i] = (limits.upper[i] - qc) / dt;
    q0[i] = options.posture_gain * speed * limits.posture_weight(i) * (limits.preferred[i] - qc);
  }

  std::array<bool, kNumJoints> fixed{};
  Joints qd{};
  for (int pass = 0; pass <= kNumJoints; ++pass) {
    // Task left for the free joints, and the free part of the Jacobian.
    double rx = v[0], ry = v[1];
    Jacobian jf = j;
    for (int i = 0; i < kNumJoints; ++i) {
      if (fixed[i]) {
        rx -= j[0][i] * qd[i];
        ry -= j[1][i] * qd[i];
        jf[0][i] = jf[1][i] = 0.0;
      } else {
        rx -= j[0][i] * q0[i];
        ry -= j[1][i] * q0[i];
      }
    }
    const double s = min_singular_value(jf);
    double lambda2 = 0.0;
    if (s < options.singular_threshold) {
      const double t = s / options.singular_threshold;
      lambda2 = (1.0 - t * t) * options.max_damping * options.max_damping;
    }
    if (pass == 0) r.damping = std::sqrt(lambda2);
    double a = lambda2, b = 0.0, c = lambda2;  // Jf Jf^T + lambda^2 I
    for (int i = 0; i < kNumJoints; ++i) {
      a += jf[0][i] * jf[0][i];
      b += jf[0][i] * jf[1][i];
      c += jf[1][i] * jf[1][i];
    }
    const double det = a * c - b * b;
    double yx = 0.0, yy = 0.0;
    if (det > 1e-300) {
      yx = (c * rx - b * ry) / det;
      yy = (a * ry - b * rx) / det;
    }
    bool violated = false;
    for (int i = 0; i < kNumJoints; ++i) {
      if (fixed[i]) continue;
      qd[i] = q0[i] + jf[0][i] * yx + jf[1][i] * yy;
    }
    if (pass == kNumJoints) break;
    for (int i = 0; i < kNumJoints; ++i) {
      if (fixed[i]) continue;
      if (qd[i] > hi[i] || qd[i] < lo[i]) {
        qd[i] = std::clamp(qd[i], lo[i], hi[i]);
        fixed[i] = true;
        violated = true;
      }
    }
    if (!violated) break;
  }
  double m = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    qd[i] = std::clamp(qd[i], lo[i], hi[i]);
    if (!finite(qd[i])) qd[i] = 0.0;
    m = std::max(m, std::abs(qd[i]));
    if (fixed[i]) ++r.limited_joints;
  }
  if (m > options.max_joint_speed) {
    const double k = options.max_joint_speed / m;
    for (double& x : qd) x *= k;
    r.speed_scaled = true;
  }
  r.qdot = qd;
  return r;
}

IkResult inverse_kinematics(const Vec2& target, const JointLimits& limits, double max_radius) {
  IkResult out;
  if (!finite(target[0]) || !finite(target[1]) || !(max_radius > 0.0)) return out;
  Vec2 p = target;
  const double r = std::hypot(p[0], p[1]);
  if (r > max_radius) {
    p = {p[0] * max_radius / r, p[1] * max_radius / r};
    out.clamped = true;
  }
  if (solve_exact(p, limits, out.q)) {
    out.ok = true;
    out.target = p;
    return out;
  }
  // No posture within the limits reaches p: try the nearest points along the ray from the base,
  // alternately farther and nearer, in 5 mm steps.
  const double rp = std::max(std::hypot(p[0], p[1]), 1e-9);
  const Vec2 u = r > 1e-9 ? Vec2{p[0] / rp, p[1] / rp} : Vec2{0.0, 1.0};
  for (int k = 1; k <= 200; ++k) {
    for (int sign : {+1, -1}) {
      const double rr = rp + sign * 0.005 * k;
      if (rr <= 0.0 || rr > max_radius) continue;
      const Vec2 c{u[0] * rr, u[1] * rr};
      if (solve_exact(c, limits, out.q)) {
        out.ok = true;
        out.clamped = true;
        out.target = c;
        return out;
      }
    }
  }
  return out;
}

}  // namespace ilogmr::sim
