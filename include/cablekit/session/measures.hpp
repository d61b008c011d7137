// Measures of a session over its record (docs/simulate.md "Measures"): the tracking errors of
// Ennaiem Table 4, the exercise's rest points and ISO 9283 pose accuracy and repeatability over
// their repeated visits (with the per-axis repeatability of CUBE^2 eq. (12)), the largest angle
// between a cable leaving a moving block and its guide's normal (thesis 3.24), and the tension
// extrema. Offline.
#pragma once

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

}  // namespace cablekit
