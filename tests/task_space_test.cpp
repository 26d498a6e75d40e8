#include "protocol/task_space.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "protocol/arm_features.hpp"

namespace {

using ilogmr::task::arm_task_space;
using ilogmr::task::load_task_space;
using ilogmr::task::parse_task_space;
using ilogmr::task::TaskSpace;
using nlohmann::json;

std::string error_of(const std::string& text, const std::string& source = "space.json") {
  try {
    parse_task_space(text, source);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

json arm_json() { return json::parse(ilogmr::task::arm_task_space_json()); }

TEST(TaskSpace, ArmSpaceGivesTodaysStateBitForBit) {
  const TaskSpace ts = arm_task_space();
  ASSERT_EQ(ts.state_dim(), ilogmr::arm::kStateDim);
  ASSERT_EQ(ts.output_dim(), ilogmr::arm::kOutputDim);
  EXPECT_EQ(ts.framing_dims(), ilogmr::arm::paper_framings());
  const auto o = ts.model_options(), a = ilogmr::arm::model_options();
  EXPECT_EQ(o.state_dim, a.state_dim);
  EXPECT_EQ(o.output_dim, a.output_dim);
  EXPECT_EQ(o.framings, a.framings);
  EXPECT_EQ(ts.points[static_cast<std::size_t>(ts.controlled)], "hand");
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const int hand = ts.point_index("hand"), start = ts.point_index("start"), base = ts.point_index("base"),
            object = ts.point_index("object");
  for (int trial = 0; trial < 10000; ++trial) {
    double pos[4][2] = {};
    for (int c = 0; c < 2; ++c) {
      pos[hand][c] = u(rng);
      pos[start][c] = u(rng);
      pos[object][c] = u(rng);
      pos[base][c] = 0.0;  // the arm's robot frame: the base is the origin
    }
    double x[8];
    ts.make_state(&pos[0][0], x);
    const auto want = ilogmr::arm::make_state(pos[hand], pos[start], pos[object]);
    ASSERT_EQ(std::memcmp(x, want.data(), sizeof x), 0) << "trial " << trial;
  }
}

TEST(TaskSpace, ShippedFilesParse) {
  const std::string dir = ILOGMR_TASK_SPACES_DIR;
  const TaskSpace arm = load_task_space(dir + "/arm.json");
  EXPECT_EQ(arm.framing_dims(), arm_task_space().framing_dims());
  EXPECT_EQ(arm.points, arm_task_space().points);
  const TaskSpace h = load_task_space(dir + "/hand3d.json");
  EXPECT_EQ(h.dim, 3);
  EXPECT_EQ(h.state_dim(), 12);
  EXPECT_EQ(h.output_dim(), 3);
  EXPECT_EQ(h.framing_dims()[2], (std::vector<int>{6, 7, 8, 9, 10, 11}));
  const double pos[4][3] = {{1, 2, 3}, {0.5, 0.5, 0.5}, {0, 0, -1}, {2, 0, 1}};  // hand, start, base, cup
  double x[12];
  h.make_state(&pos[0][0], x);
  const double want[12] = {0.5, 1.5, 2.5, 1, 2, 4, -1, 2, 2, 2, 0, 2};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(x[i], want[i]) << i;
  const TaskSpace two = load_task_space(dir + "/two_objects.json");
  EXPECT_EQ(two.state_dim(), 12);
  EXPECT_EQ(two.framings.size(), 4u);
  EXPECT_EQ(two.framing_dims()[3], (std::vector<int>{6, 7, 8, 9, 10, 11}));
}

// One broken key at a time: the error names the source and the key, and says what is wrong.
TEST(TaskSpace, EachBadKeyIsNamed) {
  struct Case {
    const char* what;
    void (*edit)(json&);
    const char* expect;
  };
  const Case cases[] = {
      {"dim 4", [](json& j) { j["dim"] = 4; }, "space.json: /dim: must be 2 or 3 (got 4)"},
      {"dim text", [](json& j) { j["dim"] = "2"; }, "/dim: must be 2 or 3"},
      {"no points", [](json& j) { j.erase("points"); }, "space.json: /points: missing"},
      {"empty points", [](json& j) { j["points"] = json::array(); }, "/points: must be a non-empty array"},
      {"bad point name", [](json& j) { j["points"][1] = "st art"; }, "/points/1: a point name is a word"},
      {"duplicate point", [](json& j) { j["points"][3] = "hand"; }, "/points/3: duplicate point \"hand\""},
      {"unknown controlled", [](json& j) { j["controlled"] = "foot"; }, "/controlled: unknown point \"foot\""},
      {"unknown point in state", [](json& j) { j["state"][2] = "hand - objet"; },
       "/state/2: unknown point \"objet\" (points: hand, start, base, object)"},
      {"not a vector", [](json& j) { j["state"][0] = "hand"; }, "/state/0: a state vector is \"point - point\""},
      {"self vector", [](json& j) { j["state"][0] = "hand - hand"; }, "/state/0: a vector from a point to itself"},
      {"duplicate vector", [](json& j) { j["state"][1] = "hand-start"; },
       "/state/1: duplicate vector \"hand - start\""},
      {"framing vector not in state", [](json& j) { j["framings"][1]["vectors"][0] = "start - base"; },
       "/framings/1/vectors/0: \"start - base\" is not a state vector"},
      {"framing vector twice", [](json& j) { j["framings"][0]["vectors"][1] = "hand - start"; },
       "/framings/0/vectors/1: vector listed twice"},
      {"framing without name", [](json& j) { j["framings"][2].erase("name"); }, "/framings/2/name: missing"},
      {"duplicate framing", [](json& j) { j["framings"][2]["name"] = "hand-start"; },
       "/framings/2/name: duplicate framing \"hand-start\""},
      {"vector used by no framing",
       [](json& j) {
         j["framings"].erase(1);  // the only framing of "hand - base"
       },
       "/state/1: \"hand - base\" is used by no framing"},
      {"point in no vector", [](json& j) { j["points"].push_back("cup"); },
       "/points/4: point \"cup\" is in no state vector"},
      {"unknown top key", [](json& j) { j["framing"] = 1; }, "space.json: /framing: unknown key"},
      {"unknown framing key", [](json& j) { j["framings"][0]["condition"] = json::array(); },
       "/framings/0/condition: unknown key"},
      {"nine framings",
       [](json& j) {
         for (int i = 0; i < 6; ++i)
           j["framings"].push_back({{"name", "f" + std::to_string(i)}, {"vectors", {"hand - start"}}});
       },
       "/framings: 9 framings, at most 8"},
      {"not an object", [](json& j) { j = json::array(); }, "space.json: /: a task space is a JSON object"},
  };
  for (const auto& c : cases) {
    json j = arm_json();
    c.edit(j);
    const std::string e = error_of(j.dump(2));
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.what << ": got \"" << e << "\"";
  }
  EXPECT_EQ(error_of(arm_json().dump(2)), "(no error)");  // the edits above are what broke them
}

TEST(TaskSpace, BadJsonGivesTheLineAndColumn) {
  const std::string text = "{\n  \"dim\": 2,\n  \"points\": [\"hand\" \"start\"]\n}\n";
  const std::string e = error_of(text, "robot.json");
  EXPECT_EQ(e.rfind("robot.json:3:", 0), 0u) << e;
  EXPECT_NE(e.find("not JSON"), std::string::npos) << e;
}

TEST(TaskSpace, AnUnreadableFileIsNamed) {
  try {
    load_task_space("/nonexistent/space.json");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/space.json: cannot read the task space file");
  }
}

}  // namespace
