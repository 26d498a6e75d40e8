#include "teacher/tasks.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

namespace ilogmr::teacher {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr int kGeometrySamples = 4000;

Vec2 add(const Vec2& a, const Vec2& b) { return {a[0] + b[0], a[1] + b[1]}; }
Vec2 sub(const Vec2& a, const Vec2& b) { return {a[0] - b[0], a[1] - b[1]}; }
Vec2 mul(const Vec2& a, double k) { return {a[0] * k, a[1] * k}; }
double norm(const Vec2& a) { return std::hypot(a[0], a[1]); }
Vec2 polar(double r, double th) { return {r * std::cos(th), r * std::sin(th)}; }
Vec2 rotate(const Vec2& a, double th) {
  const double c = std::cos(th), s = std::sin(th);
  return {c * a[0] - s * a[1], s * a[0] + c * a[1]};
}
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}
//! 6x^5 - 15x^4 + 10x^3: zero first and second derivatives at both ends (curvature-continuous
//! blends). Also the minimum-jerk position profile on [0, 1] (bell-shaped speed).
double min_jerk(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

//! nominal + variability * uniform(-half, half); always draws one number.
double vary(Rng& rng, const TaskOptions& o, double nominal, double half) {
  return nominal + o.variability * rng.uniform(-half, half);
}

//! Small smooth 2-D perturbation along the path parameter u in [0, 1].
struct SmoothNoise {
  struct Term {
    double amp[2], freq[2], phase[2];
  };
  Term terms[3]{};
  bool taper_end = true;

  SmoothNoise(Rng& rng, const TaskOptions& o, double length_m, bool taper_at_end) : taper_end(taper_at_end) {
    for (Term& t : terms) {
      for (int a = 0; a < 2; ++a) {
        t.amp[a] = o.variability * 0.0015 * rng.normal();             // [m]
        t.freq[a] = std::max(1.0, length_m * rng.uniform(1.5, 5.0));  // cycles per path
        t.phase[a] = rng.uniform(0.0, 2.0 * kPi);
      }
    }
  }
  Vec2 operator()(double u) const {
    double w = smoothstep(u / 0.08);
    if (taper_end) w *= smoothstep((1.0 - u) / 0.08);
    Vec2 n{0.0, 0.0};
    for (const Term& t : terms)
      for (int a = 0; a < 2; ++a) n[a] += t.amp[a] * std::sin(2.0 * kPi * t.freq[a] * u + t.phase[a]);
    return mul(n, w);
  }
};

//! A dense polyline with cumulative arc length, for arc-length interpolation.
struct Geometry {
  std::vector<Vec2> pts;
  std::vector<double> s;

  double length() const { return s.back(); }
  Vec2 at(double arc) const {
    if (arc <= 0.0) return pts.front();
    if (arc >= s.back()) return pts.back();
    const auto it = std::upper_bound(s.begin(), s.end(), arc);
    const std::size_t i = static_cast<std::size_t>(it - s.begin());
    const double seg = s[i] - s[i - 1];
    const double w = seg > 0.0 ? (arc - s[i - 1]) / seg : 0.0;
    return add(pts[i - 1], mul(sub(pts[i], pts[i - 1]), w));
  }
};

double curve_length(const std::function<Vec2(double)>& curve) {
  double len = 0.0;
  Vec2 prev = curve(0.0);
  for (int i = 1; i <= kGeometrySamples; ++i) {
    const Vec2 p = curve(static_cast<double>(i) / kGeometrySamples);
    len += norm(sub(p, prev));
    prev = p;
  }
  return len;
}

Geometry build_geometry(const std::function<Vec2(double)>& curve, const SmoothNoise& noise) {
  Geometry g;
  g.pts.reserve(kGeometrySamples + 1);
  g.s.reserve(kGeometrySamples + 1);
  for (int i = 0; i <= kGeometrySamples; ++i) {
    const double u = static_cast<double>(i) / kGeometrySamples;
    g.pts.push_back(add(curve(u), noise(u)));
    g.s.push_back(i == 0 ? 0.0 : g.s.back() + norm(sub(g.pts[i], g.pts[i - 1])));
  }
  return g;
}

void finish_velocities(RefPath& p) {
  const std::size_t n = p.pos.size();
  p.vel.assign(n, Vec2{0.0, 0.0});
  for (std::size_t k = 0; k + 1 < n; ++k) p.vel[k] = mul(sub(p.pos[k + 1], p.pos[k]), 1.0 / p.dt);
  if (p.cyclic && n >= 2) p.vel[n - 1] = p.vel[n - 2];
}

//! Point-to-point timing: a (skewed) minimum-jerk profile over T, then a hold at rest. T grows
//! until the path respects the speed limit.
RefPath time_min_jerk(Region region, const Geometry& g, double duration, double skew, double hold,
                      const TaskOptions& o) {
  RefPath p;
  p.region = region;
  p.dt = o.dt;
  double T = std::max(duration, 1.875 * g.length() / (0.98 * o.max_speed));
  const double a = o.onset;
  for (int attempt = 0; attempt < 20; ++attempt) {
    p.pos.clear();
    const int n = static_cast<int>(std::ceil(T / o.dt));
    for (int k = 0; k <= n; ++k) {
      const double x = std::min(1.0, k * o.dt / T);
      // (1 - a) minimum jerk + a (1 - (1 - x)^2): starts at speed 2 a L / T, ends at rest.
      const double u = (1.0 - a) * min_jerk(std::pow(x, skew)) + a * (1.0 - (1.0 - x) * (1.0 - x));
      p.pos.push_back(g.at(g.length() * u));
    }
    const int nh = static_cast<int>(std::lround(hold / o.dt));
    for (int k = 0; k < nh; ++k) p.pos.push_back(p.pos.back());
    finish_velocities(p);
    const double v = p.max_speed();
    if (v <= o.max_speed) return p;
    T *= 1.02 * v / o.max_speed;
  }
  return p;
}

//! Cyclic timing: speed ramps up from rest, then cruises with a slow modulation until the end of
//! the geometry (no final stop).
RefPath time_cruise(Region region, const Geometry& g, double cycle_arc, double cruise, double ramp_s, double mod,
                    double mod_period, double mod_phase, const TaskOptions& o) {
  RefPath p;
  p.region = region;
  p.dt = o.dt;
  p.cyclic = true;
  cruise = std::min(cruise, 0.97 * o.max_speed / (1.0 + std::abs(mod)));
  double s = 0.0;
  p.pos.push_back(g.at(0.0));
  // Whole steps only: the path ends at the last sample before the geometry runs out, still at
  // cruise speed (a clipped final step would look like a sudden stop).
  for (int k = 0; k < 10'000'000; ++k) {
    const double t = (k + 0.5) * o.dt;
    const double v = cruise * (o.onset + (1.0 - o.onset) * smoothstep(t / ramp_s)) *
                     (1.0 + mod * std::sin(2.0 * kPi * t / mod_period + mod_phase));
    const double next = s + std::max(v, 0.0) * o.dt;
    if (next > g.length()) break;
    if (s < cycle_arc && next >= cycle_arc) p.cycle_start = p.pos.size();
    s = next;
    p.pos.push_back(g.at(s));
  }
  finish_velocities(p);
  return p;
}

}  // namespace

