// In-process tests of the recorder over memq://: BEGIN, states, END become one committed
// demonstration (x = the 8-D state, y = the forward-difference hand velocity) whose samples are
// then published on ILOGMR_SAMPLE; CANCEL, bad messages, over-long demonstrations, scene resets
// and store failures. Also the ilogmr-recorder command line (import, list, export, delete).
#include "recorder/recorder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/demo_sample_t.hpp"
#include "protocol/arm_features.hpp"
#include "protocol/channels.hpp"
#include "protocol/lcm_codec.hpp"
#include "store/demo_csv.hpp"
#include "store/demo_store.hpp"

namespace fs = std::filesystem;
using ilogmr::recorder::Recorder;
using ilogmr::recorder::RecorderOptions;
using ilogmr::store::DemoStore;

namespace {

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/ilogmr_recorder_test_XXXXXX";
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

//! A recorder on a shared memq:// instance plus a listener for the samples it publishes.
class Rig {
 public:
  explicit Rig(const std::string& db, RecorderOptions o = {}) : store(db) {
    o.publish_rate_hz = 0.0;
    o.log = [this](const std::string& line) { logs.push_back(line); };
    rec = std::make_unique<Recorder>(lcm, store, o);
    lcm.subscribeFunction(
        ilogmr::channels::kSample,
        +[](const lcm::ReceiveBuffer* rbuf, const std::string&, Rig* self) {
          ilogmr::demo_sample_t m;
          EXPECT_TRUE(ilogmr::decode_exact(rbuf->data, rbuf->data_size, m));
          self->samples.push_back(m);
        },
        this);
  }
  ~Rig() { rec.reset(); }

