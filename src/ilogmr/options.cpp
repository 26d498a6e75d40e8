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

namespace {

void check_dim(const char* field, int value, int max) {
  if (value == 0) fail(field, "set (> 0)");
  if (value < 1 || value > max) fail(field, "in [1, " + std::to_string(max) + "]" + got(value));
}

void check_framing(const Options& o, std::size_t f) {
  const auto& fr = o.framings[f];
  const std::string name = "framings[" + std::to_string(f) + "]";
  if (fr.empty()) fail(name, "non-empty");
  std::vector<bool> seen(static_cast<std::size_t>(o.state_dim), false);
  for (int d : fr) {
    if (d < 0 || d >= o.state_dim) {
      std::ostringstream s;
      s << "a list of state indices in [0, state_dim) (got " << d << " with state_dim " << o.state_dim << ")";
      fail(name, s.str());
    }
    if (seen[static_cast<std::size_t>(d)]) fail(name, "free of repeated indices" + got(d));
    seen[static_cast<std::size_t>(d)] = true;
  }
}

// kFramingOwnDims with several framings: every framing needs a dimension of its own, or its GMR
// would have no input.
void check_own_dims(const Options& o) {
  if (o.conditioning != Conditioning::kFramingOwnDims || o.framings.size() < 2) return;
  for (std::size_t f = 0; f < o.framings.size(); ++f) {
    bool own = false;
    for (int d : o.framings[f]) {
      bool in_all = true;
      for (const auto& g : o.framings) in_all = in_all && std::find(g.begin(), g.end(), d) != g.end();
      own = own || !in_all;
    }
    if (!own)
      fail("framings[" + std::to_string(f) + "]",
           "a framing with a dimension that not every framing has, under conditioning kFramingOwnDims (all its "
           "dimensions are shared)");
  }
}

void check_local_model(const Options& o) {
  if (o.num_components < 1 || o.num_components > kMaxComponents)
    fail("num_components", "in [1, " + std::to_string(kMaxComponents) + "]" + got(o.num_components));
  if (o.num_neighbors < o.num_components) {
    std::ostringstream s;
    s << ">= num_components (got " << o.num_neighbors << " < " << o.num_components << ")";
    fail("num_neighbors", s.str());
  }
  if (o.num_neighbors > kMaxNeighbors)
    fail("num_neighbors", "<= " + std::to_string(kMaxNeighbors) + got(o.num_neighbors));
  if (o.em_max_iterations < 1) fail("em_max_iterations", ">= 1" + got(o.em_max_iterations));
  if (o.em_max_iterations_warm < 1) fail("em_max_iterations_warm", ">= 1" + got(o.em_max_iterations_warm));
  if (!(o.em_tolerance >= 0.0) || !std::isfinite(o.em_tolerance))
    fail("em_tolerance", "finite and >= 0" + got(o.em_tolerance));
  if (o.kmeans_iterations < 0) fail("kmeans_iterations", ">= 0" + got(o.kmeans_iterations));
  if (!(o.covariance_regularization >= 0.0) || !std::isfinite(o.covariance_regularization))
    fail("covariance_regularization", "finite and >= 0" + got(o.covariance_regularization));
}

void check_weights_and_store(const Options& o) {
  if (o.conditioning != Conditioning::kAllDims && o.conditioning != Conditioning::kFramingOwnDims)
    fail("conditioning", "kAllDims or kFramingOwnDims" + got(static_cast<int>(o.conditioning)));
  if (!(o.framing_error_floor > 0.0) || !std::isfinite(o.framing_error_floor))
    fail("framing_error_floor", "finite and > 0" + got(o.framing_error_floor));
  if (o.framing_error_memory < 0) fail("framing_error_memory", ">= 0" + got(o.framing_error_memory));
  if (o.framing_error_every < 1) fail("framing_error_every", ">= 1" + got(o.framing_error_every));
  if (!(o.framing_weight_power >= 0.0) || !std::isfinite(o.framing_weight_power))
    fail("framing_weight_power", "finite and >= 0" + got(o.framing_weight_power));
  if (!(o.framing_goal_floor > 0.0) || !std::isfinite(o.framing_goal_floor))
    fail("framing_goal_floor", "finite and > 0" + got(o.framing_goal_floor));
  if (!(o.state_unit >= 0.0) || !std::isfinite(o.state_unit)) fail("state_unit", "finite and >= 0" + got(o.state_unit));
  if (!(o.output_unit >= 0.0) || !std::isfinite(o.output_unit))
    fail("output_unit", "finite and >= 0" + got(o.output_unit));
  if (!(o.context_radius >= 0.0) || !std::isfinite(o.context_radius))
    fail("context_radius", "finite and >= 0" + got(o.context_radius));
  if (o.capacity < 1 || o.capacity > static_cast<std::size_t>(std::numeric_limits<std::uint32_t>::max()))
    fail("capacity", "in [1, 2^32 - 1]" + got(o.capacity));
  if (o.brute_force_tail < 0) fail("brute_force_tail", ">= 0" + got(o.brute_force_tail));
}

}  // namespace

void Options::validate() const {
  check_dim("state_dim", state_dim, kMaxStateDim);
  check_dim("output_dim", output_dim, kMaxOutputDim);
  check_local_model(*this);
  if (framings.size() > static_cast<std::size_t>(kMaxFramings))
    fail("framings", "at most " + std::to_string(kMaxFramings) + " framings" + got(framings.size()));
  for (std::size_t f = 0; f < framings.size(); ++f) check_framing(*this, f);
  check_weights_and_store(*this);
  check_own_dims(*this);
}

}  // namespace ilogmr
