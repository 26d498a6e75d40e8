// Fuzz target: the whole input side of the running controller. A Controller (lockstep, reproduce
// mode, empty store) runs its threads on a memq:// instance; every record of the input is
// published as one message on the channel its tag selects (tag % 4: ILOGMR_STATE, ILOGMR_MODE,
// ILOGMR_DEMO_EVENT, ILOGMR_SAMPLE; a state with tag bit 2 set gets the next sequence number
// written into its bytes, so mutated streams stay in order) and dispatched to the daemon's own LCM callbacks (decode,
// admission, mode and event handling, learner submission). Samples that pass go into the model,
// states that pass are ticked, so fuzzed data reaches prediction and the limits. Invariants:
//  - every message is accounted for exactly once: admitted (state, sample, mode, event), refused
//    by reason, or refused by the learner's full queue; no callback throws; LCM never errors;
//  - every command published is finite, at most the maximum speed, never carries a hand inside
//    the workspace out of it within one period, and is zero when flagged stale/no data/shutdown;
//  - the tick never allocates (the daemon's own counter), every status message decodes and is
//    consistent.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "controller/control_loop.hpp"
#include "fuzz_check.hpp"
#include "fuzz_records.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/controller_status_t.hpp"
#include "ilogmr/velocity_command_t.hpp"
#include "protocol/channels.hpp"
#include "protocol/lcm_codec.hpp"

namespace ctl = ilogmr::controller;
using ilogmr::arm_state_t;
using ilogmr::controller_status_t;
using ilogmr::velocity_command_t;

namespace {

constexpr const char* kChannels[4] = {ilogmr::channels::kState, ilogmr::channels::kMode, ilogmr::channels::kDemoEvent,
                                      ilogmr::channels::kSample};
constexpr int kInputsPerController = 4000;  // a fresh controller (empty model) this often
constexpr std::size_t kMaxRemembered = 1 << 16;

std::int64_t accounted(const ctl::RunSummary& s) {
  // Samples refused on the I/O side (implausible, too fast, not committed, over the rate) are counted apart.
  std::int64_t n =
      s.io.states + s.io.samples + s.io.refused_samples() + s.io.modes + s.io.events + s.learner.queue_full;
  for (std::size_t i = 1; i < s.io.rejected.size(); ++i) n += s.io.rejected[i];
  return n;
}

class Harness {
 public:
  Harness() : lcm_("memq://") {
    FUZZ_CHECK(lcm_.good(), "memq:// did not open");
    lcm_.subscribe(ilogmr::channels::kCommand, &Harness::on_command, this);
    lcm_.subscribe(ilogmr::channels::kStatus, &Harness::on_status, this);
    config_.url = "memq://";
    config_.no_store = true;
    config_.lockstep = true;
    config_.initial_mode = ilogmr::controller_mode_t::REPRODUCE;
    config_.model.num_neighbors = 16;  // small local sets keep the ticks fast; same code paths
    config_.model.num_components = 2;
    config_.model.capacity = 4096;
    config_.max_pending_samples = 1024;
    config_.max_samples_per_demo = 256;
    config_.status_hz = 100.0;
    config_.quiet = true;
    limits_ = config_.effective_limits();
    fresh();
  }
  ~Harness() {
    stop();
    if (std::getenv("ILOGMR_FUZZ_VERBOSE") != nullptr) {
      std::fprintf(stderr,
                   "fuzz_controller_io: %ld inputs, %lld messages, %lld states admitted, %lld samples learned, "
                   "%lld commands checked (%lld valid, %lld clamped), %lld status messages\n",
                   inputs_, messages_, states_, samples_, commands_, valid_, clamped_, statuses_);
    }
  }