void check_options(const TaskOptions& o) {
  if (!(o.dt > 0.0 && o.dt <= 0.1)) throw std::invalid_argument("TaskOptions::dt must be in (0, 0.1] s");
  if (!(o.max_speed > 0.0 && o.max_speed <= scene::kMaxHandSpeed)) {
    throw std::invalid_argument("TaskOptions::max_speed must be in (0, scene::kMaxHandSpeed]");
  }
  if (!(o.onset >= 0.0 && o.onset < 1.0)) throw std::invalid_argument("TaskOptions::onset must be in [0, 1)");
  if (!(o.variability >= 0.0 && o.variability <= 2.0)) {
    throw std::invalid_argument("TaskOptions::variability must be in [0, 2]");
  }
}

std::uint64_t Rng::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double Rng::uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
double Rng::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}
int Rng::below(int n) { return n <= 1 ? 0 : static_cast<int>(next() % static_cast<std::uint64_t>(n)); }

Vec2 RefPath::position_at(double t) const {
  if (pos.empty()) return {0.0, 0.0};
  if (!(t > 0.0)) return pos.front();
  const double x = t / dt;
  const auto k = static_cast<std::size_t>(x);
  if (k + 1 >= pos.size()) return pos.back();
  const double w = x - static_cast<double>(k);
  return add(pos[k], mul(sub(pos[k + 1], pos[k]), w));
}

