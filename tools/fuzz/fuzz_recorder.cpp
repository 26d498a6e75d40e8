// Fuzz target: the recorder's input side (tools/recorder), Recorder::on_event and
// Recorder::on_state, the functions its LCM handlers call with the received bytes. Each record
// of the input goes to on_event (odd tag) or on_state (even tag); then the recorder is flushed,
// committing to a real store (SQLite in /dev/shm, else the temp dir) and publishing the samples
// on memq://. Invariants:
//  - no crash, no undefined behaviour, no exception out of the handlers;
//  - what the store gained is exactly what the recorder reports as committed; every new
//    demonstration holds 1..max_samples samples, loads with a valid checksum and finite values;
//  - the published samples are exactly the committed ones (demo id, index, count, values);
//  - a demonstration over max_samples is refused, not buffered without bound.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "fuzz_check.hpp"
#include "fuzz_records.hpp"
#include "ilogmr/demo_sample_t.hpp"
#include "protocol/channels.hpp"
#include "protocol/lcm_codec.hpp"
#include "recorder/recorder.hpp"
#include "store/demo_store.hpp"

using ilogmr::demo_sample_t;
namespace store = ilogmr::store;

namespace {

constexpr std::size_t kMaxSamples = 48;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

class Harness {
 public:
  Harness() : lcm_("memq://") {
    FUZZ_CHECK(lcm_.good(), "memq:// did not open");
    const std::string dir =
        std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
    path_ = dir + "/ilogmr-fuzz-recorder-" + std::to_string(::getpid()) + ".db";
    remove_files();
    store_ = std::make_unique<store::DemoStore>(path_);
    lcm_.subscribe(ilogmr::channels::kSample, &Harness::on_sample, this);
  }
  ~Harness() {
    if (std::getenv("ILOGMR_FUZZ_VERBOSE") != nullptr) {
      std::fprintf(stderr,
                   "fuzz_recorder: %ld inputs, %lld states admitted, %lld demonstrations committed, "
                   "%lld samples published, %lld refused as too long, %lld non-finite refusals\n",
                   inputs_, states_, committed_, published_total_, too_long_, nonfinite_);
    }
    store_.reset();
    remove_files();
  }

  void run(const std::uint8_t* data, std::size_t size) {
    published_.clear();
    ilogmr::recorder::RecorderOptions opt;
    opt.max_samples = kMaxSamples;
    opt.source = "fuzz";
    opt.publish = true;
    opt.publish_rate_hz = 0.0;
    // Refusals for back-pressure (too many commits pending) are allowed, and so (known
    // limitation, see the reliability notes) is the store refusing a demonstration whose finite
    // but huge positions give an infinite velocity: nothing is stored and it is counted. Any other
    // store failure breaks an invariant.
    std::vector<std::string> failures;
    long long nonfinite = 0;
    opt.log = [&failures, &nonfinite](const std::string& line) {
      if (line.find("NOT stored") == std::string::npos || line.find("already pending") != std::string::npos) return;
      if (line.find("has a non-finite value") != std::string::npos) {
        ++nonfinite;
      } else {
        failures.push_back(line);
      }
    };
    ilogmr::recorder::Recorder rec(lcm_, *store_, opt);
    ilogmr::fuzz::RecordReader in(data, size);
    ilogmr::fuzz::Record r;
    std::int64_t states = 0;
    while (in.next(r)) {
      const void* p = r.size > 0 ? r.data : nullptr;
      if ((r.tag & 1) != 0) {
        rec.on_event(p, static_cast<std::int64_t>(r.size));
      } else {
        rec.on_state(p, static_cast<std::int64_t>(r.size));
        ++states;
      }
    }
    rec.flush();
    for (int i = 0; i < 1000000 && lcm_.handleTimeout(0) > 0; ++i) {
    }
    const ilogmr::recorder::RecorderStats st = rec.stats();
    FUZZ_CHECK(st.states <= states, "more states counted than received");
    for (const std::string& f : failures) std::fprintf(stderr, "%s\n", f.c_str());
    FUZZ_CHECK(failures.empty(), "the store refused a demonstration the recorder built");
    const auto demos = store_->list();
    FUZZ_CHECK(static_cast<std::int64_t>(demos.size()) == st.committed, "store and committed count differ");
    std::size_t total = 0;
    for (const auto& d : demos) {
      FUZZ_CHECK(d.num_samples >= 1 && d.num_samples <= static_cast<std::int64_t>(kMaxSamples),
                 "a demonstration beyond max_samples was stored");
      const std::vector<store::Sample> samples = store_->load(d.id);  // checksum, finite values
      total += samples.size();
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const auto it = published_.find({d.id, static_cast<std::int32_t>(i)});
        FUZZ_CHECK(it != published_.end(), "a committed sample was not published");
        const demo_sample_t& m = it->second;
        FUZZ_CHECK(m.count == static_cast<std::int32_t>(samples.size()), "published count differs");
        for (int k = 0; k < 8; ++k)
          FUZZ_CHECK(same_bits(m.state[k], samples[i].state[static_cast<std::size_t>(k)]), "published state differs");
        for (int k = 0; k < 2; ++k)
          FUZZ_CHECK(same_bits(m.velocity[k], samples[i].velocity[static_cast<std::size_t>(k)]),
                     "published velocity differs");
      }
    }
    FUZZ_CHECK(published_.size() == total, "samples published that were not committed");
    FUZZ_CHECK(st.samples_published == static_cast<std::int64_t>(total), "samples_published miscounted");
    ++inputs_;
    states_ += st.states;
    committed_ += st.committed;
    published_total_ += st.samples_published;
    too_long_ += st.refused_too_long;
    nonfinite_ += nonfinite;
    for (const auto& d : demos) store_->remove(d.id);  // keep the store small across runs
  }

 private:
  void remove_files() {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path_ + suffix);
  }
  void on_sample(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    demo_sample_t m{};
    FUZZ_CHECK(ilogmr::decode_exact(rbuf->data, rbuf->data_size, m), "a published sample does not decode");
    for (double v : m.state) FUZZ_CHECK(std::isfinite(v), "a published sample is not finite");
    for (double v : m.velocity) FUZZ_CHECK(std::isfinite(v), "a published sample is not finite");
    FUZZ_CHECK(m.index >= 0 && m.index < m.count, "a published sample's index is out of range");
    FUZZ_CHECK(published_.emplace(std::make_pair(m.demo_id, m.index), m).second, "a sample was published twice");
  }

  lcm::LCM lcm_;
  std::string path_;
  std::unique_ptr<store::DemoStore> store_;
  std::map<std::pair<std::int64_t, std::int32_t>, demo_sample_t> published_;
  long inputs_ = 0;
  long long states_ = 0, committed_ = 0, published_total_ = 0, too_long_ = 0, nonfinite_ = 0;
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
