#include "ilogmr/options.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "protocol/arm_features.hpp"

namespace {

std::string error_of(const ilogmr::Options& o) {
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// The library's defaults with the dimensions set (the library has no default for them).
ilogmr::Options valid() {
  ilogmr::Options o;
  o.state_dim = 8;
  o.output_dim = 2;
  return o;
}

TEST(Options, DefaultsAreValidOnceTheDimensionsAreSet) {
  ilogmr::Options o;
  EXPECT_EQ(o.state_dim, 0);
  EXPECT_EQ(o.output_dim, 0);
  EXPECT_EQ(error_of(o), "Options::state_dim must be set (> 0)");
  o.state_dim = 8;
  EXPECT_EQ(error_of(o), "Options::output_dim must be set (> 0)");
  o.output_dim = 2;
  EXPECT_NO_THROW(o.validate());
  EXPECT_EQ(o.num_components, 2);
  EXPECT_DOUBLE_EQ(o.framing_error_floor, 0.001);
  // Deviations from the paper (src/ilogmr/README.md).
  EXPECT_EQ(o.num_neighbors, 500);  // the paper: 200
  EXPECT_DOUBLE_EQ(o.covariance_regularization, 1e-4);
  EXPECT_DOUBLE_EQ(o.framing_weight_power, 2.0);
  EXPECT_EQ(o.framing_error_memory, 100);
  EXPECT_EQ(o.framing_error_every, 2);
  EXPECT_EQ(o.conditioning, ilogmr::Conditioning::kFramingOwnDims);
}

TEST(Options, ArmModelOptionsAreTheDefaultsWithTheArmsStateAndFramings) {
  const ilogmr::Options a = ilogmr::arm::model_options();
  EXPECT_EQ(a.state_dim, 8);
  EXPECT_EQ(a.output_dim, 2);
  EXPECT_EQ(a.framings, (std::vector<std::vector<int>>{{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}}));
  const ilogmr::Options d = valid();
  EXPECT_EQ(a.num_neighbors, d.num_neighbors);
  EXPECT_EQ(a.num_components, 3);  // the arm's, with the stable end (the library's: 2)
  EXPECT_TRUE(a.stable_end);
  EXPECT_FALSE(d.stable_end);
  EXPECT_TRUE(a.path_attraction);
  EXPECT_FALSE(d.path_attraction);
  EXPECT_TRUE(a.local_speed_cap);
  EXPECT_FALSE(d.local_speed_cap);
  EXPECT_TRUE(a.bounded_extrapolation);
  EXPECT_FALSE(d.bounded_extrapolation);
  EXPECT_EQ(a.state_unit, ilogmr::arm::kStateUnit);
  EXPECT_EQ(a.output_unit, ilogmr::arm::kOutputUnit);
  EXPECT_EQ(d.state_unit, 0.0);
  EXPECT_EQ(d.output_unit, 0.0);
  EXPECT_EQ(a.covariance_regularization, d.covariance_regularization);
  EXPECT_EQ(a.conditioning, d.conditioning);
  EXPECT_EQ(a.framing_error_memory, d.framing_error_memory);
  EXPECT_EQ(a.framing_error_every, d.framing_error_every);
  EXPECT_EQ(a.framing_weight_power, d.framing_weight_power);
  EXPECT_EQ(a.warm_start, d.warm_start);
  EXPECT_NO_THROW(a.validate());
}

TEST(Options, EffectiveFramingsDefaultToAllDimensions) {
  ilogmr::Options o;
  o.state_dim = 3;
  const auto f = o.effective_framings();
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0], (std::vector<int>{0, 1, 2}));
  o.framings = {{2}, {0, 1}};
  EXPECT_EQ(o.effective_framings(), o.framings);
}

