// Demonstrations as CSV: the exchange format for demonstrations recorded by someone else.
//
// Required header columns (any order, case-insensitive, extra columns ignored):
//   demo,t,hand_x,hand_y,object_x,object_y
// demo: a label (rows of one demonstration are contiguous); t [s] strictly increasing within a
// demonstration; hand and object positions [m] in the robot frame. The start of each
// demonstration is its first hand position. Optional columns written by `ilogmr-recorder
// export`: start_x,start_y [m] (the episode's start, overriding the first hand position) and
// vel_x,vel_y [m/s] (the recorded hand velocity, used instead of finite differences).
// Blank lines and lines starting with '#' are skipped; CRLF line ends are accepted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "protocol/scene.hpp"
#include "store/demo_store.hpp"
#include "store/plausibility.hpp"

namespace ilogmr::store {

//! A malformed CSV; the message names the file and line ("demos.csv:17: expected 6 fields, found 5").
class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! One demonstration read from a CSV file.
struct CsvDemo {
  std::string label;                  //!< value of the `demo` column
  std::size_t first_line = 0;         //!< [-] 1-based line of its first row
  std::vector<std::size_t> line;      //!< [-] 1-based line of each row
  std::vector<double> t;              //!< [s] time of each row, strictly increasing
  std::vector<scene::Vec2> hand;      //!< [m] hand position, robot frame
  std::vector<scene::Vec2> object;    //!< [m] object position, robot frame
  scene::Vec2 start{};                //!< [m] starting position (first hand position unless start_x/start_y given)
  std::vector<scene::Vec2> velocity;  //!< [m/s] vel_x/vel_y per row if given, else empty
};

//! Limits of the parser.
struct CsvOptions {
  std::size_t max_rows = 10'000'000;  //!< [-] more data rows than this is an error (bounded memory)
  std::size_t min_rows = 2;           //!< [-] fewest rows per demonstration
};

//! Parses CSV text; `name` (the file name) prefixes every error. Throws CsvError on any malformed
//! input and never crashes or reads out of bounds, whatever the bytes.
std::vector<CsvDemo> parse_demo_csv(const std::string& text, const std::string& name = "<csv>",
                                    const CsvOptions& options = {});
//! Reads and parses a file; a file that cannot be read is a CsvError naming it.
std::vector<CsvDemo> read_demo_csv(const std::string& path, const CsvOptions& options = {});

//! Checks a parsed demonstration against the bounds the recorder applies to live states: every
//! hand, object and start coordinate within them, consecutive rows at least 1 us and at most
//! max_step_s apart once t is rounded to the store's microseconds, and every hand speed (vel_x,
//! vel_y, or the step from the previous row) within max_speed_m_s. Throws CsvError naming the file
//! and the line of the first row that breaks a bound ("demos.csv:17: ...").
void check_plausible(const CsvDemo& demo, const Plausibility& bounds, const std::string& name);

//! Training samples of a demonstration: x = arm::make_state(hand, start, object) per row and
//! y = the velocity column if given (all rows), else the forward difference
//! (hand[k+1] - hand[k]) / (t[k+1] - t[k]) (the last row has none and gives no sample).
//! utime [us] = round(t * 1e6).
std::vector<Sample> demo_samples(const CsvDemo& demo);

//! The inverse of demo_samples for stored demonstrations: hand = x[2..3], object = x[6..7],
//! start = hand - x[0..1], velocity = y, t = (utime - first utime) * 1e-6.
CsvDemo csv_demo_from_samples(const std::string& label, const std::vector<Sample>& samples);

//! Writes `demo,t,hand_x,hand_y,object_x,object_y,start_x,start_y[,vel_x,vel_y]` with 17
//! significant digits (lossless); vel_x,vel_y only when every demonstration has velocities.
void write_demo_csv(std::ostream& out, const std::vector<CsvDemo>& demos);

}  // namespace ilogmr::store
