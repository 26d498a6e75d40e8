#include "protocol/task_space.hpp"

#include "protocol/arm_features.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace ilogmr::task {
namespace {

using nlohmann::json;

// Errors name the source and the key: "arm.json: /framings/1/vectors/0: unknown vector ...".
[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& what) {
  throw std::invalid_argument(source + ": " + key + ": " + what);
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

void check_keys(const json& j, const std::set<std::string>& allowed, const std::string& source, const std::string& at) {
  for (const auto& [k, v] : j.items()) {
    (void)v;
    if (allowed.count(k) == 0) {
      std::vector<std::string> names(allowed.begin(), allowed.end());
      fail(source, at + "/" + k, "unknown key (known: " + join(names) + ")");
    }
  }
}

const json& require(const json& j, const char* key, const std::string& source, const std::string& at) {
  const auto it = j.find(key);
  if (it == j.end()) fail(source, at + "/" + key, "missing");
  return *it;
}

std::vector<std::string> parse_points(const json& j, const std::string& source) {
  if (!j.is_array() || j.empty()) fail(source, "/points", "must be a non-empty array of point names");
  std::vector<std::string> points;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string at = "/points/" + std::to_string(i);
    if (!j[i].is_string() || !is_identifier(j[i].get<std::string>()))
      fail(source, at, "a point name is a word of letters, digits and _ (got " + j[i].dump() + ")");
    const auto name = j[i].get<std::string>();
    if (std::find(points.begin(), points.end(), name) != points.end())
      fail(source, at, "duplicate point \"" + name + "\"");
    points.push_back(name);
  }
  return points;
}

// "hand - start" -> the vector from start to hand.
Vector parse_vector(const json& j, const TaskSpace& ts, const std::string& source, const std::string& at) {
  const std::string text = j.is_string() ? j.get<std::string>() : std::string();
  const auto dash = text.find('-');
  if (dash == std::string::npos || text.find('-', dash + 1) != std::string::npos)
    fail(source, at, "a state vector is \"point - point\" (got " + j.dump() + ")");
  Vector v;
  const std::string a = trim(text.substr(0, dash)), b = trim(text.substr(dash + 1));
  v.from = ts.point_index(a);
  v.to = ts.point_index(b);
  for (const auto& [name, index] : {std::pair{a, v.from}, std::pair{b, v.to}})
    if (index < 0) fail(source, at, "unknown point \"" + name + "\" (points: " + join(ts.points) + ")");
  if (v.from == v.to) fail(source, at, "a vector from a point to itself is always zero");
  v.name = a + " - " + b;
  return v;
}

void parse_state(const json& j, TaskSpace& ts, const std::string& source) {
  if (!j.is_array() || j.empty()) fail(source, "/state", "must be a non-empty array of \"point - point\" vectors");
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string at = "/state/" + std::to_string(i);
    Vector v = parse_vector(j[i], ts, source, at);
    for (const auto& o : ts.state)
      if (o.name == v.name) fail(source, at, "duplicate vector \"" + v.name + "\"");
    ts.state.push_back(std::move(v));
  }
  if (ts.state_dim() > kMaxStateDim)
    fail(source, "/state",
         std::to_string(ts.state_dim()) + " state dimensions, at most " + std::to_string(kMaxStateDim));
}

int state_vector_index(const TaskSpace& ts, const json& j, const std::string& source, const std::string& at) {
  const Vector v = parse_vector(j, ts, source, at);
  for (std::size_t i = 0; i < ts.state.size(); ++i)
    if (ts.state[i].name == v.name) return static_cast<int>(i);
  std::vector<std::string> names;
  for (const auto& s : ts.state) names.push_back(s.name);
  fail(source, at, "\"" + v.name + "\" is not a state vector (state: " + join(names) + ")");
}

Framing parse_framing(const json& j, const TaskSpace& ts, const std::string& source, const std::string& at) {
  if (!j.is_object()) fail(source, at, "a framing is {\"name\": ..., \"vectors\": [...]}");
  check_keys(j, {"name", "vectors"}, source, at);
  Framing f;
  const json& name = require(j, "name", source, at);
  if (!name.is_string() || name.get<std::string>().empty()) fail(source, at + "/name", "must be a non-empty string");
  f.name = name.get<std::string>();
  const json& vs = require(j, "vectors", source, at);
  if (!vs.is_array() || vs.empty()) fail(source, at + "/vectors", "must be a non-empty array of state vectors");
  for (std::size_t i = 0; i < vs.size(); ++i) {
    const std::string vat = at + "/vectors/" + std::to_string(i);
    const int index = state_vector_index(ts, vs[i], source, vat);
    if (std::find(f.vectors.begin(), f.vectors.end(), index) != f.vectors.end())
      fail(source, vat, "vector listed twice in the framing");
    f.vectors.push_back(index);
  }
  return f;
}

void parse_framings(const json& j, TaskSpace& ts, const std::string& source) {
  if (!j.is_array() || j.empty()) fail(source, "/framings", "must be a non-empty array of framings");
  if (j.size() > static_cast<std::size_t>(kMaxFramings))
    fail(source, "/framings", std::to_string(j.size()) + " framings, at most " + std::to_string(kMaxFramings));
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string at = "/framings/" + std::to_string(i);
    Framing f = parse_framing(j[i], ts, source, at);
    for (const auto& o : ts.framings)
      if (o.name == f.name) fail(source, at + "/name", "duplicate framing \"" + f.name + "\"");
    ts.framings.push_back(std::move(f));
  }
}

