// One logged session from start to end (docs/log.md "Logging a run"): opens the store, finds or
// adds the patient, records the prescription, begins the session and runs its writer; at the end
// adds the measures and the final status. `cablekit run --db` and the console use it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cablekit/log/store.hpp"
#include "cablekit/log/writer.hpp"

namespace cablekit {

/// What a logged session is.
struct SessionLogSetup {
  std::string db;       ///< The SQLite file (created when missing).
  std::string patient;  ///< Found or added by name; empty: a session without a patient.
  std::string robot;
  /// The prescription (its patient is set from `patient`; kept only with a patient).
  Prescription prescription;
  double control_rate = 1000.0;  ///< Rate of the runtime's cycles (Hz).
};

/// A session being logged; ends as interrupted when destroyed before finish().
class SessionLog {
 public:
  /// Throws cablekit::Error naming the file or the field that is wrong.
  explicit SessionLog(const SessionLogSetup& setup);
  /// The writer of the real-time thread's samples and events.
  SessionWriter& writer() noexcept { return *writer_; }
  long session() const noexcept { return session_; }
  const std::string& path() const noexcept { return store_->path(); }
  /// Commits everything queued, adds the measures, ends with `status`; returns the counters.
  SessionWriterCounters finish(SessionState status, const std::vector<LogMeasure>& measures);

 private:
  std::unique_ptr<SqliteStore> store_;
  long session_ = 0;
  std::unique_ptr<SessionWriter> writer_;
};

}  // namespace cablekit