  //! Handles everything queued (also what the writer thread publishes after a commit).
  void drain() {
    while (lcm.handleTimeout(0) > 0) {
    }
    rec->flush();
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  void event(int type) {
    ilogmr::demo_event_t e{};
    e.utime = 0;
    e.type = type;
    e.demo_id = -1;
    lcm.publish(ilogmr::channels::kDemoEvent, &e);
    drain();
  }
  //! Publishes state `seq` at utime = seq * 10 ms with hand = start + v * t.
  ilogmr::arm_state_t state(std::int64_t seq, std::int64_t episode = 1) {
    ilogmr::arm_state_t s{};
    s.utime = seq * 10'000;
    s.seq = seq;
    s.episode_id = episode;
    const double t = static_cast<double>(s.utime) * 1e-6;
    s.start[0] = 0.02;
    s.start[1] = 0.73;
    s.object[0] = -0.31;
    s.object[1] = 1.02;
    s.hand[0] = s.start[0] + vx * t;
    s.hand[1] = s.start[1] + vy * t * t;  // accelerating in y: velocity differs per sample
    s.hand_velocity[0] = vx;
    s.hand_velocity[1] = 2 * vy * t;
    s.num_joints = 3;
    return s;
  }
  void publish(const ilogmr::arm_state_t& s) {
    lcm.publish(ilogmr::channels::kState, &s);
    drain();
  }
  void raw(const char* channel, const std::string& bytes) {
    lcm.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
    drain();
  }

  const double vx = 0.2, vy = 0.5;
  lcm::LCM lcm{"memq://"};
  DemoStore store;
  std::unique_ptr<Recorder> rec;
  std::vector<ilogmr::demo_sample_t> samples;
  std::vector<std::string> logs;
};

std::string encoded(const ilogmr::arm_state_t& s) {
  std::string b(static_cast<std::size_t>(s.getEncodedSize()), '\0');
  s.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

}  // namespace

TEST(Recorder, SeparateMemqInstancesDoNotSeeEachOther) {
  // Why the tests share one lcm::LCM("memq://"): each instance is its own in-process bus.
  lcm::LCM a("memq://"), b("memq://");
  int got = 0;
  b.subscribeFunction(
      "X", +[](const lcm::ReceiveBuffer*, const std::string&, int* n) { ++*n; }, &got);
  a.subscribeFunction(
      "X", +[](const lcm::ReceiveBuffer*, const std::string&, int*) {}, &got);
  const char byte = 1;
  a.publish("X", &byte, 1);
  b.handleTimeout(20);
  EXPECT_EQ(got, 0);
  b.publish("X", &byte, 1);
  b.handleTimeout(20);
  EXPECT_EQ(got, 1);
}

TEST(Recorder, CommitsTheStatesBetweenBeginAndEndAndPublishesTheirSamples) {
  TempDir tmp;
  Rig rig(tmp.file("d.db"));
  for (int k = 1; k <= 3; ++k) rig.publish(rig.state(k));  // before BEGIN: ignored
  rig.event(ilogmr::demo_event_t::BEGIN);
  EXPECT_TRUE(rig.rec->collecting());
  std::vector<ilogmr::arm_state_t> sent;
  for (int k = 4; k <= 53; ++k) {
    sent.push_back(rig.state(k));
    rig.publish(sent.back());
  }
  rig.event(ilogmr::demo_event_t::END);
  EXPECT_FALSE(rig.rec->collecting());
  for (int k = 54; k <= 60; ++k) rig.publish(rig.state(k));  // after END: ignored

  const auto all = rig.store.load_all();
  ASSERT_EQ(all.size(), 1u);
  const auto& [info, stored] = all[0];
  ASSERT_EQ(stored.size(), 49u) << "50 states give 49 forward differences";
  EXPECT_EQ(info.source, "lcm");
  for (std::size_t k = 0; k < stored.size(); ++k) {
    const auto& s = sent[k];
    const auto x = ilogmr::arm::make_state(s.hand, s.start, s.object);
    EXPECT_EQ(stored[k].state, x);
    EXPECT_EQ(stored[k].utime, s.utime);
    // Forward difference of hand positions over the sim clock.
    const double t0 = static_cast<double>(s.utime) * 1e-6, t1 = t0 + 0.01;
    EXPECT_NEAR(stored[k].velocity[0], rig.vx, 1e-9);
    EXPECT_NEAR(stored[k].velocity[1], rig.vy * (t1 + t0), 1e-9) << k;
  }
  ASSERT_EQ(rig.samples.size(), 49u);
  for (std::size_t i = 0; i < rig.samples.size(); ++i) {
    const auto& m = rig.samples[i];
    EXPECT_EQ(m.demo_id, info.id);
    EXPECT_EQ(m.index, static_cast<int>(i));
    EXPECT_EQ(m.count, 49);
    EXPECT_EQ(m.utime, stored[i].utime);
    for (int d = 0; d < 8; ++d) EXPECT_EQ(m.state[d], stored[i].state[static_cast<std::size_t>(d)]);
    EXPECT_EQ(m.velocity[0], stored[i].velocity[0]);
    EXPECT_EQ(m.velocity[1], stored[i].velocity[1]);
  }
  const auto st = rig.rec->stats();
  EXPECT_EQ(st.committed, 1);
  EXPECT_EQ(st.samples_published, 49);
  EXPECT_EQ(st.states, 60);
  ASSERT_FALSE(rig.logs.empty());
  EXPECT_NE(rig.logs.back().find("demonstration " + std::to_string(info.id) + " committed: 49 samples"),
            std::string::npos)
      << rig.logs.back();

  // A second demonstration gets the next id.
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 61; k <= 70; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::END);
  const auto infos = rig.store.list();
  ASSERT_EQ(infos.size(), 2u);
  EXPECT_GT(infos[1].id, infos[0].id);
  EXPECT_EQ(infos[1].num_samples, 9);
  EXPECT_EQ(rig.samples.size(), 49u + 9u);
  EXPECT_EQ(rig.samples.back().demo_id, infos[1].id);
}

TEST(Recorder, CancelAndRestartDropTheDemonstration) {
  TempDir tmp;
  Rig rig(tmp.file("d.db"));
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 1; k <= 20; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::CANCEL);
  EXPECT_TRUE(rig.store.list().empty());
  EXPECT_TRUE(rig.samples.empty());
  // BEGIN twice: the first is dropped, the second recorded from its own start.
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 21; k <= 30; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 31; k <= 35; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::END);
  const auto all = rig.store.load_all();
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].second.size(), 4u);
  EXPECT_EQ(all[0].second.front().utime, 31 * 10'000);
  // END and CANCEL without a demonstration in progress are counted, not fatal.
  rig.event(ilogmr::demo_event_t::END);
  rig.event(ilogmr::demo_event_t::CANCEL);
  const auto st = rig.rec->stats();
  EXPECT_EQ(st.cancelled, 2);
  EXPECT_EQ(st.end_without_begin, 2);
  EXPECT_EQ(st.committed, 1);
}

