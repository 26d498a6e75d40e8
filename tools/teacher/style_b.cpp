// Style B of the teacher's six tasks: a second demonstrator, written apart from style A
// (tasks.cpp). A path is traced from piecewise primitives (straight lines, circular arcs, cubic
// Beziers) densely in the frame of the hand's start, then timed along its arc length by a
// trapezoidal speed profile: constant acceleration from the onset speed to a cruise speed, cruise,
// constant (gentler) deceleration to rest, and slower in curves, where a lateral acceleration
// limit caps the speed. A few slow sinusoids of ~1 mm add a hand's wobble, faded in after the
// start and, for paths that end at rest, out before the end.
//   1 reach:    a cubic Bezier to the object bulging to the right of the start->object line
//               (~9% of its length, peak before half way), ending at rest on the object.
//   2 S:        arc ccw (r ~0.086 m, ~175 deg) heading left and down, a short straight, arc cw
//               (r ~0.097 m, ~185 deg): ~0.37 m tall, in the hand-start frame.
//   3 encircle: the straight tangent from the start onto a circle of ~0.13 m around the object,
//               then ~410 deg counter-clockwise on it (cyclic).
//   4 square:   straight down, a quarter turn onto the bottom edge of a square of half side
//               ~0.172 m with corners rounded by ~0.032 m centred on scene::kCenter, ~1.17 cycles
//               counter-clockwise (cyclic).
//   5 loop:     a short straight up, a clockwise arc onto a circle of ~0.086 m centred on the
//               start, ~1.2 cycles clockwise on it (cyclic).
//   6 around:   a Bezier down towards the object onto a circle of ~0.12 m around it at ~55 deg,
//               clockwise past its right side to ~-95 deg (below it), ending at rest.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "teacher/tasks.hpp"

namespace ilogmr::teacher {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kTraceStep = 5e-4;  // [m] spacing of the traced geometry
constexpr double kNoiseFade = 0.7;   // [s] the wobble fades in (and out) over this time

Vec2 add(const Vec2& a, const Vec2& b) { return {a[0] + b[0], a[1] + b[1]}; }
Vec2 sub(const Vec2& a, const Vec2& b) { return {a[0] - b[0], a[1] - b[1]}; }
Vec2 mul(const Vec2& a, double k) { return {a[0] * k, a[1] * k}; }
double norm(const Vec2& a) { return std::hypot(a[0], a[1]); }
//! a / |a|, or `fallback` if a is (nearly) zero.
Vec2 unit(const Vec2& a, const Vec2& fallback) {
  const double n = norm(a);
  return n > 1e-9 ? mul(a, 1.0 / n) : fallback;
}
Vec2 dir(double heading) { return {std::cos(heading), std::sin(heading)}; }
double angle_of(const Vec2& a) { return std::atan2(a[1], a[0]); }
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

//! A random offset in (-half, half) x variability, triangular (most draws near the nominal).
double spread(Rng& rng, double variability, double half) {
  const double u = rng.uniform() + rng.uniform() - 1.0;
  return variability * half * u;
}

//! Distance from p to the nearest wall of the workspace box [m].
double room(const Vec2& p) {
  return std::min({p[0] - scene::kWorkspaceMin[0], scene::kWorkspaceMax[0] - p[0], p[1] - scene::kWorkspaceMin[1],
                   scene::kWorkspaceMax[1] - p[1]});
}

//! Traces a path as a dense polyline, turtle-like: lines and arcs continue the current heading.
class Tracer {
 public:
  Tracer(const Vec2& p, double heading) : pts_{p}, heading_(heading) {}

