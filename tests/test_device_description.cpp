// Tests of the device description (`device:` in a robot file; include/cablekit/model/device.hpp,
// docs/robot-format.md "device"): the built-in devices against the numbers of their sources, the
// defaults, the round trip through robotYaml, the consistency of each built-in device with its
// robot, and the loader's errors on the bad_device_*.yaml files of tests/corpus/.
//
// The expected values are the sources' numbers (thesis, CUBE^2 paper, Ennaiem et al.), converted
// here from the units the sources print; they are not copied from the program's output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/model/write.hpp"
#include "cablekit/statics/tension_distribution.hpp"

namespace cablekit {
namespace {

namespace fs = std::filesystem;

constexpr double kRpm = 2 * std::numbers::pi / 60;  // rad/s per rpm

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

// ---------------------------------------------------------------------------------------------
// The built-in devices against their sources.

TEST(DeviceBuiltin, Sophia3MatchesTheThesis) {
  const RobotModel r = loadRobot("sophia3");
  const DeviceSpec& d = r.device();
  ASSERT_TRUE(r.hasDevice());
  // Sec. 5.2: at most 600 Hz; the file takes 500 Hz (2 ms, a whole number of 0.1 ms steps).
  EXPECT_LE(d.control_rate, 600.0);
  EXPECT_DOUBLE_EQ(1.0 / d.control_rate, 2e-3);
  // Table 4.7: a brake on each of the three pulley-block drives.
  EXPECT_EQ(d.brakes, std::vector<bool>({true, true, true}));
  // Sec. 4.11.3: two proximity switches and two limit switches on the lower guide.
  ASSERT_EQ(d.sensors.proximity.size(), 2u);
  ASSERT_EQ(d.sensors.limits.size(), 2u);
  EXPECT_EQ(d.sensors.proximity[0].name, "prox_left");
  EXPECT_EQ(d.sensors.proximity[0].block, 0);
  EXPECT_NEAR(d.sensors.proximity[0].position, -0.160, 1e-15);
  EXPECT_NEAR(d.sensors.proximity[1].position, 0.160, 1e-15);
  EXPECT_NEAR(d.sensors.proximity[0].width, 0.005, 1e-15);
  EXPECT_NEAR(d.sensors.limits[0].position, -0.169, 1e-15);
  EXPECT_FALSE(d.sensors.limits[0].upper);
  EXPECT_NEAR(d.sensors.limits[1].position, 0.169, 1e-15);
  EXPECT_TRUE(d.sensors.limits[1].upper);
  EXPECT_TRUE(d.sensors.potentiometer);  // Sec. 4.11.4
  EXPECT_EQ(d.sensors.emergency_buttons, 2);
  EXPECT_FALSE(d.sensors.pose_source);
  // f_min = 5 N (CoppiaMin, 5.4.1.1); f_max: the SC05D's rated 2.15 N m on r_p = 23 mm (4.3.1).
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(d.limits.f_min[i], 5.0);
    EXPECT_NEAR(d.limits.f_max[i], 2.15 / 0.023, 1.0);
  }
  EXPECT_EQ(d.limits.max_speed, 1.0);                         // 4.3.1: v = 1 m/s
  EXPECT_NEAR(d.limits.max_motor_speed, 3000 * kRpm, 1e-2);   // Table 4.4, SC05D
  EXPECT_NEAR(d.faults.free_run_speed, 2 * 415 * kRpm, 0.5);  // twice 415 rpm (4.3.1)
  EXPECT_EQ(d.limits.max_interaction_force, 80.0);            // SAFETY.md
  // The workspace box is the robot's: x in [-100, 100] mm, y in [-120, 150] mm.
  EXPECT_NEAR(d.limits.workspace_min[0], -0.100, 1e-15);
  EXPECT_NEAR(d.limits.workspace_min[1], -0.120, 1e-15);
  EXPECT_NEAR(d.limits.workspace_max[1], 0.150, 1e-15);
  EXPECT_EQ(d.faults.slack_time, 0.005);  // issue 10: 5 ms
  EXPECT_NEAR(d.faults.following_error, 0.005, 1e-15);
  EXPECT_NEAR(d.faults.fk_residual, 0.003, 1e-15);
  // Sec. 5.3.2, 5.4.2, 5.6.3.
  const CalibrationSpec& c = d.calibration;
  EXPECT_EQ(c.kind, CalibrationKind::TablePoint);
  EXPECT_EQ(c.homing_block, 0);
  EXPECT_EQ(c.homing_switch, 0);  // the left switch
  EXPECT_EQ(c.homing_coarse_speed, 0.02);
  EXPECT_EQ(c.homing_fine_speed, 0.002);
  EXPECT_NEAR(c.home_offset, -0.160 + 0.005 / 2, 1e-15);
  EXPECT_EQ(c.hold_tension, 5.0);
  ASSERT_EQ(c.reference_point.size(), 2);
  EXPECT_EQ(c.reference_point[0], 0.0);
  EXPECT_EQ(c.reference_point[1], 0.0);
  EXPECT_NEAR(c.calibration_block, 0.0 + 0.023, 1e-15);  // x_cal + r_p
  // Second step: the upper tensions raised above the lower motor's hold, and the equilibrium
  // (5.26) they reach inside the box: on the symmetry axis 2 f sin(a) = f_3 with the upper cables'
  // angle a below the pulleys (centres at (+-450, 212.4) mm; the pulleys' radius neglected).
  EXPECT_GT(c.second_step_tension, c.hold_tension);
  const double sa = c.hold_tension / (2 * c.second_step_tension);
  const double y = 0.2123655914 - 0.45 * sa / std::sqrt(1 - sa * sa);
  EXPECT_GT(y, d.limits.workspace_min[1]);
  EXPECT_LT(y, d.limits.workspace_max[1]);
  EXPECT_EQ(c.tension_ramp_time, 1.0);
}

TEST(DeviceBuiltin, Cube2MatchesThePaper) {
  const RobotModel r = loadRobot("cube2");
  const DeviceSpec& d = r.device();
  ASSERT_TRUE(r.hasDevice());
  EXPECT_EQ(d.brakes, std::vector<bool>(6, false));  // Sec. 5 names no brakes
  EXPECT_TRUE(d.sensors.proximity.empty());
  EXPECT_TRUE(d.sensors.limits.empty());
  EXPECT_EQ(d.sensors.emergency_buttons, 1);  // Sec. 6
  EXPECT_TRUE(d.sensors.pose_source);         // Sec. 5-6: the webcam
  EXPECT_FALSE(d.sensors.potentiometer);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(d.limits.f_max[i], 10.42);  // Sec. 4
  // No-load speed of a 12 V motor with k_e = 0.0114 V s/rad, rounded to 1050 rad/s.
  EXPECT_NEAR(d.limits.max_motor_speed, 12.0 / 0.0114, 5.0);
  EXPECT_EQ(d.calibration.kind, CalibrationKind::Autotune);
  EXPECT_NEAR(d.calibration.home_tolerance, 0.5e-3, 1e-15);  // issue 10 Sec. 5
  // Sec. 6: the 70 mm marker spans 42.49 px; a tenth of a pixel, rounded up to 0.2 mm.
  EXPECT_GE(d.calibration.pose_noise, 0.1 * 70e-3 / 42.49);
  EXPECT_NEAR(d.calibration.pose_noise, 0.2e-3, 1e-15);
}

TEST(DeviceBuiltin, EnnaiemMatchesThePaper) {
  const RobotModel r = loadRobot("ennaiem");
  const DeviceSpec& d = r.device();
  ASSERT_TRUE(r.hasDevice());
  for (int i = 0; i < 4; ++i) {  // Table 1: T_min = 0.5 N, T_max = 15 N
    EXPECT_EQ(d.limits.f_min[i], 0.5);
    EXPECT_EQ(d.limits.f_max[i], 15.0);
  }
  EXPECT_EQ(d.brakes, std::vector<bool>(4, false));
  EXPECT_EQ(d.calibration.kind, CalibrationKind::KnownHome);
  EXPECT_NEAR(d.limits.max_motor_speed, 45 * kRpm, 0.02);  // MX-106T at 12 V
}

// ---------------------------------------------------------------------------------------------
// Defaults.

/// Three eyelets, distinct tension limits per cable, a line block.
const std::string kBase = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.05], max: [0.1, 0.2]}
blocks:
  - {name: lower, guide: {type: line, origin: [0, -0.3], direction: [1, 0], min: -0.2, max: 0.2}, home: 0}
