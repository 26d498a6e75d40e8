// SQLite demonstration store. Layout (schema 2):
//   PRAGMA application_id = 0x494C4F47 ('ILOG'), PRAGMA user_version = 2,
//   meta(key, value)      : format description; 'task_space' (canonical JSON of the store's task
//                           space) and 'task_space_signature' (task::signature of it),
//   demos(id, created_utime, num_samples, source, checksum, samples)
// `samples` is one blob per demonstration: num_samples records, little-endian: int64 utime [us],
// float64 position[num_points * dim] [m] (the space's points in its order), float64 velocity[dim]
// [m/s] (the controlled point's); `checksum` is FNV-1a 64 of the blob. For the arm's space a record
// is 88 bytes: utime, hand, start, base, object, velocity.
// Schema 1 (before issue 16): no task space (the arm's), records of 88 bytes (int64 utime,
// float64 state[8], float64 velocity[2]). Read as it is read-only; migrated when opened for writing.
// Journal: WAL with synchronous=FULL, so a committed demonstration survives power loss and a
// commit interrupted at any point (kill -9, full disk) leaves the store as it was before.
#include "store/demo_store.hpp"

#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <sstream>

#include "protocol/arm_features.hpp"
#include "protocol/clock.hpp"

namespace ilogmr::store {
namespace {

constexpr std::int32_t kApplicationId = 0x494C4F47;  // 'ILOG'
constexpr std::size_t kRecordBytes = 8 + 8 * 8 + 2 * 8;

std::uint64_t fnv1a64(const unsigned char* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

void put_u64(unsigned char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
std::uint64_t get_u64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
void put_f64(unsigned char* p, double d) {
  std::uint64_t v;
  std::memcpy(&v, &d, 8);
  put_u64(p, v);
}
double get_f64(const unsigned char* p) {
  const std::uint64_t v = get_u64(p);
  double d;
  std::memcpy(&d, &v, 8);
  return d;
}

std::vector<unsigned char> encode_points(const std::vector<PointSample>& samples, int dim) {
  std::size_t bytes = 0;
  for (const PointSample& s : samples) bytes += 8 + 8 * (s.position.size() + static_cast<std::size_t>(dim));
  std::vector<unsigned char> blob(bytes);
  unsigned char* p = blob.data();
  for (const PointSample& s : samples) {
    put_u64(p, static_cast<std::uint64_t>(s.utime));
    p += 8;
    for (double v : s.position) {
      put_f64(p, v);
      p += 8;
    }
    for (int c = 0; c < dim; ++c) {
      put_f64(p, s.velocity[static_cast<std::size_t>(c)]);
      p += 8;
    }
  }
  return blob;
}

// The arm's points (hand, start, base, object) of an 8-D state: hand = hand - base, start = hand -
// (hand - start), base 0, object = object - base. False unless arm::make_state of them is the state,
// bit for bit (the state may not be one of any points, e.g. hand - object inconsistent).
bool arm_points_of(const Sample& s, PointSample& out) {
  const auto& x = s.state;
  out.utime = s.utime;
  out.position = {x[2], x[3], x[2] - x[0], x[3] - x[1], 0.0, 0.0, x[6], x[7]};
  out.velocity = {s.velocity[0], s.velocity[1], 0.0};
  const double* pos = out.position.data();
  const auto back = arm::make_state(pos, pos + 2, pos + 6);
  return std::memcmp(back.data(), x.data(), sizeof back) == 0;
}

Sample arm_sample_of(const PointSample& p) {
  Sample s;
  s.utime = p.utime;
  const double* pos = p.position.data();
  s.state = arm::make_state(pos, pos + 2, pos + 6);
  s.velocity = {p.velocity[0], p.velocity[1]};
  return s;
}

bool finite_sample(const Sample& s) {
  for (double v : s.state)
    if (!std::isfinite(v)) return false;
  for (double v : s.velocity)
    if (!std::isfinite(v)) return false;
  return true;
}

//! A file: URI for sqlite3_open_v2 (SQLITE_OPEN_URI) naming `path`, with the query `query`.
std::string file_uri(const std::string& path, const char* query) {
  std::string uri = path.rfind('/', 0) == 0 ? "file://" : "file:";  // file:///abs, file:rel
  static const char* hex = "0123456789ABCDEF";
  for (const char c : path) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '%' || c == '?' || c == '#' || u < 0x21 || u >= 0x7f) {
      uri += '%';
      uri += hex[u >> 4];
      uri += hex[u & 0xf];
    } else {
      uri += c;
    }
  }
  return uri + "?" + query;
}

//! True if files can be created next to `path` (its directory is writable, not read-only mounted).
bool directory_writable(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  return ::access(dir.c_str(), W_OK) == 0;
}

//! Size of a file [bytes], -1 if it does not exist.
long long file_size(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1;
}

//! Owns a prepared statement.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) { rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr); }
  ~Stmt() { sqlite3_finalize(stmt_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  bool ok() const { return rc_ == SQLITE_OK && stmt_ != nullptr; }
  int prepare_rc() const { return rc_; }
  sqlite3_stmt* get() { return stmt_; }
  int step() { return sqlite3_step(stmt_); }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int rc_ = SQLITE_ERROR;
};

}  // namespace

struct DemoStore::Impl {
  std::string path;
  bool read_only = false;
  sqlite3* db = nullptr;
  task::TaskSpace space;         // the store's (a schema-1 store: the arm's)
  bool arm = true;               // space has the arm's signature: Sample (8-D state) access works
  int version = kSchemaVersion;  // user_version as opened (1: not migrated, read-only)

