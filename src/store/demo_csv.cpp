#include "store/demo_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>
#include <string_view>

#include "protocol/arm_features.hpp"
#include "store/csv_text.hpp"

namespace ilogmr::store {
namespace {

constexpr const char* kRequired[] = {"demo", "t", "hand_x", "hand_y", "object_x", "object_y"};
enum Col { kDemo, kT, kHandX, kHandY, kObjX, kObjY, kStartX, kStartY, kVelX, kVelY, kNumCols };
constexpr const char* kNames[kNumCols] = {"demo",     "t",       "hand_x",  "hand_y", "object_x",
                                          "object_y", "start_x", "start_y", "vel_x",  "vel_y"};

using csv::excerpt;
using csv::lower;
using csv::split;
using csv::trim;

std::string where(const std::string& name, std::size_t line) { return name + ":" + std::to_string(line) + ": "; }

bool parse_number(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto res = std::from_chars(s.data(), end, out);
  return res.ec == std::errc() && res.ptr == end;
}

}  // namespace

std::vector<CsvDemo> parse_demo_csv(const std::string& text, const std::string& name, const CsvOptions& options) {
  std::string_view all(text);
  if (all.size() >= 3 && all.substr(0, 3) == "\xEF\xBB\xBF") all.remove_prefix(3);  // UTF-8 BOM

  std::vector<CsvDemo> demos;
  std::map<std::string, std::size_t> first_seen;  // label -> line of its first row
  int col[kNumCols];
  for (int& c : col) c = -1;
  std::size_t num_fields = 0;
  bool have_header = false;
  std::size_t rows = 0;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= all.size()) {
    const std::size_t nl = all.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? all.size() : nl;
    std::string_view line = trim(all.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') {
      if (nl == std::string_view::npos) break;
      continue;
    }
    const std::vector<std::string_view> f = split(line);
    if (!have_header) {
      have_header = true;
      num_fields = f.size();
      for (std::size_t i = 0; i < f.size(); ++i) {
        const std::string key = lower(f[i]);
        for (int c = 0; c < kNumCols; ++c) {
          if (key != kNames[c]) continue;
          if (col[c] >= 0) {
            throw CsvError(where(name, line_no) + "column '" + kNames[c] + "' appears twice in the header");
          }
          col[c] = static_cast<int>(i);
        }
      }
      for (int c = 0; c < 6; ++c) {
        if (col[c] < 0) {
          throw CsvError(where(name, line_no) + "header lacks column '" + kRequired[c] +
                         "' (need demo,t,hand_x,hand_y,object_x,object_y; found '" + excerpt(line) + "')");
        }
      }
      if ((col[kStartX] < 0) != (col[kStartY] < 0)) {
        throw CsvError(where(name, line_no) + "header has only one of start_x, start_y");
      }
      if ((col[kVelX] < 0) != (col[kVelY] < 0)) {
        throw CsvError(where(name, line_no) + "header has only one of vel_x, vel_y");
      }
      if (nl == std::string_view::npos) break;
      continue;
    }
    if (f.size() != num_fields) {
      throw CsvError(where(name, line_no) + "expected " + std::to_string(num_fields) + " fields, found " +
                     std::to_string(f.size()));
    }
    if (++rows > options.max_rows) {
      throw CsvError(where(name, line_no) + "more than " + std::to_string(options.max_rows) + " rows");
    }
    double v[kNumCols] = {};
    for (int c = 1; c < kNumCols; ++c) {
      if (col[c] < 0) continue;
      const std::string_view tok = f[static_cast<std::size_t>(col[c])];
      if (!parse_number(tok, v[c])) {
        throw CsvError(where(name, line_no) + "column '" + kNames[c] + "': '" + excerpt(tok) + "' is not a number");
      }
      if (!std::isfinite(v[c])) {
        throw CsvError(where(name, line_no) + "column '" + kNames[c] + "': non-finite value '" + excerpt(tok) + "'");
      }
    }
    const std::string_view label = f[static_cast<std::size_t>(col[kDemo])];
    if (label.empty()) throw CsvError(where(name, line_no) + "column 'demo' is empty");
    if (demos.empty() || demos.back().label != label) {
      const std::string key(label);
      const auto seen = first_seen.find(key);
      if (seen != first_seen.end()) {
        throw CsvError(where(name, line_no) + "demo '" + excerpt(label) +
                       "' appears again after another demonstration (its rows must be contiguous; "
                       "first seen at line " +
                       std::to_string(seen->second) + ")");
      }
      if (!demos.empty() && demos.back().t.size() < options.min_rows) {
        throw CsvError(where(name, demos.back().first_line) + "demo '" + excerpt(demos.back().label) + "' has " +
                       std::to_string(demos.back().t.size()) + " row(s); need at least " +
                       std::to_string(options.min_rows));
      }
      first_seen.emplace(key, line_no);
      CsvDemo d;
      d.label = key;
      d.first_line = line_no;
      d.start = col[kStartX] >= 0 ? scene::Vec2{v[kStartX], v[kStartY]} : scene::Vec2{v[kHandX], v[kHandY]};
      demos.push_back(std::move(d));
    }
    CsvDemo& d = demos.back();
    if (!d.t.empty() && !(v[kT] > d.t.back())) {
      std::ostringstream m;
      m.precision(17);
      m << "demo '" << excerpt(d.label) << "': t=" << v[kT] << " does not increase (previous row t=" << d.t.back()
        << ")";
      throw CsvError(where(name, line_no) + m.str());
    }
    d.line.push_back(line_no);
    d.t.push_back(v[kT]);
    d.hand.push_back({v[kHandX], v[kHandY]});
    d.object.push_back({v[kObjX], v[kObjY]});
    if (col[kVelX] >= 0) d.velocity.push_back({v[kVelX], v[kVelY]});
    if (nl == std::string_view::npos) break;
  }
  if (!have_header) throw CsvError(name + ": no header line (empty file)");
  if (demos.empty()) throw CsvError(name + ": no demonstrations (header only)");
  if (demos.back().t.size() < options.min_rows) {
    throw CsvError(where(name, demos.back().first_line) + "demo '" + excerpt(demos.back().label) + "' has " +
                   std::to_string(demos.back().t.size()) + " row(s); need at least " +
                   std::to_string(options.min_rows));
  }
  return demos;
}