Vec2 RefPath::velocity_at(double t) const {
  if (vel.empty()) return {0.0, 0.0};
  const double x = t > 0.0 ? t / dt : 0.0;
  const auto k = static_cast<std::size_t>(x);
  if (k + 1 >= pos.size()) return cyclic ? vel.back() : Vec2{0.0, 0.0};
  return vel[k];
}

double RefPath::max_speed() const {
  double v = 0.0;
  for (const Vec2& u : vel) v = std::max(v, norm(u));
  return v;
}

const char* task_name(Region region) {
  switch (region) {
    case Region::kUpperLeft: return "reach";
    case Region::kUpperRight: return "S";
    case Region::kLowerLeft: return "encircle";
    case Region::kLowerRight: return "square";
    case Region::kUpperMiddle: return "loop";
    case Region::kLowerMiddle: return "around";
  }
  return "?";
}

Region region_from_int(int task) {
  if (task < 1 || task > scene::kNumRegions)
    throw std::invalid_argument("task must be 1.." + std::to_string(scene::kNumRegions) + ", got " +
                                std::to_string(task));
  return static_cast<Region>(task);
}

const char* style_name(Style style) { return style == Style::kB ? "B" : "A"; }

Style style_from_string(const std::string& name) {
  if (name == "A" || name == "a") return Style::kA;
  if (name == "B" || name == "b") return Style::kB;
  throw std::invalid_argument("style must be A or B, got '" + name + "'");
}

namespace {
double checked_scale(double scale) {
  if (!(scale > 0.0 && scale <= scene::kMaxSceneScale))
    throw std::invalid_argument("scene scale must be in (0, " + std::to_string(scene::kMaxSceneScale) + "], got " +
                                std::to_string(scale));
  return scale;
}
}  // namespace

Vec2 random_start(Rng& rng, double scale) {
  const double h = scene::kStartHalf * checked_scale(scale);
  return {scene::kCenter[0] + rng.uniform(-h, h), scene::kCenter[1] + rng.uniform(-h, h)};
}

Vec2 random_object(Region region, Rng& rng, double scale) {
  const Vec2 c = scene::region_center(region);
  const double h = scene::kRegionHalf * checked_scale(scale);
  return {c[0] + rng.uniform(-h, h), c[1] + rng.uniform(-h, h)};
}

Vec2 random_outside_start(Rng& rng, double scale) {
  const double inner = scene::kStartHalf * checked_scale(scale), outer = scene::kOutsideHalf * scale;
  for (;;) {
    const Vec2 d{rng.uniform(-outer, outer), rng.uniform(-outer, outer)};
    if (std::max(std::abs(d[0]), std::abs(d[1])) > inner) return add(scene::kCenter, d);
  }
}

RefPath make_reach(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& o) {
  check_options(o);
  const Vec2 d = sub(object, start);
  const double dist = norm(d);
  const Vec2 n = dist > 1e-9 ? Vec2{-d[1] / dist, d[0] / dist} : Vec2{0.0, 0.0};
  const double bow = dist * vary(rng, o, 0.06, 0.04);  // [m] sideways bulge, always to the same side
  const double bow_skew = std::exp(vary(rng, o, 0.0, 0.25));
  const double v_avg = vary(rng, o, 0.20, 0.05);  // [m/s]
  const double skew = std::exp(vary(rng, o, 0.0, 0.12));
  const double hold = vary(rng, o, 0.4, 0.1);  // [s]
  auto curve = [&](double u) {
    return add(add(start, mul(d, u)), mul(n, bow * std::sin(kPi * std::pow(u, bow_skew))));
  };
  const SmoothNoise noise(rng, o, curve_length(curve), /*taper_at_end=*/true);
  const Geometry g = build_geometry(curve, noise);
  return time_min_jerk(Region::kUpperLeft, g, g.length() / v_avg, skew, hold, o);
}

