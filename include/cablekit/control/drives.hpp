// Motor side of the cables as the controllers use it: the robot's winch map
// (kinematics/winch_map.hpp) with every drum radius known (thesis 5.6.2-5.6.3, (2.18); Simulator's
// convention).
#pragma once

#include "cablekit/kinematics/winch_map.hpp"
#include "cablekit/model/robot_model.hpp"

namespace cablekit {

/// Options of DriveMap: the winch fallbacks; drum_radius_if_unknown 0 refuses a robot whose file
/// gives no drum radius.
using DriveMapOptions = WinchDefaults;

/// The winches of a robot as the controllers use them (built offline, immutable): a WinchMap that
/// refuses unknown drum radii. Motor angle q_i is zero when cable i is unstretched at the home
/// pose and positive pays cable out; a positive torque winds cable in, as in Simulator.
class DriveMap : public WinchMap {
 public:
  /// Checks every winch (drum radius, gear ratio > 0) and IK at home; throws cablekit::Error.
  explicit DriveMap(const RobotModel& model, const DriveMapOptions& options = {});
};

}  // namespace cablekit
