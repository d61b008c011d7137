// The device description: defaults and checks (docs/robot-format.md "device").
#include "cablekit/model/device.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "cablekit/error.hpp"
#include "cablekit/model/robot_model.hpp"

namespace cablekit {

const char* fileName(CalibrationKind k) {
  switch (k) {
    case CalibrationKind::KnownHome:
      return "known_home";
    case CalibrationKind::TablePoint:
      return "table_point";
    case CalibrationKind::Autotune:
      return "autotune";
  }
  return "?";
}

namespace {

void positive(double v, const char* key, const std::string& robot) {
  if (!(std::isfinite(v) && v > 0))
    throw Error(fmt::format("robot '{}': key 'device.{}': must be > 0, got {}", robot, key, v));
}

}  // namespace

DeviceSpec completedDevice(const RobotSpec& spec) {
  DeviceSpec d = spec.device.value_or(DeviceSpec{});
  const std::string& robot = spec.name;
  const int n = static_cast<int>(spec.cables.size());
  const int m = static_cast<int>(spec.home.size());
  DeviceLimits& L = d.limits;
  if (L.f_min.size() == 0) {
    L.f_min.resize(n);
    for (int i = 0; i < n; ++i) L.f_min[i] = spec.cables[static_cast<size_t>(i)].f_min;
  }
  if (L.f_max.size() == 0) {
    L.f_max.resize(n);
    for (int i = 0; i < n; ++i) L.f_max[i] = spec.cables[static_cast<size_t>(i)].f_max;
  }
  if (L.f_min.size() != n)
    throw Error(fmt::format(
        "robot '{}': key 'device.limits.f_min': needs {} values (one per cable)", robot, n));
  if (L.f_max.size() != n)
    throw Error(fmt::format(
        "robot '{}': key 'device.limits.f_max': needs {} values (one per cable)", robot, n));
  for (int i = 0; i < n; ++i) {
    const Cable& c = spec.cables[static_cast<size_t>(i)];
    if (!(std::isfinite(L.f_min[i]) && L.f_min[i] >= c.f_min))
      throw Error(fmt::format(
          "robot '{}': key 'device.limits.f_min': cable '{}' needs f_min >= its own {} N, got {} N",
          robot, c.name, c.f_min, L.f_min[i]));
    if (!(std::isfinite(L.f_max[i]) && L.f_max[i] > L.f_min[i] && L.f_max[i] <= c.f_max))
      throw Error(fmt::format(
          "robot '{}': key 'device.limits.f_max': cable '{}' needs f_min < f_max <= its own {} N, "
          "got [{}, {}] N",
          robot, c.name, c.f_max, L.f_min[i], L.f_max[i]));
  }
  if (L.workspace_min.size() == 0) L.workspace_min = spec.workspace_min;
  if (L.workspace_max.size() == 0) L.workspace_max = spec.workspace_max;
  if (L.workspace_min.size() != m)
    throw Error(fmt::format("robot '{}': key 'device.limits.workspace.min': needs {} coordinates",
                            robot, m));
  if (L.workspace_max.size() != m)
    throw Error(fmt::format("robot '{}': key 'device.limits.workspace.max': needs {} coordinates",
                            robot, m));
  for (int k = 0; k < m; ++k)
    if (!(L.workspace_min[k] < L.workspace_max[k]))
      throw Error(fmt::format(
          "robot '{}': key 'device.limits.workspace.min': coordinate {} must be below max", robot,
          k + 1));
  positive(L.max_speed, "limits.max_speed", robot);
  positive(L.max_interaction_force, "limits.max_interaction_force", robot);
  positive(L.max_motor_speed, "limits.max_motor_speed", robot);
  // The over-speed threshold against the motors' physical limits (winch.max_speed): the default
  // comes down to the fastest motor's; one set above it could never fire.
  double fastest = 0.0;
  for (const Cable& c : spec.cables) fastest = std::max(fastest, c.winch.max_speed);
  if (n > 0 && L.max_motor_speed > fastest) {
    if (L.max_motor_speed != DeviceLimits{}.max_motor_speed)
      throw Error(fmt::format(
          "robot '{}': key 'device.limits.max_motor_speed': {} rad/s is above every motor's "
          "winch.max_speed (the fastest: {} rad/s), so the over-speed rule could never fire",
          robot, L.max_motor_speed, fastest));
    L.max_motor_speed = fastest;
  }
  if (d.brakes.empty()) d.brakes.assign(static_cast<size_t>(n), true);
  if (static_cast<int>(d.brakes.size()) != n)
    throw Error(fmt::format("robot '{}': key 'device.brakes': needs {} values, got {}", robot, n,
                            d.brakes.size()));
  positive(d.control_rate, "control_rate", robot);
  const FaultThresholds& f = d.faults;
  if (f.encoder_window < 0 || f.encoder_window == 1)
    throw Error(fmt::format(
        "robot '{}': key 'device.faults.encoder_window': must be 0 (off) or >= 2", robot));
  if (f.drive_lost_cycles < 1)
    throw Error(
        fmt::format("robot '{}': key 'device.faults.drive_lost_cycles': must be >= 1", robot));
  positive(f.following_error, "faults.following_error", robot);
  positive(f.following_error_time, "faults.following_error_time", robot);
  positive(f.slack_time, "faults.slack_time", robot);
  if (!(f.tension_filter >= 0 && f.tension_filter <= 1))
    throw Error(
        fmt::format("robot '{}': key 'device.faults.tension_filter': must be in [0, 1] s, got {}",
                    robot, f.tension_filter));
  positive(f.fk_residual, "faults.fk_residual", robot);
  positive(f.free_run_speed, "faults.free_run_speed", robot);
  positive(f.proximity_margin, "faults.proximity_margin", robot);
  positive(f.watchdog_overrun, "faults.watchdog_overrun", robot);
  const int nb = static_cast<int>(spec.blocks.size());
  for (const auto& p : d.sensors.proximity)
    if (p.block < 0 || p.block >= nb)
      throw Error(
          fmt::format("robot '{}': key 'device.sensors.proximity': switch '{}' names no "
                      "block of the robot",
                      robot, p.name));
  for (const auto& p : d.sensors.limits)
    if (p.block < 0 || p.block >= nb)
      throw Error(fmt::format(
          "robot '{}': key 'device.sensors.limits': switch '{}' names no block of the robot", robot,
          p.name));
  if (d.sensors.emergency_buttons < 1)
    throw Error(
        fmt::format("robot '{}': key 'device.sensors.emergency_buttons': must be >= 1", robot));
  const CalibrationSpec& c = d.calibration;
  if (c.kind == CalibrationKind::TablePoint) {
    if (nb == 0)
      throw Error(fmt::format(
          "robot '{}': key 'device.calibration.kind': table_point homes a block; the robot has "
          "none",
          robot));
    if (c.homing_block < 0 || c.homing_block >= nb)
      throw Error(
          fmt::format("robot '{}': key 'device.calibration.homing_block': block {} does not exist",
                      robot, c.homing_block));
    if (c.homing_switch < 0 || c.homing_switch >= static_cast<int>(d.sensors.proximity.size()))
      throw Error(fmt::format(
          "robot '{}': key 'device.calibration.homing_switch': proximity switch {} does not exist",
          robot, c.homing_switch));
    if (c.reference_point.size() != m)
      throw Error(fmt::format(
          "robot '{}': key 'device.calibration.reference_point': needs {} coordinates", robot, m));
    positive(c.homing_coarse_speed, "calibration.homing_coarse_speed", robot);
    positive(c.homing_fine_speed, "calibration.homing_fine_speed", robot);
    positive(c.hold_tension, "calibration.hold_tension", robot);
    positive(c.second_step_tension, "calibration.second_step_tension", robot);
    positive(c.tension_ramp_time, "calibration.tension_ramp_time", robot);
  }
  if (c.kind == CalibrationKind::Autotune) {
    positive(c.home_tolerance, "calibration.home_tolerance", robot);
    positive(c.autotune_timeout, "calibration.autotune_timeout", robot);
    if (!(std::isfinite(c.pose_noise) && c.pose_noise >= 0))
      throw Error(
          fmt::format("robot '{}': key 'device.calibration.pose_noise': must be >= 0", robot));
  }
  return d;
}

}  // namespace cablekit