  int dim() const { return space.dim; }
  std::size_t num_values() const { return space.points.size() * static_cast<std::size_t>(space.dim); }
  //! Bytes per sample record of this store's layout.
  std::size_t record_bytes() const {
    return version == 1 ? kRecordBytes : 8 + 8 * (num_values() + static_cast<std::size_t>(dim()));
  }
  mutable std::mutex mu;

  ~Impl() {
    if (db != nullptr) sqlite3_close_v2(db);
  }

  //! "<path>: <what>" with SQLite's own wording for the usual failure classes.
  [[noreturn]] void fail(const std::string& what, int rc) const {
    std::ostringstream m;
    m << path << ": ";
    const int primary = rc & 0xff;
    const char* msg = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    if (primary == SQLITE_CORRUPT) {
      m << "database disk image is malformed (while " << what << ")";
    } else if (primary == SQLITE_NOTADB) {
      m << "not an ilogmr store (file is not a database)";
    } else {
      m << what << ": " << (msg != nullptr ? msg : sqlite3_errstr(rc));
    }
    throw StoreError(m.str());
  }
  [[noreturn]] void fail_msg(const std::string& what) const { throw StoreError(path + ": " + what); }

  void exec(const char* sql, const char* what) const {
    char* err = nullptr;
    const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
    sqlite3_free(err);
    if (rc != SQLITE_OK) fail(what, rc);
  }

  std::int64_t pragma_int(const char* sql, const char* what) const {
    Stmt st(db, sql);
    if (!st.ok()) fail(what, st.prepare_rc());
    const int rc = st.step();
    if (rc == SQLITE_ROW) return sqlite3_column_int64(st.get(), 0);
    if (rc == SQLITE_DONE) return 0;
    fail(what, rc);
  }

  // One INSERT of a validated demonstration, inside the caller's transaction; returns its id.
  std::int64_t insert_demo(const PendingDemo& demo, const std::vector<unsigned char>& blob) {
    const std::uint64_t checksum = fnv1a64(blob.data(), blob.size());
    Stmt ins(db,
             "INSERT INTO demos(created_utime, num_samples, source, checksum, samples) "
             "VALUES(?,?,?,?,?)");
    if (!ins.ok()) fail("cannot commit demonstration", ins.prepare_rc());
    sqlite3_bind_int64(ins.get(), 1, wall_utime());
    sqlite3_bind_int64(ins.get(), 2, static_cast<std::int64_t>(demo.samples.size()));
    sqlite3_bind_text(ins.get(), 3, demo.source.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(ins.get(), 4, static_cast<std::int64_t>(checksum));
    sqlite3_bind_blob64(ins.get(), 5, blob.data(), blob.size(), SQLITE_STATIC);
    const int rc = ins.step();
    if (rc != SQLITE_DONE) fail("cannot commit demonstration", rc);
    const std::int64_t id = sqlite3_last_insert_rowid(db);
    return id;
  }

  void rollback_if_open() const {
    if (db != nullptr && sqlite3_get_autocommit(db) == 0) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    }
  }

