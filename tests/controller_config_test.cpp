// Configuration: file + flags, precedence, validation (src/controller/config.hpp).
#include "controller/config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "controller_test_util.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "protocol/arm_features.hpp"

namespace {

using ilogmr::controller::ControllerConfig;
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

// Names of the Options fields (those the controller's flags and keys set) in which a and b differ.
std::vector<std::string> differing_fields(const ilogmr::Options& a, const ilogmr::Options& b) {
  std::vector<std::string> d;
  const auto check = [&d](bool same, const char* name) {
    if (!same) d.push_back(name);
  };
  check(a.state_dim == b.state_dim, "state_dim");
  check(a.output_dim == b.output_dim, "output_dim");
  check(a.framings == b.framings, "framings");
  check(a.num_neighbors == b.num_neighbors, "num_neighbors");
  check(a.num_components == b.num_components, "num_components");
  check(a.covariance_regularization == b.covariance_regularization, "covariance_regularization");
  check(a.conditioning == b.conditioning, "conditioning");
  check(a.framing_error_memory == b.framing_error_memory, "framing_error_memory");
  check(a.framing_error_every == b.framing_error_every, "framing_error_every");
  check(a.framing_weight_power == b.framing_weight_power, "framing_weight_power");
  check(a.em_max_iterations == b.em_max_iterations, "em_max_iterations");
  check(a.em_max_iterations_warm == b.em_max_iterations_warm, "em_max_iterations_warm");
  check(a.em_tolerance == b.em_tolerance, "em_tolerance");
  check(a.warm_start == b.warm_start, "warm_start");
  check(a.stable_end == b.stable_end, "stable_end");
  check(a.path_attraction == b.path_attraction, "path_attraction");
  check(a.local_speed_cap == b.local_speed_cap, "local_speed_cap");
  check(a.bounded_extrapolation == b.bounded_extrapolation, "bounded_extrapolation");
  check(a.state_unit == b.state_unit, "state_unit");
  check(a.output_unit == b.output_unit, "output_unit");
  check(a.capacity == b.capacity, "capacity");
  return d;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

TEST(ControllerConfig, DefaultsAreTheArmsAndValid) {
  ControllerConfig c;
  ASSERT_TRUE(parse({}, c).run);
  EXPECT_EQ(c.url, ilogmr::channels::kDefaultUrl);
  EXPECT_EQ(c.rate_hz, 100.0);
  EXPECT_EQ(c.initial_mode, ilogmr::controller_mode_t::IDLE);
  EXPECT_FALSE(c.lockstep);
  EXPECT_EQ(c.watchdog_timeout_us(), 30000) << "3 periods at 100 Hz";
  EXPECT_EQ(c.model.state_dim, 8);
  EXPECT_EQ(c.model.output_dim, 2);
  EXPECT_EQ(c.model.framings, ilogmr::arm::paper_framings());
  EXPECT_EQ(joined(differing_fields(c.model, ilogmr::arm::model_options())), "") << "the arm's model";
  EXPECT_EQ(c.effective_limits().lookahead_s, 0.01);
  EXPECT_EQ(c.limits.max_speed, ilogmr::scene::kMaxHandSpeed);
}

// Each model key of the configuration file lands in its Options field (and only there).
TEST(ControllerConfig, EachModelKeySetsItsOptionsField) {
  struct Case {
    std::string line;
    std::function<void(ilogmr::Options&)> expect;  // sets the field to the value the line should give
  };
  const std::vector<Case> cases = {
      {"num-neighbors = 120", [](ilogmr::Options& o) { o.num_neighbors = 120; }},
      {"num-components = 2", [](ilogmr::Options& o) { o.num_components = 2; }},
      {"stable-end = false", [](ilogmr::Options& o) { o.stable_end = false; }},
      {"path-attraction = false", [](ilogmr::Options& o) { o.path_attraction = false; }},
      {"local-speed-cap = false", [](ilogmr::Options& o) { o.local_speed_cap = false; }},
      {"bounded-extrapolation = false", [](ilogmr::Options& o) { o.bounded_extrapolation = false; }},
      {"state-unit = 0.5", [](ilogmr::Options& o) { o.state_unit = 0.5; }},
      {"output-unit = 0.25", [](ilogmr::Options& o) { o.output_unit = 0.25; }},
      {"covariance-regularization = 0.002", [](ilogmr::Options& o) { o.covariance_regularization = 0.002; }},
      {"conditioning = \"all\"", [](ilogmr::Options& o) { o.conditioning = ilogmr::Conditioning::kAllDims; }},
      {"framing-error-memory = 0", [](ilogmr::Options& o) { o.framing_error_memory = 0; }},
      {"framing-error-every = 1", [](ilogmr::Options& o) { o.framing_error_every = 1; }},
      {"framing-weight-power = 1", [](ilogmr::Options& o) { o.framing_weight_power = 1.0; }},
      {"em-max-iterations = 7", [](ilogmr::Options& o) { o.em_max_iterations = 7; }},
      {"em-max-iterations-warm = 4", [](ilogmr::Options& o) { o.em_max_iterations_warm = 4; }},
      {"em-tolerance = 0.01", [](ilogmr::Options& o) { o.em_tolerance = 0.01; }},
      {"warm-start = false", [](ilogmr::Options& o) { o.warm_start = false; }},
      {"framings = \"all\"", [](ilogmr::Options& o) { o.framings = ilogmr::arm::all_dims_framing(); }},
      {"capacity = 5000", [](ilogmr::Options& o) { o.capacity = 5000; }},
  };
  ctltest::TempDir dir;
  for (const auto& k : cases) {
    const std::string file = dir.file("model.toml");
    write(file, k.line + "\n");
    ControllerConfig c;
    const auto r = parse({"--config", file}, c);
    ASSERT_TRUE(r.run) << k.line << ": " << r.message;
    ilogmr::Options want = ilogmr::arm::model_options();
    k.expect(want);
    ASSERT_EQ(differing_fields(want, ilogmr::arm::model_options()).size(), 1u) << k.line << ": not a default value";
    EXPECT_EQ(joined(differing_fields(c.model, want)), "") << k.line;
  }
}

TEST(ControllerConfig, FileThenFlagsOverride) {
  ctltest::TempDir dir;
  const std::string file = dir.file("ctl.toml");
  write(file,
        "# controller settings\n"
        "rate = 250\n"
        "mode = \"reproduce\"\n"
        "framings = \"all\"\n"
        "num-neighbors = 120\n"
        "framing-error-memory = 0\n"
        "framing-weight-power = 1\n"
        "lockstep = true\n"
        "workspace = [-0.5, 0.2, 0.5, 1.1]\n"
        "url = \"memq://\"\n");
  ControllerConfig c;
  const auto r = parse({"--config", file, "--num-neighbors", "150", "--max-speed", "0.4"}, c);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_EQ(c.config_file, file);
  EXPECT_EQ(c.rate_hz, 250.0);
  EXPECT_EQ(c.initial_mode, ilogmr::controller_mode_t::REPRODUCE);
  EXPECT_EQ(c.model.framings, ilogmr::arm::all_dims_framing());
  EXPECT_EQ(c.model.num_neighbors, 150) << "the flag overrides the file";
  EXPECT_EQ(c.model.framing_error_memory, 0) << "the paper's per-tick weights, from the file";
  EXPECT_EQ(c.model.framing_weight_power, 1.0) << "the paper's w_f = 1 / (0.001 + E_f), from the file";
  EXPECT_TRUE(c.lockstep);
  EXPECT_EQ(c.url, "memq://");
  EXPECT_EQ(c.limits.max_speed, 0.4);
  EXPECT_EQ(c.limits.workspace_min[0], -0.5);
  EXPECT_EQ(c.limits.workspace_max[1], 1.1);
  EXPECT_EQ(c.watchdog_timeout_us(), 12000) << "3 periods at 250 Hz";
}

// A misspelt key, and the keys of the deleted density weighting, are errors, not ignored.
TEST(ControllerConfig, UnknownKeyInFileIsAnError) {
  ctltest::TempDir dir;
  for (const char* key : {"rat", "density", "density-power"}) {
    const std::string file = dir.file("bad.toml");
    write(file, std::string(key) + " = 2\n");
    ControllerConfig c;
    const auto r = parse({"--config", file}, c);
    EXPECT_FALSE(r.run) << key;
    EXPECT_NE(r.exit_code, 0) << key;
    EXPECT_NE(r.message.find(key), std::string::npos) << r.message;
  }
}

TEST(ControllerConfig, TaskSpaceFileSetsTheFramings) {
  ctltest::TempDir dir;
  const std::string file = dir.file("two.json");
  write(file, R"({"dim": 2, "points": ["hand", "start", "base", "object"], "controlled": "hand",
    "state": ["hand - start", "hand - base", "hand - object", "object - base"],
    "framings": [{"name": "start", "vectors": ["hand - start", "hand - base", "object - base"]},
                 {"name": "object", "vectors": ["hand - object"]}]})");
  ControllerConfig c;
  const auto r = parse({"--task-space", file}, c);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_EQ(c.model.framings, (std::vector<std::vector<int>>{{0, 1, 2, 3, 6, 7}, {4, 5}}));
  EXPECT_EQ(c.model.state_dim, ilogmr::arm::kStateDim);
  ControllerConfig shipped;
  ASSERT_TRUE(
      parse({"--task-space", std::string(ILOGMR_SOURCE_DIR) + "/src/protocol/task_spaces/arm.json"}, shipped).run);
  EXPECT_EQ(shipped.model.framings, ilogmr::arm::paper_framings());
}

// Until issue 16 a space whose state was not the arm's was refused; now it takes the generic path
// (task_state_t in, task_command_t out) with the space's dims and framings.
TEST(ControllerConfig, TaskSpaceOtherThanTheArmsTakesTheGenericPath) {
  ctltest::TempDir dir;
  const std::string file = dir.file("other.json");
  write(file, R"({"dim": 2, "points": ["hand", "start", "base", "object"], "controlled": "hand",
    "state": ["hand - object", "hand - start", "hand - base", "object - base"],
    "framings": [{"name": "all", "vectors": ["hand - object", "hand - start", "hand - base", "object - base"]}]})");
  ControllerConfig c;
  auto r = parse({"--task-space", file}, c);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_TRUE(c.generic) << "a reordered state is not arm_state_t's";
  EXPECT_EQ(c.model.state_dim, 8);
  EXPECT_EQ(c.command_dim(), 2);
  write(file, "{\"dim\": 3}");
  r = parse({"--task-space", file}, c);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find(file + ": /points: missing"), std::string::npos) << r.message;
  r = parse({"--task-space", file, "--framings", "all"}, c);
  EXPECT_EQ(r.exit_code, 2) << "--task-space and --framings exclude each other";
}