TEST(Options, ErrorsNameFieldAndConstraint) {
  const ilogmr::Options base = valid();
  ilogmr::Options o = base;
  o.num_neighbors = 1;
  EXPECT_EQ(error_of(o), "Options::num_neighbors must be >= num_components (got 1 < 2)");

  o = base;
  o.state_dim = 33;
  EXPECT_EQ(error_of(o), "Options::state_dim must be in [1, 32] (got 33)");
  o.state_dim = -1;
  EXPECT_EQ(error_of(o), "Options::state_dim must be in [1, 32] (got -1)");
  o = base;
  o.output_dim = 9;
  EXPECT_NE(error_of(o).find("Options::output_dim"), std::string::npos);
  o = base;
  o.num_components = 0;
  EXPECT_NE(error_of(o).find("Options::num_components"), std::string::npos);
  o = base;
  o.framings = {{0, 1}, {8}};
  EXPECT_NE(error_of(o).find("Options::framings[1] must be a list of state indices in [0, state_dim)"),
            std::string::npos)
      << error_of(o);
  o = base;
  o.framings = {{}};
  EXPECT_NE(error_of(o).find("Options::framings[0] must be non-empty"), std::string::npos);
  o = base;
  o.framings = {{1, 1}};
  EXPECT_NE(error_of(o).find("repeated"), std::string::npos);
  o = base;
  o.framings = {{0}, {1}, {2}, {3}, {4}, {5}, {6}, {7}, {0, 1}};
  EXPECT_NE(error_of(o).find("Options::framings must be at most 8 framings (got 9)"), std::string::npos) << error_of(o);
  o = base;
  o.em_max_iterations = 0;
  EXPECT_NE(error_of(o).find("Options::em_max_iterations must be >= 1"), std::string::npos);
  o = base;
  o.em_max_iterations_warm = 0;
  EXPECT_NE(error_of(o).find("Options::em_max_iterations_warm must be >= 1"), std::string::npos);
  o = base;
  o.em_tolerance = -1;
  EXPECT_NE(error_of(o).find("Options::em_tolerance"), std::string::npos);
  o = base;
  o.covariance_regularization = std::nan("");
  EXPECT_NE(error_of(o).find("Options::covariance_regularization"), std::string::npos);
  o = base;
  o.conditioning = static_cast<ilogmr::Conditioning>(7);
  EXPECT_NE(error_of(o).find("Options::conditioning must be kAllDims or kFramingOwnDims (got 7)"), std::string::npos);
  o = base;
  o.framing_error_floor = 0;
  EXPECT_NE(error_of(o).find("Options::framing_error_floor must be finite and > 0"), std::string::npos);
  o = base;
  o.framing_error_memory = -1;
  EXPECT_NE(error_of(o).find("Options::framing_error_memory must be >= 0 (got -1)"), std::string::npos);
  o = base;
  o.framing_error_every = 0;
  EXPECT_NE(error_of(o).find("Options::framing_error_every must be >= 1 (got 0)"), std::string::npos);
  o = base;
  o.framing_weight_power = -1;
  EXPECT_NE(error_of(o).find("Options::framing_weight_power must be finite and >= 0 (got -1)"), std::string::npos);
  o.framing_weight_power = std::numeric_limits<double>::infinity();
  EXPECT_NE(error_of(o).find("Options::framing_weight_power must be finite and >= 0"), std::string::npos);
  o.framing_weight_power = 0;  // equal weights
  EXPECT_EQ(error_of(o), "");
  o = base;
  o.capacity = 0;
  EXPECT_NE(error_of(o).find("Options::capacity"), std::string::npos);
  o = base;
  o.brute_force_tail = -1;
  EXPECT_NE(error_of(o).find("Options::brute_force_tail"), std::string::npos);
  o = base;  // kFramingOwnDims: {6, 7} is in every framing, so framings[1] would have no GMR input
  o.framings = {{0, 1, 6, 7}, {6, 7}};
  o.conditioning = ilogmr::Conditioning::kFramingOwnDims;
  EXPECT_NE(error_of(o).find("Options::framings[1] must be a framing with a dimension that not every framing has"),
            std::string::npos);
  o.conditioning = ilogmr::Conditioning::kAllDims;  // every framing conditions on all dimensions
  EXPECT_NO_THROW(o.validate());
  o.framings = {{6, 7}};  // a single framing keeps all its dimensions
  o.conditioning = ilogmr::Conditioning::kFramingOwnDims;
  EXPECT_NO_THROW(o.validate());
  o = base;
  o.kmeans_iterations = -1;
  EXPECT_NE(error_of(o).find("Options::kmeans_iterations"), std::string::npos);
}

}  // namespace
