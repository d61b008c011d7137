// One run of a controller on a device, for the simulator, the runtime and the console alike
// (DESIGN.md "session"; docs/simulate.md "Sessions in the library"): every cycle reads the
// backend, updates the controller, limits the tensions, writes the command, lets the period pass
// and records a row. cycle() is noexcept and allocation-free; run() loops it with progress and a
// stop request.
#pragma once

#include <functional>
#include <span>
#include <stop_token>
#include <string>
#include <vector>

#include "cablekit/control/controller.hpp"
#include "cablekit/control/drives.hpp"
#include "cablekit/session/backend.hpp"
#include "cablekit/session/record.hpp"

namespace cablekit {

/// What a session does with the command's tensions after the controller.
enum class TensionLimitMode {
  Clamp,  ///< Each tension clamped to [f_min, f_max] before the write (a device).
  None,   ///< Sent as the controller asks (controller studies on the simulated robot).
};

/// Options of a Session; defaults listed here.
struct SessionOptions {
  double duration = 0.0;  ///< Run time (s): round(duration / period) cycles.
  TensionLimitMode limits = TensionLimitMode::Clamp;
  /// Bounds of the clamp (N), one per cable; empty: the cables' f_min and f_max.
  CableVector f_min, f_max;
  bool record = true;  ///< Keep one row per cycle (preallocated for the whole duration).
  std::vector<std::string> extra_columns;  ///< Names of the hooks' extra columns.
  double progress_interval = 0.1;          ///< run(): time between progress calls (s).
  /// Empty when valid for the robot at control period `period`, otherwise what is wrong (naming
  /// the field).
  std::string validate(const RobotModel& model, double period) const;
};

class Session;

/// What a caller adds to the cycles: goal changes before the update, and the record's reference
/// and extra columns after the period. Both real-time.
class SessionHooks {
 public:
  virtual ~SessionHooks() = default;
  /// Before the controller's update (a task sequence sets the next goal here).
  virtual void beforeUpdate(const SensorReadings& in, Controller& c) noexcept { (void)in, (void)c; }
  /// After the period: the reference pose to record (preset to the controller's) and the extra
  /// columns' values (preset to 0).
  virtual void observe(const Session& s, Pose& reference, std::span<double> extra) noexcept {
    (void)s, (void)reference, (void)extra;
  }
};

/// Outcome of a cycle or a run.
enum class SessionStatus {
  Ok,             ///< The cycle ran (a run: every cycle ran).
  Finished,       ///< The duration is over: no cycle ran.
  BackendFailed,  ///< The backend could not read, write or advance.
  Stopped,        ///< run(): stopped on request.
};
/// Readable name of a status.
const char* toString(SessionStatus s);

/// What a session counted.
struct SessionCounters {
  long cycles = 0;             ///< Cycles that ran.
  long limited = 0;            ///< Cycles whose command the tension clamp changed.
  long controller_not_ok = 0;  ///< Cycles whose controller status was not Ok.
};

/// A controller running on a backend: one allocation-free cycle at a time. The record's channels
/// (columns named by the robot's coordinates and cables): t; reference (ref_<c>), simulated
/// (sim_<c>, simulations), estimated (est_<c>, the controller's pose); tension (tension_<cable>,
/// simulations: the true ones), tension_commanded (tension_cmd_<cable>, the controller's),
/// motor_angle (motor_<cable>, measured), block (block_<name>: true in simulations, else
/// measured), extra (the hooks' columns).
class Session {
 public:
  /// The model, drives, backend, controller and hooks must outlive the session; the controller
  /// is started (warmStart) and given its goal by the caller. Throws cablekit::Error naming the
  /// option when they are not valid.
  Session(const RobotModel& model, const DriveMap& drives, DriveBackend& backend,
          Controller& controller, SessionOptions options, SessionHooks* hooks = nullptr);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// read -> hooks.beforeUpdate -> controller -> tension limits -> write -> advance -> record.
  SessionStatus cycle() noexcept;
  /// Cycles until the duration is over, the backend fails or stop is requested; progress(*this)
  /// every progress_interval and at the end.
  SessionStatus run(const std::function<void(const Session&)>& progress = {},
                    std::stop_token stop = {});

  /// Cycles planned: round(duration / period).
  long plannedCycles() const noexcept { return planned_; }
  /// Time of the last sample plus one period (s): where the session is.
  double time() const noexcept { return time_; }
  const SessionRecord& record() const noexcept { return record_; }
  const SessionCounters& counters() const noexcept { return counters_; }
  /// The last cycle's readings, command (after the limits) and controller status.
  const SensorReadings& readings() const noexcept { return in_; }
  const DriveCommand& command() const noexcept { return cmd_; }
  ControllerStatus controllerStatus() const noexcept { return status_; }
  const Controller& controller() const noexcept { return controller_; }
  const DriveBackend& backend() const noexcept { return backend_; }
  const SessionOptions& options() const noexcept { return opt_; }

 private:
  bool limit() noexcept;
  void recordRow() noexcept;

  const RobotModel& model_;
  const DriveMap& drives_;
  DriveBackend& backend_;
  Controller& controller_;
  SessionOptions opt_;
  SessionHooks* hooks_;
  SessionRecord record_;
  const RecordChannel *t_ = nullptr, *ref_ = nullptr, *sim_ = nullptr, *est_ = nullptr,
                      *f_ = nullptr, *f_cmd_ = nullptr, *q_ = nullptr, *block_ = nullptr,
                      *extra_ = nullptr;
  SensorReadings in_;
  DriveCommand cmd_;
  ControllerStatus status_ = ControllerStatus::Ok;
  SessionCounters counters_;
  CableVector f_min_, f_max_;
  CableVector limited_;  // the tensions the limited command asks for
  Pose reference_;
  long planned_ = 0;
  double period_ = 0.0, time_ = 0.0;
};

}  // namespace cablekit
