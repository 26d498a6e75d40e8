#include "results.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace ilogmr::runner {

Json Json::object() { return Json(nlohmann::ordered_json::object()); }

Json Json::array() { return Json(nlohmann::ordered_json::array()); }

Json& Json::set(const std::string& key, Json value) {
  if (!value_.is_object()) throw std::logic_error("Json::set on a non-object");
  value_[key] = std::move(value.value_);  // an ordered_json keeps the first insertion's place
  return *this;
}

Json& Json::push(Json value) {
  if (!value_.is_array()) throw std::logic_error("Json::push on a non-array");
  value_.push_back(std::move(value.value_));
  return *this;
}

std::optional<Json> Json::find(const std::string& key) const {
  if (!value_.is_object()) return std::nullopt;
  const auto it = value_.find(key);
  if (it == value_.end()) return std::nullopt;
  return Json(*it);
}

Json::Kind Json::kind() const {
  switch (value_.type()) {
    case nlohmann::ordered_json::value_t::boolean: return Kind::kBool;
    case nlohmann::ordered_json::value_t::number_integer:
    case nlohmann::ordered_json::value_t::number_unsigned:
    case nlohmann::ordered_json::value_t::number_float: return Kind::kNumber;
    case nlohmann::ordered_json::value_t::string: return Kind::kString;
    case nlohmann::ordered_json::value_t::array: return Kind::kArray;
    case nlohmann::ordered_json::value_t::object: return Kind::kObject;
    default: return Kind::kNull;
  }
}

double Json::number() const { return value_.is_number() ? value_.get<double>() : 0.0; }

namespace {
//! The value as written: non-integers rounded to 6 significant digits (%.6g), non-finite ones null
//! (nlohmann writes those as null too; explicit here).
nlohmann::ordered_json rounded(const nlohmann::ordered_json& v) {
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d)) return nullptr;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", d);
    // "100" stays an integer in the text, as %.6g writes it ("1e+06" and "0.5" stay numbers with a point).
    if (std::strpbrk(buf, ".e") == nullptr) return std::strtoll(buf, nullptr, 10);
    return std::strtod(buf, nullptr);
  }
  if (v.is_array() || v.is_object()) {
    nlohmann::ordered_json out = v;
    for (auto& item : out) item = rounded(item);
    return out;
  }
  return v;
}
}  // namespace

std::string Json::dump(int indent) const { return rounded(value_).dump(indent > 0 ? indent : -1); }

Json to_json(const metrics::Summary& s) {
  return Json::object()
      .set("count", s.count)
      .set("mean", s.mean)
      .set("median", s.median)
      .set("p90", s.p90)
      .set("min", s.min)
      .set("max", s.max);
}

void write_trajectory_rows(std::FILE* f, std::int64_t run, const std::string& condition, int task,
                           const metrics::Trajectory& tr) {
  for (std::size_t i = 0; i < tr.hand.size(); ++i) {
    std::fprintf(f, "%lld,%s,%d,%zu,%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", static_cast<long long>(run),
                 condition.c_str(), task, i, i < tr.t.size() ? tr.t[i] : 0.0, tr.hand[i][0], tr.hand[i][1], tr.start[0],
                 tr.start[1], tr.object[0], tr.object[1]);
  }
}

void write_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
}

}  // namespace ilogmr::runner
