// Tests of the demonstration CSV reader: valid files, every error naming file and line,
// round trip through the writer, and garbage/mutated input that must never crash.
#include "store/demo_csv.hpp"

#include "protocol/arm_features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

using ilogmr::store::CsvDemo;
using ilogmr::store::CsvError;
using ilogmr::store::parse_demo_csv;

namespace {

std::string error_of(const std::string& text, const std::string& name = "d.csv") {
  try {
    parse_demo_csv(text, name);
  } catch (const CsvError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no CsvError for:\n" << text;
  return "";
}

const char* kValid =
    "demo,t,hand_x,hand_y,object_x,object_y\n"
    "1,0.00,0.00,0.75,-0.30,1.05\n"
    "1,0.01,0.01,0.76,-0.30,1.05\n"
    "1,0.03,0.03,0.78,-0.30,1.05\n"
    "2,5.0,0.05,0.70,0.30,0.45\n"
    "2,5.1,0.04,0.70,0.30,0.45\n";

}  // namespace

TEST(DemoCsv, ParsesDemonstrationsWithStartAsFirstHandPosition) {
  const auto demos = parse_demo_csv(kValid, "d.csv");
  ASSERT_EQ(demos.size(), 2u);
  const CsvDemo& a = demos[0];
  EXPECT_EQ(a.label, "1");
  EXPECT_EQ(a.first_line, 2u);
  ASSERT_EQ(a.t.size(), 3u);
  EXPECT_EQ(a.line, (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_DOUBLE_EQ(a.t[2], 0.03);
  EXPECT_DOUBLE_EQ(a.hand[1][0], 0.01);
  EXPECT_DOUBLE_EQ(a.hand[1][1], 0.76);
  EXPECT_DOUBLE_EQ(a.object[0][0], -0.30);
  EXPECT_DOUBLE_EQ(a.start[0], 0.00);
  EXPECT_DOUBLE_EQ(a.start[1], 0.75);
  EXPECT_TRUE(a.velocity.empty());
  EXPECT_EQ(demos[1].label, "2");
  EXPECT_DOUBLE_EQ(demos[1].start[0], 0.05);
  EXPECT_DOUBLE_EQ(demos[1].start[1], 0.70);
}

TEST(DemoCsv, AcceptsReorderedCaseInsensitiveColumnsCrlfCommentsBomQuotesAndExtras) {
  const std::string text =
      "\xEF\xBB\xBF# exported by someone else\r\n"
      "\r\n"
      "Object_Y, object_x ,\"hand_y\",HAND_X,t,demo,comment\r\n"
      "1.05,-0.3,0.75,0.0,0,\"a\",first\r\n"
      "1.05,-0.3,0.8,+1e-2,0.5,a,x\r\n"
      "  # a comment between rows\n"
      "1.05,-0.3,0.85,0.02,1.0,a,\n";
  const auto demos = parse_demo_csv(text, "x.csv");
  ASSERT_EQ(demos.size(), 1u);
  EXPECT_EQ(demos[0].label, "a");
  ASSERT_EQ(demos[0].t.size(), 3u);
  EXPECT_DOUBLE_EQ(demos[0].hand[1][0], 0.01);
  EXPECT_DOUBLE_EQ(demos[0].hand[2][1], 0.85);
  EXPECT_DOUBLE_EQ(demos[0].object[2][1], 1.05);
  EXPECT_EQ(demos[0].line[2], 7u);
}

TEST(DemoCsv, ErrorsNameFileAndLine) {
  const std::string h = "demo,t,hand_x,hand_y,object_x,object_y\n";
  EXPECT_EQ(error_of(""), "d.csv: no header line (empty file)");
  EXPECT_EQ(error_of("# only a comment\n\n"), "d.csv: no header line (empty file)");
  EXPECT_EQ(error_of(h), "d.csv: no demonstrations (header only)");
  EXPECT_NE(error_of("demo,t,hand_x,hand_y,object_x\n1,0,0,0,0\n").find("d.csv:1: header lacks column 'object_y'"),
            std::string::npos);
  EXPECT_NE(error_of("1,0,0,0,0,0\n").find("d.csv:1: header lacks column 'demo'"), std::string::npos)
      << "a missing header is reported, not read as data";
  EXPECT_NE(error_of("demo,t,t,hand_x,hand_y,object_x,object_y\n").find("d.csv:1: column 't' appears twice"),
            std::string::npos);
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,0,0,0\n"), "d.csv:3: expected 6 fields, found 5");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,0,abc,0,0\n"), "d.csv:3: column 'hand_y': 'abc' is not a number");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,0,1.5x,0,0\n"), "d.csv:3: column 'hand_y': '1.5x' is not a number");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,0,,0,0\n"), "d.csv:3: column 'hand_y': '' is not a number");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,nan,0,0,0\n"), "d.csv:3: column 'hand_x': non-finite value 'nan'");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,0,0,inf,0\n"), "d.csv:3: column 'object_x': non-finite value 'inf'");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,0,0,0,1e999\n"), "d.csv:3: column 'object_y': '1e999' is not a number");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,0,0,0,0,0\n"), "d.csv:3: demo '1': t=0 does not increase (previous row t=0)");
  EXPECT_EQ(error_of(h + "1,0.5,0,0,0,0\n1,0.25,0,0,0,0\n"),
            "d.csv:3: demo '1': t=0.25 does not increase (previous row t=0.5)");
  EXPECT_EQ(error_of(h + ",0,0,0,0,0\n"), "d.csv:2: column 'demo' is empty");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n2,0,0,0,0,0\n2,1,0,0,0,0\n"), "d.csv:2: demo '1' has 1 row(s); need at least 2");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,0,0,0,0\n2,0,0,0,0,0\n"), "d.csv:4: demo '2' has 1 row(s); need at least 2");
  EXPECT_NE(error_of(h + "1,0,0,0,0,0\n1,1,0,0,0,0\n2,0,0,0,0,0\n2,1,0,0,0,0\n1,2,0,0,0,0\n")
                .find("d.csv:6: demo '1' appears again after another demonstration"),
            std::string::npos);
  EXPECT_EQ(error_of("demo,t,hand_x,hand_y,object_x,object_y,start_x\n"),
            "d.csv:1: header has only one of start_x, start_y");
  EXPECT_EQ(error_of(h + "1,0,0,0,0,0\n1,1,0,x,0,0\n", "/some/dir/demos.csv"),
            "/some/dir/demos.csv:3: column 'hand_y': 'x' is not a number");
}