TEST(ControllerConfig, Hand3dIsGenericWithA3dWorkspace) {
  const std::string hand3d = std::string(ILOGMR_SOURCE_DIR) + "/src/protocol/task_spaces/hand3d.json";
  ControllerConfig c;
  auto r = parse({"--task-space", hand3d}, c);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_TRUE(c.generic);
  EXPECT_EQ(c.model.state_dim, 12);
  EXPECT_EQ(c.model.output_dim, 3);
  EXPECT_EQ(c.model.framings.size(), 3u);
  EXPECT_EQ(c.command_dim(), 3);
  EXPECT_EQ(c.limits.workspace3_min, ilogmr::scene3d::kWorkspaceMin) << "the 3-D default box";
  EXPECT_EQ(c.space.points[static_cast<std::size_t>(c.space.controlled)], "hand");
  ControllerConfig box;
  r = parse({"--task-space", hand3d, "--workspace", "-2", "-2", "-1", "2", "2", "3"}, box);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_EQ(box.limits.workspace3_min, (std::array<double, 3>{-2, -2, -1}));
  EXPECT_EQ(box.limits.workspace3_max, (std::array<double, 3>{2, 2, 3}));
  ControllerConfig bad;
  r = parse({"--task-space", hand3d, "--workspace", "-2", "-2", "2", "2"}, bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("workspace: a 3-D task space takes 6 values"), std::string::npos) << r.message;
  r = parse({"--task-space", hand3d, "--workspace", "-2", "-2", "1", "2", "2", "0"}, bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("workspace3_min must be < workspace3_max"), std::string::npos) << r.message;
  ControllerConfig arm6;
  r = parse({"--workspace", "-1", "0", "0", "1", "1", "1"}, arm6);
  EXPECT_EQ(r.exit_code, 2) << "the arm takes 4 values";
  EXPECT_NE(r.message.find("workspace: a 2-D task space takes 4 values"), std::string::npos) << r.message;
  ControllerConfig alone;
  r = parse({"--task-state"}, alone);
  EXPECT_EQ(r.exit_code, 2) << "--task-state needs --task-space";
  ControllerConfig arm;
  r = parse({"--task-space", std::string(ILOGMR_SOURCE_DIR) + "/src/protocol/task_spaces/arm.json", "--task-state"},
            arm);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_TRUE(arm.generic) << "--task-state: the arm's space over task_state_t";
  EXPECT_EQ(arm.model.framings, ilogmr::arm::paper_framings());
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
      {{"--capacity", "100000000"}, "capacity"},
      {{"--max-speed", "-1"}, "max_speed"},
      {{"--workspace", "1", "0", "-1", "2"}, "workspace"},
      {{"--sched-fifo", "120"}, "sched_fifo"},
      {{"--status-rate", "0"}, "status_hz"},
  };
  for (const auto& k : cases) {
    ControllerConfig c;
    const auto r = parse(k.args, c);
    EXPECT_FALSE(r.run) << k.args[0];
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.message.find(k.field), std::string::npos) << r.message;
  }
  // The model's constraints are Options::validate()'s, with its message.
  const std::vector<Case> model_cases = {
      {{"--num-components", "0"}, "Options::num_components"},
      {{"--num-components", "3", "--num-neighbors", "2"}, "Options::num_neighbors"},
      {{"--framing-error-memory", "-1"}, "Options::framing_error_memory"},
      {{"--framing-error-every", "0"}, "Options::framing_error_every"},
      {{"--framing-weight-power", "-1"}, "Options::framing_weight_power"},
      {{"--covariance-regularization", "-1"}, "Options::covariance_regularization"},
      {{"--em-max-iterations", "0"}, "Options::em_max_iterations"},
      {{"--capacity", "0"}, "Options::capacity"},
  };
  for (const auto& k : model_cases) {
    ControllerConfig c;
    const auto r = parse(k.args, c);
    EXPECT_FALSE(r.run) << k.args[0];
    EXPECT_NE(r.exit_code, 0) << k.args[0];
    EXPECT_NE(r.message.find(k.field), std::string::npos) << r.message;
  }
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--mode", "dance"}, {"--conditioning", "framing"}, {"--framings", "some"}}) {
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
  for (const char* flag : {"--url",
                           "--store",
                           "--rate",
                           "--lockstep",
                           "--mode",
                           "--framings",
                           "--num-neighbors",
                           "--num-components",
                           "--covariance-regularization",
                           "--conditioning",
                           "--framing-error-memory",
                           "--framing-error-every",
                           "--framing-weight-power",
                           "--em-max-iterations",
                           "--warm-start",
                           "--capacity",
                           "--mlockall",
                           "--sched-fifo",
                           "--debug-allocate-in-tick",
                           "--config",
                           "--watchdog-ms",
                           "--output-url"}) {
    EXPECT_NE(r.message.find(flag), std::string::npos) << flag;
  }
}