  void line(double len) {
    const int n = steps(len);
    const Vec2 p0 = pts_.back(), d = dir(heading_);
    for (int j = 1; j <= n; ++j) push(add(p0, mul(d, len * j / n)));
  }
  //! A circular arc of `radius`; sweep > 0 turns counter-clockwise, < 0 clockwise [rad].
  void arc(double radius, double sweep) {
    const double side = sweep >= 0.0 ? 1.0 : -1.0, h0 = heading_;
    const Vec2 centre = add(pts_.back(), mul(dir(h0 + side * kPi / 2), radius));
    const int n = steps(radius * std::abs(sweep));
    for (int j = 1; j <= n; ++j) push(sub(centre, mul(dir(h0 + sweep * j / n + side * kPi / 2), radius)));
    heading_ = h0 + sweep;
  }
  //! A cubic Bezier from the current point through the controls c1, c2 to `end`.
  void bezier(const Vec2& c1, const Vec2& c2, const Vec2& end) {
    const Vec2 p0 = pts_.back();
    const int n = 2 * steps(norm(sub(c1, p0)) + norm(sub(c2, c1)) + norm(sub(end, c2)));
    for (int j = 1; j <= n; ++j) {
      const double t = static_cast<double>(j) / n, s = 1.0 - t;
      const Vec2 q =
          add(add(mul(p0, s * s * s), mul(c1, 3 * s * s * t)), add(mul(c2, 3 * s * t * t), mul(end, t * t * t)));
      push(q);
    }
    heading_ = angle_of(sub(end, c2));
  }

  const std::vector<Vec2>& points() const { return pts_; }
  const Vec2& position() const { return pts_.back(); }
  double length() const { return length_; }

 private:
  static int steps(double len) { return len > 1e-9 ? static_cast<int>(std::ceil(len / kTraceStep)) : 0; }
  void push(const Vec2& q) {
    const double d = norm(sub(q, pts_.back()));
    if (d < 1e-10) return;
    length_ += d;
    pts_.push_back(q);
  }

  std::vector<Vec2> pts_;
  double heading_;
  double length_ = 0.0;
};

//! The speed profile along a path: a trapezoid under a curvature limit.
struct Profile {
  double cruise = 0.3;  //!< [m/s] speed on the straight
  double a_up = 0.9;    //!< [m/s^2] from the onset speed up to the cruise
  double a_down = 0.5;  //!< [m/s^2] down to rest (and into curves)
  double a_lat = 1.8;   //!< [m/s^2] lateral acceleration in curves
  double onset = 0.3;   //!< [-] share of the cruise at the first sample
  bool stop = true;     //!< ends at rest; otherwise at the cruise (cyclic)
};

//! A hand's wobble: three sinusoids per axis.
struct Noise {
  std::array<double, 6> amp{}, freq{}, phase{};
};

Noise draw_noise(Rng& rng, double variability) {
  Noise n;
  for (std::size_t j = 0; j < n.amp.size(); ++j) {
    n.amp[j] = variability * 8e-4 * rng.uniform(0.5, 1.5);
    n.freq[j] = rng.uniform(0.25, 1.1);
    n.phase[j] = rng.uniform(0.0, 2.0 * kPi);
  }
  return n;
}

Vec2 noise_at(const Noise& n, double t) {
  Vec2 out{0.0, 0.0};
  for (std::size_t j = 0; j < n.amp.size(); ++j)
    out[j % 2] += n.amp[j] * std::sin(2.0 * kPi * n.freq[j] * t + n.phase[j]);
  return out;
}

//! Everything that makes a path, drawn before it is timed (the timing draws nothing).
struct Plan {
  std::vector<Vec2> pts;  //!< [m] traced path, relative to the start
  double cycle_s = 0.0;   //!< [m] arc length where the cycle begins (cyclic paths)
  Profile profile;
  Noise noise;
  double hold = 0.0;  //!< [s] at rest at the end (paths that stop)
};

//! The speed profile's random part, shared by the tasks; the cruise is kept below the limit.
Profile draw_profile(Rng& rng, const TaskOptions& o, double cruise, double a_down, bool stop) {
  const double v = o.variability;
  Profile p;
  p.cruise = std::min(cruise + spread(rng, v, 0.05), 0.9 * o.max_speed);
  p.a_up = 0.9 + spread(rng, v, 0.2);
  p.a_down = a_down + spread(rng, v, 0.08);
  p.a_lat = 1.8 + spread(rng, v, 0.25);
  p.onset = o.onset;
  p.stop = stop;
  return p;
}

std::vector<double> arc_lengths(const std::vector<Vec2>& pts) {
  std::vector<double> s(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) s[i] = s[i - 1] + norm(sub(pts[i], pts[i - 1]));
  return s;
}

//! Speed at each traced point: the cruise, slower where the path curves, reached from the onset
//! speed at a_up and left towards the end (rest, or the cruise of a cycle) at a_down.
std::vector<double> point_speeds(const std::vector<Vec2>& pts, const std::vector<double>& s, const Profile& pr) {
  const std::size_t n = pts.size();
  std::vector<double> v(n, pr.cruise);
  if (n < 2) return v;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2 a = sub(pts[i], pts[i - 1]), b = sub(pts[i + 1], pts[i]);
    const double turn = std::abs(std::atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]));
    const double kappa = turn / (0.5 * (s[i + 1] - s[i - 1]));
    if (kappa > 1e-9) v[i] = std::min(pr.cruise, std::sqrt(pr.a_lat / kappa));
  }
  v[0] = std::min(v[1], pr.onset * pr.cruise);
  for (std::size_t i = 1; i < n; ++i)
    v[i] = std::min(v[i], std::sqrt(v[i - 1] * v[i - 1] + 2.0 * pr.a_up * (s[i] - s[i - 1])));
  if (pr.stop) v[n - 1] = 0.0;
  for (std::size_t i = n - 1; i > 0; --i) {
    v[i - 1] = std::min(v[i - 1], std::sqrt(v[i] * v[i] + 2.0 * pr.a_down * (s[i] - s[i - 1])));
  }
  return v;
}

