// Writing robots back to YAML (include/cablekit/model/write.hpp; docs/robot-format.md).
#include <gtest/gtest.h>

#include <random>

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

}  // namespace
}  // namespace cablekit
