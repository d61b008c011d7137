// The examples in the documentation work as written.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>

#include "support.hpp"

using namespace cablekit;

namespace {

std::string readFile(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The first ```yaml block after `heading` in a markdown file.
std::string yamlBlockAfter(const std::string& md, const std::string& heading) {
  const size_t h = md.find(heading);
  if (h == std::string::npos) return {};
  const size_t b = md.find("```yaml\n", h);
  const size_t e = md.find("```", b + 8);
  if (b == std::string::npos || e == std::string::npos) return {};
  return md.substr(b + 8, e - b - 8);
}

}  // namespace

TEST(Docs, RobotFormatCompleteExampleLoads) {
  const std::string md = readFile(std::string(CABLEKIT_TEST_DATA_DIR) + "/../docs/robot-format.md");
  const std::string y = yamlBlockAfter(md, "## A complete example");
  ASSERT_FALSE(y.empty());
  const RobotModel r = loadRobotFromString(y, "robot-format.md example");
  EXPECT_EQ(r.name(), "example");
  EXPECT_EQ(r.numCables(), 4);
  EXPECT_EQ(r.motion(), MotionPattern::PlanarRigid);
  EXPECT_DOUBLE_EQ(r.cable(3).f_max, 20.0);
  EXPECT_DOUBLE_EQ(r.cable(0).winch.drum_radius, 0.037);
  KinematicsData d(r);
  EXPECT_EQ(inverseKinematics(r, r.home(), d), KinematicsStatus::Ok);
}

TEST(Docs, RobotFormatBlocksExampleLoads) {
  const std::string md = readFile(std::string(CABLEKIT_TEST_DATA_DIR) + "/../docs/robot-format.md");
  const std::string blocks = yamlBlockAfter(md, "## Moving blocks");
  ASSERT_FALSE(blocks.empty());
  const std::string y =
      "name: b\nmotion: planar_point\nworkspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}\n" + blocks +
      "cables:\n  - {name: a, f_min: 1, f_max: 9, exit: {type: eyelet, point: [0, 0], block: "
      "lower}}\n"
      "  - {name: b, f_min: 1, f_max: 9, exit: {type: eyelet, point: [1, 1]}}\n"
      "  - {name: c, f_min: 1, f_max: 9, exit: {type: eyelet, point: [-1, 1], block: arm}}\n";
  const RobotModel r = loadRobotFromString(y, "blocks example");
  ASSERT_EQ(r.numBlocks(), 2);
  EXPECT_NEAR(r.blocks()[0].guide.max, 0.17, 1e-15);
  EXPECT_NEAR(r.blocks()[1].guide.min, -30 * M_PI / 180, 1e-15);
  EXPECT_EQ(r.blocks()[0].max_speed, 0.75);
  EXPECT_EQ(r.blocks()[0].max_acceleration, 7.5);
  EXPECT_EQ(r.blocks()[1].max_speed, std::numeric_limits<double>::infinity());
}

TEST(Docs, RobotFormatMotorLimitsExampleLoads) {
  const std::string md = readFile(std::string(CABLEKIT_TEST_DATA_DIR) + "/../docs/robot-format.md");
  const std::string winch = yamlBlockAfter(md, "#### Motor limits");
  ASSERT_FALSE(winch.empty());
  const std::string y =
      "name: m\nmotion: planar_point\nworkspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}\n"
      "defaults:\n  f_min: 1\n  f_max: 100\n  " +
      winch +
      "cables:\n  - {name: a, exit: {type: eyelet, point: [1, 0]}}\n"
      "  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}\n"
      "  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}\n";
  const RobotModel r = loadRobotFromString(y, "motor limits example");
  EXPECT_EQ(r.cable(0).winch.max_torque, 0.955);
  EXPECT_NEAR(r.cable(0).winch.max_speed, 5000 * 2 * M_PI / 60, 1e-12);
  EXPECT_EQ(r.cable(0).winch.brake_torque, std::numeric_limits<double>::infinity());
}

TEST(Docs, RobotFormatDeviceExampleLoadsOnSophia3) {
  const std::string md = readFile(std::string(CABLEKIT_TEST_DATA_DIR) + "/../docs/robot-format.md");
  const std::string device = yamlBlockAfter(md, "## Device");
  ASSERT_FALSE(device.empty());
  const std::string robot = readFile(std::string(CABLEKIT_ROBOTS_DIR) + "/sophia3.yaml");
  const size_t cut = robot.find("\ndevice:\n");
  ASSERT_NE(cut, std::string::npos);
  const RobotModel r = loadRobotFromString(robot.substr(0, cut + 1) + device, "device example");
  ASSERT_TRUE(r.hasDevice());
  EXPECT_EQ(r.device().control_rate, 500.0);
  EXPECT_EQ(r.device().calibration.kind, CalibrationKind::TablePoint);
  EXPECT_NEAR(r.device().calibration.home_offset, -0.1575, 1e-15);
  EXPECT_NEAR(r.device().sensors.limits[0].position, -0.169, 1e-15);
}
