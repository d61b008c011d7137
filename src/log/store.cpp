// The SQLite session log (docs/log.md): schema, migrations, crash recovery, BLOB encoding.
#include "cablekit/log/store.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cablekit/error.hpp"

namespace cablekit {

static_assert(std::endian::native == std::endian::little,
              "the samples' BLOBs are little-endian doubles (docs/log.md)");

const char* toString(SessionState s) {
  switch (s) {
    case SessionState::Running:
      return "running";
    case SessionState::Completed:
      return "completed";
    case SessionState::Interrupted:
      return "interrupted";
    case SessionState::Faulted:
      return "faulted";
  }
  return "?";
}

std::optional<SessionState> parseSessionState(std::string_view s) {
  for (const SessionState v : {SessionState::Running, SessionState::Completed,
                               SessionState::Interrupted, SessionState::Faulted})
    if (s == toString(v)) return v;
  return std::nullopt;
}

const char* toString(LogEventKind k) {
  switch (k) {
    case LogEventKind::StateChange:
      return "state_change";
    case LogEventKind::Fault:
      return "fault";
    case LogEventKind::Command:
      return "command";
    case LogEventKind::Info:
      return "info";
  }
  return "?";
}

namespace {

std::optional<LogEventKind> parseEventKind(std::string_view s) {
  for (const LogEventKind k :
       {LogEventKind::StateChange, LogEventKind::Fault, LogEventKind::Command, LogEventKind::Info})
    if (s == toString(k)) return k;
  return std::nullopt;
}

template <std::size_t N>
void copyCut(std::array<char, N>& to, std::string_view from) noexcept {
  const std::size_t n = std::min(from.size(), N - 1);
  std::memcpy(to.data(), from.data(), n);
  to[n] = '\0';
}

// The schema, one entry per version: entry k takes a file from version k to k + 1.
constexpr const char* kMigrations[] = {
    // 0 -> 1: the tables.
    "CREATE TABLE patients(id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE,"
    " created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')));"
    "CREATE TABLE prescriptions(id INTEGER PRIMARY KEY,"
    " patient INTEGER NOT NULL REFERENCES patients(id), exercise TEXT NOT NULL,"
    " controller TEXT NOT NULL, mode TEXT NOT NULL DEFAULT '',"
    " assist_level REAL NOT NULL DEFAULT 0, workspace TEXT NOT NULL DEFAULT '',"
    " repetitions INTEGER NOT NULL DEFAULT 1, duration REAL NOT NULL DEFAULT 0,"
    " sample_rate REAL NOT NULL DEFAULT 100);"
    "CREATE TABLE sessions(id INTEGER PRIMARY KEY,"
    " prescription INTEGER REFERENCES prescriptions(id), robot TEXT NOT NULL,"
    " started TEXT NOT NULL, ended TEXT, status TEXT NOT NULL"
    " CHECK(status IN ('running','completed','interrupted','faulted')));"
    "CREATE TABLE events(id INTEGER PRIMARY KEY, session INTEGER NOT NULL REFERENCES sessions(id),"
    " t REAL NOT NULL, kind TEXT NOT NULL, source TEXT NOT NULL, text TEXT NOT NULL);"
    "CREATE INDEX events_by_session ON events(session, t);"
    "CREATE TABLE measures(session INTEGER NOT NULL REFERENCES sessions(id), name TEXT NOT NULL,"
    " value REAL NOT NULL, unit TEXT NOT NULL, PRIMARY KEY(session, name));"
    "CREATE TABLE samples(session INTEGER NOT NULL REFERENCES sessions(id), seq INTEGER NOT NULL,"
    " t REAL NOT NULL, state INTEGER NOT NULL, pose BLOB NOT NULL, reference BLOB NOT NULL,"
    " tension BLOB NOT NULL, tension_cmd BLOB NOT NULL, force BLOB NOT NULL,"
    " PRIMARY KEY(session, seq)) WITHOUT ROWID;",
    // 1 -> 2: the process that owns a running session (found dead on open: interrupted).
    "ALTER TABLE sessions ADD COLUMN host TEXT;"
    "ALTER TABLE sessions ADD COLUMN pid INTEGER;"
    "ALTER TABLE sessions ADD COLUMN pid_start TEXT;",
};
static_assert(std::size(kMigrations) == SqliteStore::kSchemaVersion);

constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%fZ','now')";

/// True when the last statement failed on a foreign key (a row it refers to is missing).
bool foreignKeyFailed(sqlite3* db) {
  return sqlite3_extended_errcode(db) == SQLITE_CONSTRAINT_FOREIGNKEY;
}

/// One prepared statement; throws cablekit::Error naming the file and the SQL on failure.
class Stmt {
 public:
  Stmt(sqlite3* db, const std::string& path, std::string sql)
      : db_(db), path_(path), sql_(std::move(sql)) {  // kept for the error messages
    if (sqlite3_prepare_v2(db, sql_.c_str(), -1, &s_, nullptr) != SQLITE_OK) fail("prepare");
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& bind(int i, long v) {
    check(sqlite3_bind_int64(s_, i, v));
    return *this;
  }
  Stmt& bind(int i, int v) { return bind(i, static_cast<long>(v)); }
  Stmt& bind(int i, double v) {
    check(sqlite3_bind_double(s_, i, v));
    return *this;
  }
  Stmt& bind(int i, std::string_view v) {
    check(sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& bind(int i, const std::string& v) { return bind(i, std::string_view(v)); }
  Stmt& bind(int i, const char* v) { return bind(i, std::string_view(v)); }
  /// A vector as a BLOB of its doubles (docs/log.md).
  template <class V>
  Stmt& blob(int i, const V& v) {
    check(sqlite3_bind_blob(s_, i, v.data(), static_cast<int>(v.size() * sizeof(double)),
                            SQLITE_TRANSIENT));
    return *this;
  }
  /// True while rows come.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) fail("step");
    return false;
  }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  long integer(int c) const { return static_cast<long>(sqlite3_column_int64(s_, c)); }
  double real(int c) const { return sqlite3_column_double(s_, c); }
  bool null(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(s_, c);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<size_t>(sqlite3_column_bytes(s_, c)))
             : std::string();
  }
  /// A BLOB column as a vector of at most MaxN doubles.
  template <class V>
  V vector(int c, long session, long seq) const {
    const int bytes = sqlite3_column_bytes(s_, c);
    const int n = bytes / static_cast<int>(sizeof(double));
    V v(0);
    if (bytes % static_cast<int>(sizeof(double)) != 0 || n > V::MaxRowsAtCompileTime)
      throw Error(fmt::format(
          "{}: session {} sample {}: column '{}' holds {} bytes, not up to {} "
          "doubles",
          path_, session, seq, sqlite3_column_name(s_, c), bytes, V::MaxRowsAtCompileTime));
    v.resize(n);
    if (n > 0) std::memcpy(v.data(), sqlite3_column_blob(s_, c), static_cast<size_t>(bytes));
    return v;
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail("bind");
  }
  [[noreturn]] void fail(const char* what) {
    throw Error(fmt::format("{}: {} failed: {} (SQL: {})", path_, what, sqlite3_errmsg(db_), sql_));
  }
  sqlite3* db_;
  const std::string& path_;
  std::string sql_;
  sqlite3_stmt* s_ = nullptr;
};

/// BEGIN IMMEDIATE ... COMMIT, rolled back when left by an exception.
class Transaction {
 public:
  explicit Transaction(sqlite3* db, const std::string& path) : db_(db), path_(path) {
    run("BEGIN IMMEDIATE");
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    run("COMMIT");
    done_ = true;
  }

