// ilogmr-teacher: a scripted demonstrator over LCM. For each demonstration it resets the scene,
// waits for the arm to show the new scene at its start, brackets the demonstration with BEGIN/END
// and drives the hand along the task's reference path, answering every state with one velocity
// command (so it works with a lockstep simulator). The task follows from the object's region
// only; nothing on the wire names it.
#include <lcm/lcm-cpp.hpp>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli/app.hpp"
#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/demo_sample_t.hpp"
#include "ilogmr/scene_reset_t.hpp"
#include "ilogmr/velocity_command_t.hpp"
#include "protocol/channels.hpp"
#include "protocol/clock.hpp"
#include "protocol/lcm_codec.hpp"
#include "protocol/scene.hpp"
#include "protocol/udpm_port.hpp"
#include "store/demo_csv.hpp"
#include "teacher/tasks.hpp"

namespace {

using ilogmr::scene::Region;
using ilogmr::scene::Vec2;
using ilogmr::teacher::RefPath;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

using ilogmr::wall_utime;

double dist(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

//! One demonstration to give.
struct Plan {
  Region region = Region::kUpperLeft;  // evaluation only; never published
  Vec2 start{}, object{};
  RefPath path;
  std::string label;  // "task 2 (S)" or "csv demo 'x'"
};

struct Options {
  std::string url = ilogmr::channels::kDefaultUrl;
  int demos_per_task = 5;
  std::string tasks = "1,2,3,4";
  std::string order = "shuffled";
  std::uint64_t seed = 1;
  int count = 0;
  std::vector<double> start, object;
  bool outside = false;
  double start_scale = 1.0;   // the start square's (and the outside ring's) half-sizes x this
  double object_scale = 1.0;  // the object squares' half-sizes x this
  std::string csv;
  double time_scale = 1.0;
  double gain = 8.0;
  double variability = 1.0;
  std::string style = "A";
  double dt = 0.01;
  double settle_tol = 0.005;
  double timeout_s = 10.0;
  bool wait_recorder = true;
  double recorder_timeout_s = 10.0;
  int retries = 2;  // demonstrations a recorder did not confirm are given again, this many times
  bool teach_mode = false;
  double abort_error = 0.05;
  std::string plan_csv;
  bool quiet = false;
};

std::vector<int> parse_tasks(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  std::string tok;
  while (std::getline(in, tok, ',')) {
    if (tok.empty()) continue;
    std::size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || v < 1 || v > ilogmr::scene::kNumRegions)
      throw CLI::ValidationError("--tasks",
                                 "'" + tok + "' is not a task 1.." + std::to_string(ilogmr::scene::kNumRegions));
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  if (out.empty()) throw CLI::ValidationError("--tasks", "no task given");
  return out;
}

std::vector<Plan> scripted_plans(const Options& o) {
  ilogmr::teacher::Rng rng(o.seed);
  std::vector<Region> regions;
  for (int t : parse_tasks(o.tasks))
    for (int i = 0; i < o.demos_per_task; ++i) regions.push_back(ilogmr::teacher::region_from_int(t));
  if (o.order == "shuffled") {
    for (std::size_t i = regions.size(); i > 1; --i)
      std::swap(regions[i - 1], regions[static_cast<std::size_t>(rng.below(static_cast<int>(i)))]);
  }
  if (o.count > 0) {
    std::vector<Region> c;
    for (int i = 0; i < o.count && !regions.empty(); ++i)
      c.push_back(regions[static_cast<std::size_t>(i) % regions.size()]);
    regions = c;
  }
  ilogmr::teacher::TaskOptions to;
  to.dt = o.dt;
  to.variability = o.variability;
  to.style = ilogmr::teacher::style_from_string(o.style);
  std::vector<Plan> plans;
  for (Region c : regions) {
    Plan p;
    p.region = c;
    p.start = o.outside ? ilogmr::teacher::random_outside_start(rng, o.start_scale)
                        : ilogmr::teacher::random_start(rng, o.start_scale);
    p.object = ilogmr::teacher::random_object(c, rng, o.object_scale);
    if (o.start.size() == 2) p.start = {o.start[0], o.start[1]};
    if (o.object.size() == 2) {
      p.object = {o.object[0], o.object[1]};
      p.region = c = ilogmr::scene::region_of(p.object);
    }
    p.path = ilogmr::teacher::make_task(c, p.start, p.object, rng, to);
    p.label = "task " + std::to_string(static_cast<int>(c)) + " (" + ilogmr::teacher::task_name(c) + ")";
    if (!ilogmr::teacher::inside_workspace(p.path)) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s from start (%.3f, %.3f) with object (%.3f, %.3f) leaves the workspace",
                    p.label.c_str(), p.start[0], p.start[1], p.object[0], p.object[1]);
      throw std::runtime_error(buf);
    }
    plans.push_back(std::move(p));
  }
  return plans;
}