TEST(ControllerConfig, TheShippedExampleParses) {
  ControllerConfig c;
  const auto r = parse({"--config", std::string(ILOGMR_SOURCE_DIR) + "/src/controller/controller.example.toml"}, c);
  ASSERT_TRUE(r.run) << r.message;
  EXPECT_EQ(c.initial_mode, ilogmr::controller_mode_t::REPRODUCE);
  EXPECT_EQ(c.url, ilogmr::channels::kDefaultUrl);
  EXPECT_EQ(joined(differing_fields(c.model, ilogmr::arm::model_options())), "")
      << "the example's model values are the defaults";
  EXPECT_EQ(c.limits.workspace_max[1], 1.30);
  EXPECT_FALSE(c.lockstep);
}

// Every usage error exits 2, CLI11's own errors (103-110) included; --help and --version exit 0.
TEST(ControllerConfig, EveryUsageErrorExitsTwo) {
  ctltest::TempDir dir;
  const std::string misspelt = dir.file("misspelt.toml");
  write(misspelt, "rat = 200\n");
  const std::string non_numeric = dir.file("non_numeric.toml");
  write(non_numeric, "rate = \"fast\"\n");
  const std::vector<std::vector<std::string>> cases = {
      {"--config", "/nonexistent/ctl.toml"},  // CLI11: 103 (FileError)
      {"--config", misspelt},                 // CLI11: 109 (ExtrasError / ConfigError)
      {"--config", non_numeric},              // CLI11: 105 (ConversionError)
      {"--rate", "abc"},                      // CLI11: 105
      {"--no-such-flag"},                     // CLI11: 109 (ExtrasError)
      {"--workspace", "1", "2"},              // CLI11: 107 (ArgumentMismatch)
      {"--mode", "dance"},                    // CLI11: 105 (ValidationError)
      {"--rate", "0"},                        // the controller's own check
      {"--num-components", "0"},              // Options::validate()
  };
  for (const auto& args : cases) {
    ControllerConfig c;
    const auto r = parse(args, c);
    EXPECT_FALSE(r.run) << args[0];
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << (args.size() > 1 ? args[1] : "") << ": " << r.message;
    EXPECT_FALSE(r.message.empty()) << args[0];
  }
}