//! Samples the plan every dt with all speeds x `scale`: positions relative to the start, and the
//! index of the first sample on the cycle.
std::vector<Vec2> render(const Plan& plan, double dt, double scale, std::size_t* cycle_index) {
  *cycle_index = 0;
  if (plan.pts.size() < 2) {  // a reach from the object itself: at rest there
    return std::vector<Vec2>(1 + static_cast<std::size_t>(std::lround(plan.hold / dt)), Vec2{0.0, 0.0});
  }
  const std::vector<double> s = arc_lengths(plan.pts);
  std::vector<double> v = point_speeds(plan.pts, s, plan.profile);
  for (double& x : v) x *= scale;
  std::vector<double> t(v.size(), 0.0);
  double T = 0.0;  // [s] the motion's duration
  for (std::size_t i = 1; i < v.size(); ++i) {
    T += 2.0 * (s[i] - s[i - 1]) / std::max(v[i - 1] + v[i], 1e-9);
    t[i] = T;
  }
  // A path that stops is stretched a little to end exactly on a sample; a cycle is cut.
  const auto n = std::max<std::size_t>(
      1, static_cast<std::size_t>(plan.profile.stop ? std::ceil(T / dt - 1e-9) : std::floor(T / dt)));
  const double stretch = plan.profile.stop ? T / (static_cast<double>(n) * dt) : 1.0;
  std::vector<Vec2> out;
  std::size_t i = 0;
  for (std::size_t k = 0; k <= n; ++k) {
    const double tk = static_cast<double>(k) * dt, tau = std::min(tk * stretch, T);
    while (i + 2 < t.size() && t[i + 1] <= tau) ++i;
    const double h = t[i + 1] - t[i], d = tau - t[i], ds = s[i + 1] - s[i];
    const double sl = v[i] * d + 0.5 * (v[i + 1] - v[i]) / h * d * d;
    const double f = std::clamp(sl / ds, 0.0, 1.0);
    if (*cycle_index == 0 && s[i] + f * ds >= plan.cycle_s - 1e-12) *cycle_index = k;
    double w = smoothstep(tk / kNoiseFade);
    if (plan.profile.stop) w *= smoothstep((static_cast<double>(n) * dt - tk) / kNoiseFade);
    out.push_back(add(add(plan.pts[i], mul(sub(plan.pts[i + 1], plan.pts[i]), f)), mul(noise_at(plan.noise, tk), w)));
  }
  out.front() = {0.0, 0.0};
  const auto hold = static_cast<std::size_t>(std::lround(plan.hold / dt));
  out.insert(out.end(), plan.profile.stop ? hold : 0, out.back());
  return out;
}

