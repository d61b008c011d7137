// The one winch map of a robot (DESIGN.md, layer `kinematics`): its winches completed once with
// the fallbacks for what the robot file leaves unknown, and the conversions between motor angle,
// rest (unstretched) cable length and encoder counts, tension and motor torque, rest-length rate
// and motor speed (thesis (2.18), 5.6.2-5.6.3). The simulator, the sensors and the controllers'
// DriveMap all use it.
#pragma once

#include <string>
#include <vector>

#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// Fallbacks for the winch data a robot file leaves unknown (0 in Winch); 0 here: none.
struct WinchDefaults {
  double drum_radius_if_unknown = 0.0;  ///< Drum radius (m) where the file gives none.
  double inertia_if_unknown = 0.0;      ///< Drum-side inertia (kg m^2) where the file gives none.
  int counts_per_turn_if_unknown = 0;  ///< Encoder counts per motor turn where the file gives none.
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// The winches of one robot (built offline, immutable). Motor angle q_i is zero when cable i is
/// unstretched at the home pose with the blocks at home, and positive pays cable out; a positive
/// torque winds cable in (thesis (2.18)). Lengths are NaN for a winch whose drum radius stays
/// unknown; every conversion is real-time (noexcept, no allocation).
class WinchMap {
 public:
  /// Completes the model's winches with the defaults; throws cablekit::Error on invalid defaults
  /// or when inverse kinematics fails at the home pose.
  explicit WinchMap(const RobotModel& model, const WinchDefaults& defaults = {});

  /// Number of cables.
  int size() const { return static_cast<int>(winch_.size()); }
  /// Winch of cable i with the defaults applied (its motor limits are the model's).
  const Winch& winch(int i) const { return winch_[static_cast<size_t>(i)]; }
  /// Index of the first cable whose drum radius is still unknown (0), or -1.
  int firstUnknownDrum() const noexcept;
  /// Index of the first cable whose inertia is still unknown (0), or -1.
  int firstUnknownInertia() const noexcept;
  /// Rest cable length at motor angle zero: home length minus the spring's free length (m).
  const CableVector& restLengthAtZero() const { return l0_zero_; }

  /// Motor angle for rest length l0: q = G (l0 - l0_zero) / r (elongation.hpp motorAngle).
  double motorAngle(int i, double rest_length) const noexcept;
  /// Rest length at motor angle q: l0 = l0_zero + q r / G.
  double restLength(int i, double motor_angle) const noexcept;
  /// Encoder counts at motor angle q (nearest count; 0 when counts per turn are unknown).
  long long encoderCounts(int i, double motor_angle) const noexcept;
  /// Motor angle of an encoder reading (0 when counts per turn are unknown).
  double motorAngleFromCounts(int i, long long counts) const noexcept;
  /// Static motor torque holding tension f: tau = r f / G (thesis (2.18) at rest).
  double torque(int i, double tension) const noexcept;
  /// Tension a torque holds at rest: f = G tau / r.
  double tension(int i, double torque) const noexcept;
  /// Motor speed for a rest-length rate: q' = G l0' / r.
  double motorSpeed(int i, double rest_length_rate) const noexcept;
  /// Rest-length rate at motor speed q': l0' = r q' / G.
  double restLengthRate(int i, double motor_speed) const noexcept;

 private:
  std::vector<Winch> winch_;
  CableVector l0_zero_;
};

}  // namespace cablekit