  //! Opens the store for reading only, with no write to its directory: mode=ro (which reads a WAL
  //! that a recorder may be writing concurrently, through its -shm), or, when the -shm cannot be
  //! created because the directory is read-only (a read-only mount, a snapshot), immutable=1. A
  //! non-empty -wal that cannot be read that way holds committed demonstrations that are not yet
  //! in the database file: refused rather than silently ignored.
  void open_read_only() {
    const int orc =
        sqlite3_open_v2(file_uri(path, "mode=ro").c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    const int rc = orc == SQLITE_OK ? probe() : orc;
    if ((rc & 0xff) != SQLITE_CANTOPEN || directory_writable(path)) {
      if (orc != SQLITE_OK) fail("cannot open", orc);
      return;  // a read error is reported by the caller's first read, in its words
    }
    sqlite3_close_v2(db);
    db = nullptr;
    if (file_size(path + "-wal") > 0) {
      fail_msg("its write-ahead log " + path +
               "-wal holds changes not yet in the database file, and they cannot be read from this read-only "
               "directory (open the store once where it is writable, or copy it with its -wal and -shm files)");
    }
    const int irc = sqlite3_open_v2(file_uri(path, "mode=ro&immutable=1").c_str(), &db,
                                    SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    if (irc != SQLITE_OK) fail("cannot open", irc);
  }

  //! The first read (the header): SQLITE_OK, or why the file cannot be read.
  int probe() const {
    Stmt st(db, "PRAGMA application_id");
    if (!st.ok()) return st.prepare_rc();
    const int rc = st.step();
    return rc == SQLITE_ROW || rc == SQLITE_DONE ? SQLITE_OK : rc;
  }

  // The meta rows naming the store's space and its sample layout (schema 2).
  void write_space_meta() {
    Stmt st(db, "INSERT OR REPLACE INTO meta VALUES(?, ?)");
    if (!st.ok()) fail("cannot record the task space", st.prepare_rc());
    const std::string layout = "little-endian records: int64 utime [us], float64 position[" +
                               std::to_string(num_values()) + "] [m] (points " + task::signature(space) +
                               "), float64 velocity[" + std::to_string(dim()) + "] [m/s]";
    for (const auto& [k, v] : {std::pair<std::string, std::string>{"task_space", task::canonical_json(space)},
                               {"task_space_signature", task::signature(space)},
                               {"sample_layout", layout}}) {
      sqlite3_reset(st.get());
      sqlite3_bind_text(st.get(), 1, k.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st.get(), 2, v.c_str(), -1, SQLITE_TRANSIENT);
      const int rc = st.step();
      if (rc != SQLITE_DONE) fail("cannot record the task space", rc);
    }
  }

  void create_schema() {
    exec("BEGIN IMMEDIATE", "cannot start the schema transaction");
    try {
      // Another process may have created it between our check and the lock.
      if (pragma_int("SELECT count(*) FROM sqlite_master", "reading the schema") == 0) {
        exec(
            "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
            "INSERT INTO meta VALUES('format','ilogmr demonstration store');"
            "INSERT INTO meta VALUES('checksum','FNV-1a 64 of the samples blob');"
            "CREATE TABLE demos(id INTEGER PRIMARY KEY AUTOINCREMENT,"
            " created_utime INTEGER NOT NULL, num_samples INTEGER NOT NULL,"
            " source TEXT NOT NULL, checksum INTEGER NOT NULL, samples BLOB NOT NULL);",
            "cannot create the schema");
        write_space_meta();
        exec(("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str(), "cannot set application_id");
        exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str(), "cannot set user_version");
      }
      exec("COMMIT", "cannot commit the schema");
    } catch (...) {
      rollback_if_open();
      throw;
    }
  }

  void validate_schema() const {
    const std::int64_t app = pragma_int("PRAGMA application_id", "reading the header");
    const std::int64_t file_version = pragma_int("PRAGMA user_version", "reading the header");
    if (app != kApplicationId) {
      std::ostringstream m;
      m << "not an ilogmr store (schema: application_id " << app << ", user_version " << file_version
        << "; expected application_id " << kApplicationId << ")";
      fail_msg(m.str());
    }
    if (file_version != kSchemaVersion && file_version != 1) {
      std::ostringstream m;
      m << "not an ilogmr store (schema " << file_version << ", this program reads schemas 1 and " << kSchemaVersion
        << ")";
      fail_msg(m.str());
    }
    Stmt st(db, "SELECT id, created_utime, num_samples, source, checksum, samples FROM demos LIMIT 0");
    if (!st.ok()) {
      if ((st.prepare_rc() & 0xff) == SQLITE_CORRUPT) fail("reading the schema", st.prepare_rc());
      fail_msg("not an ilogmr store (schema " + std::to_string(file_version) +
               " without a valid demos table: " + sqlite3_errmsg(db) + ")");
    }
  }

  void quick_check() const {
    Stmt st(db, "PRAGMA quick_check");
    if (!st.ok()) fail("checking integrity", st.prepare_rc());
    const int rc = st.step();
    if (rc != SQLITE_ROW) fail("checking integrity", rc);
    const unsigned char* txt = sqlite3_column_text(st.get(), 0);
    std::string result = txt != nullptr ? reinterpret_cast<const char*>(txt) : "";
    if (result == "ok") return;
    for (char& c : result)
      if (c == '\n') c = ' ';
    if (result.size() > 200) result = result.substr(0, 200) + "...";
    fail_msg("database disk image is malformed (quick_check: " + result + ")");
  }

  //! The verified blob of one row of `SELECT id, created_utime, num_samples, source, checksum,
  //! samples` (its info filled in); the pointer lives as long as the statement's row.
  const unsigned char* row_blob(sqlite3_stmt* st, DemoInfo& info) const {
    info.id = sqlite3_column_int64(st, 0);
    info.created_utime = sqlite3_column_int64(st, 1);
    info.num_samples = sqlite3_column_int64(st, 2);
    const unsigned char* src = sqlite3_column_text(st, 3);
    info.source = src != nullptr ? reinterpret_cast<const char*>(src) : "";
    const auto checksum = static_cast<std::uint64_t>(sqlite3_column_int64(st, 4));
    const auto* blob = static_cast<const unsigned char*>(sqlite3_column_blob(st, 5));
    const auto bytes = static_cast<std::size_t>(sqlite3_column_bytes(st, 5));
    const std::string demo = "demonstration " + std::to_string(info.id);
    if (info.num_samples <= 0 || info.num_samples > kMaxSamples ||
        bytes != static_cast<std::size_t>(info.num_samples) * record_bytes()) {
      std::ostringstream m;
      m << "sample count mismatch in " << demo << " (" << info.num_samples << " samples recorded, " << bytes
        << " bytes stored, " << record_bytes() << " per sample)";
      fail_msg(m.str());
    }
    if (blob == nullptr || fnv1a64(blob, bytes) != checksum) fail_msg("checksum mismatch in " + demo);
    return blob;
  }

  //! Schema 1's records: 8-D states.
  std::vector<Sample> decode_v1(const unsigned char* p, const DemoInfo& info) const {
    std::vector<Sample> out(static_cast<std::size_t>(info.num_samples));
    for (std::size_t i = 0; i < out.size(); ++i) {
      Sample& s = out[i];
      s.utime = static_cast<std::int64_t>(get_u64(p));
      p += 8;
      for (double& v : s.state) {
        v = get_f64(p);
        p += 8;
      }
      for (double& v : s.velocity) {
        v = get_f64(p);
        p += 8;
      }
      if (!finite_sample(s)) {
        fail_msg("non-finite value in sample " + std::to_string(i) + " of demonstration " + std::to_string(info.id));
      }
    }
    return out;
  }

  //! Schema 2's records: points.
  std::vector<PointSample> decode_points(const unsigned char* p, const DemoInfo& info) const {
    std::vector<PointSample> out(static_cast<std::size_t>(info.num_samples));
    for (std::size_t i = 0; i < out.size(); ++i) {
      PointSample& s = out[i];
      s.utime = static_cast<std::int64_t>(get_u64(p));
      p += 8;
      s.position.resize(num_values());
      bool finite = true;
      for (double& v : s.position) {
        v = get_f64(p);
        finite = finite && std::isfinite(v);
        p += 8;
      }
      for (int c = 0; c < dim(); ++c) {
        s.velocity[static_cast<std::size_t>(c)] = get_f64(p);
        finite = finite && std::isfinite(s.velocity[static_cast<std::size_t>(c)]);
        p += 8;
      }
      if (!finite) {
        fail_msg("non-finite value in sample " + std::to_string(i) + " of demonstration " + std::to_string(info.id));
      }
    }
    return out;
  }

  //! One row as the arm's 8-D samples (an arm store only).
  std::vector<Sample> decode_row(sqlite3_stmt* st, DemoInfo& info) const {
    if (!arm) {
      fail_msg("holds demonstrations of the task space (" + task::signature(space) +
               "), not the arm's 8-D states: read them as points");
    }
    const unsigned char* blob = row_blob(st, info);
    if (version == 1) return decode_v1(blob, info);
    std::vector<Sample> out;
    out.reserve(static_cast<std::size_t>(info.num_samples));
    for (const PointSample& p : decode_points(blob, info)) out.push_back(arm_sample_of(p));
    return out;
  }

  //! One row as points (a schema-1 row: the arm's points of its states).
  std::vector<PointSample> decode_row_points(sqlite3_stmt* st, DemoInfo& info) const {
    const unsigned char* blob = row_blob(st, info);
    if (version != 1) return decode_points(blob, info);
    std::vector<PointSample> out;
    for (const Sample& smp : decode_v1(blob, info)) {
      PointSample p;
      arm_points_of(smp, p);  // read-only: what the points are; exactness is checked by migrate()
      out.push_back(std::move(p));
    }
    return out;
  }

  //! The space a schema-2 store records (meta 'task_space').
  task::TaskSpace recorded_space() const {
    Stmt st(db, "SELECT value FROM meta WHERE key='task_space'");
    if (!st.ok()) fail("reading the task space", st.prepare_rc());
    const int rc = st.step();
    if (rc != SQLITE_ROW) fail_msg("schema 2 without a task space (meta 'task_space' missing)");
    const unsigned char* txt = sqlite3_column_text(st.get(), 0);
    const std::string json = txt != nullptr ? reinterpret_cast<const char*>(txt) : "";
    try {
      return task::parse_task_space(json, path + " (meta task_space)");
    } catch (const std::invalid_argument& e) {
      throw StoreError(e.what());
    }
  }

  //! Schema 1 -> 2 in one transaction: every demonstration's states become the arm's points,
  //! each checked to give its state back bit for bit; any failure leaves the file as it was.
  void migrate();
};

void DemoStore::Impl::migrate() {
  exec("BEGIN IMMEDIATE", "cannot start the migration to schema 2");
  try {
    if (pragma_int("PRAGMA user_version", "reading the header") == 1) {  // not migrated by another process
      std::vector<std::pair<std::int64_t, std::vector<unsigned char>>> rows;
      {
        Stmt st(db, "SELECT id, created_utime, num_samples, source, checksum, samples FROM demos ORDER BY id");
        if (!st.ok()) fail("migrating to schema 2", st.prepare_rc());
        int rc;
        while ((rc = st.step()) == SQLITE_ROW) {
          DemoInfo info;
          const std::vector<Sample> v1 = decode_v1(row_blob(st.get(), info), info);
          std::vector<PointSample> points(v1.size());
          for (std::size_t i = 0; i < v1.size(); ++i) {
            if (!arm_points_of(v1[i], points[i])) {
              fail_msg("cannot migrate to schema 2: sample " + std::to_string(i) + " of demonstration " +
                       std::to_string(info.id) +
                       " is not the arm's state of any points (its hand - object or hand - start does not "
                       "follow from them bit for bit); the store is unchanged and stays readable read-only");
            }
          }
          rows.emplace_back(info.id, encode_points(points, 2));
        }
        if (rc != SQLITE_DONE) fail("migrating to schema 2", rc);
      }
      Stmt up(db, "UPDATE demos SET samples=?, checksum=? WHERE id=?");
      if (!up.ok()) fail("migrating to schema 2", up.prepare_rc());
      for (const auto& [id, blob] : rows) {
        sqlite3_reset(up.get());
        sqlite3_bind_blob64(up.get(), 1, blob.data(), blob.size(), SQLITE_STATIC);
        sqlite3_bind_int64(up.get(), 2, static_cast<std::int64_t>(fnv1a64(blob.data(), blob.size())));
        sqlite3_bind_int64(up.get(), 3, id);
        const int rc = up.step();
        if (rc != SQLITE_DONE) fail("migrating to schema 2", rc);
      }
      version = kSchemaVersion;  // write_space_meta's layout text is schema 2's
      write_space_meta();
      exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str(), "cannot set user_version");
    }
    exec("COMMIT", "cannot commit the migration to schema 2");
    version = kSchemaVersion;
  } catch (...) {
    version = 1;
    rollback_if_open();
    throw;
  }
}

DemoStore::DemoStore(const std::string& path, bool read_only) : DemoStore(path, read_only, task::arm_task_space()) {}

DemoStore::DemoStore(const std::string& path, bool read_only, const task::TaskSpace& space)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.path = path;
  s.read_only = read_only;
  s.space = space;
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (read_only && !exists) s.fail_msg("no such store (file does not exist)");
  if (exists && S_ISDIR(st.st_mode)) s.fail_msg("is a directory, not an ilogmr store");
  if (read_only) {
    s.open_read_only();
  } else {
    const int rc = sqlite3_open_v2(path.c_str(), &s.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
    if (rc != SQLITE_OK) s.fail("cannot open", rc);
  }
  sqlite3_extended_result_codes(s.db, 1);
  sqlite3_busy_timeout(s.db, 5000);
  // Reading the header is the first access: a file that is not SQLite fails here.
  const std::int64_t app = s.pragma_int("PRAGMA application_id", "reading the header");
  const std::int64_t tables = s.pragma_int("SELECT count(*) FROM sqlite_master", "reading the schema");
  const bool blank = tables == 0 && app == 0 && s.pragma_int("PRAGMA user_version", "reading the header") == 0;
  if (blank && read_only) s.fail_msg("not an ilogmr store (empty database, no schema)");
  // Validate before any write, so a foreign database is never modified.
  if (!blank) s.validate_schema();
  if (!read_only) {
    // WAL + synchronous=FULL: a commit is durable once commit() returns.
    Stmt wal(s.db, "PRAGMA journal_mode=WAL");
    if (!wal.ok()) s.fail("cannot set WAL mode", wal.prepare_rc());
    const int wrc = wal.step();
    if (wrc != SQLITE_ROW) s.fail("cannot set WAL mode", wrc);
    const unsigned char* mode = sqlite3_column_text(wal.get(), 0);
    if (mode == nullptr || std::strcmp(reinterpret_cast<const char*>(mode), "wal") != 0) {
      s.fail_msg("cannot switch to WAL journal mode");
    }
  }
  s.exec("PRAGMA synchronous=FULL", "cannot set synchronous=FULL");
  s.exec("PRAGMA cell_size_check=ON", "cannot enable cell_size_check");
  if (blank) {
    s.create_schema();
    s.validate_schema();
  }
  s.quick_check();
  s.version = static_cast<int>(s.pragma_int("PRAGMA user_version", "reading the header"));
  const task::TaskSpace recorded = s.version == 1 ? task::arm_task_space() : s.recorded_space();
  if (task::signature(recorded) != task::signature(space)) {
    s.fail_msg("its task space (" + task::signature(recorded) + (s.version == 1 ? ", schema 1: the arm's" : "") +
               ") is not this program's (" + task::signature(space) + ")");
  }
  s.arm = task::signature(space) == task::signature(task::arm_task_space());
  if (s.version == 1 && !read_only) s.migrate();
}

DemoStore::~DemoStore() = default;

const std::string& DemoStore::path() const { return impl_->path; }
const task::TaskSpace& DemoStore::space() const { return impl_->space; }
int DemoStore::opened_version() const { return impl_->version; }
bool DemoStore::read_only() const { return impl_->read_only; }

void DemoStore::set_size_limit(std::int64_t max_bytes) {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mu);
  const std::int64_t page = s.pragma_int("PRAGMA page_size", "reading the page size");
  const std::int64_t pages = std::max<std::int64_t>(1, max_bytes / std::max<std::int64_t>(page, 512));
  s.pragma_int(("PRAGMA max_page_count=" + std::to_string(pages)).c_str(), "setting the size limit");
}

std::int64_t DemoStore::commit(const std::vector<Sample>& samples, const std::string& source) {
  return commit_all({PendingDemo{samples, source}}).front();
}

std::vector<std::int64_t> DemoStore::commit_all(const std::vector<PendingDemo>& demos) {
  Impl& s = *impl_;
  if (s.read_only) s.fail_msg("opened read-only; cannot commit a demonstration");
  std::vector<std::vector<unsigned char>> blobs;
  blobs.reserve(demos.size());
  for (std::size_t d = 0; d < demos.size(); ++d) {
    const std::vector<Sample>& samples = demos[d].samples;
    const std::string which = demos.size() > 1 ? " (demonstration " + std::to_string(d + 1) + " of " +
                                                     std::to_string(demos.size()) + "; nothing was stored)"
                                               : "";
    if (samples.empty()) s.fail_msg("refusing an empty demonstration" + which);
    if (static_cast<std::int64_t>(samples.size()) > kMaxSamples) {
      s.fail_msg("refusing a demonstration of " + std::to_string(samples.size()) + " samples (maximum " +
                 std::to_string(kMaxSamples) + ")" + which);
    }
    if (!s.arm) s.fail_msg("its task space is (" + task::signature(s.space) + "): commit points, not 8-D states");
    std::vector<PointSample> points(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!finite_sample(samples[i])) {
        s.fail_msg("refusing a demonstration: sample " + std::to_string(i) + " has a non-finite value" + which);
      }
      if (!arm_points_of(samples[i], points[i])) {
        s.fail_msg("refusing a demonstration: sample " + std::to_string(i) +
                   " is not the arm's state of any points (hand - object must be (hand - base) - (object - "
                   "base), as arm::make_state computes it)" +
                   which);
      }
    }
    blobs.push_back(encode_points(points, 2));
  }
  std::lock_guard<std::mutex> lock(s.mu);
  try {
    s.exec("BEGIN IMMEDIATE", "cannot commit demonstration");
    std::vector<std::int64_t> ids;
    ids.reserve(demos.size());
    for (std::size_t d = 0; d < demos.size(); ++d) ids.push_back(s.insert_demo(demos[d], blobs[d]));
    s.exec("COMMIT", "cannot commit demonstration");
    return ids;
  } catch (...) {
    s.rollback_if_open();
    throw;
  }
}

std::vector<std::int64_t> DemoStore::commit_points(const std::vector<PendingPointDemo>& demos) {
  Impl& s = *impl_;
  if (s.read_only) s.fail_msg("opened read-only; cannot commit a demonstration");
  std::vector<std::vector<unsigned char>> blobs;
  for (std::size_t d = 0; d < demos.size(); ++d) {
    const auto& samples = demos[d].samples;
    const std::string which =
        " (demonstration " + std::to_string(d + 1) + " of " + std::to_string(demos.size()) + "; nothing was stored)";
    if (samples.empty()) s.fail_msg("refusing an empty demonstration" + which);
    if (static_cast<std::int64_t>(samples.size()) > kMaxSamples)
      s.fail_msg("refusing a too long demonstration" + which);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (samples[i].position.size() != s.num_values()) {
        s.fail_msg("refusing a demonstration: sample " + std::to_string(i) + " has " +
                   std::to_string(samples[i].position.size()) + " coordinates, the space (" + task::signature(s.space) +
                   ") " + std::to_string(s.num_values()) + which);
      }
      bool finite = true;
      for (double v : samples[i].position) finite = finite && std::isfinite(v);
      for (int c = 0; c < s.dim(); ++c)
        finite = finite && std::isfinite(samples[i].velocity[static_cast<std::size_t>(c)]);
      if (!finite)
        s.fail_msg("refusing a demonstration: sample " + std::to_string(i) + " has a non-finite value" + which);
    }
    blobs.push_back(encode_points(samples, s.dim()));
  }
  std::lock_guard<std::mutex> lock(s.mu);
  try {
    s.exec("BEGIN IMMEDIATE", "cannot commit demonstration");
    std::vector<std::int64_t> ids;
    for (std::size_t d = 0; d < demos.size(); ++d) {
      PendingDemo info;  // insert_demo reads the sample count and the source
      info.samples.resize(demos[d].samples.size());
      info.source = demos[d].source;
      ids.push_back(s.insert_demo(info, blobs[d]));
    }
    s.exec("COMMIT", "cannot commit demonstration");
    return ids;
  } catch (...) {
    s.rollback_if_open();
    throw;
  }
}

std::vector<std::pair<DemoInfo, std::vector<PointSample>>> DemoStore::load_all_points() const {
  const Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mu);
  Stmt st(s.db, "SELECT id, created_utime, num_samples, source, checksum, samples FROM demos ORDER BY id");
  if (!st.ok()) s.fail("cannot load demonstrations", st.prepare_rc());
  std::vector<std::pair<DemoInfo, std::vector<PointSample>>> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) {
    DemoInfo info;
    std::vector<PointSample> samples = s.decode_row_points(st.get(), info);
    out.emplace_back(std::move(info), std::move(samples));
  }
  if (rc != SQLITE_DONE) s.fail("cannot load demonstrations", rc);
  return out;
}