double largest_step(const std::vector<Vec2>& q) {
  double m = 0.0;
  for (std::size_t k = 0; k + 1 < q.size(); ++k) m = std::max(m, norm(sub(q[k + 1], q[k])));
  return m;
}

//! The timed path from the start: slowed down as a whole until no step is above the speed limit
//! (decided in the start frame, so a path's shape never depends on where it starts).
RefPath finish(const Plan& plan, Region region, const Vec2& start, const TaskOptions& o) {
  double scale = 1.0;
  std::size_t cycle = 0;
  std::vector<Vec2> local = render(plan, o.dt, scale, &cycle);
  for (int it = 0; it < 40 && largest_step(local) / o.dt > o.max_speed; ++it) {
    scale *= 0.98 * o.max_speed * o.dt / largest_step(local);
    local = render(plan, o.dt, scale, &cycle);
  }
  RefPath p;
  p.region = region;
  p.dt = o.dt;
  p.cyclic = !plan.profile.stop;
  p.cycle_start = p.cyclic ? cycle : 0;
  p.pos.reserve(local.size());
  for (const Vec2& q : local) p.pos.push_back(add(start, q));
  p.pos.front() = start;
  p.vel.assign(p.pos.size(), Vec2{0.0, 0.0});
  for (std::size_t k = 0; k + 1 < p.pos.size(); ++k) p.vel[k] = mul(sub(p.pos[k + 1], p.pos[k]), 1.0 / o.dt);
  if (p.cyclic && p.vel.size() >= 2) p.vel.back() = p.vel[p.vel.size() - 2];
  return p;
}

//! 1: a Bezier from the start to the object, bulging to the right of the way (clockwise side).
Plan plan_reach(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& o) {
  const double v = o.variability;
  const double b1 = 0.15 + spread(rng, v, 0.03), b2 = 0.09 + spread(rng, v, 0.03);
  const double f1 = 0.25 + spread(rng, v, 0.04), f2 = 0.62 + spread(rng, v, 0.05);
  const Vec2 d = sub(object, start);
  const double L = norm(d);
  const Vec2 right = L > 1e-9 ? Vec2{d[1] / L, -d[0] / L} : Vec2{1.0, 0.0};
  Plan plan;
  plan.profile = draw_profile(rng, o, 0.33, 0.5, true);
  plan.hold = 0.4 + spread(rng, v, 0.1);
  plan.noise = draw_noise(rng, v);
  Tracer tr({0.0, 0.0}, 0.0);
  tr.bezier(add(mul(d, f1), mul(right, b1 * L)), add(mul(d, f2), mul(right, b2 * L)), d);
  plan.pts = tr.points();
  return plan;
}

//! 2: an S in the hand-start frame: ccw arc, short straight, cw arc (the lower bowl larger).
Plan plan_s(Rng& rng, const TaskOptions& o) {
  const double v = o.variability;
  const double r1 = 0.086 + spread(rng, v, 0.006), r2 = 0.097 + spread(rng, v, 0.006);
  const double h0 = (185.0 + spread(rng, v, 8.0)) * kDeg;
  const double th1 = (175.0 + spread(rng, v, 10.0)) * kDeg, th2 = (185.0 + spread(rng, v, 10.0)) * kDeg;
  const double mid = 0.02 + spread(rng, v, 0.008);
  Plan plan;
  plan.profile = draw_profile(rng, o, 0.27, 0.5, true);
  plan.hold = 0.4 + spread(rng, v, 0.1);
  plan.noise = draw_noise(rng, v);
  Tracer tr({0.0, 0.0}, h0);
  tr.arc(r1, th1);
  tr.line(mid);
  tr.arc(r2, -th2);
  plan.pts = tr.points();
  return plan;
}