 private:
  void run(const char* sql) {
    if (sqlite3_exec(db_, sql, nullptr, nullptr, nullptr) != SQLITE_OK)
      throw Error(fmt::format("{}: {} failed: {}", path_, sql, sqlite3_errmsg(db_)));
  }
  sqlite3* db_;
  const std::string& path_;
  bool done_ = false;
};

std::string hostName() {
  std::array<char, 256> h{};
  if (gethostname(h.data(), h.size() - 1) != 0) return "";
  return h.data();
}

/// Field 22 of /proc/PID/stat (start time in clock ticks since boot): with the pid, it names a
/// process uniquely; empty when the process does not exist or is a zombie.
std::string processStart(long pid) {
  std::ifstream f(fmt::format("/proc/{}/stat", pid));
  std::string s;
  if (!f || !std::getline(f, s)) return "";
  const size_t close = s.rfind(')');
  if (close == std::string::npos) return "";
  std::istringstream rest(s.substr(close + 1));
  std::string field, state;
  rest >> state;  // field 3
  if (state == "Z" || state == "X") return "";
  for (int k = 4; k <= 22; ++k) rest >> field;
  return field;
}

}  // namespace

void LogEvent::set(std::string_view who, std::string_view what) noexcept {
  copyCut(source, who);
  copyCut(text, what);
}

SqliteStore::SqliteStore(const std::string& path, StoreOpen mode) : path_(path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (mode == StoreOpen::Existing && !exists)
    throw Error(fmt::format("{}: no such session log (create one with cablekit run ... --db {})",
                            path, path));
  if (exists && fs::is_directory(path, ec))
    throw Error(fmt::format("{}: is a directory, not a session log", path));
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX |
                    (mode == StoreOpen::Create ? SQLITE_OPEN_CREATE : 0);
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(fmt::format("{}: cannot open the session log: {}", path, msg));
  }
  try {
    sqlite3_busy_timeout(db_, 5000);
    long appId = 0, tables = 0;
    {
      Stmt s(db_, path_, "PRAGMA application_id");
      s.step();
      appId = s.integer(0);
    }
    {
      Stmt s(db_, path_, "PRAGMA user_version");
      s.step();
      opened_version_ = static_cast<int>(s.integer(0));
    }
    {
      Stmt s(db_, path_, "SELECT COUNT(*) FROM sqlite_master");
      s.step();
      tables = s.integer(0);
    }
    const bool fresh = appId == 0 && opened_version_ == 0 && tables == 0;
    if (!fresh && appId != kApplicationId)
      throw Error(fmt::format(
          "{}: not a cablekit session log (an SQLite database with application_id {:#x}, not "
          "{:#x})",
          path, appId, kApplicationId));
    if (opened_version_ > kSchemaVersion)
      throw Error(fmt::format(
          "{}: schema version {} is newer than this build's ({}): open it with a newer cablekit",
          path, opened_version_, kSchemaVersion));
    {
      Stmt s(db_, path_, "PRAGMA journal_mode=WAL");
      s.step();
      if (s.text(0) != "wal")
        throw Error(
            fmt::format("{}: cannot use write-ahead logging (journal mode {})", path, s.text(0)));
    }
    exec("PRAGMA synchronous=FULL");
    exec("PRAGMA foreign_keys=ON");
    migrate();
    markInterrupted();
  } catch (const Error& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    const std::string what = e.what();
    if (what.find("file is not a database") != std::string::npos)
      throw Error(fmt::format("{}: not a cablekit session log (not an SQLite database)", path));
    throw;
  }
}

SqliteStore::~SqliteStore() {
  sqlite3_close(db_);
}

void SqliteStore::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw Error(fmt::format("{}: {} (SQL: {:.80})", path_, msg, sql));
  }
}