TEST(DemoCsv, RowLimitBoundsMemory) {
  std::string text = "demo,t,hand_x,hand_y,object_x,object_y\n";
  for (int i = 0; i < 20; ++i) text += "1," + std::to_string(i) + ",0,0,0,0\n";
  ilogmr::store::CsvOptions o;
  o.max_rows = 10;
  try {
    parse_demo_csv(text, "big.csv", o);
    FAIL() << "no error";
  } catch (const CsvError& e) {
    EXPECT_EQ(std::string(e.what()), "big.csv:12: more than 10 rows");
  }
}

TEST(DemoCsv, ReadingAMissingFileNamesIt) {
  try {
    ilogmr::store::read_demo_csv("/nonexistent/dir/demos.csv");
    FAIL() << "no error";
  } catch (const CsvError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/demos.csv: cannot open for reading");
  }
}

TEST(DemoCsv, SamplesUseTheFirstHandPositionAsStartAndForwardDifferences) {
  const auto demos = parse_demo_csv(kValid);
  const auto s = ilogmr::store::demo_samples(demos[0]);
  ASSERT_EQ(s.size(), 2u) << "the last row has no forward difference";
  // Row 1 of demo 1: hand (0.01, 0.76), start (0, 0.75), object (-0.3, 1.05).
  EXPECT_EQ(s[1].utime, 10'000);
  EXPECT_NEAR(s[1].state[0], 0.01, 1e-15);
  EXPECT_NEAR(s[1].state[1], 0.01, 1e-15);
  EXPECT_NEAR(s[1].state[2], 0.01, 1e-15);
  EXPECT_NEAR(s[1].state[3], 0.76, 1e-15);
  EXPECT_NEAR(s[1].state[4], 0.31, 1e-15);
  EXPECT_NEAR(s[1].state[5], -0.29, 1e-15);
  EXPECT_NEAR(s[1].state[6], -0.30, 1e-15);
  EXPECT_NEAR(s[1].state[7], 1.05, 1e-15);
  EXPECT_NEAR(s[0].velocity[0], 1.0, 1e-12);  // (0.01 - 0) / 0.01
  EXPECT_NEAR(s[1].velocity[0], 1.0, 1e-12);  // (0.03 - 0.01) / 0.02
  EXPECT_NEAR(s[1].velocity[1], 1.0, 1e-12);
}

TEST(DemoCsv, WriterRoundTripsStoredSamplesExactly) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 0.3);
  std::vector<ilogmr::store::Sample> samples(50);
  const double start[2] = {0.02, 0.71}, object[2] = {0.31, 1.02};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double hand[2] = {g(rng), 0.75 + g(rng)};
    samples[i].utime = 7'000'000 + static_cast<std::int64_t>(i) * 10'000;
    samples[i].state = ilogmr::arm::make_state(hand, start, object);
    samples[i].velocity = {g(rng), g(rng)};
  }
  const CsvDemo d = ilogmr::store::csv_demo_from_samples("7", samples);
  std::ostringstream out;
  ilogmr::store::write_demo_csv(out, {d});
  EXPECT_EQ(out.str().substr(0, out.str().find('\n')),
            "demo,t,hand_x,hand_y,object_x,object_y,start_x,start_y,vel_x,vel_y");
  const auto back = parse_demo_csv(out.str(), "export.csv");
  ASSERT_EQ(back.size(), 1u);
  const auto s2 = ilogmr::store::demo_samples(back[0]);
  ASSERT_EQ(s2.size(), samples.size()) << "with a velocity column every row is a sample";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(s2[i].utime, samples[i].utime - 7'000'000);
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(s2[i].state[k], samples[i].state[k], 1e-15) << i << "," << k;
    EXPECT_EQ(s2[i].velocity, samples[i].velocity);
  }
}