//! From the start onto the counter-clockwise circle of `radius` around c (start frame): along
//! the tangent; from a start near c (scaled scenes), a Bezier out onto it.
Tracer onto_circle_ccw(const Vec2& c, double radius) {
  const double D = norm(c);
  if (D > 1.25 * radius) {
    const Vec2 touch = add(c, mul(dir(angle_of(mul(c, -1.0)) + std::acos(radius / D)), radius));
    Tracer tr({0.0, 0.0}, angle_of(touch));
    tr.line(norm(touch));
    return tr;
  }
  const double alpha = angle_of(unit(mul(c, -1.0), {1.0, 0.0})) + kPi / 3;
  const Vec2 touch = add(c, mul(dir(alpha), radius));
  const double k = 0.4 * norm(touch);
  Tracer tr({0.0, 0.0}, angle_of(touch));
  tr.bezier(mul(unit(touch, {1.0, 0.0}), k), sub(touch, mul(dir(alpha + kPi / 2), k)), touch);
  return tr;
}

//! 3: along the tangent from the start onto a circle around the object, counter-clockwise.
Plan plan_encircle(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& o) {
  const double v = o.variability;
  double radius = 0.13 + spread(rng, v, 0.007);
  const double sweep = (410.0 + spread(rng, v, 20.0)) * kDeg;
  Plan plan;
  plan.profile = draw_profile(rng, o, 0.34, 0.5, false);
  plan.noise = draw_noise(rng, v);
  radius = std::max(0.03, std::min(radius, room(object) - 0.03));  // scaled scenes: fits the workspace
  Tracer tr = onto_circle_ccw(sub(object, start), radius);
  plan.cycle_s = tr.length();
  tr.arc(radius, sweep);
  plan.pts = tr.points();
  return plan;
}

//! Rounded square from the tracer's point on its bottom edge (heading +x), counter-clockwise,
//! `budget` metres long.
void trace_square(Tracer& tr, const Vec2& centre, double hx, double hy, double rc, double budget) {
  const std::array<double, 2> sides{2.0 * (hy - rc), 2.0 * (hx - rc)};
  double run = centre[0] + hx - rc - tr.position()[0];
  for (int side = 0; budget > 1e-9; side ^= 1) {
    const double a = std::min(run, budget);
    tr.line(a);
    budget -= a;
    if (budget <= 1e-9) break;
    const double turn = std::min(kPi / 2, budget / rc);
    tr.arc(rc, turn);
    budget -= turn * rc;
    run = sides[static_cast<std::size_t>(side)];
  }
}

//! 4: straight down, a quarter turn onto the bottom edge of a square around scene::kCenter.
Plan plan_square(const Vec2& start, Rng& rng, const TaskOptions& o) {
  const double v = o.variability;
  const double hx = 0.172 + spread(rng, v, 0.008), hy = 0.172 + spread(rng, v, 0.008);
  const double rc = 0.032 + spread(rng, v, 0.005), cycles = 1.17 + spread(rng, v, 0.06);
  double turn_radius = 0.05 + spread(rng, v, 0.01);
  Plan plan;
  plan.profile = draw_profile(rng, o, 0.34, 0.5, false);
  plan.noise = draw_noise(rng, v);
  const Vec2 c = sub(scene::kCenter, start);  // the centre in the start frame
  const double drop = hy - c[1];              // down to the bottom edge
  const double x_hi = c[0] + hx - rc - 0.005, x_lo = c[0] - hx + rc + 0.005;
  turn_radius = std::min({turn_radius, x_hi, drop - 0.005});
  Tracer tr({0.0, 0.0}, -kPi / 2);
  if (turn_radius >= 0.015 && turn_radius >= x_lo) {
    tr.line(drop - turn_radius);
    tr.arc(turn_radius, kPi / 2);
  } else {  // a start outside the usual square: a Bezier onto the bottom edge
    const Vec2 entry{c[0] + 0.3 * hx, c[1] - hy};
    const double k = 0.4 * norm(entry);
    tr = Tracer({0.0, 0.0}, angle_of(entry));
    tr.bezier(mul(unit(entry, {1.0, 0.0}), k), sub(entry, Vec2{k, 0.0}), entry);
  }
  plan.cycle_s = tr.length();
  trace_square(tr, c, hx, hy, rc, cycles * (4.0 * (hx - rc) + 4.0 * (hy - rc) + 2.0 * kPi * rc));
  plan.pts = tr.points();
  return plan;
}