cables:
  - {name: a, exit: {type: eyelet, point: [0.5, 0.3]}, f_min: 1, f_max: 100}
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.3]}, f_min: 2, f_max: 50}
  - {name: c, exit: {type: eyelet, point: [0, 0], block: lower}, f_min: 3, f_max: 70}
)";

TEST(DeviceDefaults, WithoutADeviceSection) {
  const RobotModel r = loadRobotFromString(kBase, "t.yaml");
  EXPECT_FALSE(r.hasDevice());
  const DeviceSpec& d = r.device();
  EXPECT_EQ(d.limits.f_min[0], 1.0);
  EXPECT_EQ(d.limits.f_min[1], 2.0);
  EXPECT_EQ(d.limits.f_min[2], 3.0);
  EXPECT_EQ(d.limits.f_max[0], 100.0);
  EXPECT_EQ(d.limits.f_max[1], 50.0);
  EXPECT_EQ(d.limits.f_max[2], 70.0);
  EXPECT_EQ(d.limits.workspace_min[0], -0.1);
  EXPECT_EQ(d.limits.workspace_min[1], -0.05);
  EXPECT_EQ(d.limits.workspace_max[0], 0.1);
  EXPECT_EQ(d.limits.workspace_max[1], 0.2);
  EXPECT_EQ(d.brakes, std::vector<bool>({true, true, true}));
  EXPECT_EQ(d.limits.max_interaction_force, 80.0);  // issue 10, SAFETY.md
  EXPECT_EQ(d.calibration.kind, CalibrationKind::KnownHome);
  EXPECT_EQ(d.sensors.emergency_buttons, 1);
  EXPECT_TRUE(d.sensors.proximity.empty());
  EXPECT_EQ(robotYaml(r).find("device"), std::string::npos);  // nothing written back
}

