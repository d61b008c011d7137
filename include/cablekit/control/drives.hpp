// Motor side of the cables: motor angle <-> rest length and torque <-> tension for every cable
// of a robot, with the zero of the motor angles (thesis 5.6.2-5.6.3, (2.18); Simulator's
// convention).
#pragma once

#include <string>
#include <vector>

#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// Options of DriveMap.
struct DriveMapOptions {
  /// Drum radius (m) used where the robot file gives none (0: such a robot is refused).
  double drum_radius_if_unknown = 0.0;
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// The winches of a robot as the controllers use them (built offline, immutable). Motor angle q_i
/// is zero when cable i is unstretched at the home pose and positive pays cable out; a positive
/// torque winds cable in, as in Simulator.
class DriveMap {
 public:
  /// Checks every winch (drum radius, gear ratio > 0) and IK at home; throws cablekit::Error.
  explicit DriveMap(const RobotModel& model, const DriveMapOptions& options = {});

  /// Number of cables.
  int size() const { return static_cast<int>(winch_.size()); }
  /// Winch of cable i with the fallback drum radius applied.
  const Winch& winch(int i) const { return winch_[static_cast<size_t>(i)]; }
  /// Rest (unstretched) cable length at motor angle zero: home length minus the spring's L0 (m).
  const CableVector& restLengthAtZero() const { return l0_zero_; }
  /// q = G (l0 - l0_zero) / r (elongation.hpp motorAngle).
  double motorAngle(int i, double rest_length) const noexcept;
  /// l0 = l0_zero + q r / G.
  double restLength(int i, double motor_angle) const noexcept;
  /// Static motor torque holding tension f: tau = r f / G (thesis (2.18) at rest).
  double torque(int i, double tension) const noexcept;
  /// Tension a torque holds at rest: f = G tau / r.
  double tension(int i, double torque) const noexcept;
  /// Motor speed for a rest-length rate: q' = G l0' / r.
  double motorSpeed(int i, double rest_length_rate) const noexcept;

 private:
  std::vector<Winch> winch_;
  CableVector l0_zero_;
};

}  // namespace cablekit
