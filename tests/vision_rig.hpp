// CUBE^2 with its red square for the vision tests: the robot (alive for the whole test program,
// as the pose sources keep a reference to it), the marker on its default mount, degrees.
#pragma once

#include <numbers>

#include "cablekit/device/vision.hpp"
#include "cablekit/model/load.hpp"

namespace cablekit::test {

inline constexpr double kDeg = std::numbers::pi / 180;

/// The built-in CUBE^2, loaded once.
inline const RobotModel& cube2() {
  static const RobotModel r = loadRobot("cube2");
  return r;
}

/// The paper's 70 mm red square on CUBE^2's top face (defaultMarkerMount).
inline MarkerSpec redSquare() {
  MarkerSpec m;
  m.marker_to_platform = defaultMarkerMount(cube2());
  return m;
}

}  // namespace cablekit::test
