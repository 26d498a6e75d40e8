// The controller's generic path in-process over memq:// (issue 16): a 3-D task space
// (task_spaces/hand3d.json) learns task_sample_t demonstrations, answers task_state_t with
// task_command_t of dim 3 heading where the demonstrations went, refuses (and counts) states of
// another dim, point count or an invalid point, and never allocates in the tick.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "controller/alloc_counter.hpp"
#include "controller/control_loop.hpp"
#include "controller/demo_loader.hpp"
#include "controller_test_util.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/task_command_t.hpp"
#include "ilogmr/task_sample_t.hpp"
#include "ilogmr/task_state_t.hpp"
#include "store/demo_store.hpp"

namespace {

using ilogmr::controller_mode_t;
using ilogmr::demo_event_t;
using ilogmr::task_command_t;
using ilogmr::task_sample_t;
using ilogmr::task_state_t;
using ilogmr::controller::Controller;
using ilogmr::controller::ControllerConfig;
using ilogmr::controller::Rejection;
namespace channels = ilogmr::channels;
using namespace std::chrono_literals;
using Vec3 = std::array<double, 3>;

// hand3d.json's points, in its order: hand, start, base, cup.
constexpr int kPoints = 4;
constexpr std::int64_t kSource = 77;
const Vec3 kBase{0.0, 0.0, 0.0};

ControllerConfig config() {
  ControllerConfig c;
  const char* argv[] = {"ilogmr-controller", "--task-space", ILOGMR_SOURCE_DIR "/src/protocol/task_spaces/hand3d.json"};
  const auto r = ilogmr::controller::parse_command_line(3, argv, c);
  EXPECT_TRUE(r.run) << r.message;
  c.url = "memq://";
  c.no_store = true;
  c.lockstep = true;
  c.watchdog_ms = 5000.0;
  c.initial_mode = controller_mode_t::REPRODUCE;
  c.model.num_neighbors = 60;
  c.model.capacity = 20000;
  return c;
}

void put_points(double* position, const Vec3& hand, const Vec3& start, const Vec3& cup) {
  const Vec3* pts[kPoints] = {&hand, &start, &kBase, &cup};
  for (int p = 0; p < kPoints; ++p)
    for (int c = 0; c < 3; ++c) position[p * 3 + c] = (*pts[p])[static_cast<std::size_t>(c)];
}

task_state_t make_state(std::int64_t seq, const Vec3& hand, const Vec3& start, const Vec3& cup) {
  task_state_t s{};
  s.utime = 1'000'000 + seq * 10'000;
  s.seq = seq;
  s.dim = 3;
  s.num_points = kPoints;
  put_points(s.position, hand, start, cup);
  for (int p = 0; p < kPoints; ++p) s.valid[p] = 1;
  return s;
}

// Announces and publishes a 3-D reach from start to cup as task_sample_t (the recorder's protocol).
void publish_reach(lcm::LCM& lcm, std::int64_t id, const Vec3& start, const Vec3& cup, int n) {
  demo_event_t e{};
  e.type = demo_event_t::COMMITTED;
  e.demo_id = id;
  e.count = n;
  e.source_id = kSource;
  ctltest::publish(lcm, channels::kDemoEvent, e);
  Vec3 hand = start;
  for (int i = 0; i < n; ++i) {
    task_sample_t s{};
    s.utime = i * 10'000;
    s.demo_id = id;
    s.index = i;
    s.count = n;
    s.dim = 3;
    s.num_points = kPoints;
    s.source_id = kSource;
    put_points(s.position, hand, start, cup);
    Vec3 v{};
    for (int c = 0; c < 3; ++c) v[c] = 2.0 * (cup[c] - hand[c]);
    const double speed = std::hypot(v[0], v[1], v[2]);
    for (int c = 0; c < 3; ++c) {
      if (speed > 0.3) v[c] *= 0.3 / speed;
      s.velocity[c] = v[c];
      hand[c] += v[c] * 0.01;
    }
    ctltest::publish(lcm, channels::kTaskSample, s);
  }
}

class TaskCommands {
 public:
  explicit TaskCommands(lcm::LCM& lcm) : lcm_(lcm) {
    sub_ = lcm.subscribe(channels::kTaskCommand, &TaskCommands::on, this);
    arm_sub_ = lcm.subscribe(channels::kCommand, &TaskCommands::on_arm, this);
  }
  ~TaskCommands() {
    lcm_.unsubscribe(sub_);
    lcm_.unsubscribe(arm_sub_);
  }
  std::vector<task_command_t> get() {
    std::lock_guard<std::mutex> lock(mu_);
    return commands_;
  }
  int arm_commands() {
    std::lock_guard<std::mutex> lock(mu_);
    return arm_;
  }