TEST(DeviceDefaults, APartialSectionKeepsTheOtherDefaults) {
  const RobotModel r = loadRobotFromString(kBase + "device:\n  control_rate: 250\n", "t.yaml");
  EXPECT_TRUE(r.hasDevice());
  EXPECT_EQ(r.device().control_rate, 250.0);
  EXPECT_EQ(r.device().limits.f_max[1], 50.0);
  EXPECT_EQ(r.device().brakes, std::vector<bool>({true, true, true}));
  EXPECT_EQ(r.device().limits.workspace_max[1], 0.2);
}

TEST(DeviceDefaults, ScalarAndListTensionsBrakeNamesAndUnits) {
  const RobotModel r = loadRobotFromString(kBase + R"(device:
  brakes: [c, a]
  limits: {f_min: [1.5, 2, 3], f_max: 45, workspace: {min_mm_deg: [-50, -20], max_mm_deg: [60, 80]}}
  faults: {following_error_mm: 7, fk_residual: 0.004, proximity_margin_mm: 1.5}
  sensors:
    proximity: [{name: p, block: lower, position_mm: -120, width_mm: 3}]
)",
                                           "t.yaml");
  const DeviceSpec& d = r.device();
  EXPECT_EQ(d.brakes, std::vector<bool>({true, false, true}));
  EXPECT_EQ(d.limits.f_min[0], 1.5);
  EXPECT_EQ(d.limits.f_max[0], 45.0);
  EXPECT_EQ(d.limits.f_max[2], 45.0);
  EXPECT_NEAR(d.limits.workspace_min[0], -0.050, 1e-15);
  EXPECT_NEAR(d.limits.workspace_max[1], 0.080, 1e-15);
  EXPECT_NEAR(d.faults.following_error, 0.007, 1e-15);
  EXPECT_EQ(d.faults.fk_residual, 0.004);
  EXPECT_NEAR(d.faults.proximity_margin, 0.0015, 1e-15);
  EXPECT_NEAR(d.sensors.proximity[0].position, -0.120, 1e-15);
  EXPECT_NEAR(d.sensors.proximity[0].width, 0.003, 1e-15);
}

TEST(DeviceDefaults, EveryKeyOfTheCorpusFileIsRead) {
  const fs::path p = fs::path(CABLEKIT_TEST_DATA_DIR) / "corpus" / "ok_device_every_key.yaml";
  const RobotModel r = loadRobotFile(p.string());
  const DeviceSpec& d = r.device();
  EXPECT_EQ(d.control_rate, 800.0);
  EXPECT_EQ(d.brakes, std::vector<bool>({true, false, true}));
  ASSERT_EQ(d.sensors.proximity.size(), 2u);
  EXPECT_NEAR(d.sensors.proximity[0].position, -0.150, 1e-15);
  EXPECT_EQ(d.sensors.proximity[1].position, 0.15);
  EXPECT_EQ(d.sensors.proximity[1].width, 0.004);  // the default width
  ASSERT_EQ(d.sensors.limits.size(), 2u);
  EXPECT_FALSE(d.sensors.limits[0].upper);
  EXPECT_TRUE(d.sensors.limits[1].upper);
  EXPECT_TRUE(d.sensors.potentiometer);
  EXPECT_EQ(d.sensors.emergency_buttons, 2);
  EXPECT_FALSE(d.sensors.pose_source);
  EXPECT_EQ(d.limits.f_min[2], 3.0);
  EXPECT_EQ(d.limits.f_max[1], 90.0);
  EXPECT_EQ(d.limits.max_speed, 0.4);
  EXPECT_NEAR(d.limits.workspace_min[1], -0.090, 1e-15);
  EXPECT_EQ(d.limits.workspace_max[0], 0.09);
  EXPECT_EQ(d.limits.max_interaction_force, 60.0);
  EXPECT_EQ(d.limits.max_motor_speed, 300.0);
  EXPECT_EQ(d.faults.encoder_window, 40);
  EXPECT_NEAR(d.faults.following_error, 0.004, 1e-15);
  EXPECT_EQ(d.faults.following_error_time, 0.03);
  EXPECT_EQ(d.faults.drive_lost_cycles, 2);
  EXPECT_EQ(d.faults.slack_time, 0.004);
  EXPECT_EQ(d.faults.fk_residual, 0.0025);
  EXPECT_EQ(d.faults.free_run_speed, 150.0);
  EXPECT_NEAR(d.faults.proximity_margin, 0.0015, 1e-15);
  EXPECT_EQ(d.faults.watchdog_overrun, 0.4);
  const CalibrationSpec& c = d.calibration;
  EXPECT_EQ(c.kind, CalibrationKind::TablePoint);
  EXPECT_EQ(c.homing_block, 0);
  EXPECT_EQ(c.homing_switch, 0);
  EXPECT_EQ(c.homing_coarse_speed, 0.03);
  EXPECT_EQ(c.homing_fine_speed, 0.003);
  EXPECT_NEAR(c.home_offset, -0.1475, 1e-15);
  EXPECT_EQ(c.hold_tension, 4.0);
  EXPECT_NEAR(c.reference_point[0], 0.010, 1e-15);
  EXPECT_NEAR(c.reference_point[1], -0.020, 1e-15);
  EXPECT_NEAR(c.calibration_block, 0.010, 1e-15);
  EXPECT_EQ(c.second_step_tension, 25.0);
  EXPECT_EQ(c.tension_ramp_time, 2.0);
}

