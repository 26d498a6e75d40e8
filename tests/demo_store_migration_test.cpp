// Store schema 2 (issue 16): a schema-1 store (the arm's 8-D states, written here with the old
// layout by raw SQL) is read as it is read-only and migrated, all or nothing, when opened for
// writing, its samples loading bit for bit the same; a store of another task space is refused
// naming both spaces; a 3-D store round-trips its points.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "protocol/arm_features.hpp"
#include "protocol/task_space.hpp"
#include "store/demo_store.hpp"

namespace fs = std::filesystem;
using ilogmr::store::DemoStore;
using ilogmr::store::PendingPointDemo;
using ilogmr::store::PointSample;
using ilogmr::store::Sample;
using ilogmr::store::StoreError;

namespace {

struct TempDir {
  TempDir() {
    char tmpl[] = "/tmp/ilogmr_migration_test_XXXXXX";
    dir = mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string file(const std::string& n) const { return (fs::path(dir) / n).string(); }
  std::string dir;
};

std::uint64_t fnv1a64(const std::string& b) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : b) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

void put(std::string& b, const void* p) { b.append(static_cast<const char*>(p), 8); }

// The schema-1 layout as the store wrote it before issue 16 (src/store/demo_store.cpp at 9c2d9a5).
void write_v1_store(const std::string& path, const std::vector<std::vector<Sample>>& demos) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const char* schema =
      "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
      "INSERT INTO meta VALUES('format','ilogmr demonstration store');"
      "INSERT INTO meta VALUES('sample_layout','little-endian records: int64 utime [us], float64 state[8] [m], "
      "float64 velocity[2] [m/s]');"
      "INSERT INTO meta VALUES('checksum','FNV-1a 64 of the samples blob');"
      "CREATE TABLE demos(id INTEGER PRIMARY KEY AUTOINCREMENT, created_utime INTEGER NOT NULL, num_samples "
      "INTEGER NOT NULL, source TEXT NOT NULL, checksum INTEGER NOT NULL, samples BLOB NOT NULL);"
      "PRAGMA application_id=1229737799; PRAGMA user_version=1;";
  ASSERT_EQ(sqlite3_exec(db, schema, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  for (const auto& demo : demos) {
    std::string blob;
    for (const Sample& s : demo) {
      put(blob, &s.utime);
      for (const double& v : s.state) put(blob, &v);
      for (const double& v : s.velocity) put(blob, &v);
    }
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db,
                                 "INSERT INTO demos(created_utime, num_samples, source, checksum, samples) "
                                 "VALUES(1700000000000000, ?, 'v1', ?, ?)",
                                 -1, &st, nullptr),
              SQLITE_OK);
    sqlite3_bind_int64(st, 1, static_cast<sqlite3_int64>(demo.size()));
    sqlite3_bind_int64(st, 2, static_cast<sqlite3_int64>(fnv1a64(blob)));
    sqlite3_bind_blob(st, 3, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
}

std::string pragma(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(st, 0);
    out = t != nullptr ? reinterpret_cast<const char*>(t) : "";
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

// The arm experiment's states: arm::make_state of hands, starts and objects in the scene's range.
std::vector<std::vector<Sample>> arm_demos(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::vector<Sample>> demos(5);
  for (std::size_t d = 0; d < demos.size(); ++d) {
    for (int i = 0; i < 300; ++i) {
      const double hand[2] = {0.6 * u(rng), 0.75 + 0.5 * u(rng)};
      const double start[2] = {0.08 * u(rng), 0.75 + 0.08 * u(rng)};
      const double object[2] = {0.36 * u(rng), 0.75 + 0.36 * u(rng)};
      Sample s;
      s.utime = 1'000'000 + i * 10'000;
      s.state = ilogmr::arm::make_state(hand, start, object);
      s.velocity = {0.3 * u(rng), 0.3 * u(rng)};
      demos[d].push_back(s);
    }
  }
  return demos;
}

void expect_bitwise(const std::vector<std::pair<ilogmr::store::DemoInfo, std::vector<Sample>>>& got,
                    const std::vector<std::vector<Sample>>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t d = 0; d < want.size(); ++d) {
    ASSERT_EQ(got[d].second.size(), want[d].size());
    for (std::size_t i = 0; i < want[d].size(); ++i) {
      const Sample& a = got[d].second[i];
      const Sample& b = want[d][i];
      EXPECT_EQ(a.utime, b.utime);
      EXPECT_EQ(std::memcmp(a.state.data(), b.state.data(), sizeof a.state), 0) << d << "/" << i;
      EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), sizeof a.velocity), 0) << d << "/" << i;
    }
  }
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no StoreError";
  return "";
}

