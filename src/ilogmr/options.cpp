#include "ilogmr/options.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ilogmr {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& constraint) {
  throw std::invalid_argument("Options::" + field + " must be " + constraint);
}

template <typename T>
std::string got(const T& v) {
  std::ostringstream s;
  s << " (got " << v << ")";
  return s.str();
}

}  // namespace

std::vector<std::vector<int>> Options::effective_framings() const {
  if (!framings.empty()) return framings;
  std::vector<int> all(static_cast<std::size_t>(state_dim > 0 ? state_dim : 0));
  for (int d = 0; d < state_dim; ++d) all[static_cast<std::size_t>(d)] = d;
  return {all};
}

void Options::validate() const {
  if (state_dim < 1 || state_dim > kMaxStateDim)
    fail("state_dim", "in [1, " + std::to_string(kMaxStateDim) + "]" + got(state_dim));
  if (output_dim < 1 || output_dim > kMaxOutputDim)
    fail("output_dim", "in [1, " + std::to_string(kMaxOutputDim) + "]" + got(output_dim));
  if (num_components < 1 || num_components > kMaxComponents)
    fail("num_components", "in [1, " + std::to_string(kMaxComponents) + "]" + got(num_components));
  if (num_neighbors < num_components) {
    std::ostringstream s;
    s << ">= num_components (got " << num_neighbors << " < " << num_components << ")";
    fail("num_neighbors", s.str());
  }
  if (num_neighbors > kMaxNeighbors)
    fail("num_neighbors", "<= " + std::to_string(kMaxNeighbors) + got(num_neighbors));
  if (framings.size() > static_cast<std::size_t>(kMaxFramings))
    fail("framings", "at most " + std::to_string(kMaxFramings) + " framings" + got(framings.size()));
  for (std::size_t f = 0; f < framings.size(); ++f) {
    const auto& fr = framings[f];
    const std::string name = "framings[" + std::to_string(f) + "]";
    if (fr.empty()) fail(name, "non-empty");
    std::vector<bool> seen(static_cast<std::size_t>(state_dim), false);
    for (int d : fr) {
      if (d < 0 || d >= state_dim) {
        std::ostringstream s;
        s << "a list of state indices in [0, state_dim) (got " << d << " with state_dim " << state_dim
          << ")";
        fail(name, s.str());
      }
      if (seen[static_cast<std::size_t>(d)]) fail(name, "free of repeated indices" + got(d));
      seen[static_cast<std::size_t>(d)] = true;
    }
  }
  if (em_max_iterations < 1) fail("em_max_iterations", ">= 1" + got(em_max_iterations));
  if (em_max_iterations_warm < 1) fail("em_max_iterations_warm", ">= 1" + got(em_max_iterations_warm));
  if (!(em_tolerance >= 0.0) || !std::isfinite(em_tolerance))
    fail("em_tolerance", "finite and >= 0" + got(em_tolerance));
  if (kmeans_iterations < 0) fail("kmeans_iterations", ">= 0" + got(kmeans_iterations));
  if (!(covariance_regularization >= 0.0) || !std::isfinite(covariance_regularization))
    fail("covariance_regularization", "finite and >= 0" + got(covariance_regularization));
  if (conditioning != Conditioning::kFramingDims && conditioning != Conditioning::kAllDims &&
      conditioning != Conditioning::kFramingOwnDims)
    fail("conditioning", "kFramingDims, kAllDims or kFramingOwnDims" + got(static_cast<int>(conditioning)));
  if (conditioning == Conditioning::kFramingOwnDims && framings.size() > 1) {
    // Every framing needs a dimension of its own, or its GMR would have no input.
    for (std::size_t f = 0; f < framings.size(); ++f) {
      bool own = false;
      for (int d : framings[f]) {
        bool in_all = true;
        for (const auto& g : framings) in_all = in_all && std::find(g.begin(), g.end(), d) != g.end();
        own = own || !in_all;
      }
      if (!own)
        fail("framings[" + std::to_string(f) + "]",
             "a framing with a dimension that not every framing has, under conditioning kFramingOwnDims (all its dimensions are shared)");
    }
  }
  if (!(framing_error_floor > 0.0) || !std::isfinite(framing_error_floor))
    fail("framing_error_floor", "finite and > 0" + got(framing_error_floor));
  if (framing_error_memory < 0) fail("framing_error_memory", ">= 0" + got(framing_error_memory));
  if (!(framing_weight_power > 0.0) || !std::isfinite(framing_weight_power))
    fail("framing_weight_power", "finite and > 0" + got(framing_weight_power));
  if (density_weighting != DensityWeighting::kOff && density_weighting != DensityWeighting::kAbsolute &&
      density_weighting != DensityWeighting::kRelative)
    fail("density_weighting", "kOff, kAbsolute or kRelative" + got(static_cast<int>(density_weighting)));
  if (!(density_weight_power >= 0.0) || !std::isfinite(density_weight_power))
    fail("density_weight_power", "finite and >= 0" + got(density_weight_power));
  if (std::isnan(density_log_cap)) fail("density_log_cap", "a number or +inf" + got(density_log_cap));
  if (capacity < 1 || capacity > static_cast<std::size_t>(std::numeric_limits<std::uint32_t>::max()))
    fail("capacity", "in [1, 2^32 - 1]" + got(capacity));
  if (brute_force_tail < 0) fail("brute_force_tail", ">= 0" + got(brute_force_tail));
}

}  // namespace ilogmr