TEST(DeviceDefaults, SwitchOnAnArcGuideTakesDegrees) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
blocks:
  - {name: arm, guide: {type: arc, centre: [0, 0], radius: 0.6, start: [0, 1], min_deg: -30, max_deg: 30}}
defaults: {f_min: 1, f_max: 100}
cables:
  - {name: a, exit: {type: eyelet, point: [0, 0], block: arm}}
  - {name: b, exit: {type: eyelet, point: [-0.5, -0.5]}}
  - {name: c, exit: {type: eyelet, point: [0.5, -0.5]}}
device:
  sensors:
    limits: [{name: l, block: arm, position_deg: 25, side: upper}]
)";
  const RobotModel r = loadRobotFromString(y, "t.yaml");
  EXPECT_NEAR(r.device().sensors.limits[0].position, 25 * std::numbers::pi / 180, 1e-15);
  const std::string bad = y.substr(0, y.find("position_deg")) + "position_mm: 25, side: upper}]\n";
  const std::string msg = errorOf([&] { (void)loadRobotFromString(bad, "t.yaml"); });
  EXPECT_NE(msg.find("t.yaml:13:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("key 'device.sensors.limits[0].position_mm'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("an arc guide, whose coordinate is an angle"), std::string::npos) << msg;
}

TEST(DeviceDefaults, CompletedDeviceNamesTheKeyForSpecsBuiltInCode) {
  RobotSpec s = loadRobotFromString(kBase, "t.yaml").spec();
  DeviceSpec d;
  d.limits.f_max.resize(2);
  d.limits.f_max << 40, 40;
  s.device = d;
  std::string msg = errorOf([&] { (void)RobotModel(s); });
  EXPECT_NE(msg.find("key 'device.limits.f_max'"), std::string::npos) << msg;
  d = DeviceSpec{};
  d.limits.f_max.setConstant(3, 120.0);  // above cable a's 100 N
  s.device = d;
  msg = errorOf([&] { (void)RobotModel(s); });
  EXPECT_NE(msg.find("key 'device.limits.f_max'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'a'"), std::string::npos) << msg;
  d = DeviceSpec{};
  d.calibration.kind = CalibrationKind::TablePoint;
  d.calibration.reference_point = Pose::Zero(2);
  s.device = d;  // no proximity switch to home on
  msg = errorOf([&] { (void)RobotModel(s); });
  EXPECT_NE(msg.find("key 'device.calibration.homing_switch'"), std::string::npos) << msg;
  // Motors of 100 rad/s: the default over-speed threshold (400 rad/s) comes down to theirs, and a
  // threshold set above it is refused.
  for (Cable& c : s.cables) c.winch.max_speed = 100;
  s.device.reset();
  EXPECT_EQ(RobotModel(s).device().limits.max_motor_speed, 100.0);
  s.device = DeviceSpec{};   // a section that leaves the threshold at its default: also lowered,
  const RobotModel slow(s);  // and written as lowered, so that the file reads back
  EXPECT_EQ(slow.device().limits.max_motor_speed, 100.0);
  EXPECT_EQ(loadRobotFromString(robotYaml(slow), "slow.yaml").device().limits.max_motor_speed,
            100.0);
  d = DeviceSpec{};
  d.limits.max_motor_speed = 150;
  s.device = d;
  msg = errorOf([&] { (void)RobotModel(s); });
  EXPECT_NE(msg.find("key 'device.limits.max_motor_speed': 150 rad/s is above every motor's"),
            std::string::npos)
      << msg;
}

// ---------------------------------------------------------------------------------------------
// Round trip through robotYaml: every field.

