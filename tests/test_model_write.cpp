// Writing robots back to YAML (include/cablekit/model/write.hpp; docs/robot-format.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/model/write.hpp"
#include "support.hpp"

namespace cablekit {
namespace {

TEST(RobotWrite, RobotYamlRoundTripsEveryBuiltInRobot) {
  std::mt19937_64 rng(7);
  for (const std::string& name : builtinRobotNames()) {
    const RobotModel a = loadRobot(name);
    const RobotModel b = loadRobotFromString(robotYaml(a), name + ".yaml");
    ASSERT_EQ(b.numCables(), a.numCables()) << name;
    EXPECT_EQ(b.platform().mass, a.platform().mass) << name;
    KinematicsData da(a), db(b);
    for (int k = 0; k < 20; ++k) {
      const Pose x = test::randomPose(a, rng, 0.8);
      const BlockVector s = test::randomBlocks(a, rng);
      const auto sa = inverseKinematics(a, x, s, da), sb = inverseKinematics(b, x, s, db);
      ASSERT_EQ(sa, sb) << name;
      if (sa != KinematicsStatus::Ok) continue;
      EXPECT_LT((da.length - db.length).cwiseAbs().maxCoeff(), 1e-12) << name;
      EXPECT_LT((da.A - db.A).cwiseAbs().maxCoeff(), 1e-12) << name;
    }
  }
}

/// Every field of two specs that differ, one line each; writing may round numbers to 1e-12.
std::string specDifferences(const RobotSpec& a, const RobotSpec& b) {
  std::ostringstream d;
  auto num = [&](const std::string& what, double x, double y) {
    if (!(std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(x))))
      d << what << ": " << x << " vs " << y << "\n";
  };
  auto vec = [&](const std::string& what, const auto& x, const auto& y) {
    if (x.size() != y.size()) {
      d << what << ": sizes " << x.size() << " vs " << y.size() << "\n";
      return;
    }
    for (Eigen::Index k = 0; k < x.size(); ++k)
      num(what + "[" + std::to_string(k) + "]", x.data()[k], y.data()[k]);
  };
  auto same = [&](const std::string& what, const auto& x, const auto& y) {
    if (!(x == y)) d << what << " differs\n";
  };
  same("name", a.name, b.name);
  same("description", a.description, b.description);
  same("source", a.source, b.source);
  same("motion", a.motion, b.motion);
  vec("gravity", a.gravity, b.gravity);
  num("plane_tilt", a.plane_tilt, b.plane_tilt);
  num("platform.mass", a.platform.mass, b.platform.mass);
  vec("platform.com", a.platform.com, b.platform.com);
  vec("platform.inertia", a.platform.inertia, b.platform.inertia);
  vec("home", a.home, b.home);
  vec("workspace_min", a.workspace_min, b.workspace_min);
  vec("workspace_max", a.workspace_max, b.workspace_max);
  if (a.blocks.size() != b.blocks.size()) d << "block count differs\n";
  for (size_t i = 0; i < std::min(a.blocks.size(), b.blocks.size()); ++i) {
    const Block &x = a.blocks[i], &y = b.blocks[i];
    const std::string p = "blocks[" + std::to_string(i) + "].";
    same(p + "name", x.name, y.name);
    same(p + "guide.type", x.guide.type, y.guide.type);
    vec(p + "guide.origin", x.guide.origin, y.guide.origin);
    vec(p + "guide.direction", x.guide.direction, y.guide.direction);
    if (x.guide.type == Guide::Type::Arc) {
      vec(p + "guide.axis", x.guide.axis, y.guide.axis);
      num(p + "guide.radius", x.guide.radius, y.guide.radius);
    }
    num(p + "guide.min", x.guide.min, y.guide.min);
    num(p + "guide.max", x.guide.max, y.guide.max);
    num(p + "home", x.home, y.home);
    same(p + "max_speed", x.max_speed, y.max_speed);  // exact: 17 digits, or both unlimited
    same(p + "max_acceleration", x.max_acceleration, y.max_acceleration);
  }
  if (a.cables.size() != b.cables.size()) d << "cable count differs\n";
  for (size_t i = 0; i < std::min(a.cables.size(), b.cables.size()); ++i) {
    const Cable &x = a.cables[i], &y = b.cables[i];
    const std::string p = "cables[" + std::to_string(i) + "].";
    same(p + "name", x.name, y.name);
    same(p + "exit.type", x.exit.type, y.exit.type);
    vec(p + "exit.point", x.exit.point, y.exit.point);
    same(p + "exit.block", x.exit.block, y.exit.block);
    if (x.exit.type != FrameExit::Type::Eyelet) {
      num(p + "exit.radius", x.exit.radius, y.exit.radius);
      vec(p + "exit.axis", x.exit.axis, y.exit.axis);
    }
    if (x.exit.type == FrameExit::Type::Pulley)
      vec(p + "exit.reference", x.exit.reference, y.exit.reference);
    same(p + "attachment.type", x.attachment.type, y.attachment.type);
    vec(p + "attachment.point", x.attachment.point, y.attachment.point);
    if (x.attachment.type == Attachment::Type::Circle) {
      num(p + "attachment.radius", x.attachment.radius, y.attachment.radius);
      same(p + "attachment.ccw", x.attachment.ccw, y.attachment.ccw);
      num(p + "attachment.reference", x.attachment.reference, y.attachment.reference);
    }
    num(p + "f_min", x.f_min, y.f_min);
    num(p + "f_max", x.f_max, y.f_max);
    num(p + "ea", x.ea, y.ea);
    same(p + "spring (present)", x.spring.has_value(), y.spring.has_value());
    if (x.spring && y.spring) {
      num(p + "spring.stiffness", x.spring->stiffness, y.spring->stiffness);
      num(p + "spring.free_length", x.spring->free_length, y.spring->free_length);
    }
    num(p + "winch.drum_radius", x.winch.drum_radius, y.winch.drum_radius);
    num(p + "winch.gear_ratio", x.winch.gear_ratio, y.winch.gear_ratio);
    same(p + "winch.counts_per_turn", x.winch.counts_per_turn, y.winch.counts_per_turn);
    num(p + "winch.inertia", x.winch.inertia, y.winch.inertia);
    same(p + "winch.max_torque", x.winch.max_torque, y.winch.max_torque);
    same(p + "winch.max_speed", x.winch.max_speed, y.winch.max_speed);
    same(p + "winch.brake_torque", x.winch.brake_torque, y.winch.brake_torque);
  }
  return d.str();
}

// Every field the model holds survives writing and reading back, for the built-in robots and the
// fixtures (which add swivel pulleys, mixed exits, 2R3T and 8-cable layouts).
TEST(RobotWrite, RobotYamlRoundTripsEveryField) {
  std::vector<std::string> robots = builtinRobotNames();
  for (const auto& f : test::yamlFilesIn(std::string(CABLEKIT_TEST_DATA_DIR) + "/robots"))
    robots.push_back(f.string());
  std::vector<RobotModel> models;
  for (const std::string& name : robots) models.push_back(loadRobot(name));
  {  // Sophia-3 on its table tilted by 30 deg (thesis 5.46), with a platform inertia.
    RobotSpec t = loadRobot("sophia3").spec();
    t.name = "sophia3_tilted";
    t.plane_tilt = std::numbers::pi / 6;
    t.platform.inertia = Mat3::Identity() * 2e-3;
    t.cables[0].winch.brake_torque = 3.5;  // a brake that slips above 3.5 N m
    models.emplace_back(t);
  }
  int springs = 0, winches = 0, blocks = 0, tilted = 0, circles = 0, limits = 0;
  for (const RobotModel& a : models) {
    const RobotModel b = loadRobotFromString(robotYaml(a), "written.yaml");
    EXPECT_EQ(specDifferences(a.spec(), b.spec()), "") << a.name();
    blocks += a.numBlocks() > 0;
    tilted += a.planeTilt() != 0;
    for (const Block& k : a.blocks()) limits += std::isfinite(k.max_speed);
    for (const Cable& c : a.cables()) {
      springs += c.spring.has_value();
      winches += c.winch.drum_radius > 0 && c.winch.inertia > 0;
      circles += c.attachment.type == Attachment::Type::Circle;
      limits += std::isfinite(c.winch.max_torque) && std::isfinite(c.winch.max_speed) &&
                std::isfinite(c.winch.brake_torque);
    }
  }
  // The robots exercise the fields compared (otherwise the comparison proves little).
  EXPECT_GT(springs, 0);
  EXPECT_GT(winches, 0);
  EXPECT_GT(blocks, 0);
  EXPECT_GT(circles, 0);
  EXPECT_GT(tilted, 0);
  EXPECT_GE(limits, 2);  // Sophia-3's block and the tilted copy's first winch
}

// The comparison itself sees a changed field.
TEST(RobotWrite, SpecDifferencesSeesEveryKindOfField) {
  const RobotSpec s = loadRobot("sophia3").spec();
  RobotSpec t = s;
  t.cables[1].winch.inertia += 1e-3;
  EXPECT_NE(specDifferences(s, t).find("cables[1].winch.inertia"), std::string::npos);
  t = s;
  t.cables[2].winch.max_torque = std::numeric_limits<double>::infinity();
  EXPECT_NE(specDifferences(s, t).find("cables[2].winch.max_torque"), std::string::npos);
  t = s;
  t.blocks[0].max_acceleration *= 2;
  EXPECT_NE(specDifferences(s, t).find("blocks[0].max_acceleration"), std::string::npos);
  t = s;
  t.plane_tilt += 0.1;
  EXPECT_NE(specDifferences(s, t).find("plane_tilt"), std::string::npos);
  t = s;
  const auto sprung = std::find_if(t.cables.begin(), t.cables.end(),
                                   [](const Cable& c) { return c.spring.has_value(); });
  ASSERT_NE(sprung, t.cables.end()) << "Sophia-3's lower cable has a series spring";
  sprung->spring.reset();
  EXPECT_NE(specDifferences(s, t).find("spring (present)"), std::string::npos);
  EXPECT_EQ(specDifferences(s, s), "");
}

}  // namespace
}  // namespace cablekit