void SqliteStore::migrate() {
  for (int v = opened_version_; v < kSchemaVersion; ++v) {
    Transaction t(db_, path_);
    if (v == 0) exec(fmt::format("PRAGMA application_id={}", kApplicationId).c_str());
    exec(kMigrations[v]);
    exec(fmt::format("PRAGMA user_version={}", v + 1).c_str());
    t.commit();
  }
}

void SqliteStore::markInterrupted() {
  const std::string host = hostName();
  std::vector<std::pair<long, long>> dead;  // session, pid (0: unknown)
  {
    Stmt s(db_, path_, "SELECT id, host, pid, pid_start FROM sessions WHERE status='running'");
    while (s.step()) {
      const bool here = s.null(1) || s.text(1) == host;
      const long pid = s.null(2) ? 0 : s.integer(2);
      // A session of another machine is judged there; one without an owner (a version-1 file)
      // cannot have a live writer, since version-1 builds refuse the migrated file.
      if (here && (pid == 0 || processStart(pid) != s.text(3)))
        dead.emplace_back(s.integer(0), pid);
    }
  }
  if (dead.empty()) return;
  Transaction t(db_, path_);
  Stmt mark(db_, path_, "UPDATE sessions SET status='interrupted' WHERE id=?");
  Stmt note(db_, path_,
            "INSERT INTO events(session, t, kind, source, text) VALUES(?, COALESCE((SELECT "
            "MAX(t) FROM samples WHERE session=?), 0), 'info', 'log', ?)");
  for (const auto& [id, pid] : dead) {
    mark.bind(1, id).step();
    mark.reset();
    note.bind(1, id).bind(2, id).bind(3, pid ? fmt::format("interrupted: process {} ended "
                                                           "without closing the session",
                                                           pid)
                                             : std::string("interrupted: no owner process "
                                                           "(session of a version-1 log)"));
    note.step();
    note.reset();
    interrupted_.push_back(id);
  }
  t.commit();
}

