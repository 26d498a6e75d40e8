#include "store/points_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <string_view>

#include "store/csv_text.hpp"
#include "store/plausibility.hpp"

namespace ilogmr::store {
namespace {

constexpr const char* kAxis[3] = {"x", "y", "z"};

using csv::excerpt;
using csv::lower;
using csv::split;
using csv::trim;

[[noreturn]] void fail(const std::string& name, std::size_t line, const std::string& what) {
  throw CsvError(name + ":" + std::to_string(line) + ": " + what);
}

// Column indices of the header for the space: -1 where an optional column is absent.
struct Columns {
  int demo = -1, t = -1;
  std::vector<int> point;  // num_points x dim
  std::vector<int> vel;    // dim
};

Columns header_columns(const std::vector<std::string_view>& fields, const task::TaskSpace& space,
                       const std::string& name, std::size_t line) {
  std::map<std::string, int> at;
  for (std::size_t i = 0; i < fields.size(); ++i) at.emplace(lower(fields[i]), static_cast<int>(i));
  const auto find = [&](const std::string& key) { return at.count(key) > 0 ? at[key] : -1; };
  Columns c;
  c.demo = find("demo");
  c.t = find("t");
  if (c.demo < 0) fail(name, line, "missing column 'demo'");
  if (c.t < 0) fail(name, line, "missing column 't'");
  for (const std::string& p : space.points) {
    for (int k = 0; k < space.dim; ++k) {
      const std::string key = p + "_" + kAxis[k];
      const int i = find(key);
      if (i < 0 && p != "start" && p != "base") fail(name, line, "missing column '" + key + "'");
      c.point.push_back(i);
    }
  }
  for (int k = 0; k < space.dim; ++k) c.vel.push_back(find(std::string("vel_") + kAxis[k]));
  const bool some_vel = c.vel[0] >= 0 || c.vel[1] >= 0 || (space.dim == 3 && c.vel[2] >= 0);
  for (int k = 0; k < space.dim; ++k)
    if (some_vel && c.vel[static_cast<std::size_t>(k)] < 0)
      fail(name, line, std::string("column 'vel_") + kAxis[k] + "' missing (give every vel_ column or none)");
  return c;
}

double number(std::string_view s, const std::string& column, const std::string& name, std::size_t line) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v))
    fail(name, line, "column '" + column + "': '" + excerpt(s) + "' is not a finite number");
  return v;
}

// One data row into demo (a new demonstration when the label changes).
void add_row(const std::vector<std::string_view>& f, const Columns& c, const task::TaskSpace& space,
             const std::string& name, std::size_t line, std::vector<PointsCsvDemo>& demos) {
  const Plausibility bounds;
  const auto needed = static_cast<std::size_t>(std::max(c.demo, c.t));
  if (f.size() <= needed) fail(name, line, "too few fields (" + std::to_string(f.size()) + ")");
  const std::string label(f[static_cast<std::size_t>(c.demo)]);
  if (demos.empty() || demos.back().label != label) {
    for (const auto& d : demos)
      if (d.label == label) fail(name, line, "rows of demonstration '" + excerpt(label) + "' are not contiguous");
    demos.push_back(PointsCsvDemo{label, {}, {}, {}, {}});
  }
  PointsCsvDemo& d = demos.back();
  const double t = number(f[static_cast<std::size_t>(c.t)], "t", name, line);
  if (!d.t.empty() && !(t > d.t.back())) fail(name, line, "t must increase within a demonstration");
  const std::size_t dim = static_cast<std::size_t>(space.dim);
  const std::size_t ctl = static_cast<std::size_t>(space.controlled) * dim;
  const std::size_t row0 = d.position.size();
  for (std::size_t p = 0; p < space.points.size(); ++p) {
    for (std::size_t k = 0; k < dim; ++k) {
      const int col = c.point[p * dim + k];
      double v = 0.0;  // base: the origin
      if (col >= 0) {
        const std::string key = space.points[p] + "_" + kAxis[k];
        if (static_cast<std::size_t>(col) >= f.size()) fail(name, line, "column '" + key + "' missing in this row");
        v = number(f[static_cast<std::size_t>(col)], key, name, line);
        if (!bounds.position(v)) fail(name, line, "column '" + key + "': beyond +-1000 m");
      } else if (space.points[p] == "start") {
        v = d.t.empty() ? std::nan("") : d.position[ctl + k];  // the first row's controlled point
      }
      d.position.push_back(v);
    }
  }
  if (d.t.empty()) {  // no start column: the first row's start is its own controlled point
    for (std::size_t p = 0; p < space.points.size(); ++p)
      if (space.points[p] == "start" && c.point[p * dim] < 0)
        for (std::size_t k = 0; k < dim; ++k) d.position[row0 + p * dim + k] = d.position[row0 + ctl + k];
  }
  if (c.vel[0] >= 0) {
    for (std::size_t k = 0; k < dim; ++k) {
      const int col = c.vel[k];
      if (static_cast<std::size_t>(col) >= f.size())
        fail(name, line, std::string("column 'vel_") + kAxis[k] + "' missing");
      d.velocity.push_back(number(f[static_cast<std::size_t>(col)], std::string("vel_") + kAxis[k], name, line));
    }
  }
  d.t.push_back(t);
  d.line.push_back(line);
}

}  // namespace

