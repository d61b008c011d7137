// Measures of a session over its record (docs/simulate.md "Measures"): the tracking errors of
// Ennaiem Table 4, the exercise's rest points and ISO 9283 pose accuracy and repeatability over
// their repeated visits (with the per-axis repeatability of CUBE^2 eq. (12)), the largest angle
// between a cable leaving a moving block and its guide's normal (thesis 3.24), and the tension
// extrema. Offline.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "cablekit/dynamics/measures.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/session/record.hpp"
#include "cablekit/trajectory/trajectory.hpp"

namespace cablekit {

/// Tracking errors between the record's `desired` and `measured` pose channels, row by row.
TrackingErrors trackingErrors(MotionPattern m, const SessionRecord& r,
                              const std::string& desired = "reference",
                              const std::string& measured = "simulated");

/// Knots of an exercise at rest at the end of a hold after its start (velocity 0 and the next
/// knot moving, or the last knot): the poses ISO 9283 measures.
std::vector<int> restKnots(const Trajectory& t);
/// The targets of an exercise's reaching tasks: its poses at rest after the start, each more than
/// 1 um from the previous one (polygon_sophia3: the vertices, then home).
std::vector<Pose> restTargets(const Trajectory& t);

/// A commanded pose attained at one row of a record.
struct PoseVisit {
  int id = 0;    ///< Which commanded pose (visits of one id form one ISO 9283 set).
  long row = 0;  ///< The record's row of the attained pose.
  Pose commanded;
};
/// The visits of the rest knots when an exercise of period T (its duration) runs `repeat` times
/// from the session's start at control period `period`: knot j of cycle c at time
/// c T + t_j - t_0, row round(time / period) - 1 (row k ends at (k + 1) period); rows >= `rows`
/// are left out.
std::vector<PoseVisit> restPointVisits(const Trajectory& t, int repeat, double period, long rows);

/// ISO 9283 and CUBE^2 eq. (12) at one commanded pose.
struct PoseMeasure {
  int id = 0;
  Pose commanded;
  std::vector<double> times;  ///< Times of the visits (s, the record's t).
  Iso9283Result iso;          ///< AP, RP (dynamics/measures.hpp).
  AxisRepeatability axes;     ///< R_x, R_y, R_z.
};
/// One PoseMeasure per id with at least two visits, in increasing id, from the attained poses in
/// the record's `attained` channel (visits outside the record are ignored).
std::vector<PoseMeasure> poseMeasures(MotionPattern m, const SessionRecord& r,
                                      const std::vector<PoseVisit>& visits,
                                      const std::string& attained = "simulated");

/// The largest tension over a record's channel, its cable, and the smallest.
struct TensionExtrema {
  double max = 0.0;   ///< max(0, largest value) (N).
  int max_cable = 0;  ///< Cable of the first row reaching max (0 when none exceeds 0).
  double min = 0.0;   ///< Smallest value (N); 0 for an empty record.
};
TensionExtrema tensionExtrema(const SessionRecord& r, const std::string& channel = "tension");

/// Cables leaving a moving block on a straight guide: the largest angle between the cable and the
/// guide's normal over the record, asin |u_i . d| of the unit vector u_i at (pose, blocks) of each
/// row (0 when the block tracks the end-effector exactly, thesis 3.24).
struct BlockGuideAngle {
  bool active = false;     ///< The robot has such cables.
  double max_angle = 0.0;  ///< rad.
};
BlockGuideAngle blockGuideAngle(const RobotModel& model, const SessionRecord& r,
                                const std::string& pose = "simulated",
                                const std::string& blocks = "block");

/// Bounds a simulated run is judged against (docs/simulate.md "Verdicts"). Slack and the
/// workspace follow the device's fault rules (DeviceSpec faults: slack_time, workspace_margin).
struct RunLimits {
  double max_position_error = 0.05;  ///< m: a larger |p_ref - p_sim| means the run diverged.
  double max_orientation_error = 0.5235987755982988;  ///< rad (30 deg): likewise for the angle.
  double slack_tension = 1e-3;  ///< N: a true tension at or below it is a slack cable...
  /// ... failing the run when it lasts this long (s); NaN: the device's slack_time (5 ms default).
  double slack_time = std::numeric_limits<double>::quiet_NaN();
  double tension_margin = 0.01;  ///< A true tension above (1 + this) f_max violates the limit.
  CableVector f_max;  ///< The run's f_max per cable (N; the controller's); empty: the cables'.
  /// How far outside the workspace box the pose may be (m, rad); NaN: the device's
  /// workspace_margin and workspace_margin_angle (as the runtime's workspace-exit rule).
  double workspace_margin = std::numeric_limits<double>::quiet_NaN();
  double workspace_margin_angle = std::numeric_limits<double>::quiet_NaN();
  /// Empty when valid for n cables, otherwise what is wrong (naming the field).
  std::string validate(int n) const;
};

/// What can go wrong in a run, in the order a report lists them.
enum class RunFindingKind {
  NonFinite,            ///< A simulated pose or tension is not finite.
  PositionDiverged,     ///< |p_ref - p_sim| > max_position_error.
  OrientationDiverged,  ///< Orientation error > max_orientation_error.
  OutsideWorkspace,     ///< The simulated pose left the workspace box.
  SlackCable,           ///< A true tension <= slack_tension for slack_time or longer.
  AboveMaxTension,      ///< A true tension > (1 + tension_margin) f_max.
};
/// Key of a kind in JSON and text (non_finite, position_diverged, ...).
const char* toString(RunFindingKind k);

/// One kind of failure over a record: where it first happened and how often.
struct RunFinding {
  RunFindingKind kind = RunFindingKind::NonFinite;
  double first_time = 0.0;  ///< The record's t at the first offending row (s).
  long first_row = 0;
  long rows = 0;       ///< Rows where it holds.
  int index = -1;      ///< At the first row: the cable (tensions) or pose coordinate (workspace).
  double worst = 0;    ///< Largest error (m, rad), lowest or highest tension (N), farthest excess.
  double longest = 0;  ///< Longest unbroken stretch of rows it held in (s).
};
/// The findings of a run; none: the run is sound.
struct RunVerdict {
  std::vector<RunFinding> findings;  ///< At most one per kind, in kind order.
  /// Below the failing bounds but worth a word: slack shorter than slack_time.
  std::vector<RunFinding> notes;
  bool ok() const { return findings.empty(); }
};
/// Judges a simulated run from its record's `reference`, `simulated` and `tension` channels (the
/// true tensions) against the limits and the robot's workspace box and f_max.
RunVerdict judgeRun(const RobotModel& model, const SessionRecord& r, const RunLimits& limits = {});

}  // namespace cablekit