std::vector<DemoInfo> DemoStore::list() const {
  const Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mu);
  Stmt st(s.db, "SELECT id, created_utime, num_samples, source FROM demos ORDER BY id");
  if (!st.ok()) s.fail("cannot list demonstrations", st.prepare_rc());
  std::vector<DemoInfo> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) {
    DemoInfo d;
    d.id = sqlite3_column_int64(st.get(), 0);
    d.created_utime = sqlite3_column_int64(st.get(), 1);
    d.num_samples = sqlite3_column_int64(st.get(), 2);
    const unsigned char* src = sqlite3_column_text(st.get(), 3);
    d.source = src != nullptr ? reinterpret_cast<const char*>(src) : "";
    out.push_back(std::move(d));
  }
  if (rc != SQLITE_DONE) s.fail("cannot list demonstrations", rc);
  return out;
}

std::vector<Sample> DemoStore::load(std::int64_t id) const {
  const Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mu);
  Stmt st(s.db, "SELECT id, created_utime, num_samples, source, checksum, samples FROM demos WHERE id=?");
  if (!st.ok()) s.fail("cannot load demonstration " + std::to_string(id), st.prepare_rc());
  sqlite3_bind_int64(st.get(), 1, id);
  const int rc = st.step();
  if (rc == SQLITE_DONE) s.fail_msg("no demonstration " + std::to_string(id));
  if (rc != SQLITE_ROW) s.fail("cannot load demonstration " + std::to_string(id), rc);
  DemoInfo info;
  return s.decode_row(st.get(), info);
}

