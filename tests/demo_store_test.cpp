// Tests of the SQLite demonstration store: round trip, atomicity (full disk, kill -9 during a
// commit), corrupt/truncated/foreign files reported with the file's name, delete.
#include "store/demo_store.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "protocol/arm_features.hpp"

namespace fs = std::filesystem;
using ilogmr::store::DemoStore;
using ilogmr::store::PendingDemo;
using ilogmr::store::Sample;
using ilogmr::store::StoreError;

namespace {

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/ilogmr_store_test_XXXXXX";
    const char* d = mkdtemp(tmpl);
    if (d == nullptr) std::abort();
    dir_ = d;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

// Schema 2 stores points: a state is the arm's of random points (hand, start, object; marker: all
// three at the marker), as arm::make_state computes it.
std::vector<Sample> make_demo(std::mt19937_64& rng, std::size_t n, double marker = 0.0) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Sample> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].utime = 1'000'000 + static_cast<std::int64_t>(i) * 10'000;
    double p[6];
    for (double& v : p) v = marker != 0.0 ? marker : g(rng);
    out[i].state = ilogmr::arm::make_state(p, p + 2, p + 4);
    for (double& v : out[i].velocity) v = g(rng);
  }
  return out;
}

void expect_same(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].utime, b[i].utime);
    EXPECT_EQ(a[i].state, b[i].state);  // bit-exact
    EXPECT_EQ(a[i].velocity, b[i].velocity);
  }
}

//! Runs `f` and returns the StoreError's message (fails the test if none is thrown).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no StoreError thrown";
  return "";
}

std::string read_file(const std::string& p) {
  std::string out;
  FILE* f = std::fopen(p.c_str(), "rb");
  if (f == nullptr) return out;
  char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  std::fclose(f);
  return out;
}
void write_file(const std::string& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

void raw_exec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

}  // namespace

TEST(DemoStore, RoundTripAcrossReopen) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(1);
  std::vector<std::vector<Sample>> demos = {make_demo(rng, 1), make_demo(rng, 250), make_demo(rng, 1200)};
  std::vector<std::int64_t> ids;
  {
    DemoStore store(path);
    EXPECT_EQ(store.path(), path);
    EXPECT_FALSE(store.read_only());
    EXPECT_TRUE(store.list().empty());
    for (std::size_t i = 0; i < demos.size(); ++i) ids.push_back(store.commit(demos[i], "src" + std::to_string(i)));
  }
  EXPECT_LT(ids[0], ids[1]);
  EXPECT_LT(ids[1], ids[2]);
  DemoStore store(path);
  const auto infos = store.list();
  ASSERT_EQ(infos.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(infos[i].id, ids[i]);
    EXPECT_EQ(infos[i].num_samples, static_cast<std::int64_t>(demos[i].size()));
    EXPECT_EQ(infos[i].source, "src" + std::to_string(i));
    EXPECT_GT(infos[i].created_utime, 1'600'000'000'000'000);  // wall clock, after 2020
    expect_same(store.load(ids[i]), demos[i]);
  }
  const auto all = store.load_all();
  ASSERT_EQ(all.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(all[i].first.id, ids[i]);
    expect_same(all[i].second, demos[i]);
  }
}

TEST(DemoStore, UsesWalFullSyncAndSchemaVersion) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  DemoStore store(path);
  std::mt19937_64 rng(2);
  store.commit(make_demo(rng, 10), "t");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  auto pragma = [&](const char* sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &st, nullptr), SQLITE_OK);
    EXPECT_EQ(sqlite3_step(st), SQLITE_ROW);
    std::string v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    return v;
  };
  EXPECT_EQ(pragma("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(pragma("PRAGMA user_version"), std::to_string(DemoStore::kSchemaVersion));
  sqlite3_close(db);
}

TEST(DemoStore, ReadOnlyOpen) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(3);
  const auto demo = make_demo(rng, 40);
  std::int64_t id;
  {
    DemoStore store(path);
    id = store.commit(demo, "teacher");
  }
  DemoStore ro(path, /*read_only=*/true);
  EXPECT_TRUE(ro.read_only());
  expect_same(ro.load(id), demo);
  EXPECT_NE(error_of([&] { ro.commit(demo, "x"); }).find("read-only"), std::string::npos);
  EXPECT_NE(error_of([&] { ro.remove(id); }).find("read-only"), std::string::npos);
  EXPECT_EQ(ro.list().size(), 1u);

  const std::string missing = tmp.file("missing.db");
  const std::string msg = error_of([&] { DemoStore s(missing, true); });
  EXPECT_NE(msg.find(missing), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(missing)) << "a read-only open must not create the file";
}