void expectSameDevice(const DeviceSpec& a, const DeviceSpec& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.control_rate, b.control_rate);
  EXPECT_EQ(a.brakes, b.brakes);
  ASSERT_EQ(a.sensors.proximity.size(), b.sensors.proximity.size());
  for (size_t i = 0; i < a.sensors.proximity.size(); ++i) {
    EXPECT_EQ(a.sensors.proximity[i].name, b.sensors.proximity[i].name);
    EXPECT_EQ(a.sensors.proximity[i].block, b.sensors.proximity[i].block);
    EXPECT_EQ(a.sensors.proximity[i].position, b.sensors.proximity[i].position);
    EXPECT_EQ(a.sensors.proximity[i].width, b.sensors.proximity[i].width);
  }
  ASSERT_EQ(a.sensors.limits.size(), b.sensors.limits.size());
  for (size_t i = 0; i < a.sensors.limits.size(); ++i) {
    EXPECT_EQ(a.sensors.limits[i].name, b.sensors.limits[i].name);
    EXPECT_EQ(a.sensors.limits[i].block, b.sensors.limits[i].block);
    EXPECT_EQ(a.sensors.limits[i].position, b.sensors.limits[i].position);
    EXPECT_EQ(a.sensors.limits[i].upper, b.sensors.limits[i].upper);
  }
  EXPECT_EQ(a.sensors.potentiometer, b.sensors.potentiometer);
  EXPECT_EQ(a.sensors.emergency_buttons, b.sensors.emergency_buttons);
  EXPECT_EQ(a.sensors.pose_source, b.sensors.pose_source);
  EXPECT_EQ(a.limits.f_min, b.limits.f_min);
  EXPECT_EQ(a.limits.f_max, b.limits.f_max);
  EXPECT_EQ(a.limits.max_speed, b.limits.max_speed);
  EXPECT_EQ(a.limits.workspace_min, b.limits.workspace_min);
  EXPECT_EQ(a.limits.workspace_max, b.limits.workspace_max);
  EXPECT_EQ(a.limits.max_interaction_force, b.limits.max_interaction_force);
  EXPECT_EQ(a.limits.max_motor_speed, b.limits.max_motor_speed);
  const FaultThresholds &f = a.faults, &g = b.faults;
  EXPECT_EQ(f.encoder_window, g.encoder_window);
  EXPECT_EQ(f.following_error, g.following_error);
  EXPECT_EQ(f.following_error_time, g.following_error_time);
  EXPECT_EQ(f.drive_lost_cycles, g.drive_lost_cycles);
  EXPECT_EQ(f.slack_time, g.slack_time);
  EXPECT_EQ(f.fk_residual, g.fk_residual);
  EXPECT_EQ(f.free_run_speed, g.free_run_speed);
  EXPECT_EQ(f.proximity_margin, g.proximity_margin);
  EXPECT_EQ(f.watchdog_overrun, g.watchdog_overrun);
  const CalibrationSpec &c = a.calibration, &e = b.calibration;
  EXPECT_EQ(c.kind, e.kind);
  if (c.kind == CalibrationKind::TablePoint) {
    EXPECT_EQ(c.homing_block, e.homing_block);
    EXPECT_EQ(c.homing_switch, e.homing_switch);
    EXPECT_EQ(c.homing_coarse_speed, e.homing_coarse_speed);
    EXPECT_EQ(c.homing_fine_speed, e.homing_fine_speed);
    EXPECT_EQ(c.home_offset, e.home_offset);
    EXPECT_EQ(c.hold_tension, e.hold_tension);
    EXPECT_EQ(c.reference_point, e.reference_point);
    EXPECT_EQ(c.calibration_block, e.calibration_block);
    EXPECT_EQ(c.second_step_tension, e.second_step_tension);
    EXPECT_EQ(c.tension_ramp_time, e.tension_ramp_time);
  }
  if (c.kind == CalibrationKind::Autotune) {
    EXPECT_EQ(c.home_tolerance, e.home_tolerance);
    EXPECT_EQ(c.autotune_timeout, e.autotune_timeout);
    EXPECT_EQ(c.pose_noise, e.pose_noise);
  }
}

TEST(DeviceWrite, EveryBuiltInDeviceRoundTrips) {
  int withDevice = 0;
  for (const std::string& name : builtinRobotNames()) {
    const RobotModel a = loadRobot(name);
    const RobotModel b = loadRobotFromString(robotYaml(a), name + ".yaml");
    ASSERT_EQ(a.hasDevice(), b.hasDevice()) << name;
    if (!a.hasDevice()) continue;
    ++withDevice;
    expectSameDevice(*a.spec().device, *b.spec().device, name);
    expectSameDevice(a.device(), b.device(), name + " (completed)");
  }
  EXPECT_GE(withDevice, 3);
}

