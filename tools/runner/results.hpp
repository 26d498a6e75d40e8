// Writers of the experiment's outputs: a small ordered JSON value and the trajectory CSV format.
#pragma once

#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "metrics.hpp"

namespace ilogmr::runner {

//! An ordered JSON value (objects keep insertion order): a builder over nlohmann::ordered_json,
//! which stores, escapes and serialises it. Non-finite numbers are written as null; other
//! non-integers with 6 significant digits (what the experiment's figures need), integers exactly.
class Json {
 public:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Json() = default;                                            //!< null
  Json(bool b) : value_(b) {}                                  // NOLINT: implicit by design
  Json(double v) : value_(v) {}                                // NOLINT
  Json(int v) : value_(static_cast<std::int64_t>(v)) {}        // NOLINT
  Json(std::int64_t v) : value_(v) {}                          // NOLINT
  Json(std::size_t v) : Json(static_cast<std::int64_t>(v)) {}  // NOLINT
  Json(const char* s) : value_(s) {}                           // NOLINT
  Json(std::string s) : value_(std::move(s)) {}                // NOLINT
  static Json object();
  static Json array();

  //! Adds (or replaces) a member of an object; returns *this.
  Json& set(const std::string& key, Json value);
  //! Appends to an array; returns *this.
  Json& push(Json value);
  //! A copy of a member of an object (nullopt if absent or not an object).
  std::optional<Json> find(const std::string& key) const;
  Kind kind() const;
  double number() const;                                                      //!< value of a number (0 otherwise)
  bool boolean() const { return value_.is_boolean() && value_.get<bool>(); }  //!< true only for a true boolean
  //! Serialises with `indent` spaces per level (0: one line).
  std::string dump(int indent = 2) const;
  //! The nlohmann value (exact numbers).
  const nlohmann::ordered_json& value() const { return value_; }

 private:
  explicit Json(nlohmann::ordered_json v) : value_(std::move(v)) {}
  nlohmann::ordered_json value_;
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