TEST(ControllerConfig, VersionExitsZeroWithTheProjectVersion) {
  ControllerConfig c;
  const auto r = parse({"--version"}, c);
  EXPECT_FALSE(r.run);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.message.rfind("ilogmr-controller ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find_first_of("0123456789"), std::string::npos) << r.message;
}

TEST(ControllerConfig, AllowEmptyStoreIsOffByDefault) {
  ControllerConfig c;
  ASSERT_TRUE(parse({}, c).run);
  EXPECT_FALSE(c.allow_empty_store);
  ASSERT_TRUE(parse({"--allow-empty-store"}, c).run);
  EXPECT_TRUE(c.allow_empty_store);
}

// ttl=1 or more: the packets leave the host; LCM has no authentication.
TEST(ControllerConfig, UrlWithTtlAboveZeroIsWarnedAbout) {
  using ilogmr::controller::url_leaves_host_warning;
  for (const char* url :
       {"udpm://239.255.76.67:7667?ttl=1", "udpm://239.255.76.67:7667?recv_buf_size=2097152&ttl=32"}) {
    const std::string w = url_leaves_host_warning(url);
    EXPECT_NE(w.find("leave this host"), std::string::npos) << url << ": " << w;
    EXPECT_NE(w.find("no authentication"), std::string::npos) << url << ": " << w;
    EXPECT_NE(w.find(url), std::string::npos) << w;
  }
  for (const char* url : {"udpm://239.255.76.67:7667?ttl=0", "udpm://239.255.76.67:7667",
                          "udpm://239.255.76.67:7667?ttl=00", "memq://", "file:///tmp/x.lcmlog?mode=r", ""}) {
    EXPECT_EQ(url_leaves_host_warning(url), "") << url;
  }
}

TEST(ControllerConfig, WatchdogFlagOverridesThreePeriods) {
  ControllerConfig c;
  ASSERT_TRUE(parse({"--lockstep", "--watchdog-ms", "500"}, c).run);
  EXPECT_EQ(c.watchdog_timeout_us(), 500000);
}

}  // namespace
