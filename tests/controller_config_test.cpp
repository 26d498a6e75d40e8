// Configuration: file + flags, precedence, validation (src/controller/config.hpp).
#include "controller/config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "controller_test_util.hpp"
#include "ilogmr/controller_mode_t.hpp"

namespace {

using ilogmr::controller::ControllerConfig;
using ilogmr::controller::FramingSet;
using ilogmr::controller::parse_command_line;
using ilogmr::controller::ParseResult;

ParseResult parse(std::vector<std::string> args, ControllerConfig& c) {
  args.insert(args.begin(), "ilogmr-controller");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return parse_command_line(static_cast<int>(argv.size()), argv.data(), c);
}

void write(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

TEST(ControllerConfig, DefaultsAreThePapersAndValid) {
  ControllerConfig c;
  ASSERT_TRUE(parse({}, c).run);
  EXPECT_EQ(c.url, ilogmr::channels::kDefaultUrl);
  EXPECT_EQ(c.rate_hz, 100.0);
  EXPECT_EQ(c.neighbors, ilogmr::Options{}.num_neighbors);
  EXPECT_EQ(c.model_options().covariance_regularization, ilogmr::Options{}.covariance_regularization);
  EXPECT_EQ(c.components, 2);
  EXPECT_EQ(c.framings, FramingSet::kPaper);
  EXPECT_EQ(c.initial_mode, ilogmr::controller_mode_t::IDLE);
  EXPECT_FALSE(c.lockstep);
  EXPECT_EQ(c.watchdog_timeout_us(), 30000) << "3 periods at 100 Hz";
  const auto o = c.model_options();
  EXPECT_EQ(o.state_dim, 8);
  EXPECT_EQ(o.output_dim, 2);
  EXPECT_EQ(o.framings, ilogmr::arm::paper_framings());
  EXPECT_EQ(o.framing_error_memory, ilogmr::Options{}.framing_error_memory);
  EXPECT_EQ(o.framing_weight_power, ilogmr::Options{}.framing_weight_power);
  EXPECT_EQ(o.density_weighting, ilogmr::Options{}.density_weighting);
  EXPECT_EQ(o.density_weight_power, ilogmr::Options{}.density_weight_power);
  EXPECT_EQ(c.effective_limits().lookahead_s, 0.01);
  EXPECT_EQ(c.limits.max_speed, ilogmr::scene::kMaxHandSpeed);
}

TEST(ControllerConfig, FileThenFlagsOverride) {
  ctltest::TempDir dir;
  const std::string file = dir.file("ctl.toml");
  write(file,
        "# controller settings\n"
        "rate = 250\n"
        "mode = \"reproduce\"\n"
        "framings = \"all\"\n"
        "neighbors = 120\n"
        "error-memory = 0\n"
        "weight-power = 1\n"
        "density = \"absolute\"\n"
        "density-power = 2\n"
        "lockstep = true\n"
        "workspace = [-0.5, 0.2, 0.5, 1.1]\n"
        "url = \"memq://\"\n");
  ControllerConfig c;
  const auto r = parse({"--config", file, "--neighbors", "150", "--max-speed", "0.4"}, c);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_EQ(c.config_file, file);
  EXPECT_EQ(c.rate_hz, 250.0);
  EXPECT_EQ(c.initial_mode, ilogmr::controller_mode_t::REPRODUCE);
  EXPECT_EQ(c.framings, FramingSet::kAll);
  EXPECT_EQ(c.model_options().framings, ilogmr::arm::all_dims_framing());
  EXPECT_EQ(c.neighbors, 150) << "the flag overrides the file";
  EXPECT_EQ(c.model_options().framing_error_memory, 0) << "the paper's per-tick weights, from the file";
  EXPECT_EQ(c.model_options().framing_weight_power, 1.0) << "the paper's w_f = 1 / (0.001 + E_f), from the file";
  EXPECT_EQ(c.model_options().density_weighting, ilogmr::DensityWeighting::kAbsolute);
  EXPECT_EQ(c.model_options().density_weight_power, 2.0);
  EXPECT_TRUE(c.lockstep);
  EXPECT_EQ(c.url, "memq://");
  EXPECT_EQ(c.limits.max_speed, 0.4);
  EXPECT_EQ(c.limits.workspace_min[0], -0.5);
  EXPECT_EQ(c.limits.workspace_max[1], 1.1);
  EXPECT_EQ(c.watchdog_timeout_us(), 12000) << "3 periods at 250 Hz";
}

TEST(ControllerConfig, UnknownKeyInFileIsAnError) {
  ctltest::TempDir dir;
  const std::string file = dir.file("bad.toml");
  write(file, "rat = 200\n");
  ControllerConfig c;
  const auto r = parse({"--config", file}, c);
  EXPECT_FALSE(r.run);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.message.find("rat"), std::string::npos) << r.message;
}

TEST(ControllerConfig, MissingFileIsAnError) {
  ControllerConfig c;
  const auto r = parse({"--config", "/nonexistent/ctl.toml"}, c);
  EXPECT_FALSE(r.run);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.message.find("/nonexistent/ctl.toml"), std::string::npos) << r.message;
}