std::vector<PointsCsvDemo> parse_points_csv(const std::string& text, const task::TaskSpace& space,
                                            const std::string& name) {
  std::string_view all(text);
  if (all.size() >= 3 && all.substr(0, 3) == "\xEF\xBB\xBF") all.remove_prefix(3);
  std::vector<PointsCsvDemo> demos;
  Columns cols;
  bool have_header = false;
  std::size_t line = 0;
  for (std::size_t at = 0; at < all.size();) {
    const std::size_t nl = all.find('\n', at);
    const std::string_view raw = all.substr(at, nl == std::string_view::npos ? std::string_view::npos : nl - at);
    at = nl == std::string_view::npos ? all.size() : nl + 1;
    ++line;
    const std::string_view l = trim(raw);
    if (l.empty() || l.front() == '#') continue;
    const auto fields = split(l);
    if (!have_header) {
      cols = header_columns(fields, space, name, line);
      have_header = true;
      continue;
    }
    add_row(fields, cols, space, name, line, demos);
  }
  if (!have_header) throw CsvError(name + ": no header line");
  if (demos.empty()) throw CsvError(name + ": no demonstrations");
  for (const auto& d : demos)
    if (d.t.size() < 2) fail(name, d.line.front(), "demonstration '" + excerpt(d.label) + "' has fewer than 2 rows");
  return demos;
}

std::vector<PointsCsvDemo> read_points_csv(const std::string& path, const task::TaskSpace& space) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_points_csv(s.str(), space, path);
}

std::vector<PointSample> points_samples(const PointsCsvDemo& demo, const task::TaskSpace& space,
                                        const std::string& name) {
  const Plausibility bounds;
  const auto dim = static_cast<std::size_t>(space.dim);
  const std::size_t width = space.points.size() * dim;
  const std::size_t ctl = static_cast<std::size_t>(space.controlled) * dim;
  const std::size_t n = demo.t.size();
  const bool given = !demo.velocity.empty();
  std::vector<PointSample> out;
  for (std::size_t r = 0; r < (given ? n : n - 1); ++r) {
    PointSample s;
    s.utime = std::llround(demo.t[r] * 1e6);
    s.position.assign(demo.position.begin() + static_cast<std::ptrdiff_t>(r * width),
                      demo.position.begin() + static_cast<std::ptrdiff_t>((r + 1) * width));
    if (r + 1 < n) {
      const std::int64_t dt_us = std::llround(demo.t[r + 1] * 1e6) - s.utime;
      if (!bounds.step(dt_us)) fail(name, demo.line[r + 1], "time step of " + std::to_string(dt_us) + " us");
    }
    double speed2 = 0.0;
    for (std::size_t k = 0; k < dim; ++k) {
      const double v = given ? demo.velocity[r * dim + k]
                             : (demo.position[(r + 1) * width + ctl + k] - demo.position[r * width + ctl + k]) /
                                   (demo.t[r + 1] - demo.t[r]);
      s.velocity[k] = v;
      speed2 += v * v;
    }
    if (!bounds.speed(std::sqrt(speed2))) fail(name, demo.line[r], "speed beyond 10 m/s");
    out.push_back(std::move(s));
  }
  return out;
}

void write_points_csv(std::ostream& out, const task::TaskSpace& space,
                      const std::vector<std::pair<std::string, std::vector<PointSample>>>& demos) {
  out << "demo,t";
  for (const auto& p : space.points)
    for (int k = 0; k < space.dim; ++k) out << ',' << p << '_' << kAxis[k];
  for (int k = 0; k < space.dim; ++k) out << ",vel_" << kAxis[k];
  out << '\n';
  char buf[32];
  const auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  };
  for (const auto& [label, samples] : demos) {
    if (samples.empty()) continue;
    for (const PointSample& s : samples) {
      out << label << ',' << num(static_cast<double>(s.utime - samples.front().utime) * 1e-6);
      for (double v : s.position) out << ',' << num(v);
      for (int k = 0; k < space.dim; ++k) out << ',' << num(s.velocity[static_cast<std::size_t>(k)]);
      out << '\n';
    }
  }
}

}  // namespace ilogmr::store