long SqliteStore::addPatient(const std::string& name) {
  std::lock_guard lock(mutex_);
  if (name.empty()) throw Error(fmt::format("{}: a patient needs a name", path_));
  Stmt find(db_, path_, "SELECT id FROM patients WHERE name=?");
  find.bind(1, name);
  if (find.step()) throw Error(fmt::format("{}: patient '{}' exists already", path_, name));
  Stmt s(db_, path_, "INSERT INTO patients(name) VALUES(?)");
  s.bind(1, name).step();
  return static_cast<long>(sqlite3_last_insert_rowid(db_));
}

std::optional<Patient> SqliteStore::findPatient(const std::string& name) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, "SELECT id, name, created FROM patients WHERE name=?");
  s.bind(1, name);
  if (!s.step()) return std::nullopt;
  return Patient{s.integer(0), s.text(1), s.text(2)};
}

std::vector<Patient> SqliteStore::patients() {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, "SELECT id, name, created FROM patients ORDER BY id");
  std::vector<Patient> out;
  while (s.step()) out.push_back({s.integer(0), s.text(1), s.text(2)});
  return out;
}

long SqliteStore::addPrescription(const Prescription& p) {
  std::lock_guard lock(mutex_);
  if (!(p.sample_rate > 0) || !(p.assist_level >= 0 && p.assist_level <= 1) || p.repetitions < 0 ||
      !(p.duration >= 0))
    throw Error(
        fmt::format("{}: prescription: sample_rate {} must be > 0 Hz, assist_level {} in [0, 1], "
                    "repetitions {} and duration {} s >= 0",
                    path_, p.sample_rate, p.assist_level, p.repetitions, p.duration));
  Stmt s(db_, path_,
         "INSERT INTO prescriptions(patient, exercise, controller, mode, assist_level, workspace, "
         "repetitions, duration, sample_rate) VALUES(?,?,?,?,?,?,?,?,?)");
  s.bind(1, p.patient).bind(2, p.exercise).bind(3, p.controller).bind(4, p.mode);
  s.bind(5, p.assist_level).bind(6, p.workspace).bind(7, p.repetitions).bind(8, p.duration);
  s.bind(9, p.sample_rate);
  try {
    s.step();
  } catch (const Error&) {
    if (!foreignKeyFailed(db_)) throw;  // busy, I/O, a full disk: its own message
    throw Error(fmt::format("{}: prescription: no patient {}", path_, p.patient));
  }
  return static_cast<long>(sqlite3_last_insert_rowid(db_));
}

