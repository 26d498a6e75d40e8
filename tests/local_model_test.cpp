#include "ilogmr/local_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

TEST(MeanAngleError, AnglesAndSkippedZeroTargets) {
  // columns: same direction (0), orthogonal (pi/2), opposite (pi), zero target (skipped)
  const double pred[] = {1, 0, 0, 1, -2, 0, 1, 1};
  const double targ[] = {3, 0, 1, 0, 1, 0, 0, 0};
  int used = 0;
  const double e =
      ilogmr::mean_angle_error(ilogmr::ConstMatrixMap(pred, 2, 4), ilogmr::ConstMatrixMap(targ, 2, 4), 1e-9, &used);
  EXPECT_EQ(used, 3);
  EXPECT_NEAR(e, (0.0 + M_PI / 2 + M_PI) / 3.0, 1e-12);
}

TEST(MeanAngleError, SmallAnglesAreAccurate) {
  const double a = 1e-7;
  const double pred[] = {std::cos(a), std::sin(a)};
  const double targ[] = {2, 0};
  EXPECT_NEAR(
      ilogmr::mean_angle_error(ilogmr::ConstMatrixMap(pred, 2, 1), ilogmr::ConstMatrixMap(targ, 2, 1), 0, nullptr), a,
      1e-15);
}

TEST(MeanAngleError, ZeroPredictionCountsHalfPiAndAllSkippedIsHalfPi) {
  const double pred[] = {0, 0};
  const double targ[] = {1, 1};
  EXPECT_NEAR(
      ilogmr::mean_angle_error(ilogmr::ConstMatrixMap(pred, 2, 1), ilogmr::ConstMatrixMap(targ, 2, 1), 0, nullptr),
      M_PI / 2, 1e-15);
  const double zero[] = {0, 0};
  EXPECT_NEAR(
      ilogmr::mean_angle_error(ilogmr::ConstMatrixMap(targ, 2, 1), ilogmr::ConstMatrixMap(zero, 2, 1), 1e-6, nullptr),
      M_PI / 2, 1e-15);
}

TEST(FramingWeight, PaperFormula) {
  EXPECT_DOUBLE_EQ(ilogmr::framing_weight(0.0, 0.001), 1000.0);
  EXPECT_DOUBLE_EQ(ilogmr::framing_weight(0.999, 0.001), 1.0);
  EXPECT_DOUBLE_EQ(ilogmr::framing_weight(0.2, 0.001, 1.0), ilogmr::framing_weight(0.2, 0.001));
}

TEST(FramingWeight, PowerSharpensTheRatio) {
  // (1 / (floor + E))^p: the ratio of two framings' weights is the paper's ratio to the p-th power.
  EXPECT_NEAR(ilogmr::framing_weight(0.1, 0.001, 3.0), 1.0 / (0.101 * 0.101 * 0.101), 1e-9);
  const double r1 = ilogmr::framing_weight(0.1, 0.001, 1.0) / ilogmr::framing_weight(0.3, 0.001, 1.0);
  const double r3 = ilogmr::framing_weight(0.1, 0.001, 3.0) / ilogmr::framing_weight(0.3, 0.001, 3.0);
  EXPECT_NEAR(r3, r1 * r1 * r1, 1e-9 * r3);
  EXPECT_GT(ilogmr::framing_weight(0.1, 0.001, 3.0), ilogmr::framing_weight(0.3, 0.001, 3.0));
}

}  // namespace