RefPath make_s_shape(const Vec2& start, Rng& rng, const TaskOptions& o) {
  check_options(o);
  const double r1 = vary(rng, o, 0.072, 0.008);       // [m] upper arc radius
  const double r2 = r1 * vary(rng, o, 1.0, 0.1);      // [m] lower arc radius
  const double a0 = vary(rng, o, 30.0, 10.0) * kDeg;  // start angle on the upper arc
  const double sweep2 = vary(rng, o, 235.0, 15.0) * kDeg;
  const double tilt = vary(rng, o, 0.0, 6.0) * kDeg;
  const double v_avg = vary(rng, o, 0.20, 0.04);
  const double skew = std::exp(vary(rng, o, 0.0, 0.12));
  const double hold = vary(rng, o, 0.4, 0.1);
  // Upper arc: counter-clockwise from angle a0 to 270 deg around c1; lower arc: clockwise from
  // 90 deg around c2 = c1 - (0, r1 + r2). Tangents match at the junction.
  const Vec2 c1 = mul(polar(1.0, a0), -r1);
  const Vec2 c2{c1[0], c1[1] - r1 - r2};
  const double sweep1 = 1.5 * kPi - a0;
  const double len1 = r1 * sweep1, len2 = r2 * sweep2;
  const double split = len1 / (len1 + len2);
  auto curve = [&](double u) {
    Vec2 q;
    if (u <= split) {
      q = add(c1, polar(r1, a0 + sweep1 * (u / split)));
    } else {
      q = add(c2, polar(r2, 0.5 * kPi - sweep2 * ((u - split) / (1.0 - split))));
    }
    return add(start, rotate(q, tilt));
  };
  const SmoothNoise noise(rng, o, curve_length(curve), /*taper_at_end=*/true);
  const Geometry g = build_geometry(curve, noise);
  return time_min_jerk(Region::kUpperRight, g, g.length() / v_avg, skew, hold, o);
}

RefPath make_encircle(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& o) {
  check_options(o);
  const double R = vary(rng, o, 0.10, 0.01);                  // [m] circle radius
  const double ecc = o.variability * rng.uniform(0.0, 0.04);  // [-] slight ellipticity
  const double ecc_phase = rng.uniform(0.0, kPi);
  const double approach = vary(rng, o, 65.0, 15.0) * kDeg;  // angle swept while spiralling in
  const double sweep = vary(rng, o, 405.0, 25.0) * kDeg;    // angle swept on the circle
  const double cruise = vary(rng, o, 0.26, 0.04);
  const double ramp = vary(rng, o, 0.5, 0.15);
  const double mod = 0.08 * o.variability, mod_period = rng.uniform(1.2, 2.5), mod_phase = rng.uniform(0.0, 2.0 * kPi);
  const Vec2 rel = sub(start, object);
  const double r0 = norm(rel);
  const double th0 = r0 > 1e-6 ? std::atan2(rel[1], rel[0]) : 0.0;
  const double total = approach + sweep;
  const double split = approach / total;  // parameter share of the approach
  auto radius = [&](double th) { return R * (1.0 + ecc * std::cos(2.0 * (th - ecc_phase))); };
  auto curve = [&](double u) {
    if (u <= split) {
      const double v = u / split;
      const double th = th0 + approach * v * v;
      const double r = radius(th) + (r0 - radius(th)) * (1.0 - min_jerk(v));
      return add(object, polar(r, th));
    }
    const double th = th0 + approach + sweep * (u - split) / (1.0 - split);
    return add(object, polar(radius(th), th));
  };
  const SmoothNoise noise(rng, o, curve_length(curve), /*taper_at_end=*/false);
  const Geometry g = build_geometry(curve, noise);
  const double cycle_arc = g.s[static_cast<std::size_t>(std::lround(split * kGeometrySamples))];
  return time_cruise(Region::kLowerLeft, g, cycle_arc, cruise, ramp, mod, mod_period, mod_phase, o);
}