std::vector<CsvDemo> read_demo_csv(const std::string& path, const CsvOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError(path + ": cannot open for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw CsvError(path + ": read error");
  return parse_demo_csv(buf.str(), path, options);
}

void check_plausible(const CsvDemo& demo, const Plausibility& bounds, const std::string& name) {
  const std::string label = "demo '" + excerpt(demo.label) + "': ";
  auto line_of = [&](std::size_t k) { return k < demo.line.size() ? demo.line[k] : demo.first_line; };
  auto refuse = [&](std::size_t k, const std::ostringstream& m) {
    throw CsvError(where(name, line_of(k)) + label + m.str());
  };
  auto position = [&](const char* what, const scene::Vec2& p, std::size_t k) {
    if (bounds.position(p[0]) && bounds.position(p[1])) return;
    std::ostringstream m;
    m << what << " beyond +-" << bounds.max_coordinate_m << " m (the recorder's plausibility bound)";
    refuse(k, m);
  };
  auto speed = [&](double v, const char* from, std::size_t k) {
    if (bounds.speed(v)) return;
    std::ostringstream m;
    m << "hand speed " << v << " m/s " << from << " beyond " << bounds.max_speed_m_s
      << " m/s (the recorder's plausibility bound)";
    refuse(k, m);
  };
  const bool given = demo.velocity.size() == demo.t.size();
  position("start position", demo.start, 0);
  for (std::size_t k = 0; k < demo.t.size(); ++k) {
    if (!(std::abs(demo.t[k]) <= 1e12)) refuse(k, std::ostringstream("t beyond +-1e12 s"));
    position("hand position", demo.hand[k], k);
    position("object position", demo.object[k], k);
    if (given) speed(std::hypot(demo.velocity[k][0], demo.velocity[k][1]), "in vel_x, vel_y", k);
    if (k == 0) continue;
    const std::int64_t dt_us = std::llround(demo.t[k] * 1e6) - std::llround(demo.t[k - 1] * 1e6);
    if (!bounds.step(dt_us)) {
      std::ostringstream m;
      m << "time step " << (demo.t[k] - demo.t[k - 1]) << " s from the previous row: outside [1e-6, "
        << bounds.max_step_s << "] s (t is stored in microseconds)";
      refuse(k, m);
    }
    const double step = std::hypot(demo.hand[k][0] - demo.hand[k - 1][0], demo.hand[k][1] - demo.hand[k - 1][1]);
    if (!given) speed(step / (static_cast<double>(dt_us) * 1e-6), "from the previous row", k);
  }
}

std::vector<Sample> demo_samples(const CsvDemo& demo) {
  std::vector<Sample> out;
  const std::size_t n = demo.t.size();
  const bool has_vel = demo.velocity.size() == n;
  const std::size_t count = has_vel ? n : (n > 0 ? n - 1 : 0);
  out.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    Sample s;
    s.utime = static_cast<std::int64_t>(std::llround(demo.t[k] * 1e6));
    s.state = arm::make_state(demo.hand[k].data(), demo.start.data(), demo.object[k].data());
    if (has_vel) {
      s.velocity = {demo.velocity[k][0], demo.velocity[k][1]};
    } else {
      const double dt = demo.t[k + 1] - demo.t[k];
      s.velocity = {(demo.hand[k + 1][0] - demo.hand[k][0]) / dt, (demo.hand[k + 1][1] - demo.hand[k][1]) / dt};
    }
    out.push_back(s);
  }
  return out;
}

CsvDemo csv_demo_from_samples(const std::string& label, const std::vector<Sample>& samples) {
  CsvDemo d;
  d.label = label;
  if (samples.empty()) return d;
  const std::int64_t t0 = samples.front().utime;
  const Sample& f = samples.front();
  d.start = {f.state[2] - f.state[0], f.state[3] - f.state[1]};
  for (const Sample& s : samples) {
    d.t.push_back(static_cast<double>(s.utime - t0) * 1e-6);
    d.hand.push_back({s.state[2], s.state[3]});
    d.object.push_back({s.state[6], s.state[7]});
    d.velocity.push_back({s.velocity[0], s.velocity[1]});
  }
  return d;
}

void write_demo_csv(std::ostream& out, const std::vector<CsvDemo>& demos) {
  bool vel = !demos.empty();
  for (const CsvDemo& d : demos) vel = vel && d.velocity.size() == d.t.size();
  out << "demo,t,hand_x,hand_y,object_x,object_y,start_x,start_y" << (vel ? ",vel_x,vel_y" : "") << "\n";
  const auto old_precision = out.precision(std::numeric_limits<double>::max_digits10);
  for (const CsvDemo& d : demos) {
    for (std::size_t k = 0; k < d.t.size(); ++k) {
      out << d.label << ',' << d.t[k] << ',' << d.hand[k][0] << ',' << d.hand[k][1] << ',' << d.object[k][0] << ','
          << d.object[k][1] << ',' << d.start[0] << ',' << d.start[1];
      if (vel) out << ',' << d.velocity[k][0] << ',' << d.velocity[k][1];
      out << '\n';
    }
  }
  out.precision(old_precision);
}

}  // namespace ilogmr::store
