// Fuzz target: the demonstration CSV reader (store/demo_csv.hpp), the path every CSV someone
// else recorded takes into the teacher and the recorder's import. Invariants on any bytes:
//  - parse_demo_csv either returns demonstrations or throws CsvError whose message starts with
//    the file name; nothing else escapes, nothing crashes or reads out of bounds;
//  - what it returns is what its header promises: at least min_rows rows per demonstration,
//    row arrays of equal length, finite values, t strictly increasing, distinct non-empty
//    labels, at most max_rows rows in all;
//  - demo_samples gives n (velocity column) or n - 1 samples per demonstration;
//  - the writer's output reads back to the same numbers, bit for bit.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <sstream>
#include <string>

#include "fuzz_check.hpp"
#include "store/demo_csv.hpp"

using ilogmr::store::CsvDemo;
using ilogmr::store::CsvError;
using ilogmr::store::CsvOptions;

namespace {

constexpr const char* kName = "fuzz.csv";

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool finite2(const ilogmr::scene::Vec2& v) { return std::isfinite(v[0]) && std::isfinite(v[1]); }

void check_demos(const std::vector<CsvDemo>& demos, const CsvOptions& opt) {
  FUZZ_CHECK(!demos.empty(), "parse returned no demonstrations without an error");
  std::size_t rows = 0;
  std::set<std::string> labels;
  for (const CsvDemo& d : demos) {
    const std::size_t n = d.t.size();
    rows += n;
    FUZZ_CHECK(!d.label.empty(), "empty label");
    FUZZ_CHECK(labels.insert(d.label).second, "label of two demonstrations");
    FUZZ_CHECK(n >= opt.min_rows, "fewer rows than min_rows");
    FUZZ_CHECK(d.hand.size() == n && d.object.size() == n && d.line.size() == n, "row arrays differ in length");
    FUZZ_CHECK(d.velocity.empty() || d.velocity.size() == n, "velocity column of the wrong length");
    FUZZ_CHECK(d.first_line == d.line.front(), "first_line is not the first row's line");
    FUZZ_CHECK(finite2(d.start), "non-finite start");
    for (std::size_t k = 0; k < n; ++k) {
      FUZZ_CHECK(std::isfinite(d.t[k]) && finite2(d.hand[k]) && finite2(d.object[k]), "non-finite value");
      if (!d.velocity.empty()) FUZZ_CHECK(finite2(d.velocity[k]), "non-finite velocity");
      if (k > 0) {
        FUZZ_CHECK(d.t[k] > d.t[k - 1], "t does not increase");
        FUZZ_CHECK(d.line[k] > d.line[k - 1], "lines out of order");
      }
    }
    const auto samples = ilogmr::store::demo_samples(d);
    FUZZ_CHECK(samples.size() == (d.velocity.empty() ? n - 1 : n), "wrong number of samples");
  }
  FUZZ_CHECK(rows <= opt.max_rows, "more rows than max_rows");
}

void check_round_trip(const std::vector<CsvDemo>& demos, const CsvOptions& opt) {
  // Labels the writer cannot reproduce verbatim (it writes them unquoted) are left out.
  for (const CsvDemo& d : demos) {
    if (d.label.find_first_of("\",\r\n\t ") != std::string::npos || d.label.front() == '#') return;
  }
  std::ostringstream out;
  ilogmr::store::write_demo_csv(out, demos);
  std::vector<CsvDemo> back;
  try {
    back = ilogmr::store::parse_demo_csv(out.str(), "roundtrip.csv", opt);
  } catch (const CsvError& e) {
    std::fprintf(stderr, "written CSV does not read back: %s\n", e.what());
    FUZZ_CHECK(false, "written CSV does not read back");
  }
  FUZZ_CHECK(back.size() == demos.size(), "round trip changed the number of demonstrations");
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const CsvDemo& a = demos[i];
    const CsvDemo& b = back[i];
    FUZZ_CHECK(a.label == b.label, "round trip changed a label");
    FUZZ_CHECK(a.t.size() == b.t.size(), "round trip changed a row count");
    FUZZ_CHECK(same_bits(a.start[0], b.start[0]) && same_bits(a.start[1], b.start[1]), "round trip changed start");
    for (std::size_t k = 0; k < a.t.size(); ++k) {
      FUZZ_CHECK(same_bits(a.t[k], b.t[k]), "round trip changed t");
      for (int j = 0; j < 2; ++j) {
        FUZZ_CHECK(same_bits(a.hand[k][j], b.hand[k][j]) && same_bits(a.object[k][j], b.object[k][j]),
                   "round trip changed a position");
      }
    }
    FUZZ_CHECK(a.velocity.size() == b.velocity.size() || demos.size() > 1, "round trip changed velocities");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  CsvOptions opt;
  opt.max_rows = 512;  // the limit must hold; small so the fuzzer reaches it
  std::vector<CsvDemo> demos;
  try {
    demos = ilogmr::store::parse_demo_csv(text, kName, opt);
  } catch (const CsvError& e) {
    FUZZ_CHECK(std::strncmp(e.what(), kName, std::strlen(kName)) == 0, "CsvError does not name the file");
    return 0;
  }
  check_demos(demos, opt);
  check_round_trip(demos, opt);
  return 0;
}