TEST(Recorder, BadMessagesAreCountedAndIgnored) {
  TempDir tmp;
  Rig rig(tmp.file("d.db"));
  rig.event(ilogmr::demo_event_t::BEGIN);
  std::vector<ilogmr::arm_state_t> good;
  for (int k = 1; k <= 10; ++k) {
    good.push_back(rig.state(k));
    rig.publish(good.back());
  }
  rig.raw(ilogmr::channels::kState, "garbage bytes, not an arm_state_t");
  rig.raw(ilogmr::channels::kState, encoded(rig.state(11)).substr(0, 40));  // truncated
  rig.raw(ilogmr::channels::kState, encoded(rig.state(11)) + "x");          // trailing byte
  auto nan_state = rig.state(11);
  nan_state.hand[0] = std::nan("");
  rig.publish(nan_state);
  auto inf_state = rig.state(11);
  inf_state.joint_velocity[2] = INFINITY;
  rig.publish(inf_state);
  auto bad_joints = rig.state(11);
  bad_joints.num_joints = 7;
  rig.publish(bad_joints);
  rig.publish(rig.state(10));  // repeated seq
  rig.publish(rig.state(4));   // older seq
  // Finite but implausible: a position of 1e308 m (its velocity would be infinite), a negative
  // clock (and, after the good states below, a jump of the clock by ~2^63 us, whose time
  // difference from a negative clock would overflow).
  auto far_state = rig.state(11);
  far_state.object[1] = 1e308;
  rig.publish(far_state);
  auto neg_clock = rig.state(11);
  neg_clock.utime = INT64_MIN;
  rig.publish(neg_clock);
  rig.raw(ilogmr::channels::kDemoEvent, "junk");
  {
    ilogmr::demo_event_t e{};
    e.utime = 0;
    e.type = 99;
    e.demo_id = -1;
    rig.lcm.publish(ilogmr::channels::kDemoEvent, &e);
    rig.drain();
  }
  for (int k = 11; k <= 15; ++k) {
    good.push_back(rig.state(k));
    rig.publish(good.back());
  }
  auto jump = rig.state(16);
  jump.utime = INT64_MAX;
  rig.publish(jump);
  rig.event(ilogmr::demo_event_t::END);
  const auto st = rig.rec->stats();
  EXPECT_EQ(st.rejected_decode, 4);
  EXPECT_EQ(st.rejected_nonfinite, 2);
  EXPECT_EQ(st.rejected_size, 2);  // num_joints 7, event type 99
  EXPECT_EQ(st.rejected_out_of_order, 2);
  EXPECT_EQ(st.rejected_implausible, 3);
  const auto all = rig.store.load_all();
  ASSERT_EQ(all.size(), 1u);
  ASSERT_EQ(all[0].second.size(), good.size() - 1);
  for (std::size_t k = 0; k < all[0].second.size(); ++k) {
    EXPECT_EQ(all[0].second[k].state, ilogmr::arm::make_state(good[k].hand, good[k].start, good[k].object));
    for (double v : all[0].second[k].velocity) EXPECT_TRUE(std::isfinite(v));
  }
}

TEST(Recorder, OverlongDemonstrationIsRefusedWithBoundedMemory) {
  TempDir tmp;
  RecorderOptions o;
  o.max_samples = 10;
  Rig rig(tmp.file("d.db"), o);
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 1; k <= 40; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::END);
  EXPECT_TRUE(rig.store.list().empty());
  EXPECT_TRUE(rig.samples.empty());
  EXPECT_EQ(rig.rec->stats().refused_too_long, 1);
  ASSERT_FALSE(rig.logs.empty());
  EXPECT_NE(rig.logs.back().find("longer than 10 samples"), std::string::npos) << rig.logs.back();
  // Exactly max_samples is accepted (max_samples + 1 states).
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 41; k <= 51; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::END);
  ASSERT_EQ(rig.store.list().size(), 1u);
  EXPECT_EQ(rig.store.list()[0].num_samples, 10);
}

TEST(Recorder, TooShortOrSceneResetDemonstrationsAreRefused) {
  TempDir tmp;
  Rig rig(tmp.file("d.db"));
  rig.event(ilogmr::demo_event_t::BEGIN);
  rig.event(ilogmr::demo_event_t::END);
  rig.event(ilogmr::demo_event_t::BEGIN);
  rig.publish(rig.state(1));
  rig.event(ilogmr::demo_event_t::END);
  EXPECT_EQ(rig.rec->stats().refused_too_short, 2);
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 2; k <= 10; ++k) rig.publish(rig.state(k, /*episode=*/k < 6 ? 1 : 2));
  rig.event(ilogmr::demo_event_t::END);
  EXPECT_EQ(rig.rec->stats().refused_scene_change, 1);
  EXPECT_EQ(rig.rec->stats().end_without_begin, 1) << "the END after the dropped demonstration";
  EXPECT_TRUE(rig.store.list().empty());
}

