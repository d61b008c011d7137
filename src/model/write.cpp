// Writing robots as YAML (include/cablekit/model/write.hpp; docs/robot-format.md).
#include "cablekit/model/write.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

namespace cablekit {

namespace {

/// The `device:` section (docs/robot-format.md "device"), SI, only what the spec sets; the
/// over-speed threshold as completed (a default lowered to the motors' max_speed).
void writeDevice(YAML::Emitter& e, const RobotSpec& s, const DeviceSpec& d,
                 double max_motor_speed) {
  auto list = [&](const auto& v) {
    e << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index k = 0; k < v.size(); ++k) e << v[k];
    e << YAML::EndSeq;
  };
  auto blockName = [&](int b) { return s.blocks[static_cast<size_t>(b)].name; };
  e << YAML::Key << "device" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "control_rate" << YAML::Value << d.control_rate;
  if (!d.brakes.empty()) {
    e << YAML::Key << "brakes" << YAML::Value;
    const auto on = std::count(d.brakes.begin(), d.brakes.end(), true);
    if (on == static_cast<long>(d.brakes.size())) {
      e << "all";
    } else if (on == 0) {
      e << "none";
    } else {
      e << YAML::Flow << YAML::BeginSeq;
      for (size_t i = 0; i < d.brakes.size() && i < s.cables.size(); ++i)
        if (d.brakes[i]) e << s.cables[i].name;
      e << YAML::EndSeq;
    }
  }
  const DeviceSensors& sn = d.sensors;
  e << YAML::Key << "sensors" << YAML::Value << YAML::BeginMap;
  if (!sn.proximity.empty()) {
    e << YAML::Key << "proximity" << YAML::Value << YAML::BeginSeq;
    for (const ProximitySwitch& p : sn.proximity)
      e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p.name << YAML::Key
        << "block" << YAML::Value << blockName(p.block) << YAML::Key << "position" << YAML::Value
        << p.position << YAML::Key << "width" << YAML::Value << p.width << YAML::EndMap;
    e << YAML::EndSeq;
  }
  if (!sn.limits.empty()) {
    e << YAML::Key << "limits" << YAML::Value << YAML::BeginSeq;
    for (const LimitSwitch& p : sn.limits)
      e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p.name << YAML::Key
        << "block" << YAML::Value << blockName(p.block) << YAML::Key << "position" << YAML::Value
        << p.position << YAML::Key << "side" << YAML::Value << (p.upper ? "upper" : "lower")
        << YAML::EndMap;
    e << YAML::EndSeq;
  }
  e << YAML::Key << "potentiometer" << YAML::Value << sn.potentiometer;
  e << YAML::Key << "emergency_buttons" << YAML::Value << sn.emergency_buttons;
  e << YAML::Key << "pose_source" << YAML::Value << sn.pose_source << YAML::EndMap;
  const DeviceLimits& L = d.limits;
  e << YAML::Key << "limits" << YAML::Value << YAML::BeginMap;
  if (L.f_min.size() > 0) {
    e << YAML::Key << "f_min" << YAML::Value;
    list(L.f_min);
  }
  if (L.f_max.size() > 0) {
    e << YAML::Key << "f_max" << YAML::Value;
    list(L.f_max);
  }
  e << YAML::Key << "max_speed" << YAML::Value << L.max_speed;
  if (L.workspace_min.size() > 0 || L.workspace_max.size() > 0) {
    e << YAML::Key << "workspace" << YAML::Value << YAML::BeginMap << YAML::Key << "min"
      << YAML::Value;
    list(L.workspace_min.size() > 0 ? L.workspace_min : s.workspace_min);
    e << YAML::Key << "max" << YAML::Value;
    list(L.workspace_max.size() > 0 ? L.workspace_max : s.workspace_max);
    e << YAML::EndMap;
  }
  e << YAML::Key << "max_interaction_force" << YAML::Value << L.max_interaction_force;
  e << YAML::Key << "max_motor_speed" << YAML::Value << max_motor_speed << YAML::EndMap;
  const FaultThresholds& f = d.faults;
  e << YAML::Key << "faults" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "encoder_window" << YAML::Value << f.encoder_window;
  e << YAML::Key << "following_error" << YAML::Value << f.following_error;
  e << YAML::Key << "following_error_time" << YAML::Value << f.following_error_time;
  e << YAML::Key << "drive_lost_cycles" << YAML::Value << f.drive_lost_cycles;
  e << YAML::Key << "slack_time" << YAML::Value << f.slack_time;
  e << YAML::Key << "tension_filter" << YAML::Value << f.tension_filter;
  e << YAML::Key << "fk_residual" << YAML::Value << f.fk_residual;
  e << YAML::Key << "free_run_speed" << YAML::Value << f.free_run_speed;
  e << YAML::Key << "proximity_margin" << YAML::Value << f.proximity_margin;
  e << YAML::Key << "workspace_margin" << YAML::Value << f.workspace_margin;
  e << YAML::Key << "workspace_margin_angle" << YAML::Value << f.workspace_margin_angle;
  e << YAML::Key << "watchdog_overrun" << YAML::Value << f.watchdog_overrun << YAML::EndMap;
  const CalibrationSpec& c = d.calibration;
  e << YAML::Key << "calibration" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "kind" << YAML::Value << fileName(c.kind);
  if (c.kind == CalibrationKind::TablePoint) {
    e << YAML::Key << "homing_block" << YAML::Value << blockName(c.homing_block);
    e << YAML::Key << "homing_switch" << YAML::Value
      << sn.proximity[static_cast<size_t>(c.homing_switch)].name;
    e << YAML::Key << "homing_coarse_speed" << YAML::Value << c.homing_coarse_speed;
    e << YAML::Key << "homing_fine_speed" << YAML::Value << c.homing_fine_speed;
    e << YAML::Key << "home_offset" << YAML::Value << c.home_offset;
    e << YAML::Key << "hold_tension" << YAML::Value << c.hold_tension;
    e << YAML::Key << "reference_point" << YAML::Value;
    list(c.reference_point);
    e << YAML::Key << "calibration_block" << YAML::Value << c.calibration_block;
    e << YAML::Key << "second_step_tension" << YAML::Value << c.second_step_tension;
    e << YAML::Key << "tension_ramp_time" << YAML::Value << c.tension_ramp_time;
  } else if (c.kind == CalibrationKind::Autotune) {
    e << YAML::Key << "home_tolerance" << YAML::Value << c.home_tolerance;
    e << YAML::Key << "autotune_timeout" << YAML::Value << c.autotune_timeout;
    e << YAML::Key << "pose_noise" << YAML::Value << c.pose_noise;
  }
  e << YAML::EndMap << YAML::EndMap;
}

}  // namespace

