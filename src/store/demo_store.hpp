// Durable store of demonstrations (SQLite, WAL, schema version, per-demonstration checksum).
// A demonstration is committed atomically or not at all; a corrupt store is reported with the
// file's name and never loaded silently.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "protocol/task_space.hpp"

namespace ilogmr::store {

//! One (x, y) sample of the arm experiment: the paper's 8-D state and the hand velocity.
struct Sample {
  std::int64_t utime = 0;            //!< [us] time the state was taken
  std::array<double, 8> state{};     //!< [m] see protocol/arm_features.hpp
  std::array<double, 2> velocity{};  //!< [m/s]
};

//! One sample of any task space: the space's points and the controlled point's velocity.
struct PointSample {
  std::int64_t utime = 0;            //!< [us] time the state was taken
  std::vector<double> position;      //!< [m] num_points x dim, point i at [i * dim]
  std::array<double, 3> velocity{};  //!< [m/s] the first dim entries
};

//! A demonstration of points to commit.
struct PendingPointDemo {
  std::vector<PointSample> samples;
  std::string source;
};

struct DemoInfo {
  std::int64_t id = 0;             //!< [-] assigned at commit, increasing
  std::int64_t created_utime = 0;  //!< [us] wall clock at commit
  std::int64_t num_samples = 0;    //!< [-]
  std::string source;              //!< free text: "teacher", "csv:<file>", ...
};

//! Errors name the file and what is wrong ("<path>: checksum mismatch in demonstration 7").
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! A demonstration to commit: its samples and its source text.
struct PendingDemo {
  std::vector<Sample> samples;
  std::string source;  //!< free text: "teacher", "csv:<file>:<label>", ...
};

//! Thread-safe: every member may be called from any thread (calls are serialised). Several
//! processes may open the same file (SQLite WAL: one writer at a time, readers never blocked).
//!
//! Schema 2 (issue 16): the store records its task space (meta 'task_space': canonical JSON,
//! 'task_space_signature': task::signature) and stores the demonstrations as the space's points.
//! A schema-1 store (the arm's 8-D states) is read as the arm's space; opened for writing it is
//! migrated first, in one transaction (all or nothing): each sample's points are recovered from
//! its state (hand, start = hand - (hand - start), base 0, object) and refused, with nothing
//! changed, unless arm::make_state of them gives the stored state bit for bit.
class DemoStore {
 public:
  static constexpr int kSchemaVersion = 2;
  //! Opens a store of the arm's space (task::arm_task_space()), creating it unless read_only.
  //! Throws StoreError if the file is not a store of schema 1 or 2, is corrupt, cannot be opened,
  //! or records another task space.
  explicit DemoStore(const std::string& path, bool read_only = false);
  //! Opens a store of `space`, creating it (recording the space) unless read_only. A store that
  //! records a space of another signature is refused: StoreError naming both spaces.
  DemoStore(const std::string& path, bool read_only, const task::TaskSpace& space);
  ~DemoStore();
  DemoStore(const DemoStore&) = delete;
  DemoStore& operator=(const DemoStore&) = delete;

  //! Commits one demonstration atomically; returns its id. Throws StoreError (e.g. disk full),
  //! in which case nothing of it is stored and earlier demonstrations are untouched.
  std::int64_t commit(const std::vector<Sample>& samples, const std::string& source);
  //! Commits several demonstrations in one transaction (an import): all of them or, on any
  //! StoreError, none. Returns their ids in order.
  std::vector<std::int64_t> commit_all(const std::vector<PendingDemo>& demos);
  std::vector<DemoInfo> list() const;
  //! Samples of one demonstration; throws StoreError if missing or its checksum fails.
  std::vector<Sample> load(std::int64_t id) const;
  //! Every demonstration, verified, in id order.
  std::vector<std::pair<DemoInfo, std::vector<Sample>>> load_all() const;
  //! Deletes one demonstration; false if no such id.
  bool remove(std::int64_t id);
  const std::string& path() const;
  //! True if opened read-only (commit and remove then throw StoreError).
  bool read_only() const;
  //! Commits demonstrations of points (num_points x dim positions and dim velocities per
  //! sample, the store's space's) in one transaction, all or none. Returns their ids.
  std::vector<std::int64_t> commit_points(const std::vector<PendingPointDemo>& demos);
  //! Every demonstration as points, verified, in id order.
  std::vector<std::pair<DemoInfo, std::vector<PointSample>>> load_all_points() const;
  //! The space the store records (a schema-1 store: the arm's).
  const task::TaskSpace& space() const;
  //! The schema the file had when opened (1: an arm store read-only, not migrated).
  int opened_version() const;
  //! Caps the file's size [bytes] (SQLite max_page_count); a commit beyond it fails exactly
  //! like a full disk: StoreError, nothing of the demonstration stored.
  void set_size_limit(std::int64_t max_bytes);
  //! Largest demonstration commit() accepts [samples].
  static constexpr std::int64_t kMaxSamples = 10'000'000;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ilogmr::store