TEST(Recorder, StoreFailurePublishesNothingAndKeepsEarlierDemonstrations) {
  TempDir tmp;
  Rig rig(tmp.file("d.db"));
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 1; k <= 20; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::END);
  ASSERT_EQ(rig.store.list().size(), 1u);
  const std::size_t published = rig.samples.size();
  rig.store.set_size_limit(64 * 1024);
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 21; k <= 3000; ++k) {
    auto s = rig.state(k);
    rig.lcm.publish(ilogmr::channels::kState, &s);
    if (k % 100 == 0) rig.drain();
  }
  rig.event(ilogmr::demo_event_t::END);
  EXPECT_EQ(rig.rec->stats().store_failures, 1);
  EXPECT_EQ(rig.samples.size(), published) << "nothing published for a demonstration that is not stored";
  EXPECT_EQ(rig.store.load_all().size(), 1u);
  ASSERT_FALSE(rig.logs.empty());
  EXPECT_NE(rig.logs.back().find("NOT stored"), std::string::npos) << rig.logs.back();
}

TEST(Recorder, PublishSamplesIsPacedAndComplete) {
  lcm::LCM lcm("memq://");
  std::vector<ilogmr::demo_sample_t> got;
  lcm.subscribeFunction(
      ilogmr::channels::kSample,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string&, std::vector<ilogmr::demo_sample_t>* out) {
        ilogmr::demo_sample_t m;
        ASSERT_TRUE(ilogmr::decode_exact(rbuf->data, rbuf->data_size, m));
        out->push_back(m);
      },
      &got);
  std::vector<ilogmr::store::Sample> samples(200);
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i].utime = static_cast<std::int64_t>(i);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(ilogmr::recorder::publish_samples(lcm, 42, samples, 2000.0, 77), 200);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(took, 0.08) << "200 messages at 2000/s take about 0.1 s";  // lower bound only
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(got.size(), 200u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].demo_id, 42);
    EXPECT_EQ(got[i].index, static_cast<int>(i));
    EXPECT_EQ(got[i].count, 200);
  }
  for (const auto& m : got) EXPECT_EQ(m.source_id, 77) << "each sample names the recorder that committed it";
}

namespace {

std::string run(const std::string& args, int* status = nullptr) {
  const std::string out_file = "/tmp/ilogmr_recorder_cli_" + std::to_string(getpid()) + ".out";
  const std::string cmd = std::string(ILOGMR_BIN_DIR) + "/ilogmr-recorder " + args + " > " + out_file + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (status != nullptr) *status = WEXITSTATUS(rc);
  std::ifstream in(out_file);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(out_file);
  return ss.str();
}

}  // namespace

