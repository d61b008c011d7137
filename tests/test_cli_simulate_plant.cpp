// cablekit simulate's plant does not depend on the controller (docs/simulate.md): one cable
// damping time and winch friction per robot and physics step, 40 ms where the explicit damping
// term is stable (tau omega^2 h < 1/2) and the bound where it is not; with it the force
// controller runs on Ennaiem's robot, where 40 ms had made the simulation diverge.
#include <gtest/gtest.h>

#include <string>

#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/session/runner_backend.hpp"
#include "cli_run.hpp"

using cablekit::test::run;
using cablekit::test::runJson;

TEST(CliSimulatePlant, SameDampingAndFrictionWhoeverControls) {
  for (const char* robot : {"sophia3 --exercise polygon_sophia3",
                            "cube2 --exercise "
                            "cube2_shoulder_flexion"}) {
    const std::string cmd = std::string("simulate ") + robot + " --duration 0.01 --json";
    const auto joint = runJson(cmd);
    const auto force = runJson(cmd + " --controller force");
    EXPECT_EQ(joint["cable_damping_time"], force["cable_damping_time"]) << robot;
    EXPECT_EQ(joint["viscous_friction"].get<double>(), 1e-4) << robot;
    EXPECT_EQ(force["viscous_friction"].get<double>(), 1e-4) << robot;
  }
  const auto set = runJson(
      "simulate sophia3 --exercise polygon_sophia3 --duration 0.01 --json --cable-damping 0.002 "
      "--friction 0");
  EXPECT_EQ(set["cable_damping_time"].get<double>(), 0.002);
  EXPECT_EQ(set["viscous_friction"].get<double>(), 0.0);
  const auto r = run("simulate sophia3 --exercise polygon_sophia3 --cable-damping -1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--cable-damping -1"), std::string::npos) << r.out;
}

TEST(CliSimulatePlant, DampingIsFortyMillisecondsOrTheStabilityBound) {
  using namespace cablekit;
  // Sophia-3's stiffest cable-drum mode allows 40 ms at 10 kHz; CUBE^2's does not: there the
  // damping time is the bound itself, tau omega^2 h = 1/2.
  EXPECT_EQ(plantOptions(loadRobot("sophia3")).cable_damping_time, 4e-2);
  const RobotModel m = loadRobot("cube2");
  const SimulatorOptions o = plantOptions(m);
  SimulatorOptions undamped = o;
  undamped.cable_damping_time = 0;
  Simulator sim(m, undamped);
  CableVector f(m.numCables());
  for (int i = 0; i < f.size(); ++i) f[i] = m.cable(i).f_min;
  sim.reset(m.home(), f, m.homeBlocks());
  const double wh = sim.stiffestModeTimesStep(), h = o.time_step;
  EXPECT_LT(o.cable_damping_time, 4e-2);
  EXPECT_NEAR(o.cable_damping_time * (wh / h) * (wh / h) * h, 0.5, 1e-12);
  EXPECT_EQ(o.viscous_friction, 1e-4);
}

TEST(CliSimulatePlant, ForceControlRunsOnEnnaiemsRobot) {
  // With the 40 ms of the former force-control plant, above Ennaiem's stability bound (3.98 ms at
  // 10 kHz), this run diverged (inverse kinematics failed at 1.38 s, 222 mm RMS); with the bound
  // it follows the figure-eight within 0.1 mm (measured RMS 0.024 mm, max 0.062 mm).
  const auto j = runJson(
      "simulate ennaiem --controller force --exercise ennaiem_figure8 "
      "--duration 2 --json");
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_NEAR(j["simulated_time"].get<double>(), 2.0, 1e-9);
  EXPECT_LT(j["tracking"]["position"]["rms"].get<double>(), 0.1e-3);
  EXPECT_LT(j["cable_damping_time"].get<double>(), 4e-2);
}