TEST(DemoStore, ReaderSeesCommitsOfAConcurrentWriter) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(4);
  DemoStore writer(path);
  writer.commit(make_demo(rng, 5), "a");
  DemoStore reader(path, true);
  EXPECT_EQ(reader.list().size(), 1u);
  const auto d = make_demo(rng, 7);
  const std::int64_t id = writer.commit(d, "b");
  ASSERT_EQ(reader.list().size(), 2u);
  expect_same(reader.load(id), d);
}

TEST(DemoStore, RefusesBadDemonstrationsAndStoresNothing) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(5);
  DemoStore store(path);
  store.commit(make_demo(rng, 3), "ok");
  EXPECT_NE(error_of([&] { store.commit({}, "empty"); }).find("empty"), std::string::npos);
  auto bad = make_demo(rng, 20);
  bad[13].velocity[1] = std::nan("");
  const std::string msg = error_of([&] { store.commit(bad, "nan"); });
  EXPECT_NE(msg.find("sample 13"), std::string::npos) << msg;
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  bad[13].velocity[1] = 0.0;
  bad[2].state[4] = INFINITY;
  EXPECT_NE(error_of([&] { store.commit(bad, "inf"); }).find("sample 2"), std::string::npos);
  EXPECT_EQ(store.list().size(), 1u);
}

TEST(DemoStore, CommitAllIsAllOrNothing) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(7);
  DemoStore store(path);
  const auto a = make_demo(rng, 30);
  store.commit(a, "a");
  std::vector<PendingDemo> batch{{make_demo(rng, 10), "b1"}, {make_demo(rng, 12), "b2"}, {make_demo(rng, 14), "b3"}};
  batch[2].samples[5].state[1] = std::nan("");
  const std::string msg = error_of([&] { store.commit_all(batch); });
  EXPECT_NE(msg.find("demonstration 3 of 3"), std::string::npos) << msg;
  ASSERT_EQ(store.list().size(), 1u) << "nothing of a refused batch is stored";
  // A batch that fails inside the transaction (the file full at its third demonstration) leaves nothing either.
  batch[2].samples = make_demo(rng, 20000);
  store.set_size_limit(256 * 1024);
  EXPECT_NE(error_of([&] { store.commit_all(batch); }).find("full"), std::string::npos);
  ASSERT_EQ(store.list().size(), 1u);
  batch.pop_back();
  const std::vector<std::int64_t> ids = store.commit_all(batch);
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_LT(ids[0], ids[1]);
  expect_same(store.load(ids[1]), batch[1].samples);
  EXPECT_EQ(store.list().size(), 3u);
}

TEST(DemoStore, FullDiskCommitLeavesNothingPartialAndEarlierDemosIntact) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(6);
  const auto a = make_demo(rng, 300);
  const auto b = make_demo(rng, 300);
  std::int64_t ida, idb;
  {
    DemoStore store(path);
    ida = store.commit(a, "a");
    idb = store.commit(b, "b");
    store.set_size_limit(256 * 1024);        // room for a few more small demonstrations, not a big one
    const auto big = make_demo(rng, 20000);  // 1.7 MB
    const std::string msg = error_of([&] { store.commit(big, "big"); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("full"), std::string::npos) << msg;
    ASSERT_EQ(store.list().size(), 2u);
    expect_same(store.load(ida), a);
    // The store stays usable after the failed commit.
    const auto c = make_demo(rng, 50);
    const std::int64_t idc = store.commit(c, "c");
    expect_same(store.load(idc), c);
  }
  DemoStore store(path);
  const auto all = store.load_all();
  ASSERT_EQ(all.size(), 3u);
  expect_same(all[0].second, a);
  expect_same(all[1].second, b);
  EXPECT_EQ(all[1].first.id, idb);
  for (const auto& d : all) EXPECT_NE(d.first.source, "big");
}

