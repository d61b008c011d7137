// The session log (docs/log.md): patients, prescriptions, sessions and their events, measures and
// samples, behind the SessionStore interface; SqliteStore keeps them in one SQLite file (WAL,
// synchronous=FULL, schema versioned by PRAGMA user_version and migrated on open).
#pragma once

#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cablekit/types.hpp"

struct sqlite3;

namespace cablekit {

/// Where a session stands (docs/log.md "sessions").
enum class SessionState {
  Running,      ///< Its writer is alive (or was when last seen).
  Completed,    ///< Ended normally.
  Interrupted,  ///< Its process died before ending it (found on open).
  Faulted,      ///< Ended in a fault (the runtime's emergency).
};
/// Name in the database and JSON ("running", ...).
const char* toString(SessionState s);
/// Parses a name; std::nullopt when unknown.
std::optional<SessionState> parseSessionState(std::string_view s);

/// What an event records (docs/log.md "events").
enum class LogEventKind { StateChange, Fault, Command, Info };
/// Name in the database and JSON ("state_change", "fault", "command", "info").
const char* toString(LogEventKind k);

/// A patient.
struct Patient {
  long id = 0;
  std::string name;
  std::string created;  ///< UTC, ISO 8601.
};

/// What a therapist prescribed for a patient's sessions.
struct Prescription {
  long id = 0;
  long patient = 0;
  std::string exercise;       ///< Exercise or task name (data/exercises).
  std::string controller;     ///< joint, force, tunnel, wall.
  std::string mode;           ///< Therapy mode (e.g. assist-as-needed, passive); free text.
  double assist_level = 0.0;  ///< Assistance level, 0 (none) to 1 (full).
  std::string workspace;      ///< Workspace limits as written by the therapist; free text.
  int repetitions = 1;
  double duration = 0.0;       ///< Planned duration (s); 0: none.
  double sample_rate = 100.0;  ///< Rate at which the session's samples are kept (Hz).
};

/// A session as the log knows it.
struct SessionInfo {
  long id = 0;
  long prescription = 0;  ///< 0: none.
  long patient = 0;       ///< The prescription's patient; 0: none.
  std::string patient_name;
  std::string robot;
  std::string started, ended;  ///< UTC, ISO 8601; ended empty while running.
  SessionState status = SessionState::Running;
  long samples = 0, events = 0;  ///< Rows kept.
};

/// One event; fixed size so that the real-time thread can queue it without allocating.
struct LogEvent {
  double time = 0.0;  ///< Session time (s).
  LogEventKind kind = LogEventKind::Info;
  std::array<char, 16> source{};  ///< Who sent it: "runtime", "script", "therapist", "log".
  std::array<char, 160> text{};   ///< What happened (NUL-terminated, cut to fit).
  /// Sets source and text (cut to fit). Real-time.
  void set(std::string_view who, std::string_view what) noexcept;
  std::string_view sourceText() const noexcept { return source.data(); }
  std::string_view message() const noexcept { return text.data(); }
};

/// One sample of a session (docs/log.md "samples": each vector a BLOB of little-endian doubles).
struct LogSample {
  double time = 0.0;        ///< Session time (s).
  int state = 0;            ///< The DeviceState's number (docs/run.md).
  Pose pose;                ///< Estimated pose (m, rad).
  Pose reference;           ///< The controller's reference (m, rad).
  CableVector tension;      ///< Tensions measured (N).
  CableVector tension_cmd;  ///< Tensions commanded (N).
  Wrench force;             ///< Interaction force (N, N m); empty when the device has no sensor.
};

/// A named number of a session.
struct LogMeasure {
  std::string name;
  double value = 0.0;
  std::string unit;
};

/// Persistent store of the session log; a second implementation (PostgreSQL) is planned behind
/// the same calls. Every call is one transaction; calls may come from several threads.
class SessionStore {
 public:
  virtual ~SessionStore() = default;
  /// Adds a patient; returns its id. Throws cablekit::Error when the name is taken.
  virtual long addPatient(const std::string& name) = 0;
  /// The patient of that name, or std::nullopt.
  virtual std::optional<Patient> findPatient(const std::string& name) = 0;
  virtual std::vector<Patient> patients() = 0;
  /// Adds a prescription (its patient must exist); returns its id.
  virtual long addPrescription(const Prescription& p) = 0;
  /// The prescription; throws cablekit::Error naming the id when there is none.
  virtual Prescription prescription(long id) = 0;
  /// The prescriptions of a patient (0: of everyone), oldest first.
  virtual std::vector<Prescription> prescriptions(long patient = 0) = 0;
  /// Starts a running session of this process (prescription 0: none); returns its id.
  virtual long beginSession(long prescription, const std::string& robot) = 0;
  /// Ends a session with a final status.
  virtual void endSession(long session, SessionState status) = 0;
  /// Appends samples and events to a session in one transaction.
  virtual void append(long session, std::span<const LogSample> samples,
                      std::span<const LogEvent> events) = 0;
  /// Adds a measure to a session.
  virtual void addMeasure(long session, const LogMeasure& m) = 0;
  /// Sessions, oldest first.
  virtual std::vector<SessionInfo> sessions() = 0;
  /// The session, or std::nullopt.
  virtual std::optional<SessionInfo> session(long id) = 0;
  virtual std::vector<LogEvent> events(long session) = 0;
  virtual std::vector<LogMeasure> measures(long session) = 0;
  virtual std::vector<LogSample> samples(long session) = 0;
};

/// How SqliteStore opens its file.
enum class StoreOpen {
  Create,    ///< Creates the file when it does not exist.
  Existing,  ///< The file must exist (throws cablekit::Error naming it otherwise).
};

/// The session log in one SQLite file. Opening checks that the file is a cablekit log
/// (PRAGMA application_id), applies the migrations from its user_version up to kSchemaVersion in
/// order, refuses a newer schema, and marks as interrupted the running sessions whose process is
/// gone. Throws cablekit::Error naming the file and what is wrong.
class SqliteStore final : public SessionStore {
 public:
  static constexpr int kSchemaVersion = 2;           ///< The schema this build writes.
  static constexpr int kApplicationId = 0x43424c47;  ///< 'CBLG' in PRAGMA application_id.

