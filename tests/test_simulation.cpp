// simulateExercise (session/simulation.hpp), the one run behind `cablekit simulate` and the
// Python module's simulate: settings named in the caller's spelling, the record against the
// measures computed again from it, the tunnel's targets, and the command's JSON document being
// the library's.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/session/simulation.hpp"
#include "cablekit_json/results.hpp"
#include "cli_run.hpp"

namespace cablekit {
namespace {

/// The message of the Error simulateExercise throws, or "" when it does not.
std::string errorOf(const RobotModel& m, const Trajectory& t, const SimulationOptions& o) {
  try {
    simulateExercise(m, t, "ex", o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Simulation, NamesEachSettingInTheCallersSpelling) {
  SimulationOptions o;
  EXPECT_EQ(o.name("hand_start"), "hand_start");
  o.spelling = SettingSpelling::CommandLine;
  EXPECT_EQ(o.name("hand_start"), "--hand-start");
  EXPECT_EQ(o.name("tunnel_time"), "--time");
  EXPECT_EQ(o.name("track_blocks"), "--blocks track");

  const RobotModel m = loadRobot("ennaiem");
  const Trajectory t = loadSimulationExercise("ennaiem_figure8");
  SimulationOptions bad;
  bad.bandwidth = 0;
  EXPECT_EQ(errorOf(m, t, bad).rfind("bandwidth 0: must be > 0 (rad/s)", 0), 0u)
      << errorOf(m, t, bad);
  bad.spelling = SettingSpelling::CommandLine;
  EXPECT_EQ(errorOf(m, t, bad).rfind("--bandwidth 0: must be > 0 (rad/s)", 0), 0u);
  SimulationOptions rate;
  rate.control_rate = 3000;  // 10 kHz / 3 kHz is not whole
  EXPECT_NE(errorOf(m, t, rate).find("whole number of physics steps"), std::string::npos);
  SimulationOptions ctl;
  ctl.controller = "tunnel";  // a planar point field on a 1R2T robot
  EXPECT_NE(errorOf(m, t, ctl).find("moves as planar_rigid"), std::string::npos)
      << errorOf(m, t, ctl);
  SimulationOptions tilt;
  tilt.tilt = 2.0;  // rad, beyond pi/2
  EXPECT_EQ(errorOf(m, t, tilt).rfind("tilt 2: must be within [-pi/2, pi/2] (rad)", 0), 0u);
}

TEST(Simulation, TheMeasuresAreThoseOfItsRecord) {
  const RobotModel m = loadRobot("ennaiem");
  const Trajectory t = loadSimulationExercise("ennaiem_figure8");
  SimulationOptions o;
  o.duration = 0.5;
  const SimulationResult r = simulateExercise(m, t, "ennaiem_figure8", o);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.record.rows(), 500);  // 0.5 s at 1 kHz
  EXPECT_EQ(r.control_cycles, 500);
  EXPECT_EQ(r.physics_steps, 5000);
  // The tracking errors again from the record's columns (1R2T: x, y are the translation).
  const RecordChannel &ref = *r.record.channel("reference"), &sim = *r.record.channel("simulated");
  double max = 0, sum2 = 0;
  for (long k = 0; k < r.record.rows(); ++k) {
    const double e = std::hypot(r.record.at(k, ref, 0) - r.record.at(k, sim, 0),
                                r.record.at(k, ref, 1) - r.record.at(k, sim, 1));
    max = std::max(max, e), sum2 += e * e;
  }
  EXPECT_DOUBLE_EQ(r.tracking.position.max_absolute, max);
  EXPECT_NEAR(r.tracking.position.rms, std::sqrt(sum2 / 500), 1e-15);
  EXPECT_GT(max, 0.0);
  EXPECT_LT(max, 0.05);
  EXPECT_EQ(r.hand, "none");
  EXPECT_EQ(r.spec.type, ControllerType::Joint);
  EXPECT_FALSE(r.summary.empty());
}

TEST(Simulation, TheTunnelReachesTheExercisesRestPointsInTurn) {
  const RobotModel m = loadRobot("sophia3");
  const Trajectory t = loadSimulationExercise(defaultSimulationExercise("tunnel"));
  SimulationOptions o;
  o.controller = "tunnel";
  o.duration = 1.0;
  const SimulationResult r = simulateExercise(m, t, "polygon_sophia3", o);
  const std::vector<Pose> rest = restTargets(t);
  ASSERT_EQ(r.tunnel_targets.size(), rest.size());
  for (size_t k = 0; k < rest.size(); ++k) {
    EXPECT_EQ(r.tunnel_targets[k].x(), rest[k][0]);
    EXPECT_EQ(r.tunnel_targets[k].y(), rest[k][1]);
  }
  EXPECT_FALSE(r.tunnel_start.has_value());
  EXPECT_EQ(r.extra_columns.front(), "task");
  EXPECT_EQ(r.spec.tunnel.r, 0.02);
}

TEST(Simulation, TheCommandPrintsTheLibrarysDocument) {
  // The same run from the command line and from the library: one document but the wall time.
  const RobotModel m = loadRobot("sophia3");
  SimulationOptions o;
  o.controller = "wall";
  o.duration = 1.0;
  const SimulationResult r = simulateExercise(m, loadSimulationExercise("wall_5_7"), "wall_5_7", o);
  nlohmann::json lib = toJson(m, o, r);
  nlohmann::json cli = test::runJson("simulate sophia3 --controller wall --duration 1 --json");
  for (const char* k : {"wall_time", "real_time_factor"}) lib.erase(k), cli.erase(k);
  cli.erase("files");
  EXPECT_EQ(lib, cli);
  EXPECT_EQ(lib["hand"], "follow");  // the wall's subject follows the path
  EXPECT_TRUE(lib["wall"].contains("rendered_stiffness"));
}

}  // namespace
}  // namespace cablekit