TEST(DeviceWrite, EveryFieldRoundTripsWithNonDefaultValues) {
  // A table-point device with every field away from its default.
  RobotSpec s = loadRobot("sophia3").spec();
  DeviceSpec d = *s.device;
  d.control_rate = 333;
  d.brakes = {true, false, true};
  d.sensors.proximity.push_back({"prox_mid", 0, 0.01, 0.0031});
  d.sensors.limits[0].position = -0.1685;
  d.sensors.potentiometer = false;
  d.sensors.emergency_buttons = 3;
  d.limits.f_min.resize(3);
  d.limits.f_min << 5, 6, 7;
  d.limits.f_max.resize(3);
  d.limits.f_max << 90, 91, 92;
  d.limits.max_speed = 0.37;
  d.limits.workspace_min = s.workspace_min * 0.5;
  d.limits.workspace_max = s.workspace_max * 0.75;
  d.limits.max_interaction_force = 61;
  d.limits.max_motor_speed = 123.25;
  d.faults = {17, 0.0041, 0.031, 4, 0.0061, 0.0027, 55.5, 0.0013, 0.35};
  d.calibration.homing_switch = 1;
  d.calibration.homing_coarse_speed = 0.031;
  d.calibration.homing_fine_speed = 0.0031;
  d.calibration.home_offset = 0.1575;
  d.calibration.hold_tension = 7.5;
  d.calibration.reference_point = Pose::Zero(2);
  d.calibration.reference_point << 0.01, -0.02;
  d.calibration.calibration_block = 0.033;
  d.calibration.second_step_tension = 21.5;
  d.calibration.tension_ramp_time = 1.7;
  s.device = d;
  const RobotModel a(s);
  const RobotModel b = loadRobotFromString(robotYaml(a), "sophia3-mod.yaml");
  expectSameDevice(*a.spec().device, *b.spec().device, "table_point");

  // An autotune device, brakes none, no workspace given.
  RobotSpec t = loadRobot("cube2").spec();
  DeviceSpec e = *t.device;
  e.brakes = std::vector<bool>(6, false);
  e.calibration.home_tolerance = 0.0007;
  e.calibration.autotune_timeout = 12.5;
  e.calibration.pose_noise = 0.0;
  t.device = e;
  const RobotModel c(t);
  const RobotModel g = loadRobotFromString(robotYaml(c), "cube2-mod.yaml");
  expectSameDevice(*c.spec().device, *g.spec().device, "autotune");
  EXPECT_EQ(g.spec().device->limits.workspace_min.size(), 0);
}

// ---------------------------------------------------------------------------------------------
// Consistency of each built-in device with its robot.

class DeviceConsistency : public ::testing::TestWithParam<std::string> {};

TEST_P(DeviceConsistency, LimitsLieInsideTheRobotsOwn) {
  const RobotModel r = loadRobot(GetParam());
  const DeviceSpec& d = r.device();
  for (int i = 0; i < r.numCables(); ++i) {
    EXPECT_GE(d.limits.f_min[i], r.cable(i).f_min);
    EXPECT_LE(d.limits.f_max[i], r.cable(i).f_max);
    EXPECT_LT(d.limits.f_min[i], d.limits.f_max[i]);
  }
  for (int k = 0; k < r.dof(); ++k) {
    EXPECT_GE(d.limits.workspace_min[k], r.workspaceMin()[k]);
    EXPECT_LE(d.limits.workspace_max[k], r.workspaceMax()[k]);
    EXPECT_LE(d.limits.workspace_min[k], r.home()[k]);
    EXPECT_GE(d.limits.workspace_max[k], r.home()[k]);
  }
}

TEST_P(DeviceConsistency, TheSpeedLimitIsWithinTheMotorLimit) {
  // A pure translation at max_speed changes a cable's length at most that fast (|u . v| <= |v|),
  // so its motor turns at most max_speed * gear_ratio / drum_radius.
  const RobotModel r = loadRobot(GetParam());
  const DeviceSpec& d = r.device();
  for (int i = 0; i < r.numCables(); ++i) {
    const Winch& w = r.cable(i).winch;
    ASSERT_GT(w.drum_radius, 0) << r.cable(i).name;
    EXPECT_LE(d.limits.max_speed * w.gear_ratio / w.drum_radius, d.limits.max_motor_speed)
        << r.cable(i).name;
  }
  EXPECT_LE(d.faults.free_run_speed, d.limits.max_motor_speed);
  // The over-speed threshold is one a motor can reach: at most the fastest motor's physical limit.
  double fastest = 0;
  for (const Cable& c : r.cables()) fastest = std::max(fastest, c.winch.max_speed);
  EXPECT_LE(d.limits.max_motor_speed, fastest);
}

TEST_P(DeviceConsistency, SwitchesSitInsideTheTravelAndCatchOverrunsFirst) {
  const RobotModel r = loadRobot(GetParam());
  const DeviceSpec& d = r.device();
  for (const ProximitySwitch& p : d.sensors.proximity) {
    const Guide& g = r.blocks()[static_cast<size_t>(p.block)].guide;
    EXPECT_GE(p.position - p.width / 2, g.min) << p.name;
    EXPECT_LE(p.position + p.width / 2, g.max) << p.name;
  }
  for (const LimitSwitch& l : d.sensors.limits) {
    const Block& b = r.blocks()[static_cast<size_t>(l.block)];
    EXPECT_GE(l.position, b.guide.min) << l.name;
    EXPECT_LE(l.position, b.guide.max) << l.name;
    EXPECT_TRUE(l.upper ? b.home < l.position : b.home > l.position) << l.name;
    // A silent proximity switch is noticed (passed by the margin) before the limit switch trips.
    for (const ProximitySwitch& p : d.sensors.proximity) {
      if (p.block != l.block) continue;
      if (l.upper) {
        EXPECT_LT(p.position + p.width / 2 + d.faults.proximity_margin, l.position) << p.name;
      } else {
        EXPECT_GT(p.position - p.width / 2 - d.faults.proximity_margin, l.position) << p.name;
      }
    }
  }
}