TEST(DemoCsv, GarbageAndMutatedInputNeverCrashes) {
  std::mt19937_64 rng(12345);
  const std::string base = std::string(kValid) + "3,0,1,2,3,4\n3,1,1,2,3,4\n";
  const std::string alphabet = "0123456789.,-+eE \t\r\n#\"demotanxyhbjcinf\xEF\xBB\xBF";
  std::size_t parsed = 0, rejected = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::string text;
    switch (iter % 3) {
      case 0: {  // random bytes
        text.resize(rng() % 300);
        for (char& c : text) c = static_cast<char>(rng() & 0xff);
        if (iter % 2 == 0) text = "demo,t,hand_x,hand_y,object_x,object_y\n" + text;
        break;
      }
      case 1: {  // valid file with a few mutations
        text = base;
        const int m = 1 + static_cast<int>(rng() % 4);
        for (int j = 0; j < m && !text.empty(); ++j) {
          const std::size_t at = rng() % text.size();
          switch (rng() % 3) {
            case 0: text[at] = alphabet[rng() % alphabet.size()]; break;
            case 1: text.erase(at, 1 + rng() % 5); break;
            default: text.insert(at, 1, alphabet[rng() % alphabet.size()]);
          }
        }
        break;
      }
      default: {  // random tokens from the CSV alphabet
        text.resize(rng() % 200);
        for (char& c : text) c = alphabet[rng() % alphabet.size()];
      }
    }
    try {
      const auto demos = parse_demo_csv(text, "fuzz.csv");
      ++parsed;
      for (const auto& d : demos) {
        ASSERT_GE(d.t.size(), 2u);
        ASSERT_EQ(d.hand.size(), d.t.size());
        ASSERT_EQ(d.object.size(), d.t.size());
        for (std::size_t k = 1; k < d.t.size(); ++k) ASSERT_GT(d.t[k], d.t[k - 1]);
        for (const auto& h : d.hand) ASSERT_TRUE(std::isfinite(h[0]) && std::isfinite(h[1]));
        (void)ilogmr::store::demo_samples(d);
      }
    } catch (const CsvError& e) {
      ++rejected;
      ASSERT_EQ(std::string(e.what()).rfind("fuzz.csv", 0), 0u) << e.what();
    }
  }
  EXPECT_GT(parsed, 100u);
  EXPECT_GT(rejected, 1000u);
}