std::vector<Plan> csv_plans(const Options& o) {
  const auto demos = ilogmr::store::read_demo_csv(o.csv);
  std::vector<Plan> plans;
  for (const auto& d : demos) {
    if (o.count > 0 && static_cast<int>(plans.size()) >= o.count) break;
    const std::string where = o.csv + ":" + std::to_string(d.first_line) + ": demo '" + d.label + "': ";
    for (std::size_t k = 0; k < d.t.size(); ++k) {
      if (dist(d.object[k], d.object[0]) > 1e-6) {
        throw std::runtime_error(o.csv + ":" + std::to_string(d.line[k]) + ": demo '" + d.label +
                                 "': the object moves during the demonstration (the scene's object is fixed)");
      }
      const Vec2& h = d.hand[k];
      if (h[0] < ilogmr::scene::kWorkspaceMin[0] || h[0] > ilogmr::scene::kWorkspaceMax[0] ||
          h[1] < ilogmr::scene::kWorkspaceMin[1] || h[1] > ilogmr::scene::kWorkspaceMax[1]) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "hand (%.3f, %.3f) is outside the workspace box [%.2f, %.2f] x [%.2f, %.2f]",
                      h[0], h[1], ilogmr::scene::kWorkspaceMin[0], ilogmr::scene::kWorkspaceMax[0],
                      ilogmr::scene::kWorkspaceMin[1], ilogmr::scene::kWorkspaceMax[1]);
        throw std::runtime_error(o.csv + ":" + std::to_string(d.line[k]) + ": demo '" + d.label + "': " + buf);
      }
    }
    std::vector<double> t(d.t);
    for (double& v : t) v = (v - d.t.front()) * o.time_scale;
    Plan p;
    p.object = d.object.front();
    p.start = d.start;
    p.region = ilogmr::scene::region_of(p.object);
    p.path = ilogmr::teacher::track_path(t, d.hand, o.dt);
    p.path.region = p.region;
    p.label = "csv demo '" + d.label + "'";
    const double v = p.path.max_speed();
    if (v > ilogmr::scene::kMaxHandSpeed) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "speed %.2f m/s exceeds the hand speed limit %.2f m/s (slow it down with --time-scale %.2f)", v,
                    ilogmr::scene::kMaxHandSpeed, 1.05 * v / ilogmr::scene::kMaxHandSpeed * o.time_scale);
      throw std::runtime_error(where + buf);
    }
    plans.push_back(std::move(p));
  }
  return plans;
}

void write_plan_csv(const std::string& file, const std::vector<Plan>& plans) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file + ": cannot open for writing");
  out << "demo,t,hand_x,hand_y,object_x,object_y,start_x,start_y,region\n";
  out.precision(9);
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const Plan& p = plans[i];
    for (std::size_t k = 0; k < p.path.pos.size(); ++k) {
      out << i + 1 << ',' << static_cast<double>(k) * p.path.dt << ',' << p.path.pos[k][0] << ',' << p.path.pos[k][1]
          << ',' << p.object[0] << ',' << p.object[1] << ',' << p.start[0] << ',' << p.start[1] << ','
          << static_cast<int>(p.region) << '\n';
    }
  }
  if (!out) throw std::runtime_error(file + ": write error");
}