TEST_P(DeviceConsistency, CalibrationFitsTheRobot) {
  const RobotModel r = loadRobot(GetParam());
  const DeviceSpec& d = r.device();
  const CalibrationSpec& c = d.calibration;
  for (int i = 0; i < r.numCables(); ++i) {
    if (c.kind != CalibrationKind::TablePoint) break;
    EXPECT_GE(c.hold_tension, d.limits.f_min[i]);
    EXPECT_LE(c.hold_tension, d.limits.f_max[i]);
  }
  if (c.kind == CalibrationKind::Autotune) {
    EXPECT_TRUE(d.sensors.pose_source);
    EXPECT_LT(c.pose_noise, c.home_tolerance);  // one sample can land within the tolerance
  }
  if (c.kind != CalibrationKind::TablePoint) return;
  const Block& b = r.blocks()[static_cast<size_t>(c.homing_block)];
  const ProximitySwitch& sw = d.sensors.proximity[static_cast<size_t>(c.homing_switch)];
  EXPECT_EQ(sw.block, c.homing_block);
  EXPECT_TRUE(std::abs(c.home_offset - (sw.position + sw.width / 2)) < 1e-12 ||
              std::abs(c.home_offset - (sw.position - sw.width / 2)) < 1e-12)
      << "the home offset is the coordinate of an edge of the homing switch";
  EXPECT_GE(c.calibration_block, b.guide.min);
  EXPECT_LE(c.calibration_block, b.guide.max);
  EXPECT_LT(c.homing_fine_speed, c.homing_coarse_speed);
  for (int k = 0; k < r.dof(); ++k) {
    EXPECT_GE(c.reference_point[k], d.limits.workspace_min[k]);
    EXPECT_LE(c.reference_point[k], d.limits.workspace_max[k]);
  }
  // First step: the reference point with the block at the calibration coordinate.
  BlockVector s = r.homeBlocks();
  s[c.homing_block] = c.calibration_block;
  KinematicsData kin(r);
  ASSERT_EQ(inverseKinematics(r, c.reference_point, s, kin), KinematicsStatus::Ok);
  // The cable on the block leaves it orthogonally to the guide (eq. 3.24, PosInizVite).
  for (int i = 0; i < r.numCables(); ++i) {
    if (r.cable(i).exit.block != c.homing_block) continue;
    EXPECT_NEAR(kin.unit_vectors.col(i).dot(b.guide.direction), 0.0, 1e-9);
  }
  // Tensions within the device limits hold the end-effector there (horizontal table: w = 0).
  MinimumNormResult res;
  minimumNormTensions(kin.A, Wrench::Zero(r.dof()), d.limits.f_min, d.limits.f_max,
                      TensionOptions{}, res);
  EXPECT_TRUE(res.ok()) << toString(res.status);
  // Second step (5.26): with the other cables at second_step_tension, the block's cable balances
  // them within its limits.
  for (int i = 0; i < r.numCables(); ++i) {
    if (r.cable(i).exit.block != c.homing_block) continue;
    Vec3 sum = Vec3::Zero();
    for (int j = 0; j < r.numCables(); ++j)
      if (j != i) sum += c.second_step_tension * kin.unit_vectors.col(j).head<3>();
    const double f3 = sum.norm();
    EXPECT_GE(f3, d.limits.f_min[i]);
    EXPECT_LE(f3, d.limits.f_max[i]);
    EXPECT_LE(2 * c.second_step_tension, d.limits.f_max[i]);  // f3 <= f1 + f2 <= f_max
  }
}

INSTANTIATE_TEST_SUITE_P(Builtin, DeviceConsistency,
                         ::testing::Values("sophia3", "cube2", "ennaiem"));

// ---------------------------------------------------------------------------------------------
// Bad device files: tests/corpus/bad_device_*.yaml, each with its line, key and reason.

struct BadDevice {
  const char* file;
  int line;
  const char* key;
  std::vector<std::string> reasons;
};