namespace {
constexpr const char* kPrescriptionColumns =
    "SELECT id, patient, exercise, controller, mode, assist_level, workspace, repetitions, "
    "duration, sample_rate FROM prescriptions";
/// The prescription of a row of kPrescriptionColumns.
Prescription prescriptionRow(Stmt& s) {
  Prescription p;
  p.id = s.integer(0);
  p.patient = s.integer(1);
  p.exercise = s.text(2);
  p.controller = s.text(3);
  p.mode = s.text(4);
  p.assist_level = s.real(5);
  p.workspace = s.text(6);
  p.repetitions = static_cast<int>(s.integer(7));
  p.duration = s.real(8);
  p.sample_rate = s.real(9);
  return p;
}
}  // namespace

Prescription SqliteStore::prescription(long id) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, std::string(kPrescriptionColumns) + " WHERE id=?");
  s.bind(1, id);
  if (!s.step()) throw Error(fmt::format("{}: no prescription {}", path_, id));
  return prescriptionRow(s);
}

std::vector<Prescription> SqliteStore::prescriptions(long patient) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_,
         std::string(kPrescriptionColumns) +
             (patient > 0 ? " WHERE patient=? ORDER BY id" : " ORDER BY id"));
  if (patient > 0) s.bind(1, patient);
  std::vector<Prescription> out;
  while (s.step()) out.push_back(prescriptionRow(s));
  return out;
}

long SqliteStore::beginSession(long prescription, const std::string& robot) {
  std::lock_guard lock(mutex_);
  const long pid = static_cast<long>(getpid());
  Stmt s(db_, path_,
         fmt::format("INSERT INTO sessions(prescription, robot, started, status, host, pid, "
                     "pid_start) VALUES(?, ?, {}, 'running', ?, ?, ?)",
                     kNow));
  if (prescription > 0) s.bind(1, prescription);  // else NULL: no prescription
  s.bind(2, robot).bind(3, hostName()).bind(4, pid).bind(5, processStart(pid));
  try {
    s.step();
  } catch (const Error&) {
    if (!foreignKeyFailed(db_)) throw;
    throw Error(fmt::format("{}: no prescription {}", path_, prescription));
  }
  return static_cast<long>(sqlite3_last_insert_rowid(db_));
}

void SqliteStore::endSession(long session, SessionState status) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, fmt::format("UPDATE sessions SET status=?, ended={} WHERE id=?", kNow));
  s.bind(1, toString(status)).bind(2, session).step();
  if (sqlite3_changes(db_) != 1) throw Error(fmt::format("{}: no session {}", path_, session));
}

void SqliteStore::append(long session, std::span<const LogSample> samples,
                         std::span<const LogEvent> events) {
  std::lock_guard lock(mutex_);
  Transaction t(db_, path_);
  if (!samples.empty()) {
    Stmt next(db_, path_, "SELECT COALESCE(MAX(seq), -1) + 1 FROM samples WHERE session=?");
    next.bind(1, session).step();
    long seq = next.integer(0);
    Stmt s(db_, path_,
           "INSERT INTO samples(session, seq, t, state, pose, reference, tension, tension_cmd, "
           "force) VALUES(?,?,?,?,?,?,?,?,?)");
    for (const LogSample& x : samples) {
      s.bind(1, session).bind(2, seq++).bind(3, x.time).bind(4, x.state);
      s.blob(5, x.pose).blob(6, x.reference).blob(7, x.tension).blob(8, x.tension_cmd);
      s.blob(9, x.force).step();
      s.reset();
    }
  }
  if (!events.empty()) {
    Stmt s(db_, path_, "INSERT INTO events(session, t, kind, source, text) VALUES(?,?,?,?,?)");
    for (const LogEvent& e : events) {
      s.bind(1, session).bind(2, e.time).bind(3, toString(e.kind)).bind(4, e.sourceText());
      s.bind(5, e.message()).step();
      s.reset();
    }
  }
  t.commit();
}

