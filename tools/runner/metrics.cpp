#include "metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ilogmr::metrics {
namespace {

constexpr double kPi = 3.14159265358979323846;

double dist(const Point& a, const Point& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

// Linear-interpolated quantile of sorted values, q in [0, 1].
double quantile_sorted(const std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return v[lo] * (1.0 - frac) + v[hi] * frac;
}

// Demonstration k of ref as a reproduction is compared with it: decimated, and for a cyclic task
// continued by its own last cycle when it is shorter than the reproduction (at its own rate).
Path reference_path(const TaskReference& ref, std::size_t k, const Trajectory& repro, const Criteria& criteria) {
  if (k >= ref.full_demos.size() || repro.t.size() != repro.hand.size() || repro.t.empty()) return ref.demos[k];
  const Path& full = ref.full_demos[k];
  const double duration = repro.t.back() - repro.t.front(), own = ref.demo_durations[k];
  if (!(own > 0.0) || duration <= own || full.size() < 2) return ref.demos[k];
  const double dt = own / static_cast<double>(full.size() - 1);
  const auto points = static_cast<std::size_t>(std::lround(duration / dt)) + 1;
  return decimate(continue_cycle(full, ref.cycle_starts[k], points), criteria.dtw_points);
}

}  // namespace

const char* to_string(Frame f) {
  switch (f) {
    case Frame::kStart: return "hand-start";
    case Frame::kRobot: return "hand-robot";
    case Frame::kObject: return "hand-object";
  }
  return "?";
}

Path to_frame(const Trajectory& tr, Frame f) {
  Point origin{0.0, 0.0};
  if (f == Frame::kStart) origin = tr.start;
  if (f == Frame::kObject) origin = tr.object;
  Path out;
  out.reserve(tr.hand.size());
  for (const Point& p : tr.hand) out.push_back({p[0] - origin[0], p[1] - origin[1]});
  return out;
}

double dtw_mean_distance(const Path& a, const Path& b) {
  if (a.empty() || b.empty()) throw std::invalid_argument("dtw_mean_distance: empty path");
  const std::size_t m = b.size();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Two rows (alternating by i's parity) of accumulated cost and of the optimal path's length;
  // ties go to the shorter path.
  const std::size_t w = m + 1;
  std::vector<double> cost(2 * w, kInf);
  std::vector<long> len(2 * w, 0);
  cost[0] = 0.0;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    const std::size_t prev = ((i - 1) & 1u) * w, cur = (i & 1u) * w;
    cost[cur] = kInf;
    len[cur] = 0;
    for (std::size_t j = 1; j <= m; ++j) {
      // Candidates: diagonal (i-1, j-1), vertical (i-1, j), horizontal (i, j-1).
      double best = cost[prev + j - 1];
      long l = len[prev + j - 1];
      if (cost[prev + j] < best || (cost[prev + j] == best && len[prev + j] < l)) {
        best = cost[prev + j];
        l = len[prev + j];
      }
      if (cost[cur + j - 1] < best || (cost[cur + j - 1] == best && len[cur + j - 1] < l)) {
        best = cost[cur + j - 1];
        l = len[cur + j - 1];
      }
      cost[cur + j] = best + dist(a[i - 1], b[j - 1]);
      len[cur + j] = l + 1;
    }
  }
  const std::size_t last = (a.size() & 1u) * w;
  return cost[last + m] / static_cast<double>(len[last + m]);
}

Path decimate(const Path& p, std::size_t max_points) {
  if (max_points < 2 || p.size() <= max_points) return p;
  Path out;
  out.reserve(max_points);
  const double step = static_cast<double>(p.size() - 1) / static_cast<double>(max_points - 1);
  for (std::size_t k = 0; k < max_points; ++k) {
    const auto idx = static_cast<std::size_t>(std::lround(step * static_cast<double>(k)));
    out.push_back(p[std::min(idx, p.size() - 1)]);
  }
  return out;
}

double extent(const Path& p) {
  if (p.size() < 2) return 0.0;
  Point lo = p.front(), hi = p.front();
  for (const Point& q : p) {
    lo = {std::min(lo[0], q[0]), std::min(lo[1], q[1])};
    hi = {std::max(hi[0], q[0]), std::max(hi[1], q[1])};
  }
  return dist(lo, hi);
}

double swept_angle(const Path& p, double min_radius) {
  double total = 0.0;
  bool have_prev = false;
  double prev = 0.0;
  for (const Point& q : p) {
    if (std::hypot(q[0], q[1]) < min_radius) continue;
    const double a = std::atan2(q[1], q[0]);
    if (have_prev) {
      double d = a - prev;
      while (d > kPi) d -= 2.0 * kPi;
      while (d < -kPi) d += 2.0 * kPi;
      total += d;
    }
    prev = a;
    have_prev = true;
  }
  return total;
}

double median_radius(const Path& p) {
  std::vector<double> r;
  r.reserve(p.size());
  for (const Point& q : p) r.push_back(std::hypot(q[0], q[1]));
  std::sort(r.begin(), r.end());
  return quantile_sorted(r, 0.5);
}

Frame relevant_frame(int task) {
  switch (task) {
    case 1: return Frame::kObject;
    case 2: return Frame::kStart;
    case 3: return Frame::kObject;
    case 4: return Frame::kRobot;
    case 5: return Frame::kStart;
    case 6: return Frame::kObject;
    default: throw std::invalid_argument("relevant_frame: task must be 1..6, got " + std::to_string(task));
  }
}

bool is_cyclic(int task) { return task == 3 || task == 4 || task == 5; }

std::size_t last_cycle_start(const Path& p) {
  if (p.size() < 3) return p.size();
  Point c{0.0, 0.0};
  for (const Point& q : p) c = {c[0] + q[0], c[1] + q[1]};
  c = {c[0] / static_cast<double>(p.size()), c[1] / static_cast<double>(p.size())};
  double swept = 0.0;
  for (std::size_t j = p.size() - 1; j > 0; --j) {
    double d = std::atan2(p[j][1] - c[1], p[j][0] - c[0]) - std::atan2(p[j - 1][1] - c[1], p[j - 1][0] - c[0]);
    while (d > kPi) d -= 2.0 * kPi;
    while (d < -kPi) d += 2.0 * kPi;
    swept += d;
    if (std::fabs(swept) >= 2.0 * kPi) return j - 1;
  }
  return p.size();
}

Path continue_cycle(const Path& p, std::size_t cycle_start, std::size_t points) {
  Path out = p;
  if (p.empty() || cycle_start + 1 >= p.size()) return out;
  out.reserve(std::max(points, p.size()));
  while (out.size() < points) {
    for (std::size_t j = cycle_start + 1; j < p.size() && out.size() < points; ++j) {
      const Point& last = out.back();
      out.push_back({last[0] + p[j][0] - p[j - 1][0], last[1] + p[j][1] - p[j - 1][1]});
    }
  }
  return out;
}

const char* task_name(int task) {
  switch (task) {
    case 1: return "reach the object";
    case 2: return "draw an S from the start";
    case 3: return "encircle the object";
    case 4: return "rounded square around the robot";
    case 5: return "loop around the start";
    case 6: return "half circle around the object";
    default: return "?";
  }
}

TaskReference make_reference(int task, const std::vector<Trajectory>& demos, const Criteria& criteria) {
  if (demos.empty())
    throw std::invalid_argument("make_reference: task " + std::to_string(task) + " has no demonstrations");
  TaskReference ref;
  ref.task = task;
  ref.frame = relevant_frame(task);
  const double n = static_cast<double>(demos.size());
  for (const Trajectory& d : demos) {
    if (d.hand.empty()) throw std::invalid_argument("make_reference: empty demonstration");
    const Path in_frame = to_frame(d, ref.frame);
    ref.size += extent(in_frame) / n;
    ref.demos.push_back(decimate(in_frame, criteria.dtw_points));
    if (is_cyclic(task)) {
      ref.cycle_starts.push_back(last_cycle_start(in_frame));
      ref.demo_durations.push_back(d.t.size() == d.hand.size() ? d.t.back() - d.t.front() : 0.0);
      ref.full_demos.push_back(in_frame);
    }
    const Path rel_obj = to_frame(d, Frame::kObject);
    ref.reach_size += std::hypot(rel_obj.front()[0], rel_obj.front()[1]) / n;
    ref.demo_final_distance += std::hypot(rel_obj.back()[0], rel_obj.back()[1]) / n;
    ref.demo_final_offset[0] += rel_obj.back()[0] / n;
    ref.demo_final_offset[1] += rel_obj.back()[1] / n;
    ref.demo_radius += median_radius(rel_obj) / n;
    ref.demo_swept += std::fabs(swept_angle(rel_obj)) / n;
  }
  if (!(ref.size > 0.0))
    throw std::invalid_argument("make_reference: task " + std::to_string(task) + " demonstrations have zero size");
  return ref;
}

int count_reversals(const std::vector<double>& t, const Path& hand, double min_speed) {
  if (t.size() != hand.size() || hand.size() < 3) return 0;
  int count = 0;
  for (std::size_t i = 2; i < hand.size(); ++i) {
    const double ax = hand[i - 1][0] - hand[i - 2][0], ay = hand[i - 1][1] - hand[i - 2][1];
    const double bx = hand[i][0] - hand[i - 1][0], by = hand[i][1] - hand[i - 1][1];
    const double na = std::hypot(ax, ay), nb = std::hypot(bx, by);
    const bool fast = na >= min_speed * (t[i - 1] - t[i - 2]) && nb >= min_speed * (t[i] - t[i - 1]);
    if (fast && na > 0.0 && nb > 0.0 && ax * bx + ay * by < -0.5 * na * nb) ++count;
  }
  return count;
}

Evaluation evaluate(const TaskReference& ref, const Trajectory& repro, const Criteria& criteria) {
  if (repro.hand.empty()) throw std::invalid_argument("evaluate: empty reproduction");
  Evaluation ev;
  const Path in_frame = decimate(to_frame(repro, ref.frame), criteria.dtw_points);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < ref.demos.size(); ++k) {
    const double d = dtw_mean_distance(in_frame, reference_path(ref, k, repro, criteria));
    if (d < best) {
      best = d;
      ev.nearest_demo = static_cast<int>(k);
    }
  }
  ev.error = best / ref.size;
  ev.reversals = count_reversals(repro.t, repro.hand, criteria.reversal_min_speed);
  const Path rel_obj = to_frame(repro, Frame::kObject);
  ev.final_distance = std::hypot(rel_obj.back()[0], rel_obj.back()[1]);
  ev.final_offset_error =
      std::hypot(rel_obj.back()[0] - ref.demo_final_offset[0], rel_obj.back()[1] - ref.demo_final_offset[1]);
  ev.swept_deg = std::fabs(swept_angle(rel_obj)) * 180.0 / kPi;
  ev.radius_ratio = ref.demo_radius > 0.0 ? median_radius(rel_obj) / ref.demo_radius : 0.0;
  switch (ref.task) {
    case 1: ev.success = ev.final_distance <= criteria.reach_tolerance * ref.reach_size; break;
    case 6: ev.success = ev.final_offset_error <= criteria.reach_tolerance * ref.reach_size; break;
    case 3:
      ev.success = ev.swept_deg * kPi / 180.0 >= criteria.encircle_min_angle &&
                   std::fabs(ev.radius_ratio - 1.0) <= criteria.encircle_radius_tolerance;
      break;
    default: ev.success = ev.error <= criteria.shape_tolerance; break;
  }
  return ev;
}

double pair_distance(const Trajectory& a, const Trajectory& b, Frame f, double size, std::size_t dtw_points) {
  if (!(size > 0.0)) throw std::invalid_argument("pair_distance: size must be > 0");
  return dtw_mean_distance(decimate(to_frame(a, f), dtw_points), decimate(to_frame(b, f), dtw_points)) / size;
}

double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return quantile_sorted(values, q);
}

Summary summarize(std::vector<double> values) {
  Summary s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  s.median = quantile_sorted(values, 0.5);
  s.p90 = quantile_sorted(values, 0.9);
  s.min = values.front();
  s.max = values.back();
  return s;
}

}  // namespace ilogmr::metrics