//! Drives the arm through the plans over LCM.
class Driver {
 public:
  Driver(lcm::LCM& lcm, const Options& o) : lcm_(lcm), o_(o) {
    // LCM drops messages beyond a subscription's queue capacity (default 30): every state must be
    // answered (lockstep) and a recorder's sample burst must not be lost.
    lcm::Subscription* state = lcm_.subscribeFunction(ilogmr::channels::kState, &Driver::on_state_raw, this);
    lcm::Subscription* sample = lcm_.subscribeFunction(ilogmr::channels::kSample, &Driver::on_sample_raw, this);
    if (state == nullptr || sample == nullptr)
      throw std::runtime_error("cannot subscribe on " + o.url + " (see the LCM message above)");
    state->setQueueCapacity(10'000);
    sample->setQueueCapacity(100'000);
  }

  //! Gives every demonstration; returns the process exit code.
  int run(const std::vector<Plan>& plans) {
    if (o_.teach_mode) publish_mode(ilogmr::controller_mode_t::TEACH);
    int given = 0;
    for (std::size_t i = 0; i < plans.size() && !g_stop; ++i) {
      const Plan& p = plans[i];
      std::string error;
      bool ok = give(p, error);
      // A demonstration that no recorder confirmed (its BEGIN or END datagram lost, or the
      // recorder not yet subscribed) is given again: a person would repeat it too.
      for (int attempt = 1; ok && !g_stop && o_.wait_recorder && !recorded_ && attempt <= o_.retries; ++attempt) {
        ++repeated_;
        std::fprintf(stderr, "teacher: demo %zu/%zu (%s) was not confirmed by a recorder; giving it again (%d/%d)\n",
                     i + 1, plans.size(), p.label.c_str(), attempt, o_.retries);
        ok = give(p, error);
      }
      if (g_stop) break;
      if (!ok) {
        std::fprintf(stderr, "teacher: demo %zu/%zu (%s): %s\n", i + 1, plans.size(), p.label.c_str(), error.c_str());
        finish();
        return 1;
      }
      ++given;
      if (!o_.quiet) {
        char rec[64] = "";
        if (recorded_)
          std::snprintf(rec, sizeof rec, "; recorded as demonstration %lld", static_cast<long long>(last_demo_id_));
        std::printf(
            "demo %zu/%zu: %s, start (%.3f, %.3f), object (%.3f, %.3f), %.2f s, %d states, tracking error max %.1f "
            "mm%s\n",
            i + 1, plans.size(), p.label.c_str(), p.start[0], p.start[1], p.object[0], p.object[1], p.path.duration(),
            states_in_demo_, 1000.0 * max_error_, rec);
        std::fflush(stdout);
      }
    }
    finish();
    if (g_stop) {
      std::fprintf(stderr, "teacher: interrupted after %d demonstration(s)\n", given);
      return 130;
    }
    std::printf(
        "teacher: %d demonstration(s) given (%d given again, unconfirmed); %lld repeated or out-of-order state(s) "
        "ignored, "
        "%lld bad message(s)\n",
        given, repeated_, static_cast<long long>(ignored_states_), static_cast<long long>(bad_messages_));
    return 0;
  }

 private:
  enum class Phase { kReset, kSettle, kRun, kWaitRecorder, kDone };

  static void on_state_raw(const lcm::ReceiveBuffer* rbuf, const std::string&, Driver* self) {
    ilogmr::arm_state_t s{};
    if (!ilogmr::decode_exact(rbuf->data, rbuf->data_size, s) || !finite_state(s)) {
      ++self->bad_messages_;
      return;
    }
    if (self->have_seq_ && s.seq <= self->last_seq_) {
      ++self->ignored_states_;
      return;
    }
    self->have_seq_ = true;
    self->last_seq_ = s.seq;
    self->inbox_.push_back(s);
  }

  static void on_sample_raw(const lcm::ReceiveBuffer* rbuf, const std::string&, Driver* self) {
    ilogmr::demo_sample_t m{};
    if (!ilogmr::decode_exact(rbuf->data, rbuf->data_size, m)) return;
    // Samples are published only after the commit: the first one of a new demonstration id, with
    // the time of a state of this demonstration, proves that the recorder has stored it. (A
    // recorder still republishing an earlier demonstration, e.g. another teacher's last one, sends
    // a new id too, but with earlier states.)
    if (self->phase_ == Phase::kWaitRecorder && m.demo_id != self->last_demo_id_ && m.utime >= self->demo_t0_) {
      self->recorded_ = true;
      self->last_demo_id_ = m.demo_id;
    }
  }

  static bool finite_state(const ilogmr::arm_state_t& s) {
    for (int i = 0; i < 2; ++i) {
      if (!std::isfinite(s.hand[i]) || !std::isfinite(s.start[i]) || !std::isfinite(s.object[i]) ||
          !std::isfinite(s.hand_velocity[i])) {
        return false;
      }
    }
    return true;
  }

  void publish_mode(int mode) {
    ilogmr::controller_mode_t m;
    m.utime = wall_utime();
    m.mode = mode;
    lcm_.publish(ilogmr::channels::kMode, &m);
  }

  void publish_event(int type) {
    ilogmr::demo_event_t e{};  // count and source_id 0: a demonstrator's event
    e.utime = wall_utime();
    e.type = type;
    e.demo_id = -1;
    lcm_.publish(ilogmr::channels::kDemoEvent, &e);
  }

  void publish_reset(const Plan& p) {
    ilogmr::scene_reset_t r;
    r.utime = wall_utime();
    r.object[0] = p.object[0];
    r.object[1] = p.object[1];
    r.start[0] = p.start[0];
    r.start[1] = p.start[1];
    lcm_.publish(ilogmr::channels::kReset, &r);
  }

  void command(const ilogmr::arm_state_t& s, const Vec2& v) {
    ilogmr::velocity_command_t c;
    c.utime = wall_utime();
    c.state_seq = s.seq;
    double vx = v[0], vy = v[1];
    const double speed = std::hypot(vx, vy), limit = 0.95 * ilogmr::scene::kMaxHandSpeed;
    if (speed > limit) {
      vx *= limit / speed;
      vy *= limit / speed;
    }
    c.velocity[0] = vx;
    c.velocity[1] = vy;
    for (double& x : c.covariance) x = 0.0;
    c.flags = ilogmr::velocity_command_t::FLAG_TEACHER;
    cmd_buf_.encode(c);
    lcm_.publish(ilogmr::channels::kCommand, cmd_buf_.data(), cmd_buf_.size());
  }

  //! Gives one demonstration; false with a reason on failure.
  bool give(const Plan& p, std::string& error) {
    phase_ = Phase::kReset;
    recorded_ = false;
    demo_t0_ = INT64_MAX;
    max_error_ = 0.0;
    states_in_demo_ = 0;
    bool have_t0 = false;
    std::int64_t t0 = 0;
    std::int64_t episode_before = have_episode_ ? episode_ : INT64_MIN;
    publish_reset(p);
    auto phase_start = Clock::now();
    auto last_state = Clock::now();
    int resets_sent = 1;
    while (!g_stop) {
      lcm_.handleTimeout(50);
      const auto now = Clock::now();
      const double since_phase = std::chrono::duration<double>(now - phase_start).count();
      if (inbox_.empty()) {
        if (std::chrono::duration<double>(now - last_state).count() > o_.timeout_s) {
          if (phase_ == Phase::kRun) publish_event(ilogmr::demo_event_t::CANCEL);
          error = "no state on " + std::string(ilogmr::channels::kState) + " for " + std::to_string(o_.timeout_s) +
                  " s (is ilogmr-sim running on " + o_.url + "?)";
          return false;
        }
      } else {
        last_state = now;
      }
      if (phase_ == Phase::kReset && since_phase > o_.timeout_s / 2 && resets_sent < 2) {
        publish_reset(p);  // the first one may have been lost
        ++resets_sent;
      }
      if ((phase_ == Phase::kReset || phase_ == Phase::kSettle) && since_phase > o_.timeout_s) {
        error = phase_ == Phase::kReset
                    ? "the simulator did not apply the scene reset within " + std::to_string(o_.timeout_s) + " s"
                    : "the hand did not settle at the start within " + std::to_string(o_.timeout_s) + " s";
        return false;
      }
      if (phase_ == Phase::kWaitRecorder && (recorded_ || !o_.wait_recorder || since_phase > o_.recorder_timeout_s)) {
        if (!recorded_ && o_.wait_recorder) {
          std::fprintf(
              stderr,
              "teacher: warning: no samples from a recorder on %s within %.0f s (is ilogmr-recorder running?)\n",
              ilogmr::channels::kSample, o_.recorder_timeout_s);
        }
        phase_ = Phase::kDone;
      }
      std::vector<ilogmr::arm_state_t> states;
      states.swap(inbox_);
      for (const auto& s : states) {
        episode_ = s.episode_id;
        have_episode_ = true;
        const Vec2 hand{s.hand[0], s.hand[1]};
        switch (phase_) {
          case Phase::kReset:
            command(s, {0.0, 0.0});
            if (s.episode_id != episode_before && dist({s.object[0], s.object[1]}, p.object) < 1e-6) {
              if (dist({s.start[0], s.start[1]}, p.start) > 1e-6) {
                char buf[160];
                std::snprintf(buf, sizeof buf, "the simulator moved the start to (%.4f, %.4f) (unreachable?)",
                              s.start[0], s.start[1]);
                error = buf;
                return false;
              }
              phase_ = Phase::kSettle;
              phase_start = now;
              episode_before = s.episode_id;
            }
            break;
          case Phase::kSettle:
            if (s.episode_id != episode_before) {
              error = "the scene was reset by someone else while settling";
              return false;
            }
            if (dist(hand, p.start) < o_.settle_tol && std::hypot(s.hand_velocity[0], s.hand_velocity[1]) < 0.02) {
              // The demonstration starts with the next state.
              publish_event(ilogmr::demo_event_t::BEGIN);
              phase_ = Phase::kRun;
              phase_start = now;
            }
            command(s, {0.0, 0.0});
            break;
          case Phase::kRun: {
            if (s.episode_id != episode_before) {
              publish_event(ilogmr::demo_event_t::CANCEL);
              error = "the scene was reset by someone else during the demonstration (cancelled)";
              return false;
            }
            if (!have_t0) {
              have_t0 = true;
              t0 = s.utime;
              demo_t0_ = t0;
            }
            ++states_in_demo_;
            const double tau = static_cast<double>(s.utime - t0) * 1e-6;
            const Vec2 ref = p.path.position_at(tau);
            const double err = dist(ref, hand);
            max_error_ = std::max(max_error_, err);
            if (err > o_.abort_error) {
              publish_event(ilogmr::demo_event_t::CANCEL);
              command(s, {0.0, 0.0});
              char buf[160];
              std::snprintf(buf, sizeof buf,
                            "the hand is %.0f mm off the reference at t = %.2f s (cancelled; joint limits?)",
                            1000.0 * err, tau);
              error = buf;
              return false;
            }
            if (tau >= p.path.duration() - 1e-9) {
              publish_event(ilogmr::demo_event_t::END);
              command(s, {0.0, 0.0});
              phase_ = Phase::kWaitRecorder;
              phase_start = now;
              break;
            }
            const Vec2 v = p.path.velocity_at(tau);
            command(s, {v[0] + o_.gain * (ref[0] - hand[0]), v[1] + o_.gain * (ref[1] - hand[1])});
            break;
          }
          case Phase::kWaitRecorder:
          case Phase::kDone: command(s, {0.0, 0.0}); break;
        }
      }
      if (phase_ == Phase::kDone) return true;
    }
    if (phase_ == Phase::kRun) publish_event(ilogmr::demo_event_t::CANCEL);
    return false;
  }

  void finish() {
    if (o_.teach_mode) publish_mode(ilogmr::controller_mode_t::IDLE);
  }

  lcm::LCM& lcm_;
  const Options& o_;
  std::vector<ilogmr::arm_state_t> inbox_;
  ilogmr::EncodeBuffer<256> cmd_buf_;
  Phase phase_ = Phase::kReset;
  bool have_seq_ = false;
  std::int64_t last_seq_ = 0;
  bool have_episode_ = false;
  std::int64_t episode_ = 0;
  bool recorded_ = false;
  int repeated_ = 0;  // demonstrations given again because no recorder confirmed them
  std::int64_t last_demo_id_ = -1;
  std::int64_t demo_t0_ = INT64_MAX;  // utime of this demonstration's first state (INT64_MAX before it)
  double max_error_ = 0.0;
  int states_in_demo_ = 0;
  std::int64_t ignored_states_ = 0;
  std::int64_t bad_messages_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "ilogmr-teacher: a scripted demonstrator. For each demonstration it resets the scene (object at\n"
      "random in the task's region square, start at random in the central square), waits for the arm,\n"
      "publishes BEGIN, drives the hand along the task (1 reach the object, 2 draw an S, 3 encircle the\n"
      "object, 4 a cyclic rounded square around the centre) with one velocity command per state, and\n"
      "publishes END. The task follows from the region only; nothing on the wire names it."};
  app.add_option("--url", o.url, "LCM URL")->capture_default_str();
  app.add_option("--demos-per-task", o.demos_per_task, "Demonstrations of each task")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--tasks", o.tasks, "Tasks to demonstrate, e.g. 2 or 1,2,3,4,5,6")->capture_default_str();
  app.add_option("--style", o.style, "Demonstrator: A or B (two styles of the same tasks, written apart)")
      ->capture_default_str()
      ->check(CLI::IsMember({"A", "B", "a", "b"}));
  app.add_option("--order", o.order, "shuffled or grouped")
      ->capture_default_str()
      ->check(CLI::IsMember({"shuffled", "grouped"}));
  app.add_option("--seed", o.seed, "Random seed (scenes, order, variability)")->capture_default_str();
  app.add_option("--count", o.count, "Give only the first N demonstrations (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--start", o.start, "Fixed hand start x,y [m] instead of random")->delimiter(',')->expected(2);
  app.add_option("--object", o.object, "Fixed object x,y [m] instead of random (its region selects the task)")
      ->delimiter(',')
      ->expected(2);
  app.add_flag("--outside", o.outside, "Random starts outside the central start square (within scene::kOutsideHalf)");
  app.add_option("--start-scale", o.start_scale,
                 "Scale the start square (and the --outside ring) about the centre "
                 "by this factor (1: the paper experiment's scene)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, ilogmr::scene::kMaxSceneScale));
  app.add_option("--object-scale", o.object_scale,
                 "Scale each object square about its region's centre by this "
                 "factor (1: the paper experiment's scene)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, ilogmr::scene::kMaxSceneScale));
  app.add_option("--csv", o.csv,
                 "Teach from someone else's CSV (demo,t,hand_x,hand_y,object_x,object_y) instead of the scripted tasks")
      ->check(CLI::ExistingFile);
  app.add_option("--time-scale", o.time_scale, "CSV: stretch time by this factor (> 1 slows down)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--gain", o.gain, "Tracking feedback gain [1/s]: v = v_ref + gain * (p_ref - hand)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 50.0));
  app.add_option("--variability", o.variability, "Human-like variation: 0 nominal shapes, 1 default")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 2.0));
  app.add_option("--dt", o.dt, "Reference path sample period [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 0.1));
  app.add_option("--settle-tol", o.settle_tol, "Hand within this of the start before BEGIN [m]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--timeout", o.timeout_s, "Give up when no state arrives or the scene is not applied within this [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--abort-error", o.abort_error,
                 "Cancel a demonstration when the hand is this far off its reference [m]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--wait-recorder,!--no-wait-recorder", o.wait_recorder,
               "After END, wait until the recorder has published the demonstration's samples (default: wait)");
  app.add_option("--recorder-timeout", o.recorder_timeout_s, "How long to wait for the recorder [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--retries", o.retries, "Give a demonstration that no recorder confirmed again, up to this many times")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  app.add_flag("--teach-mode", o.teach_mode, "Publish controller mode TEACH before teaching and IDLE at the end");
  app.add_option("--plan", o.plan_csv, "Write the planned reference paths to this CSV and exit (no LCM)");
  app.add_flag("-q,--quiet", o.quiet, "No line per demonstration (a non-default URL is still printed)");
  ilogmr::cli::add_version_flag(app, "ilogmr-teacher");
  ILOGMR_CLI_PARSE(app, argc, argv);

  std::vector<Plan> plans;
  try {
    plans = o.csv.empty() ? scripted_plans(o) : csv_plans(o);
    if (!o.plan_csv.empty()) {
      write_plan_csv(o.plan_csv, plans);
      std::printf("teacher: wrote %zu planned demonstration(s) to %s\n", plans.size(), o.plan_csv.c_str());
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teacher: %s\n", e.what());
    return 2;
  }
  if (plans.empty()) {
    std::fprintf(stderr, "teacher: nothing to demonstrate\n");
    return 2;
  }
  if (const std::string why = ilogmr::udpm_port_problem(o.url); !why.empty()) {
    std::fprintf(stderr, "teacher: %s\n", why.c_str());
    return 2;
  }
  lcm::LCM lcm(o.url);
  if (!lcm.good()) {
    std::fprintf(stderr, "teacher: cannot open LCM on %s (multicast route missing? see tools/lib/multicast-route)\n",
                 o.url.c_str());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // A non-default URL is always shown, even with --quiet: the bus the demonstrations go out on.
  if (o.quiet && o.url != ilogmr::channels::kDefaultUrl) {
    std::printf("teacher: LCM URL %s\n", o.url.c_str());
    std::fflush(stdout);
  }
  if (!o.quiet) {
    std::printf("teacher: %zu demonstration(s) %s on %s\n", plans.size(),
                o.csv.empty()
                    ? ("(tasks " + o.tasks + ", " + o.order + ", seed " + std::to_string(o.seed) + ")").c_str()
                    : ("from " + o.csv).c_str(),
                o.url.c_str());
    std::fflush(stdout);
  }
  try {
    Driver driver(lcm, o);
    return driver.run(plans);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teacher: %s\n", e.what());
    return 2;
  }
}