std::string robotYaml(const RobotModel& model) {
  const RobotSpec& s = model.spec();
  const bool planar = isPlanar(s.motion);
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  auto vec = [&](const Vec3& v) {
    e << YAML::Flow << YAML::BeginSeq << v.x() << v.y();
    if (!planar) e << v.z();
    e << YAML::EndSeq;
  };
  auto pose = [&](const Pose& p) {
    e << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index k = 0; k < p.size(); ++k) e << p[k];
    e << YAML::EndSeq;
  };
  // A limit only when there is one (absent: unlimited).
  auto finiteKey = [&](const char* key, double v) {
    if (std::isfinite(v)) e << YAML::Key << key << YAML::Value << v;
  };
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << s.name;
  if (!s.description.empty()) e << YAML::Key << "description" << YAML::Value << s.description;
  if (!s.source.empty()) e << YAML::Key << "source" << YAML::Value << s.source;
  e << YAML::Key << "motion" << YAML::Value << fileName(s.motion);
  e << YAML::Key << "gravity" << YAML::Value << YAML::Flow << YAML::BeginSeq << s.gravity.x()
    << s.gravity.y() << s.gravity.z() << YAML::EndSeq;
  if (s.plane_tilt != 0) e << YAML::Key << "plane_tilt" << YAML::Value << s.plane_tilt;
  e << YAML::Key << "platform" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "mass" << YAML::Value << s.platform.mass;
  e << YAML::Key << "com" << YAML::Value;
  vec(s.platform.com);
  const Mat3& I = s.platform.inertia;
  e << YAML::Key << "inertia" << YAML::Value << YAML::Flow << YAML::BeginSeq << I(0, 0) << I(1, 1)
    << I(2, 2) << I(0, 1) << I(0, 2) << I(1, 2) << YAML::EndSeq;
  e << YAML::EndMap;
  e << YAML::Key << "home" << YAML::Value;
  pose(s.home);
  e << YAML::Key << "workspace" << YAML::Value << YAML::BeginMap << YAML::Key << "min"
    << YAML::Value;
  pose(s.workspace_min);
  e << YAML::Key << "max" << YAML::Value;
  pose(s.workspace_max);
  e << YAML::EndMap;
  if (!s.blocks.empty()) {
    e << YAML::Key << "blocks" << YAML::Value << YAML::BeginSeq;
    for (const Block& b : s.blocks) {
      e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << b.name;
      e << YAML::Key << "guide" << YAML::Value << YAML::BeginMap;
      if (b.guide.type == Guide::Type::Line) {
        e << YAML::Key << "type" << YAML::Value << "line" << YAML::Key << "origin" << YAML::Value;
        vec(b.guide.origin);
        e << YAML::Key << "direction" << YAML::Value;
        vec(b.guide.direction);
      } else {
        e << YAML::Key << "type" << YAML::Value << "arc" << YAML::Key << "centre" << YAML::Value;
        vec(b.guide.origin);
        e << YAML::Key << "radius" << YAML::Value << b.guide.radius << YAML::Key << "start"
          << YAML::Value;
        vec(b.guide.direction);
        // The loader reads an arc's axis as three numbers, planar robots included.
        e << YAML::Key << "axis" << YAML::Value << YAML::Flow << YAML::BeginSeq << b.guide.axis.x()
          << b.guide.axis.y() << b.guide.axis.z() << YAML::EndSeq;
      }
      e << YAML::Key << "min" << YAML::Value << b.guide.min << YAML::Key << "max" << YAML::Value
        << b.guide.max << YAML::EndMap;
      e << YAML::Key << "home" << YAML::Value << b.home;
      finiteKey("max_speed", b.max_speed);
      finiteKey("max_acceleration", b.max_acceleration);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  e << YAML::Key << "cables" << YAML::Value << YAML::BeginSeq;
  for (const Cable& c : s.cables) {
    e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << c.name;
    e << YAML::Key << "exit" << YAML::Value << YAML::Flow << YAML::BeginMap;
    switch (c.exit.type) {
      case FrameExit::Type::Eyelet:
        e << YAML::Key << "type" << YAML::Value << "eyelet" << YAML::Key << "point" << YAML::Value;
        vec(c.exit.point);
        break;
      case FrameExit::Type::Pulley:
        e << YAML::Key << "type" << YAML::Value << "pulley" << YAML::Key << "centre" << YAML::Value;
        vec(c.exit.point);
        e << YAML::Key << "radius" << YAML::Value << c.exit.radius << YAML::Key << "axis"
          << YAML::Value << YAML::Flow << YAML::BeginSeq << c.exit.axis.x() << c.exit.axis.y()
          << c.exit.axis.z() << YAML::EndSeq << YAML::Key << "reference" << YAML::Value;
        vec(c.exit.reference);
        break;
      case FrameExit::Type::SwivelPulley:
        e << YAML::Key << "type" << YAML::Value << "swivel_pulley" << YAML::Key << "point"
          << YAML::Value;
        vec(c.exit.point);
        e << YAML::Key << "radius" << YAML::Value << c.exit.radius << YAML::Key << "axis"
          << YAML::Value;
        vec(c.exit.axis);
        break;
    }
    if (c.exit.block >= 0)
      e << YAML::Key << "block" << YAML::Value << s.blocks[static_cast<size_t>(c.exit.block)].name;
    e << YAML::EndMap;
    e << YAML::Key << "attachment" << YAML::Value << YAML::Flow << YAML::BeginMap;
    if (c.attachment.type == Attachment::Type::Point) {
      e << YAML::Key << "type" << YAML::Value << "point" << YAML::Key << "point" << YAML::Value;
      vec(c.attachment.point);
    } else {
      e << YAML::Key << "type" << YAML::Value << "circle" << YAML::Key << "centre" << YAML::Value;
      vec(c.attachment.point);
      e << YAML::Key << "radius" << YAML::Value << c.attachment.radius << YAML::Key << "sense"
        << YAML::Value << (c.attachment.ccw ? "ccw" : "cw") << YAML::Key << "reference"
        << YAML::Value << c.attachment.reference;
    }
    e << YAML::EndMap;
    e << YAML::Key << "f_min" << YAML::Value << c.f_min << YAML::Key << "f_max" << YAML::Value
      << c.f_max;
    if (c.ea > 0) e << YAML::Key << "ea" << YAML::Value << c.ea;
    if (c.spring)
      e << YAML::Key << "spring" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "stiffness" << YAML::Value << c.spring->stiffness << YAML::Key << "free_length"
        << YAML::Value << c.spring->free_length << YAML::EndMap;
    e << YAML::Key << "winch" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "drum_radius" << YAML::Value << c.winch.drum_radius << YAML::Key << "gear_ratio"
      << YAML::Value << c.winch.gear_ratio << YAML::Key << "counts_per_turn" << YAML::Value
      << c.winch.counts_per_turn << YAML::Key << "inertia" << YAML::Value << c.winch.inertia;
    finiteKey("max_torque", c.winch.max_torque);
    finiteKey("max_speed", c.winch.max_speed);
    finiteKey("brake_torque", c.winch.brake_torque);
    e << YAML::EndMap;
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  if (s.device) writeDevice(e, s, *s.device, model.device().limits.max_motor_speed);
  e << YAML::EndMap;
  std::string out = e.c_str();
  out += "\n";
  return out;
}

}  // namespace cablekit