TEST(ControllerConfig, InvalidValuesNameTheField) {
  struct Case {
    std::vector<std::string> args;
    std::string field;
  };
  const std::vector<Case> cases = {
      {{"--rate", "0"}, "rate_hz"},
      {{"--rate", "5000"}, "rate_hz"},
      {{"--components", "0"}, "components"},
      {{"--components", "3", "--neighbors", "2"}, "neighbors"},
      {{"--max-speed", "-1"}, "max_speed"},
      {{"--workspace", "1", "0", "-1", "2"}, "workspace"},
      {{"--sched-fifo", "120"}, "sched_fifo"},
      {{"--status-rate", "0"}, "status_hz"},
      {{"--error-memory", "-1"}, "error_memory"},
      {{"--weight-power", "0"}, "weight_power"},
      {{"--density-power", "-1"}, "density_power"},
  };
  for (const auto& k : cases) {
    ControllerConfig c;
    const auto r = parse(k.args, c);
    EXPECT_FALSE(r.run) << k.args[0];
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.message.find(k.field), std::string::npos) << r.message;
  }
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--mode", "dance"}, {"--density", "sometimes"}}) {
    ControllerConfig c;
    const auto r = parse(args, c);
    EXPECT_FALSE(r.run) << args[0];
    EXPECT_NE(r.exit_code, 0) << args[0];
    EXPECT_NE(r.message.find(args[1]), std::string::npos) << r.message;
  }
}

TEST(ControllerConfig, HelpExitsZeroWithText) {
  ControllerConfig c;
  const auto r = parse({"--help"}, c);
  EXPECT_FALSE(r.run);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--url", "--store", "--rate", "--lockstep", "--mode", "--framings", "--neighbors",
                           "--components", "--mlockall", "--sched-fifo", "--debug-allocate-in-tick", "--config",
                           "--watchdog-ms", "--output-url"}) {
    EXPECT_NE(r.message.find(flag), std::string::npos) << flag;
  }
}

TEST(ControllerConfig, TheShippedExampleParses) {
  ControllerConfig c;
  const auto r = parse({"--config", std::string(ILOGMR_SOURCE_DIR) + "/src/controller/controller.example.toml"}, c);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_EQ(c.initial_mode, ilogmr::controller_mode_t::REPRODUCE);
  EXPECT_EQ(c.url, ilogmr::channels::kDefaultUrl);
  EXPECT_EQ(c.neighbors, 500);
  EXPECT_EQ(c.covariance_regularization, 1e-4);
  EXPECT_EQ(c.limits.workspace_max[1], 1.30);
  EXPECT_FALSE(c.lockstep);
}

TEST(ControllerConfig, WatchdogFlagOverridesThreePeriods) {
  ControllerConfig c;
  ASSERT_TRUE(parse({"--lockstep", "--watchdog-ms", "500"}, c).run);
  EXPECT_EQ(c.watchdog_timeout_us(), 500000);
}

}  // namespace