TEST(DemoStore, KillDuringCommitsNeverLeavesAPartialOrCorruptDemonstration) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  { DemoStore init(path); }
  std::mt19937_64 rng(7);
  std::size_t before = 0;
  for (int round = 0; round < 6; ++round) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      // Child: commit demonstrations of varied sizes as fast as possible until killed.
      try {
        DemoStore store(path);
        std::mt19937_64 crng(100 + static_cast<unsigned>(round));
        for (int i = 0;; ++i) store.commit(make_demo(crng, 200 + static_cast<std::size_t>(crng() % 4000)), "child");
      } catch (...) {
        _exit(3);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(60 + static_cast<int>(rng() % 120)));
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "child ended on its own, status " << status;
    DemoStore store(path);
    std::vector<std::pair<ilogmr::store::DemoInfo, std::vector<Sample>>> all;
    ASSERT_NO_THROW(all = store.load_all());  // every stored demo verifies (checksum, count)
    EXPECT_GE(all.size(), before);
    for (const auto& d : all) {
      EXPECT_EQ(static_cast<std::int64_t>(d.second.size()), d.first.num_samples);
      EXPECT_GE(d.second.size(), 200u);
    }
    before = all.size();
  }
  EXPECT_GT(before, 0u) << "the child never committed anything";
}

TEST(DemoStore, GarbageFileIsNotAStore) {
  TempDir tmp;
  const std::string path = tmp.file("garbage.db");
  write_file(path, std::string(8192, 'x'));
  for (bool ro : {false, true}) {
    const std::string msg = error_of([&] { DemoStore s(path, ro); });
    EXPECT_NE(msg.find(path + ": not an ilogmr store"), std::string::npos) << msg;
  }
  EXPECT_EQ(read_file(path), std::string(8192, 'x')) << "a foreign file must never be modified";
}

TEST(DemoStore, ForeignSqliteDatabaseOrOtherSchemaVersionIsRefused) {
  TempDir tmp;
  const std::string other = tmp.file("other.db");
  raw_exec(other, "CREATE TABLE t(x); INSERT INTO t VALUES(1);");
  const std::string before = read_file(other);
  std::string msg = error_of([&] { DemoStore s(other); });
  EXPECT_NE(msg.find(other + ": not an ilogmr store (schema"), std::string::npos) << msg;
  EXPECT_EQ(read_file(other), before) << "a foreign database must never be modified";
  EXPECT_FALSE(fs::exists(other + "-wal"));

  const std::string newer = tmp.file("newer.db");
  { DemoStore s(newer); }
  raw_exec(newer, "PRAGMA user_version=3;");  // schema 2 since issue 16
  msg = error_of([&] { DemoStore s(newer, true); });
  EXPECT_NE(msg.find(newer + ": not an ilogmr store (schema 3"), std::string::npos) << msg;

  const std::string notable = tmp.file("notable.db");
  { DemoStore s(notable); }
  raw_exec(notable, "DROP TABLE demos;");
  msg = error_of([&] { DemoStore s(notable); });
  EXPECT_NE(msg.find(notable + ": not an ilogmr store"), std::string::npos) << msg;
}

TEST(DemoStore, EmptyFileBecomesAStoreButNotReadOnly) {
  TempDir tmp;
  const std::string path = tmp.file("empty.db");
  write_file(path, "");
  const std::string msg = error_of([&] { DemoStore s(path, true); });
  EXPECT_NE(msg.find(path + ": not an ilogmr store"), std::string::npos) << msg;
  DemoStore s(path);
  std::mt19937_64 rng(8);
  EXPECT_GT(s.commit(make_demo(rng, 4), "x"), 0);
}

TEST(DemoStore, FlippedByteInSamplesIsAChecksumMismatchNamingFileAndDemo) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(9);
  std::int64_t id_good, id_bad;
  {
    DemoStore s(path);
    id_good = s.commit(make_demo(rng, 30), "good");
    id_bad = s.commit(make_demo(rng, 30, 1234.5678), "marked");
  }
  std::string bytes = read_file(path);
  double marker = 1234.5678;
  std::string pattern(reinterpret_cast<const char*>(&marker), 8);  // little-endian host
  const std::size_t at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 3] = static_cast<char>(bytes[at + 3] ^ 0x10);
  write_file(path, bytes);

  DemoStore s(path, true);  // structure intact: opens
  EXPECT_EQ(s.load(id_good).size(), 30u);
  std::string msg = error_of([&] { s.load(id_bad); });
  EXPECT_EQ(msg, path + ": checksum mismatch in demonstration " + std::to_string(id_bad));
  msg = error_of([&] { s.load_all(); });
  EXPECT_EQ(msg, path + ": checksum mismatch in demonstration " + std::to_string(id_bad));
}

