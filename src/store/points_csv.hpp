// Demonstrations of any task space as CSV: one column per point coordinate.
//
// Header (any order, case-insensitive, extra columns ignored): demo, t, then <point>_<c> for every
// point of the space and c in x, y (and z in 3-D), e.g. for task_spaces/hand3d.json
//   demo,t,hand_x,hand_y,hand_z,start_x,start_y,start_z,base_x,base_y,base_z,cup_x,cup_y,cup_z
// A point named `start` may be left out (each demonstration's first position of the controlled
// point), a point named `base` too (the origin). Optional vel_x, vel_y[, vel_z] [m/s]: the
// controlled point's velocity, used instead of the forward difference. For the arm's space
// (task_spaces/arm.json: hand, start, base, object) these rules accept exactly the arm's CSV
// (demo_csv.hpp: demo,t,hand_x,hand_y,object_x,object_y[,start_x,start_y][,vel_x,vel_y]).
// t [s] strictly increasing per demonstration (>= 1 us apart once in microseconds), rows of a
// demonstration contiguous, at least 2 rows; positions within store::Plausibility. Errors name the
// file and line ("hand3d.csv:17: column 'cup_z': 'abc' is not a number").
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "protocol/task_space.hpp"
#include "store/demo_csv.hpp"
#include "store/demo_store.hpp"

namespace ilogmr::store {

//! One demonstration of points read from a CSV file.
struct PointsCsvDemo {
  std::string label;              //!< value of the `demo` column
  std::vector<std::size_t> line;  //!< [-] 1-based line of each row
  std::vector<double> t;          //!< [s] time of each row
  std::vector<double> position;   //!< [m] rows x num_points x dim
  std::vector<double> velocity;   //!< [m/s] rows x dim, or empty (forward differences)
};

//! Parses CSV text for `space`; `name` prefixes every error. Throws CsvError.
std::vector<PointsCsvDemo> parse_points_csv(const std::string& text, const task::TaskSpace& space,
                                            const std::string& name = "<csv>");
//! Reads and parses a file (a CsvError names an unreadable one).
std::vector<PointsCsvDemo> read_points_csv(const std::string& path, const task::TaskSpace& space);

//! The store's samples of a demonstration: the points of each row and the velocity column, or the
//! controlled point's forward difference (the last row then gives no sample); utime = round(t * 1e6).
//! Throws CsvError (naming name:line) for a step under 1 us or over Plausibility::max_step_s, or a
//! speed beyond Plausibility::max_speed_m_s.
std::vector<PointSample> points_samples(const PointsCsvDemo& demo, const task::TaskSpace& space,
                                        const std::string& name);

//! Writes stored demonstrations (label, samples) with every point column and vel_* (17 digits).
void write_points_csv(std::ostream& out, const task::TaskSpace& space,
                      const std::vector<std::pair<std::string, std::vector<PointSample>>>& demos);

}  // namespace ilogmr::store