  void run(const std::uint8_t* data, std::size_t size) {
    if (++inputs_ % kInputsPerController == 0) fresh();
    const ctl::RunSummary before = controller_->summary();
    std::int64_t sent = 0;
    ilogmr::fuzz::RecordReader in(data, size);
    ilogmr::fuzz::Record r;
    while (in.next(r)) {
      const int ch = r.tag % 4;
      const std::uint8_t* payload = r.data;
      if (ch == 0 && (r.tag & 4) != 0 && r.size >= 24) {
        // Renumbered: seq (bytes 16..23, big-endian) set to the next of this controller's
        // stream, so mutated states are not all refused as repeated or out of order.
        buf_.assign(r.data, r.data + r.size);
        const std::int64_t seq = next_seq_++;
        for (int i = 0; i < 8; ++i)
          buf_[16 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(seq >> (56 - 8 * i));
        payload = buf_.data();
      }
      if (ch == 0) remember_state(payload, r.size);
      lcm_.publish(kChannels[ch], payload, static_cast<unsigned int>(r.size));
      ++sent;
      drain();
    }
    drain();
    const ctl::RunSummary after = controller_->summary();
    FUZZ_CHECK(accounted(after) - accounted(before) == sent, "a message was not accounted for exactly once");
    FUZZ_CHECK(after.io.callback_errors == 0, "an exception reached an LCM callback");
    FUZZ_CHECK(after.io.lcm_errors == 0, "LCM reported an error");
    FUZZ_CHECK(after.tick_allocations == 0, "the control tick allocated");
    FUZZ_CHECK(after.io.publish_failures == 0, "a publication failed");
    FUZZ_CHECK(after.store_size <= static_cast<std::int64_t>(config_.model.capacity),
               "the model holds more than its capacity");
    messages_ += sent;
    states_ += after.io.states - before.io.states;
    samples_ += after.io.samples - before.io.samples;
  }

 private:
  void fresh() {
    stop();
    controller_ = std::make_unique<ctl::Controller>(config_, std::vector<ctl::Demo>{});
    next_seq_ = 0;
    controller_->start(lcm_, /*handle_input=*/false);
  }
  void stop() {
    if (!controller_) return;
    controller_->stop();
    drain();  // the final zero command and status
    controller_.reset();
  }
  void drain() {
    for (int i = 0; i < 100000 && lcm_.handleTimeout(0) > 0; ++i) {
    }
  }
  void remember_state(const std::uint8_t* data, std::size_t size) {
    arm_state_t s{};
    if (!ilogmr::decode_exact(size > 0 ? data : nullptr, static_cast<std::int64_t>(size), s)) return;
    if (hands_.size() >= kMaxRemembered) hands_.clear();
    hands_.emplace(s.seq, std::array<double, 2>{s.hand[0], s.hand[1]});
  }

  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    velocity_command_t c{};
    FUZZ_CHECK(ilogmr::decode_exact(rbuf->data, rbuf->data_size, c), "a command does not decode");
    for (double v : c.velocity) FUZZ_CHECK(std::isfinite(v), "non-finite command velocity");
    for (double v : c.covariance) FUZZ_CHECK(std::isfinite(v), "non-finite command covariance");
    const double speed = std::hypot(c.velocity[0], c.velocity[1]);
    FUZZ_CHECK(speed <= limits_.max_speed * (1.0 + 1e-12), "command above the maximum speed");
    const int zero_flags =
        velocity_command_t::FLAG_STALE | velocity_command_t::FLAG_NO_DATA | velocity_command_t::FLAG_SHUTDOWN;
    if ((c.flags & zero_flags) != 0) FUZZ_CHECK(speed == 0.0, "a stale/no-data/shutdown command moves");
    FUZZ_CHECK((c.flags & ~63) == 0, "unknown command flags");
    ++commands_;
    if ((c.flags & velocity_command_t::FLAG_VALID) != 0) ++valid_;
    if ((c.flags & velocity_command_t::FLAG_CLAMPED) != 0) ++clamped_;
    if (c.state_seq < 0) {
      FUZZ_CHECK(speed == 0.0, "a command answering no state moves");
      return;
    }
    // The hand of the answered state (a restarted source may reuse a seq: any match will do).
    const auto range = hands_.equal_range(c.state_seq);
    if (range.first == range.second) return;  // forgotten
    bool some_ok = false;
    for (auto it = range.first; it != range.second && !some_ok; ++it) {
      bool ok = true;
      for (int i = 0; i < 2; ++i) {
        const double h = it->second[static_cast<std::size_t>(i)];
        const double lo = limits_.workspace_min[static_cast<std::size_t>(i)];
        const double hi = limits_.workspace_max[static_cast<std::size_t>(i)];
        const double next = h + c.velocity[i] * limits_.lookahead_s;
        const double tol = 1e-9 * (1.0 + std::fabs(h));
        if (h >= lo && h <= hi) ok = ok && next >= lo - tol && next <= hi + tol;
        if (h > hi) ok = ok && c.velocity[i] <= 0.0;
        if (h < lo) ok = ok && c.velocity[i] >= 0.0;
      }
      some_ok = ok;
    }
    FUZZ_CHECK(some_ok, "a command leaves the workspace");
  }

  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    controller_status_t st{};
    FUZZ_CHECK(ilogmr::decode_exact(rbuf->data, rbuf->data_size, st), "a status does not decode");
    FUZZ_CHECK(st.tick_allocations == 0, "status reports tick allocations");
    FUZZ_CHECK(st.num_framings >= 0 && st.num_framings <= ilogmr::kMaxFramings, "status num_framings out of range");
    FUZZ_CHECK(st.rejected_decode >= 0 && st.rejected_nonfinite >= 0 && st.rejected_size >= 0 &&
                   st.rejected_out_of_order >= 0 && st.rejected_repeated >= 0 && st.rejected_samples >= 0,
               "negative rejection counter");
    FUZZ_CHECK(st.store_size >= 0 && st.store_size <= static_cast<std::int64_t>(config_.model.capacity),
               "status store_size out of range");
    FUZZ_CHECK(st.clamped >= 0 && st.clamped <= st.ticks, "status clamped out of range");
    ++statuses_;
  }

  lcm::LCM lcm_;
  ctl::ControllerConfig config_;
  ctl::Limits limits_;
  std::unique_ptr<ctl::Controller> controller_;
  std::multimap<std::int64_t, std::array<double, 2>> hands_;
  long inputs_ = 0;
  std::int64_t next_seq_ = 0;
  std::vector<std::uint8_t> buf_;
  long long messages_ = 0, states_ = 0, samples_ = 0, commands_ = 0, valid_ = 0, clamped_ = 0, statuses_ = 0;
};

Harness* harness() {
  static Harness* h = [] {
    auto* p = new Harness();
    std::atexit([] { delete harness(); });
    return p;
  }();
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  harness()->run(data, size);
  return 0;
}