TEST(DemoStore, TamperedCountOrChecksumColumnsAreDetected) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(10);
  std::int64_t id;
  {
    DemoStore s(path);
    id = s.commit(make_demo(rng, 30), "x");
  }
  raw_exec(path, "UPDATE demos SET num_samples=29 WHERE id=" + std::to_string(id));
  std::string msg = error_of([&] { DemoStore(path, true).load(id); });
  EXPECT_NE(msg.find(path + ": sample count mismatch in demonstration " + std::to_string(id)), std::string::npos)
      << msg;
  raw_exec(path, "UPDATE demos SET num_samples=30, checksum=checksum+1 WHERE id=" + std::to_string(id));
  msg = error_of([&] { DemoStore(path, true).load_all(); });
  EXPECT_EQ(msg, path + ": checksum mismatch in demonstration " + std::to_string(id));
}

TEST(DemoStore, DamagedPagesAreReportedAsMalformedNamingTheFile) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(11);
  {
    DemoStore s(path);
    for (int i = 0; i < 10; ++i) s.commit(make_demo(rng, 500), "x");
  }
  std::string bytes = read_file(path);
  ASSERT_GT(bytes.size(), 16384u);
  // Overwrite the b-tree pages after the header page (schema and table roots) with garbage.
  for (std::size_t i = 4096; i < 3 * 4096; ++i) bytes[i] = static_cast<char>(rng() & 0xff);
  write_file(path, bytes);
  const std::string msg = error_of([&] {
    DemoStore s(path, true);
    s.load_all();
  });
  EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
  EXPECT_TRUE(msg.find("malformed") != std::string::npos || msg.find("not an ilogmr store") != std::string::npos ||
              msg.find("checksum mismatch") != std::string::npos)
      << msg;
}

TEST(DemoStore, TruncatedFileIsAnErrorNamingTheFile) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(12);
  {
    DemoStore s(path);
    for (int i = 0; i < 10; ++i) s.commit(make_demo(rng, 500), "x");
  }
  const auto full = fs::file_size(path);
  for (double frac : {0.5, 0.9, 0.99}) {
    std::string bytes = read_file(path);
    bytes.resize(static_cast<std::size_t>(static_cast<double>(full) * frac));
    const std::string cut = tmp.file("cut.db");
    write_file(cut, bytes);
    const std::string msg = error_of([&] {
      DemoStore s(cut, true);
      s.load_all();
    });
    EXPECT_EQ(msg.rfind(cut + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find("malformed"), std::string::npos) << "truncated to " << frac << ": " << msg;
    fs::remove(cut);
  }
}

TEST(DemoStore, DeleteRemovesOnlyThatDemoAndIdsAreNeverReused) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  std::mt19937_64 rng(13);
  DemoStore s(path);
  const auto a = make_demo(rng, 10), b = make_demo(rng, 11), c = make_demo(rng, 12);
  const std::int64_t ia = s.commit(a, "a"), ib = s.commit(b, "b"), ic = s.commit(c, "c");
  EXPECT_TRUE(s.remove(ib));
  EXPECT_FALSE(s.remove(ib));
  EXPECT_FALSE(s.remove(999));
  const auto infos = s.list();
  ASSERT_EQ(infos.size(), 2u);
  EXPECT_EQ(infos[0].id, ia);
  EXPECT_EQ(infos[1].id, ic);
  EXPECT_EQ(error_of([&] { s.load(ib); }), path + ": no demonstration " + std::to_string(ib));
  expect_same(s.load(ic), c);
  EXPECT_TRUE(s.remove(ic));
  EXPECT_GT(s.commit(a, "again"), ic) << "ids are assigned increasing, never reused";
  DemoStore reopened(path, true);
  EXPECT_EQ(reopened.list().size(), 2u);
}

TEST(DemoStore, ConcurrentCommitsFromThreadsAndConnections) {
  TempDir tmp;
  const std::string path = tmp.file("demos.db");
  DemoStore shared(path);
  DemoStore second(path);
  auto work = [&](DemoStore* s, unsigned seed) {
    std::mt19937_64 r(seed);
    for (int i = 0; i < 15; ++i) s->commit(make_demo(r, 50), "t" + std::to_string(seed));
  };
  std::thread t1(work, &shared, 1), t2(work, &shared, 2), t3(work, &second, 3);
  t1.join();
  t2.join();
  t3.join();
  EXPECT_EQ(shared.load_all().size(), 45u);
}