void SqliteStore::addMeasure(long session, const LogMeasure& m) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, "INSERT OR REPLACE INTO measures(session, name, value, unit) VALUES(?,?,?,?)");
  s.bind(1, session).bind(2, m.name).bind(3, m.value).bind(4, m.unit);
  try {
    s.step();
  } catch (const Error&) {
    if (!foreignKeyFailed(db_)) throw;
    throw Error(fmt::format("{}: measure {}: no session {}", path_, m.name, session));
  }
}

namespace {
constexpr const char* kSessionQuery =
    "SELECT s.id, COALESCE(s.prescription, 0), COALESCE(p.patient, 0), COALESCE(pa.name, ''), "
    "s.robot, s.started, COALESCE(s.ended, ''), s.status, "
    "(SELECT COUNT(*) FROM samples WHERE session=s.id), "
    "(SELECT COUNT(*) FROM events WHERE session=s.id) "
    "FROM sessions s LEFT JOIN prescriptions p ON p.id=s.prescription "
    "LEFT JOIN patients pa ON pa.id=p.patient ";

SessionInfo sessionRow(const Stmt& s, const std::string& path) {
  SessionInfo i;
  i.id = s.integer(0);
  i.prescription = s.integer(1);
  i.patient = s.integer(2);
  i.patient_name = s.text(3);
  i.robot = s.text(4);
  i.started = s.text(5);
  i.ended = s.text(6);
  const auto st = parseSessionState(s.text(7));
  if (!st) throw Error(fmt::format("{}: session {}: unknown status '{}'", path, i.id, s.text(7)));
  i.status = *st;
  i.samples = s.integer(8);
  i.events = s.integer(9);
  return i;
}
}  // namespace

std::vector<SessionInfo> SqliteStore::sessions() {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, fmt::format("{} ORDER BY s.id", kSessionQuery));
  std::vector<SessionInfo> out;
  while (s.step()) out.push_back(sessionRow(s, path_));
  return out;
}

std::optional<SessionInfo> SqliteStore::session(long id) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, fmt::format("{} WHERE s.id=?", kSessionQuery));
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return sessionRow(s, path_);
}

std::vector<LogEvent> SqliteStore::events(long session) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, "SELECT t, kind, source, text FROM events WHERE session=? ORDER BY t, id");
  s.bind(1, session);
  std::vector<LogEvent> out;
  while (s.step()) {
    LogEvent e;
    e.time = s.real(0);
    const auto k = parseEventKind(s.text(1));
    if (!k)
      throw Error(
          fmt::format("{}: session {}: unknown event kind '{}'", path_, session, s.text(1)));
    e.kind = *k;
    e.set(s.text(2), s.text(3));
    out.push_back(e);
  }
  return out;
}

std::vector<LogMeasure> SqliteStore::measures(long session) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_, "SELECT name, value, unit FROM measures WHERE session=? ORDER BY name");
  s.bind(1, session);
  std::vector<LogMeasure> out;
  while (s.step()) out.push_back({s.text(0), s.real(1), s.text(2)});
  return out;
}

std::vector<LogSample> SqliteStore::samples(long session) {
  std::lock_guard lock(mutex_);
  Stmt s(db_, path_,
         "SELECT seq, t, state, pose, reference, tension, tension_cmd, force FROM samples WHERE "
         "session=? ORDER BY seq");
  s.bind(1, session);
  std::vector<LogSample> out;
  while (s.step()) {
    const long seq = s.integer(0);
    LogSample x;
    x.time = s.real(1);
    x.state = static_cast<int>(s.integer(2));
    x.pose = s.vector<Pose>(3, session, seq);
    x.reference = s.vector<Pose>(4, session, seq);
    x.tension = s.vector<CableVector>(5, session, seq);
    x.tension_cmd = s.vector<CableVector>(6, session, seq);
    x.force = s.vector<Wrench>(7, session, seq);
    out.push_back(x);
  }
  return out;
}

}  // namespace cablekit