TEST(RecorderCli, ImportListExportDelete) {
  TempDir tmp;
  const std::string db = tmp.file("cli.db");
  const std::string csv = tmp.file("theirs.csv");
  {
    std::ofstream out(csv);
    out << "demo,t,hand_x,hand_y,object_x,object_y\n";
    for (int d = 1; d <= 3; ++d)
      for (int k = 0; k <= 20; ++k)
        out << "d" << d << "," << 0.02 * k << "," << 0.01 * k * d << "," << 0.75 - 0.005 * k << ",-0.3,1.05\n";
  }
  int rc = -1;
  std::string out = run("--url memq:// --store " + db + " import --csv " + csv, &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("demonstration 1 committed: 20 samples"), std::string::npos) << out;
  EXPECT_NE(out.find("demonstration 3 committed"), std::string::npos) << out;

  out = run("--store " + db + " list", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("3 demonstration(s) in " + db), std::string::npos) << out;
  EXPECT_NE(out.find("csv:" + csv + ":d2"), std::string::npos) << out;

  const std::string exported = tmp.file("export.csv");
  out = run("export --store " + db + " --csv " + exported + " --id 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto back = ilogmr::store::read_demo_csv(exported);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].label, "2");
  ASSERT_EQ(back[0].t.size(), 20u);
  EXPECT_NEAR(back[0].hand[5][0], 0.01 * 5 * 2, 1e-12);
  EXPECT_NEAR(back[0].velocity[0][0], 0.01 * 2 / 0.02, 1e-9);
  EXPECT_NEAR(back[0].start[1], 0.75, 1e-12);

  out = run("delete 2 --url memq:// --store " + db, &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("demonstration 2 deleted"), std::string::npos) << out;
  out = run("delete 2 --url memq:// --store " + db, &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("no demonstration 2"), std::string::npos) << out;
  DemoStore s(db, true);
  ASSERT_EQ(s.list().size(), 2u);
  EXPECT_EQ(s.list()[1].id, 3);

  // Errors name the file.
  const std::string junk = tmp.file("junk.db");
  { std::ofstream(junk) << std::string(5000, 'j'); }
  out = run("list --store " + junk, &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find(junk + ": not an ilogmr store"), std::string::npos) << out;
  const std::string bad_csv = tmp.file("bad.csv");
  { std::ofstream(bad_csv) << "demo,t,hand_x,hand_y,object_x,object_y\n1,0,0,0,0,0\n1,x,0,0,0,0\n"; }
  out = run("import --url memq:// --store " + db + " --csv " + bad_csv, &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find(bad_csv + ":3: column 't'"), std::string::npos) << out;
  for (const char* sub : {"", "record", "list", "export", "import", "delete"}) {
    out = run(std::string(sub) + " --help", &rc);
    EXPECT_EQ(rc, 0) << sub << ": " << out;
  }
}

TEST(Recorder, CommitIsAnnouncedBeforeItsSamples) {
  TempDir tmp;
  Rig rig(tmp.file("announce.db"));
  struct Seen {
    Rig* rig;
    std::vector<std::pair<int, ilogmr::demo_event_t>> events;  // (samples seen before it, event)
  } seen{&rig, {}};
  rig.lcm.subscribeFunction(
      ilogmr::channels::kDemoEvent,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string&, Seen* ctx) {
        ilogmr::demo_event_t e{};
        if (ilogmr::decode_exact(rbuf->data, rbuf->data_size, e) && e.type == ilogmr::demo_event_t::COMMITTED)
          ctx->events.emplace_back(static_cast<int>(ctx->rig->samples.size()), e);
      },
      &seen);
  auto& events = seen.events;
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 1; k <= 11; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::END);
  ASSERT_EQ(rig.samples.size(), 10u);
  ASSERT_GE(events.size(), 1u);
  EXPECT_EQ(events[0].first, 0) << "COMMITTED comes before the first sample";
  EXPECT_EQ(events[0].second.count, 10);
  EXPECT_EQ(events[0].second.demo_id, rig.samples[0].demo_id);
  EXPECT_NE(events[0].second.source_id, 0);
  EXPECT_EQ(events[0].second.source_id, rig.rec->instance_id());
  for (const auto& m : rig.samples) EXPECT_EQ(m.source_id, rig.rec->instance_id());
}

TEST(Recorder, DemonstrationWithoutEndIsDroppedAfterItsTimeout) {
  TempDir tmp;
  RecorderOptions o;
  o.demo_timeout_s = 0.05;
  Rig rig(tmp.file("timeout.db"), o);
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 1; k <= 5; ++k) rig.publish(rig.state(k));
  EXPECT_TRUE(rig.rec->collecting());
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  rig.rec->poll();  // no state needed: the recorder's main loop polls
  EXPECT_FALSE(rig.rec->collecting()) << "the demonstrator is gone: its demonstration is dropped";
  EXPECT_EQ(rig.rec->stats().timed_out, 1);
  for (int k = 6; k <= 8; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::END);  // too late: nothing to end
  EXPECT_EQ(rig.rec->stats().end_without_begin, 1);
  EXPECT_TRUE(rig.store.load_all().empty());
  // The next demonstration is recorded as usual; a state after the timeout drops it too.
  rig.event(ilogmr::demo_event_t::BEGIN);
  for (int k = 9; k <= 12; ++k) rig.publish(rig.state(k));
  rig.event(ilogmr::demo_event_t::END);
  EXPECT_EQ(rig.store.load_all().size(), 1u);
  rig.event(ilogmr::demo_event_t::BEGIN);
  rig.publish(rig.state(13));
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  rig.publish(rig.state(14));
  EXPECT_FALSE(rig.rec->collecting());
  EXPECT_EQ(rig.rec->stats().timed_out, 2);
}