std::vector<std::pair<DemoInfo, std::vector<Sample>>> DemoStore::load_all() const {
  const Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mu);
  Stmt st(s.db, "SELECT id, created_utime, num_samples, source, checksum, samples FROM demos ORDER BY id");
  if (!st.ok()) s.fail("cannot load demonstrations", st.prepare_rc());
  std::vector<std::pair<DemoInfo, std::vector<Sample>>> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) {
    DemoInfo info;
    std::vector<Sample> samples = s.decode_row(st.get(), info);
    out.emplace_back(std::move(info), std::move(samples));
  }
  if (rc != SQLITE_DONE) s.fail("cannot load demonstrations", rc);
  return out;
}

bool DemoStore::remove(std::int64_t id) {
  Impl& s = *impl_;
  if (s.read_only) s.fail_msg("opened read-only; cannot delete a demonstration");
  std::lock_guard<std::mutex> lock(s.mu);
  Stmt st(s.db, "DELETE FROM demos WHERE id=?");
  if (!st.ok()) s.fail("cannot delete demonstration " + std::to_string(id), st.prepare_rc());
  sqlite3_bind_int64(st.get(), 1, id);
  const int rc = st.step();
  if (rc != SQLITE_DONE) s.fail("cannot delete demonstration " + std::to_string(id), rc);
  return sqlite3_changes(s.db) > 0;
}

}  // namespace ilogmr::store
