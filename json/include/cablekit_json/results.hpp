// The JSON form of results (docs/simulate.md "JSON keys"), for the cablekit command and the
// console: tracking errors, ISO 9283 pose measures, tension extrema, a session's summary and a
// controller's counters. A library of its own (cablekit_json) so that the core library does not
// depend on nlohmann-json.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "cablekit/control/controller.hpp"
#include "cablekit/dynamics/measures.hpp"
#include "cablekit/log/store.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/session/measures.hpp"
#include "cablekit/session/session.hpp"
#include "cablekit/session/simulation.hpp"

namespace cablekit {

/// {count, mean_absolute, rms, standard_deviation, max_absolute}.
nlohmann::json toJson(const ErrorStatistics& s);
/// {position, orientation}.
nlohmann::json toJson(const TrackingErrors& e);
/// A pose keyed by the pattern's coordinate names.
nlohmann::json poseJson(MotionPattern m, const Pose& p);
/// {pose, commanded, count, times, barycentre, accuracy, accuracy_axes, mean_distance,
/// distance_deviation, repeatability, axis_repeatability, axis_mean_deviation,
/// axis_deviation_sd} and, with orientation, {accuracy_angles, repeatability_angles}.
nlohmann::json toJson(MotionPattern m, const PoseMeasure& p);
/// An array of toJson(m, p).
nlohmann::json toJson(MotionPattern m, const std::vector<PoseMeasure>& p);
/// {max_tension, max_tension_cable, min_tension}.
nlohmann::json toJson(const RobotModel& model, const TensionExtrema& e);
/// A controller's counters under the keys of `cablekit simulate`: saturated_cycles,
/// controller_faults (first_controller_fault when any); force types also scaled_cycles,
/// clamped_cycles, exceeded_cycles, stale_pose_cycles; block tracking block_at_limit_cycles.
nlohmann::json toJson(const ControllerSpec& spec, const ControllerCounters& c);
/// A session's summary: {status, cycles, planned_cycles, time, limited_cycles,
/// controller_not_ok_cycles, controller: {type, counters}, ok}; ok: the session's status Ok and
/// no controller fault.
nlohmann::json summaryJson(const Session& s, SessionStatus status);
/// A run's verdict: {ok, findings, notes}, each finding {kind, first_time, cycles, longest, worst}
/// and its cable or coordinate name.
nlohmann::json toJson(const RobotModel& model, const RunVerdict& v);
/// A simulated run under the keys of `cablekit simulate --json` (docs/simulate.md), without the
/// record; the controller's figures merged in (dotted keys as nested objects).
nlohmann::json toJson(const RobotModel& model, const SimulationOptions& o,
                      const SimulationResult& r);
/// A logged session (`cablekit log list --json`, the console): {id, prescription (null: none),
/// patient (the name, null: none), patient_id (0: none), robot, started, ended, status, samples,
/// events}.
nlohmann::json toJson(const SessionInfo& s);
/// A prescription: {id, patient, exercise, controller, mode, assist_level, workspace,
/// repetitions, duration, sample_rate}.
nlohmann::json toJson(const Prescription& p);
/// A logged event: {t, kind, source, text}.
nlohmann::json toJson(const LogEvent& e);
/// A logged sample: {t, state (the state's name), pose, reference, tension, tension_cmd, force}.
nlohmann::json toJson(const LogSample& s);
/// A session's measures as an object: {NAME: {value, unit}}.
nlohmann::json measuresJson(const std::vector<LogMeasure>& measures);

}  // namespace cablekit
