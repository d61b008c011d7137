// Internal: reads the `device:` section of a robot file (docs/robot-format.md "device") with the
// robot loader's map reader, so that its errors have the same form as the rest of the file's:
// file:line:col, key path, closest valid key for typos. Included by load.cpp only; a template on
// the reader type so that load.cpp keeps its reader to itself.
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cablekit/model/device.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/model/robot_model.hpp"
#include "yaml_context.hpp"

namespace cablekit::detail {

/// A whole number >= lo under key k (def when absent).
template <class Reader>
int deviceWholeNumber(const Reader& r, const std::string& k, int def, int lo) {
  const YAML::Node n = r.get(k);
  if (!n) return def;
  const double v = r.number(n, r.sub(k));
  if (v != std::floor(v) || v < lo || v > 1e9)
    r.ctx().fail(n, r.sub(k), fmt::format("must be a whole number >= {}, got {}", lo, n.Scalar()));
  return static_cast<int>(v);
}

/// true or false under key k (def when absent).
template <class Reader>
bool deviceFlag(const Reader& r, const std::string& k, bool def) {
  const YAML::Node n = r.get(k);
  if (!n) return def;
  if (n.IsScalar() && (n.Scalar() == "true" || n.Scalar() == "false")) return n.Scalar() == "true";
  r.ctx().fail(n, r.sub(k), "expected true or false, got " + describeNode(n));
}

/// A number > 0 under key k, given as k or k<suffix> (suffix empty: SI only).
template <class Reader>
double devicePositive(const Reader& r, const std::string& k, double def,
                      const std::string& suffix = {}, double factor = 1.0) {
  const double v = suffix.empty() ? r.num(k, def) : r.scaled(k, suffix, factor, def, false);
  if (!(v > 0)) r.failAt(k, fmt::format("must be > 0, got {}", v));
  return v;
}

/// The index of the name written under key k among names (what: "block", "switch", ...).
template <class Reader>
int deviceNameIndex(const Reader& r, const std::string& k, const std::vector<std::string>& names,
                    const std::string& what, const std::string& none) {
  const std::string v = r.str(k, "", true);
  const auto it = std::find(names.begin(), names.end(), v);
  if (it == names.end()) {
    r.ctx().fail(r.get(k), r.sub(k),
                 names.empty()
                     ? fmt::format("no {} '{}': {}", what, v, none)
                     : fmt::format("no {} '{}' (did you mean '{}'?); valid names: {}", what, v,
                                   closestName(v, names), fmt::join(names, ", ")));
  }
  return static_cast<int>(it - names.begin());
}

/// A coordinate of block b under key k: k (SI), k_mm on a line guide, k_deg on an arc guide.
template <class Reader>
double deviceBlockCoordinate(const Reader& r, const std::string& k, const Block& b, double def,
                             bool required) {
  const bool line = b.guide.type == Guide::Type::Line;
  const std::string wrong = k + (line ? "_deg" : "_mm");
  if (r.has(wrong))
    r.ctx().fail(r.get(wrong), r.sub(wrong),
                 fmt::format("block '{}' runs on {} guide, whose coordinate is {}: use {} or {}",
                             b.name, line ? "a line" : "an arc", line ? "a length" : "an angle", k,
                             k + (line ? "_mm" : "_deg")));
  return line ? r.length(k, def, required) : r.angle(k, def, required);
}

/// Fails unless the block coordinate v (under key k) lies in block b's guide travel.
template <class Reader>
void deviceInTravel(const Reader& r, const std::string& k, const Block& b, double v) {
  if (v < b.guide.min || v > b.guide.max)
    r.failAt(k, fmt::format("{} is outside the travel [{}, {}] of block '{}'", v, b.guide.min,
                            b.guide.max, b.name));
}

/// A tension limit list: a scalar for every cable or one value per cable.
template <class Reader>
CableVector deviceTensions(const Reader& r, const std::string& k, int n) {
  const YAML::Node node = r.get(k);
  CableVector out;
  if (!node) return out;
  out.resize(n);
  if (node.IsSequence()) {
    const auto v = r.list(node, r.sub(k), static_cast<size_t>(n), static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) out[i] = v[static_cast<size_t>(i)];
  } else {
    out.setConstant(r.number(node, r.sub(k)));
  }
  return out;
}

/// The device section under top's key "device"; s is the rest of the robot, already read.
template <class Reader>
DeviceSpec readDevice(const Reader& top, const RobotSpec& s) {
  const auto& ctx = top.ctx();
  const YAML::Node dn = top.get("device");
  Reader r(ctx, dn, "device",
           {"control_rate", "brakes", "sensors", "limits", "faults", "calibration"});
  DeviceSpec d;
  const int n = static_cast<int>(s.cables.size());
  std::vector<std::string> cableNames, blockNames;
  for (const auto& c : s.cables) cableNames.push_back(c.name);
  for (const auto& b : s.blocks) blockNames.push_back(b.name);
  const std::string noBlocks = "the robot has no blocks";

  d.control_rate = devicePositive(r, "control_rate", d.control_rate);

  // brakes: all, none, or the names of the cables whose motor has one.
  if (const YAML::Node b = r.get("brakes")) {
    const std::string p = r.sub("brakes");
    if (b.IsScalar() && (b.Scalar() == "all" || b.Scalar() == "none")) {
      d.brakes.assign(static_cast<size_t>(n), b.Scalar() == "all");
    } else if (b.IsSequence()) {
      d.brakes.assign(static_cast<size_t>(n), false);
      for (size_t i = 0; i < b.size(); ++i) {
        const std::string pi = fmt::format("{}[{}]", p, i);
        if (!b[i].IsScalar())
          ctx.fail(b[i], pi, "expected a cable name, got " + describeNode(b[i]));
        const std::string name = b[i].Scalar();
        const auto it = std::find(cableNames.begin(), cableNames.end(), name);
        if (it == cableNames.end())
          ctx.fail(b[i], pi,
                   fmt::format("no cable '{}' (did you mean '{}'?); cables: {}", name,
                               closestName(name, cableNames), fmt::join(cableNames, ", ")));
        const auto k = static_cast<size_t>(it - cableNames.begin());
        if (d.brakes[k]) ctx.fail(b[i], pi, fmt::format("cable '{}' is listed twice", name));
        d.brakes[k] = true;
      }
    } else {
      ctx.fail(b, p, "expected all, none or a list of cable names, got " + describeNode(b));
    }
  }

  // sensors
  std::vector<std::string> switchNames, proximityNames;
  if (const YAML::Node sn = r.get("sensors")) {
    Reader sr(ctx, sn, "device.sensors",
              {"proximity", "limits", "potentiometer", "emergency_buttons", "pose_source"});
    auto readList = [&](const std::string& key, auto&& readOne) {
      const YAML::Node l = sr.get(key);
      if (!l) return;
      if (!l.IsSequence()) ctx.fail(l, sr.sub(key), "expected a list, got " + describeNode(l));
      for (size_t i = 0; i < l.size(); ++i) {
        const std::string p = fmt::format("{}[{}]", sr.sub(key), i);
        readOne(l[i], p);
      }
    };
    auto switchName = [&](const Reader& w) {
      const std::string name = w.str("name", "", true);
      if (name.empty()) ctx.fail(w.get("name"), w.sub("name"), "must not be empty");
      if (std::find(switchNames.begin(), switchNames.end(), name) != switchNames.end())
        ctx.fail(w.get("name"), w.sub("name"), fmt::format("duplicate switch name '{}'", name));
      switchNames.push_back(name);
      return name;
    };
    readList("proximity", [&](const YAML::Node& node, const std::string& p) {
      Reader w(ctx, node, p,
               {"name", "block", "position", "position_mm", "position_deg", "width", "width_mm",
                "width_deg"});
      ProximitySwitch x;
      x.name = switchName(w);
      x.block = deviceNameIndex(w, "block", blockNames, "block", noBlocks);
      const Block& b = s.blocks[static_cast<size_t>(x.block)];
      x.position = deviceBlockCoordinate(w, "position", b, 0.0, true);
      deviceInTravel(w, "position", b, x.position);
      x.width = deviceBlockCoordinate(w, "width", b, x.width, false);
      if (!(x.width > 0)) w.failAt("width", fmt::format("must be > 0, got {}", x.width));
      if (x.position - x.width / 2 < b.guide.min || x.position + x.width / 2 > b.guide.max)
        w.failAt("width",
                 fmt::format("the sensed zone [{}, {}] reaches outside the travel [{}, {}] of "
                             "block '{}'",
                             x.position - x.width / 2, x.position + x.width / 2, b.guide.min,
                             b.guide.max, b.name));
      proximityNames.push_back(x.name);
      d.sensors.proximity.push_back(x);
    });
    readList("limits", [&](const YAML::Node& node, const std::string& p) {
      Reader w(ctx, node, p, {"name", "block", "position", "position_mm", "position_deg", "side"});
      LimitSwitch x;
      x.name = switchName(w);
      x.block = deviceNameIndex(w, "block", blockNames, "block", noBlocks);
      const Block& b = s.blocks[static_cast<size_t>(x.block)];
      x.position = deviceBlockCoordinate(w, "position", b, 0.0, true);
      deviceInTravel(w, "position", b, x.position);
      const std::string side = w.str("side", "", true);
      if (side != "upper" && side != "lower")
        ctx.fail(w.get("side"), w.sub("side"), "expected upper or lower, got '" + side + "'");
      x.upper = side == "upper";
      if (x.upper ? b.home >= x.position : b.home <= x.position)
        w.failAt("position",
                 fmt::format("the {} limit switch at {} would be on at block '{}''s home {}", side,
                             x.position, b.name, b.home));
      d.sensors.limits.push_back(x);
    });
    d.sensors.potentiometer = deviceFlag(sr, "potentiometer", d.sensors.potentiometer);
    d.sensors.emergency_buttons =
        deviceWholeNumber(sr, "emergency_buttons", d.sensors.emergency_buttons, 1);
    d.sensors.pose_source = deviceFlag(sr, "pose_source", d.sensors.pose_source);
  }

  // limits
  const auto names = poseCoordinateNames(s.motion);
  if (const YAML::Node ln = r.get("limits")) {
    Reader lr(
        ctx, ln, "device.limits",
        {"f_min", "f_max", "max_speed", "workspace", "max_interaction_force", "max_motor_speed"});
    DeviceLimits& L = d.limits;
    L.f_min = deviceTensions(lr, "f_min", n);
    L.f_max = deviceTensions(lr, "f_max", n);
    for (int i = 0; i < n; ++i) {
      const Cable& c = s.cables[static_cast<size_t>(i)];
      const double lo = L.f_min.size() ? L.f_min[i] : c.f_min;
      const double hi = L.f_max.size() ? L.f_max[i] : c.f_max;
      if (L.f_min.size() && lo < c.f_min)
        lr.failAt("f_min",
                  fmt::format("{} N is below cable '{}''s own f_min = {} N", lo, c.name, c.f_min));
      if (L.f_max.size() && hi > c.f_max)
        lr.failAt("f_max",
                  fmt::format("{} N is above cable '{}''s own f_max = {} N", hi, c.name, c.f_max));
      if (!(lo < hi))
        lr.failAt(L.f_max.size() ? "f_max" : "f_min",
                  fmt::format("cable '{}' needs f_min < f_max, got [{}, {}] N", c.name, lo, hi));
    }
    L.max_speed = devicePositive(lr, "max_speed", L.max_speed);
    L.max_interaction_force = devicePositive(lr, "max_interaction_force", L.max_interaction_force);
    L.max_motor_speed = devicePositive(lr, "max_motor_speed", L.max_motor_speed);
    // The fault threshold against the motors' physical limits (winch.max_speed).
    double fastest = 0.0;
    for (const Cable& c : s.cables) fastest = std::max(fastest, c.winch.max_speed);
    if (lr.has("max_motor_speed") && n > 0 && L.max_motor_speed > fastest)
      lr.failAt("max_motor_speed",
                fmt::format("{} rad/s is above every motor's winch.max_speed (the fastest: {} "
                            "rad/s), so the over-speed rule could never fire",
                            L.max_motor_speed, fastest));
    if (const YAML::Node wn = lr.get("workspace")) {
      Reader wr(ctx, wn, "device.limits.workspace", {"min", "min_mm_deg", "max", "max_mm_deg"});
      L.workspace_min = wr.pose("min", s.motion, true);
      L.workspace_max = wr.pose("max", s.motion, true);
      for (Eigen::Index k = 0; k < L.workspace_min.size(); ++k) {
        const std::string& cn = names[static_cast<size_t>(k)];
        if (!(L.workspace_min[k] < L.workspace_max[k]))
          ctx.fail(wn, wr.sub("min"), fmt::format("min {} must be below max", cn));
        if (L.workspace_min[k] < s.workspace_min[k])
          wr.failAt("min",
                    fmt::format("{} = {} lies outside the robot's workspace box [{}, {}]", cn,
                                L.workspace_min[k], s.workspace_min[k], s.workspace_max[k]));
        if (L.workspace_max[k] > s.workspace_max[k])
          wr.failAt("max",
                    fmt::format("{} = {} lies outside the robot's workspace box [{}, {}]", cn,
                                L.workspace_max[k], s.workspace_min[k], s.workspace_max[k]));
        if (s.home[k] < L.workspace_min[k] || s.home[k] > L.workspace_max[k])
          ctx.fail(wn, wr.sub("min"),
                   fmt::format("the robot's home ({} = {}) lies outside this box", cn, s.home[k]));
      }
    }
  }

  // faults
  if (const YAML::Node fn = r.get("faults")) {
    Reader fr(ctx, fn, "device.faults",
              {"encoder_window", "following_error", "following_error_mm", "following_error_time",
               "drive_lost_cycles", "slack_time", "tension_filter", "fk_residual", "fk_residual_mm",
               "free_run_speed", "proximity_margin", "proximity_margin_mm", "watchdog_overrun",
               "workspace_margin", "workspace_margin_mm", "workspace_margin_angle",
               "workspace_margin_angle_deg"});
    FaultThresholds& f = d.faults;
    f.encoder_window = deviceWholeNumber(fr, "encoder_window", f.encoder_window, 0);
    if (f.encoder_window == 1)
      fr.ctx().fail(fr.get("encoder_window"), fr.sub("encoder_window"),
                    "must be 0 (the rule off) or a window of at least 2 samples");
    f.following_error = devicePositive(fr, "following_error", f.following_error, "_mm", 1e-3);
    f.following_error_time = devicePositive(fr, "following_error_time", f.following_error_time);
    f.drive_lost_cycles = deviceWholeNumber(fr, "drive_lost_cycles", f.drive_lost_cycles, 1);
    f.slack_time = devicePositive(fr, "slack_time", f.slack_time);
    f.tension_filter = fr.num("tension_filter", f.tension_filter);
    if (!(f.tension_filter >= 0 && f.tension_filter <= 1))
      fr.failAt("tension_filter", fmt::format("must be in [0, 1] s, got {}", f.tension_filter));
    f.fk_residual = devicePositive(fr, "fk_residual", f.fk_residual, "_mm", 1e-3);
    f.free_run_speed = devicePositive(fr, "free_run_speed", f.free_run_speed);
    f.proximity_margin = devicePositive(fr, "proximity_margin", f.proximity_margin, "_mm", 1e-3);
    f.watchdog_overrun = devicePositive(fr, "watchdog_overrun", f.watchdog_overrun);
    f.workspace_margin = devicePositive(fr, "workspace_margin", f.workspace_margin, "_mm", 1e-3);
    f.workspace_margin_angle = devicePositive(
        fr, "workspace_margin_angle", f.workspace_margin_angle, "_deg", std::numbers::pi / 180);
  }

  // calibration
  if (const YAML::Node cn = r.get("calibration")) {
    const std::string cp = "device.calibration";
    if (!cn.IsMap()) ctx.fail(cn, cp, "expected a mapping, got " + describeNode(cn));
    const YAML::Node kn = cn["kind"];
    const std::vector<std::string> kinds = {"known_home", "table_point", "autotune"};
    const std::vector<std::vector<std::string>> kindKeys = {
        {"kind"},
        {"kind", "homing_block", "homing_switch", "homing_coarse_speed", "homing_fine_speed",
         "home_offset", "home_offset_mm", "home_offset_deg", "hold_tension", "reference_point",
         "reference_point_mm_deg", "calibration_block", "calibration_block_mm",
         "calibration_block_deg", "second_step_tension", "tension_ramp_time"},
        {"kind", "home_tolerance", "home_tolerance_mm", "autotune_timeout", "pose_noise",
         "pose_noise_mm"}};
    std::vector<std::string> allKeys = {"kind"};
    for (size_t k = 1; k < kindKeys.size(); ++k)
      allKeys.insert(allKeys.end(), kindKeys[k].begin() + 1, kindKeys[k].end());
    if (!kn) {
      Reader(ctx, cn, cp, allKeys);  // a typo of a key, or of 'kind' itself, is named first
      ctx.fail(cn, cp + ".kind",
               "missing (required); expected known_home, table_point or autotune");
    }
    const auto kindIt =
        kn.IsScalar() ? std::find(kinds.begin(), kinds.end(), kn.Scalar()) : kinds.end();
    if (kindIt == kinds.end())
      ctx.fail(kn, cp + ".kind",
               fmt::format("unknown calibration kind {} (did you mean '{}'?); expected known_home, "
                           "table_point or autotune",
                           describeNode(kn), closestName(kn.IsScalar() ? kn.Scalar() : "", kinds)));
    const auto kindIndex = static_cast<size_t>(kindIt - kinds.begin());
    const std::string kind = kn.Scalar();
    for (auto it = cn.begin(); it != cn.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "";
      const auto& mine = kindKeys[kindIndex];
      if (std::find(mine.begin(), mine.end(), key) != mine.end()) continue;
      for (size_t k = 1; k < kindKeys.size(); ++k)
        if (std::find(kindKeys[k].begin(), kindKeys[k].end(), key) != kindKeys[k].end())
          ctx.fail(it->first, cp + "." + key,
                   fmt::format("belongs to calibration kind {}, not {}", kinds[k], kind));
    }
    CalibrationSpec& c = d.calibration;
    if (kind == "known_home") {
      c.kind = CalibrationKind::KnownHome;
      Reader(ctx, cn, cp, kindKeys[0]);
    } else if (kind == "table_point") {
      c.kind = CalibrationKind::TablePoint;
      Reader cr(ctx, cn, cp, kindKeys[1]);
      c.homing_block = deviceNameIndex(cr, "homing_block", blockNames, "block",
                                       "table_point homes a block; " + noBlocks);
      const Block& b = s.blocks[static_cast<size_t>(c.homing_block)];
      c.homing_switch = deviceNameIndex(cr, "homing_switch", proximityNames, "proximity switch",
                                        "device.sensors.proximity lists none");
      const ProximitySwitch& sw = d.sensors.proximity[static_cast<size_t>(c.homing_switch)];
      if (sw.block != c.homing_block)
        ctx.fail(cr.get("homing_switch"), cr.sub("homing_switch"),
                 fmt::format("switch '{}' senses block '{}', not the homing block '{}'", sw.name,
                             s.blocks[static_cast<size_t>(sw.block)].name, b.name));
      c.homing_coarse_speed = devicePositive(cr, "homing_coarse_speed", c.homing_coarse_speed);
      c.homing_fine_speed = devicePositive(cr, "homing_fine_speed", c.homing_fine_speed);
      if (!(c.homing_fine_speed < c.homing_coarse_speed))
        cr.failAt("homing_fine_speed",
                  fmt::format("the fine search ({}) must be slower than the coarse one ({})",
                              c.homing_fine_speed, c.homing_coarse_speed));
      c.home_offset = deviceBlockCoordinate(cr, "home_offset", b, c.home_offset, false);
      deviceInTravel(cr, "home_offset", b, c.home_offset);
      c.hold_tension = devicePositive(cr, "hold_tension", c.hold_tension);
      for (int i = 0; i < n; ++i) {
        const Cable& cab = s.cables[static_cast<size_t>(i)];
        const double lo = d.limits.f_min.size() ? d.limits.f_min[i] : cab.f_min;
        const double hi = d.limits.f_max.size() ? d.limits.f_max[i] : cab.f_max;
        if (c.hold_tension < lo || c.hold_tension > hi)
          cr.failAt("hold_tension", fmt::format("{} N is outside cable '{}''s limits [{}, {}] N",
                                                c.hold_tension, cab.name, lo, hi));
      }
      c.reference_point = cr.pose("reference_point", s.motion, true);
      const Pose& wmin = d.limits.workspace_min.size() ? d.limits.workspace_min : s.workspace_min;
      const Pose& wmax = d.limits.workspace_max.size() ? d.limits.workspace_max : s.workspace_max;
      for (Eigen::Index k = 0; k < c.reference_point.size(); ++k)
        if (c.reference_point[k] < wmin[k] || c.reference_point[k] > wmax[k])
          cr.failAt(
              "reference_point",
              fmt::format("coordinate {} = {} lies outside the device's workspace box [{}, "
                          "{}]",
                          names[static_cast<size_t>(k)], c.reference_point[k], wmin[k], wmax[k]));
      c.calibration_block = deviceBlockCoordinate(cr, "calibration_block", b, 0.0, true);
      deviceInTravel(cr, "calibration_block", b, c.calibration_block);
      c.second_step_tension = devicePositive(cr, "second_step_tension", c.second_step_tension);
      for (int i = 0; i < n; ++i) {
        const Cable& cab = s.cables[static_cast<size_t>(i)];
        const double lo = d.limits.f_min.size() ? d.limits.f_min[i] : cab.f_min;
        const double hi = d.limits.f_max.size() ? d.limits.f_max[i] : cab.f_max;
        if (c.second_step_tension < lo || c.second_step_tension > hi)
          cr.failAt("second_step_tension",
                    fmt::format("{} N is outside cable '{}''s limits [{}, {}] N",
                                c.second_step_tension, cab.name, lo, hi));
      }
      c.tension_ramp_time = devicePositive(cr, "tension_ramp_time", c.tension_ramp_time);
    } else {
      c.kind = CalibrationKind::Autotune;
      Reader cr(ctx, cn, cp, kindKeys[2]);
      if (!d.sensors.pose_source)
        ctx.fail(kn, cp + ".kind",
                 "autotune needs a pose source: set device.sensors.pose_source: true");
      c.home_tolerance = devicePositive(cr, "home_tolerance", c.home_tolerance, "_mm", 1e-3);
      c.autotune_timeout = devicePositive(cr, "autotune_timeout", c.autotune_timeout);
      c.pose_noise = cr.scaled("pose_noise", "_mm", 1e-3, c.pose_noise, false);
      if (!(c.pose_noise >= 0))
        cr.failAt("pose_noise", fmt::format("must be >= 0, got {}", c.pose_noise));
    }
  }
  return d;
}

}  // namespace cablekit::detail
