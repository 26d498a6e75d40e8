// CSV of any task space (src/store/points_csv.hpp): one column per point coordinate; the arm's
// CSV is that CSV for the arm's space (same x and y bit for bit as demo_csv's reader); a 3-D
// round trip through write_points_csv; errors name the file, line and column.
#include "store/points_csv.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "protocol/arm_features.hpp"

namespace {

using ilogmr::store::CsvError;
namespace task = ilogmr::task;

task::TaskSpace hand3d() { return task::load_task_space(std::string(ILOGMR_TASK_SPACES_DIR) + "/hand3d.json"); }

std::string error_of(const std::string& text, const task::TaskSpace& space) {
  try {
    ilogmr::store::parse_points_csv(text, space, "f.csv");
  } catch (const CsvError& e) {
    return e.what();
  }
  return "";
}

TEST(PointsCsv, TheArmsCsvIsThePointsCsvOfTheArmsSpace) {
  const std::string csv =
      "demo,t,hand_x,hand_y,object_x,object_y\n"
      "a,0,0.01,0.76,-0.3,1.05\n"
      "a,0.01,0.013,0.7612,-0.3,1.05\n"
      "a,0.02,0.0171,0.7633,-0.3,1.05\n"
      "b,0,-0.05,0.7,0.31,0.44\n"
      "b,0.015,-0.047,0.703,0.31,0.44\n";
  const auto arm = ilogmr::store::parse_demo_csv(csv, "f.csv");
  const task::TaskSpace space = task::arm_task_space();
  const auto pts = ilogmr::store::parse_points_csv(csv, space, "f.csv");
  ASSERT_EQ(arm.size(), pts.size());
  for (std::size_t d = 0; d < arm.size(); ++d) {
    const auto want = ilogmr::store::demo_samples(arm[d]);
    const auto got = ilogmr::store::points_samples(pts[d], space, "f.csv");
    ASSERT_EQ(want.size(), got.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      double x[8];
      space.make_state(got[i].position.data(), x);
      EXPECT_EQ(std::memcmp(x, want[i].state.data(), sizeof x), 0) << d << "/" << i;
      EXPECT_EQ(got[i].velocity[0], want[i].velocity[0]);
      EXPECT_EQ(got[i].velocity[1], want[i].velocity[1]);
      EXPECT_EQ(got[i].utime, want[i].utime);
    }
  }
  // With the arm's export columns (start, velocities) too.
  std::ostringstream out;
  std::vector<ilogmr::store::CsvDemo> demos = arm;
  ilogmr::store::write_demo_csv(out, demos);
  EXPECT_EQ(ilogmr::store::parse_points_csv(out.str(), space, "g.csv").size(), 2u);
}

TEST(PointsCsv, ThreeDimensionalRoundTripAndErrorsNameFileLineAndColumn) {
  const task::TaskSpace space = hand3d();
  const std::string csv =
      "demo,t,hand_x,hand_y,hand_z,cup_x,cup_y,cup_z\n"
      "r1,0,0,0,0.6,0.3,0.2,0.1\n"
      "r1,0.01,0.001,0.002,0.599,0.3,0.2,0.1\n"
      "r1,0.02,0.002,0.004,0.598,0.3,0.2,0.1\n";
  const auto demos = ilogmr::store::parse_points_csv(csv, space, "h.csv");
  ASSERT_EQ(demos.size(), 1u);
  const auto samples = ilogmr::store::points_samples(demos[0], space, "h.csv");
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].position.size(), 12u);
  EXPECT_EQ(samples[1].position[3 + 2], 0.6) << "start defaults to the first hand position";
  EXPECT_EQ(samples[1].position[6], 0.0) << "base defaults to the origin";
  EXPECT_NEAR(samples[0].velocity[2], -0.1, 1e-12);
  std::ostringstream out;
  ilogmr::store::write_points_csv(out, space, {{"r1", samples}});
  const auto back = ilogmr::store::parse_points_csv(out.str(), space, "w.csv");
  const auto again = ilogmr::store::points_samples(back[0], space, "w.csv");
  ASSERT_EQ(again.size(), samples.size()) << "velocity columns: every row a sample";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(again[i].position, samples[i].position);
    EXPECT_EQ(again[i].velocity, samples[i].velocity);
  }
  EXPECT_NE(out.str().find("demo,t,hand_x,hand_y,hand_z,start_x,start_y,start_z,base_x,base_y,base_z,cup_x"),
            std::string::npos);

  EXPECT_EQ(error_of("demo,t,hand_x,hand_y,hand_z,cup_x,cup_y\n", space), "f.csv:1: missing column 'cup_z'");
  EXPECT_EQ(error_of("demo,t,hand_x,hand_y,hand_z,cup_x,cup_y,cup_z\nr,0,0,0,0,0,0,abc\n", space),
            "f.csv:2: column 'cup_z': 'abc' is not a finite number");
  EXPECT_EQ(error_of("demo,t,hand_x,hand_y,hand_z,cup_x,cup_y,cup_z,vel_x\nr,0,0,0,0,0,0,0,1\n", space),
            "f.csv:1: column 'vel_y' missing (give every vel_ column or none)");
  EXPECT_EQ(error_of("demo,t,hand_x,hand_y,hand_z,cup_x,cup_y,cup_z\nr,0,0,0,0,0,0,0\nr,0,0,0,0,0,0,0\n", space),
            "f.csv:3: t must increase within a demonstration");
  EXPECT_EQ(error_of("demo,t,hand_x,hand_y,hand_z,cup_x,cup_y,cup_z\nr,0,0,0,0,0,0,2000\n", space),
            "f.csv:2: column 'cup_z': beyond +-1000 m");
}

}  // namespace