RefPath make_square(const Vec2& start, Rng& rng, const TaskOptions& o) {
  check_options(o);
  const double half = vary(rng, o, 0.175, 0.015);  // [m] half side
  const double expo = vary(rng, o, 4.25, 0.75);    // superellipse exponent: rounded regions
  const double rot = vary(rng, o, 0.0, 3.0) * kDeg;
  const Vec2 centre{scene::kCenter[0] + o.variability * 0.003 * rng.normal(),
                    scene::kCenter[1] + o.variability * 0.003 * rng.normal()};
  const double approach = vary(rng, o, 55.0, 15.0) * kDeg;
  const double cycles = vary(rng, o, 1.3, 0.15);
  const double cruise = vary(rng, o, 0.34, 0.04);
  const double ramp = vary(rng, o, 0.5, 0.15);
  const double mod = 0.08 * o.variability, mod_period = rng.uniform(1.5, 3.0), mod_phase = rng.uniform(0.0, 2.0 * kPi);
  const double random_th = rng.uniform(-kPi, kPi);
  const Vec2 rel = sub(start, centre);
  const double r0 = norm(rel);
  const double th0 = r0 > 0.02 ? std::atan2(rel[1], rel[0]) : random_th;
  auto radius = [&](double th) {  // polar radius of the (rotated) superellipse
    const double a = th - rot;
    return half / std::pow(std::pow(std::abs(std::cos(a)), expo) + std::pow(std::abs(std::sin(a)), expo), 1.0 / expo);
  };
  const double sweep = 2.0 * kPi * cycles;
  const double split = approach / (approach + sweep);
  auto curve = [&](double u) {
    if (u <= split) {
      const double v = u / split;
      const double th = th0 + approach * v * v;
      const double r = r0 + (radius(th) - r0) * min_jerk(v);
      return add(centre, polar(r, th));
    }
    const double th = th0 + approach + sweep * (u - split) / (1.0 - split);
    return add(centre, polar(radius(th), th));
  };
  const SmoothNoise noise(rng, o, curve_length(curve), /*taper_at_end=*/false);
  const Geometry g = build_geometry(curve, noise);
  const double cycle_arc = g.s[static_cast<std::size_t>(std::lround(split * kGeometrySamples))];
  return time_cruise(Region::kLowerRight, g, cycle_arc, cruise, ramp, mod, mod_period, mod_phase, o);
}

RefPath make_start_loop(const Vec2& start, Rng& rng, const TaskOptions& o) {
  check_options(o);
  const double R = vary(rng, o, 0.07, 0.008);               // [m] circle radius, centred on the start
  const double th0 = vary(rng, o, 100.0, 12.0) * kDeg;      // first heading: upward, like a reach
  const double approach = vary(rng, o, 80.0, 15.0) * kDeg;  // clockwise angle swept while spiralling out
  const double cycles = vary(rng, o, 1.2, 0.1);
  const double cruise = vary(rng, o, 0.24, 0.03);
  const double ramp = vary(rng, o, 0.4, 0.1);
  const double mod = 0.08 * o.variability, mod_period = rng.uniform(1.2, 2.5), mod_phase = rng.uniform(0.0, 2.0 * kPi);
  const double sweep = 2.0 * kPi * cycles;
  const double split = approach / (approach + sweep);
  auto curve = [&](double u) {
    if (u <= split) {  // r grows from 0 while the angle turns clockwise: leaves the start heading th0
      const double v = u / split;
      return add(start, polar(R * std::sin(0.5 * kPi * v), th0 - approach * v * v));
    }
    return add(start, polar(R, th0 - approach - sweep * (u - split) / (1.0 - split)));
  };
  const SmoothNoise noise(rng, o, curve_length(curve), /*taper_at_end=*/false);
  const Geometry g = build_geometry(curve, noise);
  const double cycle_arc = g.s[static_cast<std::size_t>(std::lround(split * kGeometrySamples))];
  return time_cruise(Region::kUpperMiddle, g, cycle_arc, cruise, ramp, mod, mod_period, mod_phase, o);
}

