#include "results.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ilogmr::runner {

Json Json::object() {
  Json j;
  j.kind_ = Kind::kObject;
  return j;
}

Json Json::array() {
  Json j;
  j.kind_ = Kind::kArray;
  return j;
}

Json& Json::set(const std::string& key, Json value) {
  if (kind_ != Kind::kObject) throw std::logic_error("Json::set on a non-object");
  for (auto& [k, v] : members_) {
    if (k == key) {
      v = std::move(value);
      return *this;
    }
  }
  members_.emplace_back(key, std::move(value));
  return *this;
}

Json& Json::push(Json value) {
  if (kind_ != Kind::kArray) throw std::logic_error("Json::push on a non-array");
  items_.push_back(std::move(value));
  return *this;
}

const Json* Json::find(const std::string& key) const {
  for (const auto& [k, v] : members_)
    if (k == key) return &v;
  return nullptr;
}

namespace {
void escape(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}
}  // namespace

void Json::dump_to(std::string& out, int indent, int depth) const {
  const auto newline = [&](int d) {
    if (indent <= 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent * d), ' ');
  };
  switch (kind_) {
    case Kind::kNull: out += "null"; break;
    case Kind::kBool: out += bool_ ? "true" : "false"; break;
    case Kind::kNumber: {
      if (!std::isfinite(number_)) {
        out += "null";
      } else if (integer_) {
        out += std::to_string(static_cast<long long>(number_));
      } else {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.6g", number_);
        out += buf;
      }
      break;
    }
    case Kind::kString: escape(out, string_); break;
    case Kind::kArray: {
      out += '[';
      // Arrays of scalars stay on one line.
      bool scalars = true;
      for (const Json& v : items_) scalars = scalars && v.kind_ != Kind::kArray && v.kind_ != Kind::kObject;
      for (std::size_t i = 0; i < items_.size(); ++i) {
        if (i) out += scalars ? ", " : ",";
        if (!scalars) newline(depth + 1);
        items_[i].dump_to(out, indent, depth + 1);
      }
      if (!scalars && !items_.empty()) newline(depth);
      out += ']';
      break;
    }
    case Kind::kObject: {
      out += '{';
      for (std::size_t i = 0; i < members_.size(); ++i) {
        if (i) out += ',';
        newline(depth + 1);
        escape(out, members_[i].first);
        out += indent > 0 ? ": " : ":";
        members_[i].second.dump_to(out, indent, depth + 1);
      }
      if (!members_.empty()) newline(depth);
      out += '}';
      break;
    }
  }
}

std::string Json::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  return out;
}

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