 private:
  void on(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    task_command_t c{};
    if (c.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) <= 0) return;
    std::lock_guard<std::mutex> lock(mu_);
    commands_.push_back(c);
  }
  void on_arm(const lcm::ReceiveBuffer*, const std::string&) {
    std::lock_guard<std::mutex> lock(mu_);
    ++arm_;
  }
  lcm::LCM& lcm_;
  lcm::Subscription* sub_ = nullptr;
  lcm::Subscription* arm_sub_ = nullptr;
  std::mutex mu_;
  std::vector<task_command_t> commands_;
  int arm_ = 0;
};

bool wait_for(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

TEST(ControllerTaskSpace, ThreeDimensionalReachIsLearnedFromTaskSamplesAndReproduced) {
  lcm::LCM lcm("memq://");
  TaskCommands out(lcm);
  Controller ctl(config(), {});
  ctl.start(lcm, true);
  const Vec3 cup{0.4, 0.3, 0.2};
  for (int i = 0; i < 8; ++i) {
    const Vec3 start{0.01 * (i - 4), -0.2 + 0.005 * i, 0.6 + 0.01 * (i % 3)};
    publish_reach(lcm, i + 1, start, {cup[0] + 0.01 * (i % 3), cup[1], cup[2] - 0.01 * (i % 2)}, 100);
  }
  ASSERT_TRUE(wait_for([&] { return ctl.summary().store_size == 800; }, 30s)) << ctl.summary().to_string();

  const auto allocs_before = ilogmr::controller::alloc::tick_allocations();
  const Vec3 start{0.0, -0.18, 0.62};
  const int kStates = 40;
  for (int k = 0; k < kStates; ++k) ctltest::publish(lcm, channels::kTaskState, make_state(k, start, start, cup));
  ASSERT_TRUE(wait_for([&] { return static_cast<int>(out.get().size()) >= kStates; }, 30s));

  // Refused, counted, not answered: another dim, another point count, a point not observed, NaN.
  task_state_t bad = make_state(kStates, start, start, cup);
  bad.dim = 2;
  ctltest::publish(lcm, channels::kTaskState, bad);
  bad = make_state(kStates + 1, start, start, cup);
  bad.num_points = 3;
  ctltest::publish(lcm, channels::kTaskState, bad);
  bad = make_state(kStates + 2, start, start, cup);
  bad.valid[3] = 0;
  ctltest::publish(lcm, channels::kTaskState, bad);
  bad = make_state(kStates + 3, start, start, cup);
  bad.position[5] = std::nan("");
  ctltest::publish(lcm, channels::kTaskState, bad);
  ASSERT_TRUE(wait_for([&] { return ctl.summary().io.rejected[static_cast<int>(Rejection::kNonFinite)] >= 1; }, 10s));
  const auto s = ctl.summary();
  ctl.stop();
  while (lcm.handleTimeout(50) > 0) {
  }

  EXPECT_EQ(s.io.rejected[static_cast<int>(Rejection::kSize)], 3) << s.to_string();
  EXPECT_EQ(s.io.states, kStates);
  EXPECT_EQ(ilogmr::controller::alloc::tick_allocations() - allocs_before, 0) << "the generic tick never allocates";
  EXPECT_EQ(s.tick_allocations - allocs_before, 0);
  const auto commands = out.get();
  int valid = 0;
  for (const auto& c : commands) {
    EXPECT_EQ(c.dim, 3);
    if ((c.flags & task_command_t::FLAG_SHUTDOWN) != 0) continue;
    ASSERT_TRUE(c.flags & task_command_t::FLAG_VALID) << c.flags;
    ++valid;
    EXPECT_GE(c.state_seq, 0);
    EXPECT_LT(c.state_seq, kStates) << "the refused states get no answer";
    const Vec3 to{cup[0] - start[0], cup[1] - start[1], cup[2] - start[2]};
    const double dot = c.velocity[0] * to[0] + c.velocity[1] * to[1] + c.velocity[2] * to[2];
    const double cosine =
        dot / (std::hypot(c.velocity[0], c.velocity[1], c.velocity[2]) * std::hypot(to[0], to[1], to[2]));
    // Within 20 degrees of the cup's direction: path attraction steers towards the nearest
    // demonstrated path, whose start lies a few cm beside this one (17.0 degrees at cf020b3, 18.2
    // with the fixed units of src/ilogmr/README.md#units).
    EXPECT_GT(cosine, std::cos(20.0 * M_PI / 180.0)) << "towards the cup, in 3-D";
    EXPECT_LE(std::hypot(c.velocity[0], c.velocity[1], c.velocity[2]), ctl.config().limits.max_speed + 1e-12);
    EXPECT_GT(c.covariance[0], 0.0);
    EXPECT_GT(c.covariance[8], 0.0) << "the 3x3 covariance's last diagonal entry";
    EXPECT_NEAR(c.covariance[2], c.covariance[6], 1e-12);
  }
  EXPECT_EQ(valid, kStates);
  ASSERT_FALSE(commands.empty());
  EXPECT_EQ(commands.back().flags, task_command_t::FLAG_SHUTDOWN);
  EXPECT_EQ(out.arm_commands(), 0) << "nothing on the arm's command channel";
}

TEST(ControllerTaskSpace, SamplesOfAnotherSpaceAreRefused) {
  lcm::LCM lcm("memq://");
  Controller ctl(config(), {});
  ctl.start(lcm, true);
  demo_event_t e{};
  e.type = demo_event_t::COMMITTED;
  e.demo_id = 1;
  e.count = 2;
  e.source_id = kSource;
  ctltest::publish(lcm, channels::kDemoEvent, e);
  task_sample_t s{};
  s.demo_id = 1;
  s.count = 2;
  s.dim = 2;  // a 2-D sample for a 3-D space
  s.num_points = kPoints;
  s.source_id = kSource;
  ctltest::publish(lcm, channels::kTaskSample, s);
  s.index = 1;
  s.dim = 3;
  s.num_points = 5;  // one point too many
  ctltest::publish(lcm, channels::kTaskSample, s);
  ASSERT_TRUE(wait_for([&] { return ctl.summary().io.rejected[static_cast<int>(Rejection::kSize)] >= 2; }, 10s));
  EXPECT_EQ(ctl.summary().store_size, 0);
  ctl.stop();
}

// The guard is live on the generic path too: an allocation in its tick is counted.
TEST(ControllerTaskSpace, TheAllocationGuardFiresInTheGenericTick) {
  lcm::LCM lcm("memq://");
  ControllerConfig cfg = config();
  cfg.debug_allocate_in_tick = true;
  Controller ctl(cfg, {});
  const auto before = ilogmr::controller::alloc::tick_allocations();
  ctl.start(lcm, true);
  for (int k = 0; k < 10; ++k)
    ctltest::publish(lcm, channels::kTaskState, make_state(k, {0, 0, 0.5}, {0, 0, 0.5}, {0.3, 0.3, 0.2}));
  ASSERT_TRUE(wait_for([&] { return ctl.summary().ticks >= 10; }, 10s));
  ctl.stop();
  EXPECT_GE(ctl.summary().tick_allocations - before, 10);
}

// A store of the space is loaded as points and x built from them; the arm's store is refused
// naming both spaces (so is a 3-D store by an arm controller).
TEST(ControllerTaskSpace, LoadsItsSpacesStoreAndRefusesAnotherSpacesNamingBoth) {
  ctltest::TempDir dir;
  const ControllerConfig cfg = config();
  const std::string path = dir.file("hand3d.db");
  ilogmr::store::PendingPointDemo demo;
  demo.source = "test";
  for (int i = 0; i < 30; ++i) {
    ilogmr::store::PointSample p;
    p.position.resize(12);
    put_points(p.position.data(), {0.01 * i, 0.0, 0.5}, {0.0, 0.0, 0.5}, {0.3, 0.3, 0.2});
    p.velocity = {0.1, 0.0, -0.01};
    demo.samples.push_back(p);
  }
  {
    ilogmr::store::DemoStore st(path, false, cfg.space);
    st.commit_points({demo, demo});
  }
  auto loaded = ilogmr::controller::load_demos(path, 1000, false, cfg.space);
  ASSERT_EQ(loaded.demos.size(), 2u);
  ASSERT_EQ(loaded.demos[0].xs.size(), 30u * 12u);
  EXPECT_DOUBLE_EQ(loaded.demos[0].xs[12 + 0], 0.01) << "sample 1's hand - start, x";
  EXPECT_DOUBLE_EQ(loaded.demos[0].xs[12 + 3 * 3 + 2], 0.2) << "cup - base, z";
  Controller ctl(cfg, std::move(loaded.demos));
  EXPECT_EQ(ctl.learner().store_size(), 60);

  const std::string arm = dir.file("arm.db");
  { ilogmr::store::DemoStore st(arm); }
  try {
    ilogmr::controller::load_demos(arm, 1000, false, cfg.space);
    ADD_FAILURE() << "the arm's store was accepted";
  } catch (const ilogmr::store::StoreError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("points hand, start, base, object"), std::string::npos) << m;
    EXPECT_NE(m.find("points hand, start, base, cup"), std::string::npos) << m;
  }
  EXPECT_THROW(ilogmr::controller::load_demos(path, 1000, false), ilogmr::store::StoreError);
}

}  // namespace