RefPath make_go_around(const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& o) {
  check_options(o);
  const double R = vary(rng, o, 0.10, 0.01);                // [m] half-circle radius around the object
  const double end_deg = vary(rng, o, -90.0, 10.0) * kDeg;  // where it stops: below the object
  const double v_avg = vary(rng, o, 0.20, 0.04);
  const double skew = std::exp(vary(rng, o, 0.0, 0.12));
  const double hold = vary(rng, o, 0.4, 0.1);
  // Approach: the straight line from the start that touches the circle on its clockwise side (it
  // arrives along the clockwise tangent), then the arc, clockwise, down to end_deg.
  const Vec2 rel = sub(start, object);
  const double d = std::max(norm(rel), 1.05 * R);
  const double phi = std::atan2(rel[1], rel[0]);
  const double th_touch = phi - std::acos(R / d);
  const double th_end = std::min(end_deg, th_touch - 30.0 * kDeg);
  const Vec2 touch = add(object, polar(R, th_touch));
  const double approach_len = norm(sub(touch, start));
  const double arc_len = R * (th_touch - th_end);
  const double split = approach_len / (approach_len + arc_len);
  auto curve = [&](double u) {
    if (u <= split) return add(start, mul(sub(touch, start), u / split));
    return add(object, polar(R, th_touch - (th_touch - th_end) * (u - split) / (1.0 - split)));
  };
  const SmoothNoise noise(rng, o, curve_length(curve), /*taper_at_end=*/true);
  const Geometry g = build_geometry(curve, noise);
  return time_min_jerk(Region::kLowerMiddle, g, g.length() / v_avg, skew, hold, o);
}

RefPath make_task(Region region, const Vec2& start, const Vec2& object, Rng& rng, const TaskOptions& o) {
  if (o.style == Style::kB) return make_task_style_b(region, start, object, rng, o);
  switch (region) {
    case Region::kUpperLeft: return make_reach(start, object, rng, o);
    case Region::kUpperRight: return make_s_shape(start, rng, o);
    case Region::kLowerLeft: return make_encircle(start, object, rng, o);
    case Region::kLowerRight: return make_square(start, rng, o);
    case Region::kUpperMiddle: return make_start_loop(start, rng, o);
    case Region::kLowerMiddle: return make_go_around(start, object, rng, o);
  }
  throw std::invalid_argument("unknown region");
}

RefPath track_path(const std::vector<double>& t, const std::vector<Vec2>& pos, double dt) {
  if (!(dt > 0.0 && dt <= 0.1)) throw std::invalid_argument("track_path: dt must be in (0, 0.1] s");
  if (t.size() != pos.size() || t.size() < 2) {
    throw std::invalid_argument("track_path: need at least 2 times and as many positions");
  }
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(pos[k][0]) || !std::isfinite(pos[k][1])) {
      throw std::invalid_argument("track_path: non-finite value at row " + std::to_string(k));
    }
    if (k > 0 && !(t[k] > t[k - 1])) throw std::invalid_argument("track_path: times must increase");
  }
  RefPath p;
  p.dt = dt;
  p.region = scene::Region::kUpperLeft;
  const double span = t.back() - t.front();
  const auto n = static_cast<std::size_t>(std::ceil(span / dt - 1e-9));
  std::size_t j = 0;
  for (std::size_t k = 0; k <= n; ++k) {
    const double tk = std::min(t.front() + static_cast<double>(k) * dt, t.back());
    while (j + 2 < t.size() && t[j + 1] < tk) ++j;
    const double w = std::clamp((tk - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0);
    p.pos.push_back(add(pos[j], mul(sub(pos[j + 1], pos[j]), w)));
  }
  finish_velocities(p);
  return p;
}

bool inside_workspace(const RefPath& path, double margin) {
  for (const Vec2& q : path.pos) {
    if (q[0] < scene::kWorkspaceMin[0] + margin || q[0] > scene::kWorkspaceMax[0] - margin ||
        q[1] < scene::kWorkspaceMin[1] + margin || q[1] > scene::kWorkspaceMax[1] - margin) {
      return false;
    }
  }
  return true;
}

}  // namespace ilogmr::teacher