// Every state vector selects some framing's neighbours, and every point takes part in a vector.
void check_used(const TaskSpace& ts, const std::string& source) {
  for (std::size_t v = 0; v < ts.state.size(); ++v) {
    const bool used = std::any_of(ts.framings.begin(), ts.framings.end(), [&](const Framing& f) {
      return std::find(f.vectors.begin(), f.vectors.end(), static_cast<int>(v)) != f.vectors.end();
    });
    if (!used) fail(source, "/state/" + std::to_string(v), "\"" + ts.state[v].name + "\" is used by no framing");
  }
  for (std::size_t p = 0; p < ts.points.size(); ++p) {
    const int pi = static_cast<int>(p);
    const bool used =
        std::any_of(ts.state.begin(), ts.state.end(), [&](const Vector& v) { return v.from == pi || v.to == pi; });
    if (!used) fail(source, "/points/" + std::to_string(p), "point \"" + ts.points[p] + "\" is in no state vector");
  }
}

void parse_controlled(const json& j, TaskSpace& ts, const std::string& source) {
  if (!j.is_string()) fail(source, "/controlled", "must be the name of the point the command moves");
  ts.controlled = ts.point_index(j.get<std::string>());
  if (ts.controlled < 0)
    fail(source, "/controlled", "unknown point " + j.dump() + " (points: " + join(ts.points) + ")");
}

}  // namespace

int TaskSpace::point_index(const std::string& name) const {
  const auto it = std::find(points.begin(), points.end(), name);
  return it == points.end() ? -1 : static_cast<int>(it - points.begin());
}

std::vector<std::vector<int>> TaskSpace::framing_dims() const {
  std::vector<std::vector<int>> out;
  for (const auto& f : framings) {
    std::vector<int> dims;
    for (int v : f.vectors)
      for (int c = 0; c < dim; ++c) dims.push_back(v * dim + c);
    out.push_back(std::move(dims));
  }
  return out;
}

void TaskSpace::make_state(const double* positions, double* x) const {
  const auto d = static_cast<std::size_t>(dim);
  for (std::size_t i = 0; i < state.size(); ++i) {
    const double* a = positions + static_cast<std::size_t>(state[i].from) * d;
    const double* b = positions + static_cast<std::size_t>(state[i].to) * d;
    for (std::size_t c = 0; c < d; ++c) x[i * d + c] = a[c] - b[c];
  }
}

Options TaskSpace::model_options() const {
  Options o;
  o.state_dim = state_dim();
  o.output_dim = output_dim();
  o.framings = framing_dims();
  o.stable_end = true;       // see Options::stable_end: own vectors "controlled - frame"
  o.path_attraction = true;  // the same framings
  o.local_speed_cap = true;
  o.bounded_extrapolation = true;
  o.state_unit = arm::kStateUnit;  // metres and m/s, as the arm's
  o.output_unit = arm::kOutputUnit;
  return o;
}

std::string signature(const TaskSpace& ts) {
  return "dim " + std::to_string(ts.dim) + "; points " + join(ts.points) + "; controlled " +
         (ts.controlled >= 0 ? ts.points[static_cast<std::size_t>(ts.controlled)] : std::string("?"));
}

std::string canonical_json(const TaskSpace& ts) {
  json j;
  j["dim"] = ts.dim;
  j["points"] = ts.points;
  j["controlled"] = ts.points.at(static_cast<std::size_t>(ts.controlled));
  json state = json::array();
  for (const auto& v : ts.state) state.push_back(v.name);
  j["state"] = state;
  json framings = json::array();
  for (const auto& f : ts.framings) {
    json vs = json::array();
    for (int v : f.vectors) vs.push_back(ts.state.at(static_cast<std::size_t>(v)).name);
    framings.push_back({{"name", f.name}, {"vectors", vs}});
  }
  j["framings"] = framings;
  return j.dump();
}

TaskSpace parse_task_space(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is 1-based; count the lines before it for "source:LINE:COL".
    const std::size_t upto = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(upto), '\n');
    const auto nl = text.rfind('\n', upto == 0 ? 0 : upto - 1);
    const std::size_t col = nl == std::string::npos || upto == 0 ? upto + 1 : upto - nl;
    throw std::invalid_argument(source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": not JSON (" +
                                e.what() + ")");
  }
  if (!j.is_object()) fail(source, "/", "a task space is a JSON object");
  check_keys(j, {"description", "dim", "points", "controlled", "state", "framings"}, source, "");
  TaskSpace ts;
  const json& dim = require(j, "dim", source, "");
  if (!dim.is_number_integer() || (dim.get<int>() != 2 && dim.get<int>() != 3))
    fail(source, "/dim", "must be 2 or 3 (got " + dim.dump() + ")");
  ts.dim = dim.get<int>();
  ts.points = parse_points(require(j, "points", source, ""), source);
  parse_controlled(require(j, "controlled", source, ""), ts, source);
  parse_state(require(j, "state", source, ""), ts, source);
  parse_framings(require(j, "framings", source, ""), ts, source);
  check_used(ts, source);
  return ts;
}

TaskSpace load_task_space(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the task space file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_task_space(text.str(), path);
}

const char* arm_task_space_json() {
  return R"json({
  "description": "The ILO-GMR paper's planar arm: robot at the origin (base), the hand's start, one object.",
  "dim": 2,
  "points": ["hand", "start", "base", "object"],
  "controlled": "hand",
  "state": ["hand - start", "hand - base", "hand - object", "object - base"],
  "framings": [
    {"name": "hand-start", "vectors": ["hand - start", "object - base"]},
    {"name": "hand-robot", "vectors": ["hand - base", "object - base"]},
    {"name": "hand-object", "vectors": ["hand - object", "object - base"]}
  ]
}
)json";
}

TaskSpace arm_task_space() { return parse_task_space(arm_task_space_json(), "arm task space (built in)"); }

}  // namespace ilogmr::task
