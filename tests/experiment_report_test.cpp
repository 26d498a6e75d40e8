// Tests of the experiment's results (tools/runner/analysis.cpp) and of their rendering
// (tools/runner/report.cpp) on a made-up record: the targets decide met / missed at their
// thresholds, the degradation pairs its levels, and results.json and results.md say the same.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "analysis.hpp"
#include "report.hpp"

namespace rn = ilogmr::runner;

namespace {

// Runs of one condition and task: `successes` of `count` succeed, every one with error `error`.
void add_runs(rn::ExperimentRecord& rec, const std::string& condition, int task, int level, int count, int successes,
              double error) {
  for (int i = 0; i < count; ++i) {
    rn::RunResult r;
    r.spec.run = static_cast<int>(rec.runs.size());
    r.spec.condition = condition;
    r.spec.task = task;
    r.spec.level = level;
    r.eval.error = error;
    r.eval.success = i < successes;
    r.data.num_framings = 3;
    r.data.weights = {{0.2, 0.7, 0.1, 0.0}};
    r.done = true;
    rec.runs.push_back(r);
  }
}

// Tasks 1 and 2; task 1: 19 of 20 in-area successes (0.95), 8 of 10 outside (0.80).
rn::ExperimentRecord record() {
  rn::ExperimentRecord rec;
  rec.tasks = {1, 2};
  for (int task : rec.tasks) {
    rec.refs[task].task = task;
    rec.refs[task].frame = ilogmr::metrics::relevant_frame(task);
    rec.demo_duration[task] = 3.0;
    rec.steps[task] = 300;
    rec.degradation_sets[{task, 1}] = {task};
    rec.degradation_sets[{task, 2}] = {1, 2};
  }
  add_runs(rec, "in_area", 1, 2, 20, 19, 0.105);
  add_runs(rec, "outside", 1, 0, 10, 8, 0.3);
  add_runs(rec, "degradation", 1, 1, 4, 4, 0.100);
  add_runs(rec, "in_area", 2, 2, 20, 18, 0.24);    // 0.90
  add_runs(rec, "degradation", 2, 1, 4, 4, 0.20);  // ratio 1.2
  add_runs(rec, "framings", 2, 0, 3, 3, 0.05);
  add_runs(rec, "no_framings", 2, 0, 3, 0, 0.15);
  return rec;
}

// The check named `key` (a test failure and an empty check if there is none).
rn::TargetCheck target(const rn::Results& r, const std::string& key) {
  for (const rn::TargetCheck& t : r.targets)
    if (t.key == key) return t;
  ADD_FAILURE() << "no target " << key;
  return {};
}

bool has_target(const rn::Results& r, const std::string& key) {
  for (const rn::TargetCheck& t : r.targets)
    if (t.key == key) return true;
  return false;
}

// A member of a JSON object; throws if it is absent.
rn::Json at(const rn::Json& j, const std::string& key) {
  const std::optional<rn::Json> m = j.find(key);
  if (!m) throw std::runtime_error("no member " + key);
  return *m;
}

}  // namespace

TEST(ExperimentAnalysis, TargetsAtTheirThresholds) {
  const rn::ExperimentRecord rec = record();
  const rn::Results r = rn::analyse(rec);
  EXPECT_TRUE(target(r, "in_area_success_task1").met);     // 0.95 >= 0.95
  EXPECT_FALSE(target(r, "in_area_success_task2").met);    // 0.90
  EXPECT_TRUE(target(r, "outside_success_task1").met);     // 0.80 >= 0.80
  EXPECT_FALSE(has_target(r, "outside_success_task2"));    // no outside runs of task 2
  EXPECT_TRUE(target(r, "degradation_ratio_task1").met);   // 1.05
  EXPECT_FALSE(target(r, "degradation_ratio_task2").met);  // 1.2
  EXPECT_TRUE(target(r, "framings_beat_none_task2").met);
  EXPECT_EQ(target(r, "in_area_success_task1").target, ">= 0.95");
  EXPECT_EQ(target(r, "degradation_ratio_task1").target, "<= 1.10");
  // The order of the claims: in-area, outside, degradation, framings.
  ASSERT_EQ(r.targets.size(), 6u);
  EXPECT_EQ(r.targets.front().key, "in_area_success_task1");
  EXPECT_EQ(r.targets.back().key, "framings_beat_none_task2");
}

