// Writing a robot back to YAML in the format the loader reads (docs/robot-format.md).
#pragma once

#include <string>

#include "cablekit/model/robot_model.hpp"

namespace cablekit {

/// A robot as YAML text in the format of docs/robot-format.md (SI keys) that loadRobot reads back.
std::string robotYaml(const RobotModel& model);

}  // namespace cablekit