const std::vector<BadDevice> kBadDevices = {
    {"unknown_key", 12, "device.control_rat", {"unknown key", "did you mean 'control_rate'?"}},
    {"brake_unknown_cable", 12, "device.brakes[1]", {"no cable 'd'", "cables: a, b, c"}},
    {"brakes_word", 12, "device.brakes", {"expected all, none or a list of cable names"}},
    {"switch_unknown_block",
     14,
     "device.sensors.proximity[0].block",
     {"no block 'lowr'", "did you mean 'lower'?"}},
    {"switch_outside_travel",
     14,
     "device.sensors.proximity[0].position_mm",
     {"outside the travel [-0.2, 0.2] of block 'lower'"}},
    {"switch_zone_outside_travel",
     14,
     "device.sensors.proximity[0].width_mm",
     {"reaches outside the travel"}},
    {"limit_side", 14, "device.sensors.limits[0].side", {"expected upper or lower, got 'top'"}},
    {"limit_on_at_home",
     14,
     "device.sensors.limits[0].position_mm",
     {"would be on at block 'lower''s home"}},
    {"duplicate_switch", 16, "device.sensors.limits[0].name", {"duplicate switch name 'p_left'"}},
    {"potentiometer_word",
     13,
     "device.sensors.potentiometer",
     {"expected true or false, got 'yes'"}},
    {"emergency_buttons_zero", 13, "device.sensors.emergency_buttons", {"whole number >= 1"}},
    {"fmax_above_cable", 13, "device.limits.f_max", {"120 N is above cable 'a''s own f_max"}},
    {"fmax_list_length", 13, "device.limits.f_max", {"expected 3 numbers, got 2"}},
    {"fmin_above_fmax", 14, "device.limits.f_max", {"cable 'c' needs f_min < f_max"}},
    {"workspace_outside",
     13,
     "device.limits.workspace.min_mm_deg",
     {"x = -0.15 lies outside the robot's workspace box"}},
    {"negative_speed", 13, "device.limits.max_speed", {"must be > 0, got -1"}},
    {"motor_speed_above_winches",
     13,
     "device.limits.max_motor_speed",
     {"400 rad/s is above every motor's winch.max_speed", "could never fire"}},
    {"encoder_window_fraction",
     13,
     "device.faults.encoder_window",
     {"must be a whole number >= 0, got 2.5"}},
    {"fault_both_units",
     14,
     "device.faults.fk_residual_mm",
     {"give either 'fk_residual' or 'fk_residual_mm', not both"}},
    {"calibration_kind_typo",
     13,
     "device.calibration.kind",
     {"unknown calibration kind 'tablepoint'", "did you mean 'table_point'?"}},
    {"calibration_missing_kind", 13, "device.calibration.kind", {"missing (required)"}},
    {"key_of_other_kind",
     14,
     "device.calibration.home_tolerance_mm",
     {"belongs to calibration kind autotune, not known_home"}},
    {"autotune_without_pose_source", 13, "device.calibration.kind", {"needs a pose source"}},
    {"homing_switch_unknown",
     18,
     "device.calibration.homing_switch",
     {"no proximity switch 'p_lft'", "did you mean 'p_left'?"}},
    {"reference_outside",
     19,
     "device.calibration.reference_point_mm_deg",
     {"y = 0.2 lies outside the device's workspace box"}},
    {"fine_faster_than_coarse",
     20,
     "device.calibration.homing_fine_speed",
     {"must be slower than the coarse one"}},
    {"calibration_block_deg",
     20,
     "device.calibration.calibration_block_deg",
     {"a line guide, whose coordinate is a length"}},
    {"hold_tension_below_fmin",
     19,
     "device.calibration.hold_tension",
     {"0.5 N is outside cable 'a''s limits [1, 100] N"}},
};

TEST(DeviceErrors, EveryBadDeviceFileNamesLineKeyAndReason) {
  const fs::path dir = fs::path(CABLEKIT_TEST_DATA_DIR) / "corpus";
  for (const BadDevice& b : kBadDevices) {
    const fs::path p = dir / (std::string("bad_device_") + b.file + ".yaml");
    SCOPED_TRACE(p.string());
    ASSERT_TRUE(fs::exists(p));
    const std::string msg = errorOf([&] { (void)loadRobotFile(p.string()); });
    const std::string where = p.string() + ":" + std::to_string(b.line) + ":";
    EXPECT_EQ(msg.rfind(where, 0), 0u) << "expected " << where << "\n  got " << msg;
    EXPECT_NE(msg.find(std::string("key '") + b.key + "':"), std::string::npos) << msg;
    for (const auto& reason : b.reasons) EXPECT_NE(msg.find(reason), std::string::npos) << msg;
  }
}

TEST(DeviceErrors, EveryBadDeviceFileIsInTheTable) {
  std::vector<std::string> listed;
  for (const BadDevice& b : kBadDevices) listed.push_back(std::string("bad_device_") + b.file);
  int files = 0;
  for (const auto& e : fs::directory_iterator(fs::path(CABLEKIT_TEST_DATA_DIR) / "corpus")) {
    const std::string stem = e.path().stem().string();
    if (stem.rfind("bad_device_", 0) != 0) continue;
    ++files;
    EXPECT_NE(std::find(listed.begin(), listed.end(), stem), listed.end()) << stem;
  }
  EXPECT_EQ(files, static_cast<int>(kBadDevices.size()));
}

}  // namespace
}  // namespace cablekit
