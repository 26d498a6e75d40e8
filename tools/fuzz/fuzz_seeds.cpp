// ilogmr-fuzz-seeds: writes the starting corpus of every fuzz target (valid encoded messages in
// the targets' record framing, plus a few broken ones), generated so nothing binary is committed.
//   ilogmr-fuzz-seeds <out dir>     creates <out dir>/<target>/seed_NNN for each target
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_records.hpp"
#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/demo_sample_t.hpp"
#include "protocol/arm_features.hpp"

using namespace ilogmr;
using Bytes = std::vector<std::uint8_t>;

namespace {

arm_state_t state(std::int64_t seq, double t) {
  arm_state_t s{};
  s.utime = 1'000'000 + seq * 10'000;
  s.seq = seq;
  s.episode_id = 1;
  s.hand[0] = 0.05 * std::cos(t);
  s.hand[1] = 0.75 + 0.05 * std::sin(t);
  s.hand_velocity[0] = -0.05 * std::sin(t);
  s.hand_velocity[1] = 0.05 * std::cos(t);
  s.start[0] = 0.05;
  s.start[1] = 0.75;
  s.object[0] = -0.30;
  s.object[1] = 1.05;
  s.num_joints = 3;
  for (int j = 0; j < 3; ++j) {
    s.joint_angle[j] = 0.3 * j + 0.01 * t;
    s.joint_velocity[j] = 0.01;
  }
  return s;
}

demo_sample_t sample(std::int64_t demo, std::int32_t index, std::int32_t count) {
  const arm_state_t s = state(index, 0.1 * index);
  demo_sample_t m{};
  m.utime = s.utime;
  m.demo_id = demo;
  m.index = index;
  m.count = count;
  const auto x = arm::make_state(s.hand, s.start, s.object);
  for (int i = 0; i < 8; ++i) m.state[i] = x[static_cast<std::size_t>(i)];
  m.velocity[0] = s.hand_velocity[0];
  m.velocity[1] = s.hand_velocity[1];
  return m;
}

demo_event_t event(std::int32_t type, std::int64_t id) {
  demo_event_t e{};
  e.utime = 1;
  e.type = type;
  e.demo_id = id;
  return e;
}

controller_mode_t mode(std::int32_t m) {
  controller_mode_t c{};
  c.utime = 1;
  c.mode = m;
  return c;
}

template <class Msg>
Bytes encoded(const Msg& m) {
  Bytes b;
  ilogmr::fuzz::append_message(b, 0, m);
  return Bytes(b.begin() + 3, b.end());
}

class Writer {
 public:
  explicit Writer(std::filesystem::path dir) : dir_(std::move(dir)) { std::filesystem::create_directories(dir_); }
  void write(const Bytes& b) {
    char name[32];
    std::snprintf(name, sizeof name, "seed_%03d", n_++);
    std::ofstream out(dir_ / name, std::ios::binary);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  int count() const { return n_; }

 private:
  std::filesystem::path dir_;
  int n_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::strcmp(argv[1], "--help") == 0) {
    std::printf(
        "usage: %s <out dir>\nWrites the starting corpus of every ilogmr fuzz target into <out dir>/<target>/.\n",
        argv[0]);
    return argc == 2 ? 0 : 2;
  }
  const std::filesystem::path out = argv[1];
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  {  // controller_state: tag = milliseconds before arrival.
    Writer w(out / "controller_state");
    Bytes b;
    for (int k = 0; k < 20; ++k) ilogmr::fuzz::append_message(b, 10, state(k, 0.1 * k));
    w.write(b);
    b.clear();  // repeats, reordering, a restart after silence
    for (int k : {0, 1, 1, 3, 2, 4}) ilogmr::fuzz::append_message(b, 10, state(k, 0.1 * k));
    ilogmr::fuzz::append_message(b, 200, state(0, 0.0));
    ilogmr::fuzz::append_message(b, 10, state(1, 0.1));
    w.write(b);
    b.clear();  // non-finite and out-of-range values
    arm_state_t s = state(5, 0.5);
    s.hand[0] = nan;
    ilogmr::fuzz::append_message(b, 10, s);
    s = state(6, 0.6);
    s.object[1] = inf;
    ilogmr::fuzz::append_message(b, 10, s);
    s = state(7, 0.7);
    s.num_joints = 4;
    ilogmr::fuzz::append_message(b, 10, s);
    s = state(8, 0.8);
    s.start[0] = 5e3;
    ilogmr::fuzz::append_message(b, 10, s);
    s = state(9, 0.9);
    s.num_joints = 1;
    s.joint_angle[2] = nan;
    ilogmr::fuzz::append_message(b, 10, s);
    const Bytes e = encoded(state(10, 1.0));
    ilogmr::fuzz::append_record(b, 10, e.data(), e.size() - 3);  // truncated
    w.write(b);
  }
  {  // controller_sample: first byte picks the cap.
    Writer w(out / "controller_sample");
    for (int cap : {0, 9}) {
      Bytes b{static_cast<std::uint8_t>(cap)};
      const Bytes m = encoded(sample(3, 4, 10));
      b.insert(b.end(), m.begin(), m.end());
      w.write(b);
    }
    demo_sample_t m = sample(3, 10, 10);  // index == count
    Bytes b{0};
    const Bytes e = encoded(m);
    b.insert(b.end(), e.begin(), e.end());
    w.write(b);
  }
  {  // controller_limits: 8 doubles.
    Writer w(out / "controller_limits");
    const double cases[][8] = {{0.0, 0.75, 0.1, 0.1, 0.6, 0.01, 0.75, 0.575},
                               {0.74, 1.29, 2.0, 2.0, 0.6, 0.01, 0.75, 0.575},
                               {-0.8, 0.1, -1.0, -1.0, 0.6, 0.01, 0.75, 0.575},
                               {0.0, 0.75, 100.0, -100.0, 0.6, 0.01, 0.75, 0.575},
                               {nan, 0.75, 0.1, 0.1, 0.6, 0.01, 0.75, 0.575}};
    for (const auto& c : cases) {
      Bytes b(sizeof c);
      std::memcpy(b.data(), c, sizeof c);
      w.write(b);
    }
  }
  {  // controller_io: tag % 4 = state, mode, event, sample; tag 4: a renumbered state.
    Writer w(out / "controller_io");
    Bytes b;
    ilogmr::fuzz::append_message(b, 1, mode(controller_mode_t::REPRODUCE));
    for (int i = 0; i < 40; ++i) ilogmr::fuzz::append_message(b, 3, sample(1, i, 40));
    for (int k = 0; k < 20; ++k) ilogmr::fuzz::append_message(b, 4, state(k, 0.1 * k));
    w.write(b);
    b.clear();
    ilogmr::fuzz::append_message(b, 2, event(demo_event_t::BEGIN, -1));
    for (int k = 0; k < 5; ++k) ilogmr::fuzz::append_message(b, 4, state(100 + k, 0.1 * k));
    ilogmr::fuzz::append_message(b, 2, event(demo_event_t::END, -1));
    ilogmr::fuzz::append_message(b, 2, event(demo_event_t::DELETED, 1));
    ilogmr::fuzz::append_message(b, 1, mode(controller_mode_t::IDLE));
    ilogmr::fuzz::append_message(b, 1, mode(7));
    w.write(b);
    b.clear();  // a fast demonstration towards the workspace edge, then states there
    ilogmr::fuzz::append_message(b, 1, mode(controller_mode_t::REPRODUCE));
    for (int i = 0; i < 30; ++i) {
      demo_sample_t m = sample(2, i, 30);
      m.velocity[0] = 50.0;
      m.velocity[1] = 50.0;
      ilogmr::fuzz::append_message(b, 3, m);
    }
    for (int k = 0; k < 10; ++k) {
      arm_state_t s = state(200 + k, 0.0);
      s.hand[0] = 0.749;
      s.hand[1] = 1.299;
      ilogmr::fuzz::append_message(b, 4, s);
    }
    w.write(b);
  }
  {  // recorder: odd tag = event, even tag = state.
    Writer w(out / "recorder");
    Bytes b;
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::BEGIN, -1));
    for (int k = 0; k < 12; ++k) ilogmr::fuzz::append_message(b, 0, state(k, 0.1 * k));
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::END, -1));
    w.write(b);
    b.clear();
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::BEGIN, -1));
    for (int k = 0; k < 4; ++k) ilogmr::fuzz::append_message(b, 0, state(k, 0.1 * k));
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::CANCEL, -1));
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::END, -1));
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::BEGIN, -1));
    for (int k = 10; k < 70; ++k) ilogmr::fuzz::append_message(b, 0, state(k, 0.1 * k));  // too long
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::END, -1));
    w.write(b);
    b.clear();  // extreme but finite values, a scene change
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::BEGIN, -1));
    arm_state_t s = state(1, 0.0);
    s.hand[0] = 1e308;
    s.utime = std::numeric_limits<std::int64_t>::min();
    ilogmr::fuzz::append_message(b, 0, s);
    s = state(2, 0.0);
    s.hand[0] = -1e308;
    s.utime = std::numeric_limits<std::int64_t>::max();
    ilogmr::fuzz::append_message(b, 0, s);
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::END, -1));
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::BEGIN, -1));
    s = state(3, 0.0);
    ilogmr::fuzz::append_message(b, 0, s);
    s = state(4, 0.0);
    s.episode_id = 2;
    ilogmr::fuzz::append_message(b, 0, s);
    ilogmr::fuzz::append_message(b, 1, event(demo_event_t::END, -1));
    w.write(b);
  }
  std::printf("ilogmr-fuzz-seeds: wrote the starting corpora under %s\n", out.c_str());
  return 0;
}