TEST(DemoStoreMigration, Version1IsReadReadOnlyAndMigratedOnOpenForWritingBitForBit) {
  TempDir tmp;
  const std::string path = tmp.file("v1.db");
  const auto demos = arm_demos(1);
  write_v1_store(path, demos);
  {
    const DemoStore ro(path, true);
    EXPECT_EQ(ro.opened_version(), 1);
    expect_bitwise(ro.load_all(), demos);
  }
  EXPECT_EQ(pragma(path, "PRAGMA user_version"), "1") << "read-only: not migrated";
  {
    DemoStore rw(path);
    EXPECT_EQ(rw.opened_version(), 2);
    expect_bitwise(rw.load_all(), demos);
    // The points: hand, start, base (0), object.
    const auto points = rw.load_all_points();
    ASSERT_EQ(points.size(), demos.size());
    EXPECT_EQ(points[0].second[0].position[2 * 2 + 0], 0.0);
    EXPECT_EQ(points[0].second[0].position[0], demos[0][0].state[2]);
  }
  EXPECT_EQ(pragma(path, "PRAGMA user_version"), "2");
  EXPECT_EQ(pragma(path, "SELECT value FROM meta WHERE key='task_space_signature'"),
            "dim 2; points hand, start, base, object; controlled hand");
  EXPECT_EQ(
      ilogmr::task::parse_task_space(pragma(path, "SELECT value FROM meta WHERE key='task_space'"), "meta").state_dim(),
      8);
  const DemoStore again(path, true);
  EXPECT_EQ(again.opened_version(), 2);
  expect_bitwise(again.load_all(), demos);
}

TEST(DemoStoreMigration, AStateOfNoPointsLeavesTheVersion1StoreUntouched) {
  TempDir tmp;
  const std::string path = tmp.file("v1bad.db");
  auto demos = arm_demos(2);
  demos[3][17].state[4] += 1e-3;  // hand - object no longer (hand) - (object)
  write_v1_store(path, demos);
  const std::string msg = error_of([&] { DemoStore rw(path); });
  EXPECT_NE(msg.find(path + ": cannot migrate to schema 2: sample 17 of demonstration 4"), std::string::npos) << msg;
  EXPECT_EQ(pragma(path, "PRAGMA user_version"), "1") << "all or nothing";
  const DemoStore ro(path, true);
  expect_bitwise(ro.load_all(), demos);
}

TEST(DemoStoreMigration, AStoreOfAnotherTaskSpaceIsRefusedNamingBoth) {
  TempDir tmp;
  const auto hand3d = ilogmr::task::load_task_space(std::string(ILOGMR_TASK_SPACES_DIR) + "/hand3d.json");
  const std::string arm_path = tmp.file("arm.db");
  const std::string hand_path = tmp.file("hand3d.db");
  { DemoStore arm(arm_path); }
  { DemoStore hand(hand_path, false, hand3d); }
  std::string msg = error_of([&] { DemoStore s(hand_path, true); });
  EXPECT_EQ(msg, hand_path +
                     ": its task space (dim 3; points hand, start, base, cup; controlled hand) is not this program's "
                     "(dim 2; points hand, start, base, object; controlled hand)");
  msg = error_of([&] { DemoStore s(arm_path, false, hand3d); });
  EXPECT_NE(msg.find("(dim 2; points hand, start, base, object; controlled hand) is not this program's (dim 3; "
                     "points hand, start, base, cup; controlled hand)"),
            std::string::npos)
      << msg;
  const std::string v1 = tmp.file("v1.db");
  write_v1_store(v1, arm_demos(3));
  msg = error_of([&] { DemoStore s(v1, true, hand3d); });
  EXPECT_NE(msg.find("schema 1: the arm's"), std::string::npos) << msg;
}

TEST(DemoStoreMigration, ThreeDimensionalPointsRoundTrip) {
  TempDir tmp;
  const auto hand3d = ilogmr::task::load_task_space(std::string(ILOGMR_TASK_SPACES_DIR) + "/hand3d.json");
  const std::string path = tmp.file("hand3d.db");
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g;
  PendingPointDemo demo;
  demo.source = "test";
  for (int i = 0; i < 50; ++i) {
    PointSample s;
    s.utime = i;
    for (int k = 0; k < 12; ++k) s.position.push_back(g(rng));
    s.velocity = {g(rng), g(rng), g(rng)};
    demo.samples.push_back(s);
  }
  {
    DemoStore st(path, false, hand3d);
    st.commit_points({demo});
    PendingPointDemo wrong = demo;
    wrong.samples[3].position.pop_back();
    EXPECT_NE(error_of([&] {
                st.commit_points({demo, wrong});
              }).find("sample 3 has 11 coordinates"),
              std::string::npos);
    EXPECT_NE(error_of([&] { st.commit({Sample{}}, "arm"); }).find("commit points, not 8-D states"), std::string::npos);
  }
  const DemoStore st(path, true, hand3d);
  const auto all = st.load_all_points();
  ASSERT_EQ(all.size(), 1u) << "the refused batch stored nothing";
  for (std::size_t i = 0; i < demo.samples.size(); ++i) {
    EXPECT_EQ(all[0].second[i].position, demo.samples[i].position);
    EXPECT_EQ(all[0].second[i].velocity, demo.samples[i].velocity);
    EXPECT_EQ(all[0].second[i].utime, demo.samples[i].utime);
  }
}

}  // namespace
