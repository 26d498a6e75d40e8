#include "ilogmr/options.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <stdexcept>
#include <string>

namespace {

std::string error_of(const ilogmr::Options& o) {
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Options, PaperDefaultsAreValid) {
  ilogmr::Options o;
  EXPECT_EQ(o.num_components, 2);
  EXPECT_DOUBLE_EQ(o.framing_error_floor, 0.001);
  // Deviations from the paper chosen by measurement (see options.hpp).
  EXPECT_EQ(o.num_neighbors, 500);  // the paper: 200
  EXPECT_DOUBLE_EQ(o.covariance_regularization, 1e-4);
  EXPECT_DOUBLE_EQ(o.framing_weight_power, 2.0);
  EXPECT_EQ(o.framing_error_memory, 100);
  EXPECT_EQ(o.conditioning, ilogmr::Conditioning::kFramingOwnDims);
  EXPECT_NO_THROW(o.validate());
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
  ilogmr::Options o;
  o.num_neighbors = 1;
  EXPECT_EQ(error_of(o), "Options::num_neighbors must be >= num_components (got 1 < 2)");

  o = {};
  o.state_dim = 0;
  EXPECT_NE(error_of(o).find("Options::state_dim must be in [1, 32]"), std::string::npos) << error_of(o);
  o = {};
  o.output_dim = 9;
  EXPECT_NE(error_of(o).find("Options::output_dim"), std::string::npos);
  o = {};
  o.num_components = 0;
  EXPECT_NE(error_of(o).find("Options::num_components"), std::string::npos);
  o = {};
  o.framings = {{0, 1}, {8}};
  EXPECT_NE(error_of(o).find("Options::framings[1] must be a list of state indices in [0, state_dim)"),
            std::string::npos)
      << error_of(o);
  o = {};
  o.framings = {{}};
  EXPECT_NE(error_of(o).find("Options::framings[0] must be non-empty"), std::string::npos);
  o = {};
  o.framings = {{1, 1}};
  EXPECT_NE(error_of(o).find("repeated"), std::string::npos);
  o = {};
  o.framings = {{0}, {1}, {2}, {3}, {4}};
  EXPECT_NE(error_of(o).find("Options::framings must be at most 4"), std::string::npos);
  o = {};
  o.em_max_iterations = 0;
  EXPECT_NE(error_of(o).find("Options::em_max_iterations must be >= 1"), std::string::npos);
  o = {};
  o.em_max_iterations_warm = 0;
  EXPECT_NE(error_of(o).find("Options::em_max_iterations_warm must be >= 1"), std::string::npos);
  o = {};
  o.em_tolerance = -1;
  EXPECT_NE(error_of(o).find("Options::em_tolerance"), std::string::npos);
  o = {};
  o.covariance_regularization = std::nan("");
  EXPECT_NE(error_of(o).find("Options::covariance_regularization"), std::string::npos);
  o = {};
  o.conditioning = static_cast<ilogmr::Conditioning>(7);
  EXPECT_NE(error_of(o).find("Options::conditioning must be kFramingDims, kAllDims or kFramingOwnDims (got 7)"), std::string::npos);
  o = {};
  o.framing_error_floor = 0;
  EXPECT_NE(error_of(o).find("Options::framing_error_floor must be finite and > 0"), std::string::npos);
  o = {};
  o.framing_error_memory = -1;
  EXPECT_NE(error_of(o).find("Options::framing_error_memory must be >= 0 (got -1)"), std::string::npos);
  o = {};
  o.framing_weight_power = 0;
  EXPECT_NE(error_of(o).find("Options::framing_weight_power must be finite and > 0 (got 0)"), std::string::npos);
  o.framing_weight_power = std::numeric_limits<double>::infinity();
  EXPECT_NE(error_of(o).find("Options::framing_weight_power must be finite and > 0"), std::string::npos);
  o = {};
  o.capacity = 0;
  EXPECT_NE(error_of(o).find("Options::capacity"), std::string::npos);
  o = {};
  o.brute_force_tail = -1;
  EXPECT_NE(error_of(o).find("Options::brute_force_tail"), std::string::npos);
  o = {};  // kFramingOwnDims: {6, 7} is in every framing, so framings[1] would have no GMR input
  o.framings = {{0, 1, 6, 7}, {6, 7}};
  o.conditioning = ilogmr::Conditioning::kFramingOwnDims;
  EXPECT_NE(error_of(o).find("Options::framings[1] must be a framing with a dimension that not every framing has"), std::string::npos);
  o.conditioning = ilogmr::Conditioning::kFramingDims;
  EXPECT_NO_THROW(o.validate());
  o.framings = {{6, 7}};  // a single framing keeps all its dimensions
  o.conditioning = ilogmr::Conditioning::kFramingOwnDims;
  EXPECT_NO_THROW(o.validate());
  o = {};
  o.kmeans_iterations = -1;
  EXPECT_NE(error_of(o).find("Options::kmeans_iterations"), std::string::npos);
  o = {};
  o.density_weighting = static_cast<ilogmr::DensityWeighting>(7);
  EXPECT_NE(error_of(o).find("Options::density_weighting"), std::string::npos);
  o = {};
  o.density_weight_power = -1.0;
  EXPECT_NE(error_of(o).find("Options::density_weight_power must be finite and >= 0"), std::string::npos);
  o = {};
  o.density_log_cap = std::nan("");
  EXPECT_NE(error_of(o).find("Options::density_log_cap"), std::string::npos);

}

}  // namespace