  explicit SqliteStore(const std::string& path, StoreOpen mode = StoreOpen::Create);
  ~SqliteStore() override;
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  long addPatient(const std::string& name) override;
  std::optional<Patient> findPatient(const std::string& name) override;
  std::vector<Patient> patients() override;
  long addPrescription(const Prescription& p) override;
  Prescription prescription(long id) override;
  std::vector<Prescription> prescriptions(long patient = 0) override;
  long beginSession(long prescription, const std::string& robot) override;
  void endSession(long session, SessionState status) override;
  void append(long session, std::span<const LogSample> samples,
              std::span<const LogEvent> events) override;
  void addMeasure(long session, const LogMeasure& m) override;
  std::vector<SessionInfo> sessions() override;
  std::optional<SessionInfo> session(long id) override;
  std::vector<LogEvent> events(long session) override;
  std::vector<LogMeasure> measures(long session) override;
  std::vector<LogSample> samples(long session) override;

  /// Sessions this open found running with their process gone and marked interrupted.
  const std::vector<long>& interruptedOnOpen() const noexcept { return interrupted_; }
  /// The file's schema version when it was opened (0: a new file).
  int openedVersion() const noexcept { return opened_version_; }
  const std::string& path() const noexcept { return path_; }

 private:
  void exec(const char* sql);
  void migrate();
  void markInterrupted();

  std::string path_;
  sqlite3* db_ = nullptr;
  std::mutex mutex_;
  std::vector<long> interrupted_;
  int opened_version_ = 0;
};

}  // namespace cablekit
