// The controllers' winch map (drives.hpp).
#include "cablekit/control/drives.hpp"

#include <sstream>

#include "cablekit/error.hpp"

namespace cablekit {

DriveMap::DriveMap(const RobotModel& model, const DriveMapOptions& options)
    : WinchMap(model, options) {
  if (const int i = firstUnknownDrum(); i >= 0) {
    std::ostringstream m;
    m << "DriveMap: cable '" << model.cable(i).name << "' of robot '" << model.name()
      << "' needs a winch drum radius > 0 (got drum_radius " << winch(i).drum_radius
      << " m); set winch.drum_radius_mm in the robot file or "
         "DriveMapOptions::drum_radius_if_unknown";
    throw Error(m.str());
  }
}

}  // namespace cablekit
