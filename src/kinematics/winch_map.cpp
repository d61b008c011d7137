// The one winch map (include/cablekit/kinematics/winch_map.hpp).
#include "cablekit/kinematics/winch_map.hpp"

#include <cmath>
#include <sstream>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/elongation.hpp"
#include "cablekit/kinematics/inverse.hpp"

namespace cablekit {

std::string WinchDefaults::validate() const {
  std::ostringstream e;
  if (!(std::isfinite(drum_radius_if_unknown) && drum_radius_if_unknown >= 0))
    e << "drum_radius_if_unknown must be finite and >= 0 (m); ";
  if (!(std::isfinite(inertia_if_unknown) && inertia_if_unknown >= 0))
    e << "inertia_if_unknown must be finite and >= 0 (kg m^2); ";
  if (counts_per_turn_if_unknown < 0) e << "counts_per_turn_if_unknown must be >= 0; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

WinchMap::WinchMap(const RobotModel& model, const WinchDefaults& defaults) {
  if (const std::string e = defaults.validate(); !e.empty())
    throw Error("winch defaults for robot '" + model.name() + "': " + e);
  const int n = model.numCables();
  KinematicsData kin(model);
  if (inverseKinematics(model, model.home(), kin, kLengthsOnly) != KinematicsStatus::Ok)
    throw Error("inverse kinematics fails at the home pose of robot '" + model.name() + "'");
  winch_.resize(static_cast<size_t>(n));
  l0_zero_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Cable& c = model.cable(i);
    Winch w = c.winch;
    if (w.drum_radius == 0) w.drum_radius = defaults.drum_radius_if_unknown;
    if (w.inertia == 0) w.inertia = defaults.inertia_if_unknown;
    if (w.counts_per_turn <= 0) w.counts_per_turn = defaults.counts_per_turn_if_unknown;
    winch_[static_cast<size_t>(i)] = w;
    l0_zero_[i] = kin.length[i] - (c.spring ? c.spring->free_length : 0.0);
  }
}

int WinchMap::firstUnknownDrum() const noexcept {
  for (int i = 0; i < size(); ++i)
    if (!(winch(i).drum_radius > 0)) return i;
  return -1;
}

int WinchMap::firstUnknownInertia() const noexcept {
  for (int i = 0; i < size(); ++i)
    if (!(winch(i).inertia > 0)) return i;
  return -1;
}

double WinchMap::motorAngle(int i, double rest_length) const noexcept {
  return cablekit::motorAngle(winch(i), rest_length, l0_zero_[i]);
}

double WinchMap::restLength(int i, double motor_angle) const noexcept {
  const Winch& w = winch(i);
  if (!(w.drum_radius > 0)) return std::nan("");
  return lengthFromMotorAngle(w, motor_angle, l0_zero_[i]);
}

long long WinchMap::encoderCounts(int i, double motor_angle) const noexcept {
  return cablekit::encoderCounts(winch(i), motor_angle);
}

double WinchMap::motorAngleFromCounts(int i, long long counts) const noexcept {
  return cablekit::motorAngleFromCounts(winch(i), counts);
}

double WinchMap::torque(int i, double tension) const noexcept {
  const Winch& w = winch(i);
  return w.drum_radius * tension / w.gear_ratio;
}

double WinchMap::tension(int i, double torque) const noexcept {
  const Winch& w = winch(i);
  return w.gear_ratio * torque / w.drum_radius;
}

double WinchMap::motorSpeed(int i, double rest_length_rate) const noexcept {
  const Winch& w = winch(i);
  return w.gear_ratio * rest_length_rate / w.drum_radius;
}

double WinchMap::restLengthRate(int i, double motor_speed) const noexcept {
  const Winch& w = winch(i);
  return w.drum_radius * motor_speed / w.gear_ratio;
}

}  // namespace cablekit