TEST(ExperimentAnalysis, TargetsComeFromTheTargetsStruct) {
  rn::Targets strict;
  strict.in_area_success = 0.96;
  strict.outside_success = 0.85;
  strict.degradation_ratio = 1.01;
  const rn::Results r = rn::analyse(record(), strict);
  EXPECT_FALSE(target(r, "in_area_success_task1").met);
  EXPECT_FALSE(target(r, "outside_success_task1").met);
  EXPECT_FALSE(target(r, "degradation_ratio_task1").met);
  EXPECT_EQ(target(r, "in_area_success_task1").target, ">= 0.96");
}

TEST(ExperimentAnalysis, DegradationPairsTheLastLevelWithTheFirst) {
  const rn::Results r = rn::analyse(record());
  const rn::Degradation& d = r.degradation.at(1);
  ASSERT_EQ(d.levels.size(), 2u);
  EXPECT_EQ(d.levels[0].runs.runs, 4);
  EXPECT_EQ(d.levels[1].runs.runs, 4);  // the first 4 of the 20 in-area runs
  EXPECT_EQ(d.levels[1].tasks_stored, "1,2");
  ASSERT_TRUE(d.ratio.has_value());
  EXPECT_NEAR(*d.ratio, 1.05, 1e-12);
  EXPECT_EQ(r.in_area.at(1).winning_framing(), 1);
  EXPECT_NEAR(r.in_area.at(1).mean_weight[1], 0.7, 1e-12);
}

TEST(ExperimentReport, JsonAndMarkdownShowTheSameTargets) {
  const rn::ExperimentRecord rec = record();
  const rn::Results r = rn::analyse(rec);
  const rn::Json j = rn::results_json(rec, r);
  const rn::Json targets = at(j, "targets");
  EXPECT_FALSE(at(at(targets, "in_area_success_task2"), "met").boolean());
  EXPECT_TRUE(at(at(targets, "degradation_ratio_task1"), "met").boolean());
  EXPECT_NEAR(at(at(at(j, "degradation"), "1"), "ratio_all_over_only").number(), 1.05, 1e-12);
  const std::string md = rn::results_markdown(rec, r);
  EXPECT_NE(md.find("- in_area_success_task1: met (0.950)\n"), std::string::npos) << md;
  EXPECT_NE(md.find("- in_area_success_task2: **missed** (0.900)\n"), std::string::npos) << md;
  EXPECT_NE(md.find("- degradation_ratio_task2: **missed** (1.200)\n"), std::string::npos) << md;
  EXPECT_NE(md.find("- framings_beat_none_task2: met ([0.05, 0.15])\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1 | 0.100 [1] | 0.105 [1,2] | \n"), std::string::npos) << md;
  EXPECT_LT(md.find("in_area_success_task1"), md.find("outside_success_task1"));
}

// results.json's writer (nlohmann::ordered_json underneath): insertion order (a replaced member
// keeps its place), 6 significant digits, whole doubles as integers, non-finite as null, escapes.
TEST(ExperimentReport, JsonWriterKeepsTheFormat) {
  rn::Json j = rn::Json::object()
                   .set("b", 1)
                   .set("a", 0.1234567891)
                   .set("whole", 100.0)
                   .set("nan", std::nan(""))
                   .set("inf", HUGE_VAL)
                   .set("s", "q\"\n\x01")
                   .set("arr", rn::Json::array().push(1.5).push(std::size_t{2}).push(1e-7))
                   .set("b", 3);
  EXPECT_EQ(j.dump(0),
            R"({"b":3,"a":0.123457,"whole":100,"nan":null,"inf":null,"s":"q\"\n\u0001","arr":[1.5,2,1e-07]})");
  EXPECT_EQ(j.dump(2).find("{\n  \"b\": 3,\n  \"a\": 0.123457,"), 0u) << j.dump(2);
  EXPECT_NEAR(at(j, "a").number(), 0.1234567891, 1e-15);  // exact until written
  EXPECT_EQ(at(j, "arr").kind(), rn::Json::Kind::kArray);
  EXPECT_FALSE(j.find("missing").has_value());
  EXPECT_THROW(rn::Json::array().set("k", 1), std::logic_error);
}
