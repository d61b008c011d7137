// Motor angle, rest length, torque and tension maps of every cable (drives.hpp).
#include "cablekit/control/drives.hpp"

#include <cmath>
#include <sstream>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/elongation.hpp"
#include "cablekit/kinematics/inverse.hpp"

namespace cablekit {

std::string DriveMapOptions::validate() const {
  if (!(std::isfinite(drum_radius_if_unknown) && drum_radius_if_unknown >= 0))
    return "drum_radius_if_unknown must be finite and >= 0 (m)";
  return {};
}

DriveMap::DriveMap(const RobotModel& model, const DriveMapOptions& options) {
  if (const std::string e = options.validate(); !e.empty())
    throw Error("DriveMap for robot '" + model.name() + "': " + e);
  const int n = model.numCables();
  winch_.resize(static_cast<size_t>(n));
  l0_zero_.resize(n);
  KinematicsData kin(model);
  if (inverseKinematics(model, model.home(), kin, kLengthsOnly) != KinematicsStatus::Ok)
    throw Error("DriveMap: inverse kinematics fails at the home pose of robot '" + model.name() +
                "'");
  for (int i = 0; i < n; ++i) {
    const Cable& c = model.cable(i);
    Winch w = c.winch;
    if (w.drum_radius == 0) w.drum_radius = options.drum_radius_if_unknown;
    if (!(std::isfinite(w.drum_radius) && w.drum_radius > 0) ||
        !(std::isfinite(w.gear_ratio) && w.gear_ratio > 0)) {
      std::ostringstream m;
      m << "DriveMap: cable '" << c.name << "' of robot '" << model.name()
        << "' needs a winch drum radius > 0 and a gear ratio > 0 (got drum_radius " << w.drum_radius
        << " m, gear_ratio " << w.gear_ratio
        << "); set winch.drum_radius_mm in the robot file or "
           "DriveMapOptions::drum_radius_if_unknown";
      throw Error(m.str());
    }
    winch_[static_cast<size_t>(i)] = w;
    l0_zero_[i] = kin.length[i] - (c.spring ? c.spring->free_length : 0.0);
  }
}

double DriveMap::motorAngle(int i, double rest_length) const noexcept {
  return cablekit::motorAngle(winch(i), rest_length, l0_zero_[i]);
}

double DriveMap::restLength(int i, double motor_angle) const noexcept {
  return lengthFromMotorAngle(winch(i), motor_angle, l0_zero_[i]);
}

double DriveMap::torque(int i, double tension) const noexcept {
  const Winch& w = winch(i);
  return w.drum_radius * tension / w.gear_ratio;
}

double DriveMap::tension(int i, double torque) const noexcept {
  const Winch& w = winch(i);
  return w.gear_ratio * torque / w.drum_radius;
}

double DriveMap::motorSpeed(int i, double rest_length_rate) const noexcept {
  const Winch& w = winch(i);
  return w.gear_ratio * rest_length_rate / w.drum_radius;
}

}  // namespace cablekit