//! 5: a short straight up, a clockwise arc onto a circle centred on the start, clockwise on it.
Plan plan_loop(Rng& rng, const TaskOptions& o) {
  const double v = o.variability;
  const double radius = 0.086 + spread(rng, v, 0.005), lead = 0.028 + spread(rng, v, 0.008);
  const double h0 = (86.0 + spread(rng, v, 10.0)) * kDeg, cycles = 1.2 + spread(rng, v, 0.05);
  Plan plan;
  plan.profile = draw_profile(rng, o, 0.30, 0.5, false);
  plan.noise = draw_noise(rng, v);
  Tracer tr({0.0, 0.0}, h0);
  tr.line(lead);
  // The arc after the straight touches the circle from inside: its centre is (R - r) from the start.
  const double r = (radius * radius - lead * lead) / (2.0 * radius);
  const Vec2 right{std::sin(h0), -std::cos(h0)};
  const Vec2 centre = add(tr.position(), mul(right, r));
  double sweep = angle_of(mul(right, -1.0)) - angle_of(centre);
  while (sweep <= 0.0) sweep += 2.0 * kPi;
  while (sweep > 2.0 * kPi) sweep -= 2.0 * kPi;
  tr.arc(r, -sweep);
  plan.cycle_s = tr.length();
  tr.arc(radius, -cycles * 2.0 * kPi);
  plan.pts = tr.points();
  return plan;
}

//! 6: a Bezier down towards the object onto a circle around it, clockwise past its right side.
Plan plan_around(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& o) {
  const double v = o.variability;
  double radius = 0.12 + spread(rng, v, 0.007);
  const double a_end = (-95.0 + spread(rng, v, 7.0)) * kDeg, lag = (35.0 + spread(rng, v, 6.0)) * kDeg;
  Plan plan;
  plan.profile = draw_profile(rng, o, 0.28, 0.45, true);
  plan.hold = 0.4 + spread(rng, v, 0.1);
  plan.noise = draw_noise(rng, v);
  const Vec2 c = sub(object, start);  // the object in the start frame
  radius = std::max(0.03, std::min({radius, room(object) - 0.03, norm(c) / 1.6}));
  // Onto the circle a little after the start's bearing from the object, on its upper right.
  const double a_in = std::clamp(angle_of(mul(c, -1.0)) - lag, 35.0 * kDeg, 65.0 * kDeg);
  const Vec2 entry = add(c, mul(dir(a_in), radius)), tangent = dir(a_in - kPi / 2);
  const Vec2 down{0.0, -1.0};
  const Vec2 u0 = unit(add(unit(entry, down), unit(c, down)), down);
  const double L = norm(entry);
  Tracer tr({0.0, 0.0}, angle_of(u0));
  tr.bezier(mul(u0, 0.3 * L), sub(entry, mul(tangent, 0.55 * L)), entry);
  tr.arc(radius, a_end - a_in);
  plan.pts = tr.points();
  return plan;
}

}  // namespace

RefPath make_task_style_b(Region region, const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& options) {
  check_options(options);
  Plan plan;
  switch (region) {
    case Region::kUpperLeft: plan = plan_reach(start, object, rng, options); break;
    case Region::kUpperRight: plan = plan_s(rng, options); break;
    case Region::kLowerLeft: plan = plan_encircle(start, object, rng, options); break;
    case Region::kLowerRight: plan = plan_square(start, rng, options); break;
    case Region::kUpperMiddle: plan = plan_loop(rng, options); break;
    case Region::kLowerMiddle: plan = plan_around(start, object, rng, options); break;
    default: throw std::invalid_argument("style B: unknown region");
  }
  return finish(plan, region, start, options);
}

}  // namespace ilogmr::teacher
