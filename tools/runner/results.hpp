// Writers of the experiment's outputs: a small ordered JSON value and the trajectory CSV format.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "metrics.hpp"

namespace ilogmr::runner {

//! An ordered JSON value (objects keep insertion order). Non-finite numbers are written as null.
class Json {
 public:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Json() = default;                                                  //!< null
  Json(bool b) : kind_(Kind::kBool), bool_(b) {}                     // NOLINT: implicit by design
  Json(double v) : kind_(Kind::kNumber), number_(v) {}               // NOLINT
  Json(int v) : kind_(Kind::kNumber), number_(v), integer_(true) {}  // NOLINT
  Json(std::int64_t v) : kind_(Kind::kNumber), number_(static_cast<double>(v)), integer_(true) {}  // NOLINT
  Json(std::size_t v) : Json(static_cast<std::int64_t>(v)) {}                                      // NOLINT
  Json(const char* s) : kind_(Kind::kString), string_(s) {}                                        // NOLINT
  Json(std::string s) : kind_(Kind::kString), string_(std::move(s)) {}                             // NOLINT
  static Json object();
  static Json array();

  //! Adds (or replaces) a member of an object; returns *this.
  Json& set(const std::string& key, Json value);
  //! Appends to an array; returns *this.
  Json& push(Json value);
  //! Member access of an object (null if absent).
  const Json* find(const std::string& key) const;
  Kind kind() const { return kind_; }
  double number() const { return number_; }                       //!< value of a number (0 otherwise)
  bool boolean() const { return kind_ == Kind::kBool && bool_; }  //!< true only for a true boolean
  //! Serialises with `indent` spaces per level (0: one line).
  std::string dump(int indent = 2) const;

 private:
  void dump_to(std::string& out, int indent, int depth) const;

  Kind kind_ = Kind::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  bool integer_ = false;
  std::string string_;
  std::vector<std::pair<std::string, Json>> members_;
  std::vector<Json> items_;
};

//! Summary statistics as a JSON object {count, mean, median, p90, min, max}.
Json to_json(const metrics::Summary& s);

//! Header of demonstrations.csv and reproductions.csv.
inline constexpr const char* kTrajectoryCsvHeader =
    "run,condition,task,step,t,hand_x,hand_y,start_x,start_y,object_x,object_y";
//! Appends one trajectory's rows (robot frame, [m], [s]) to an open CSV file.
void write_trajectory_rows(std::FILE* f, std::int64_t run, const std::string& condition, int task,
                           const metrics::Trajectory& tr);

//! Writes `text` to `path` atomically (temporary file + rename). Throws std::runtime_error.
void write_file(const std::string& path, const std::string& text);

}  // namespace ilogmr::runner
