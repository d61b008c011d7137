// The virtual-wall experiment of thesis 5.7 in closed loop on the simulated Sophia-3: a hand moves
// the end-effector along the 100 mm path from x2 = (85, 0) mm to x1 = (-15, 0) mm in 4.8 s, into
// the wall bounded by the line at 2 pi / 3 through the origin (k = 10 N/mm); torque-mode control
// at 1 kHz (pose from the motor angles, wall force, tensions, saturation, torques) on 10 kHz
// physics. Checked: the qualitative behaviour of Figs 5.17-5.18 with and without scaling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "cablekit/control/drives.hpp"
#include "cablekit/control/force_control.hpp"
#include "cablekit/control/force_field.hpp"
#include "cablekit/control/pose_estimator.hpp"
#include "cablekit/control/wall_experiment.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

/// Figures of one run.
struct WallRun {
  double free_max_force = 0;         ///< Largest |A f| (simulated) before the wall (N).
  double free_min_tension = 1e9;     ///< Smallest simulated tension before the wall (N).
  double unsat_max_angle_error = 0;  ///< Inside, not saturated: largest |phi - pi/6| (rad).
  double sat_mean_angle_error = 0;   ///< Inside and saturated: mean (phi - pi/6) (rad).
  double sat_mean_ratio = 0;         ///< Inside and saturated: mean |F| / |F_id|.
  double max_tension = 0;            ///< Largest simulated tension (N).
  double max_pose_error = 0;         ///< Largest |estimated - true| pose (m).
  double max_ideal_tension = 0;      ///< Largest tension of F_id without f_max (N).
  int saturated_samples = 0;
  int stale_poses = 0;  ///< Control cycles whose forward kinematics was not accepted.
  int unsaturated_wall_samples = 0;
};

WallRun runWallExperiment(SaturationMode mode, bool elongation_compensation = true) {
  const RobotModel model = loadRobot("sophia3");
  const DriveMap drives(model);
  const WallExperiment ex;  // path, wall, bounds and hand of thesis 5.7 (wall_experiment.hpp)
  ForceController force(model, drives, ex.forceOptions(mode, 3));
  PoseEstimatorOptions po;
  po.elongation_compensation = elongation_compensation;
  PoseEstimator estimator(model, drives, po);

  SimulatorOptions so;
  so.cable_damping_time = 4e-2;  // damps the cable-drum modes of the torque-driven winches
  so.viscous_friction = 1e-4;
  Simulator sim(model, so);
  Pose p0(2);
  p0 << ex.from.x(), ex.from.y();
  ForceCommand cmd;
  force.cycle(p0, model.homeBlocks(), Wrench::Zero(2), 0.0, cmd);
  sim.reset(p0, cmd.f);
  estimator.reset(p0);

  // The hand: a stiff spring-damper to a point moving along the path (minimum jerk, 4.8 s), then
  // held 0.5 s at x1 (WallExperiment::handForce).
  const int steps_per_control = 10;  // 10 kHz physics, 1 kHz control
  WallRun r;
  WallStatistics stats(ex.f_max);
  CableVector tau = cmd.torque;
  for (int k = 0; sim.state().time < ex.move_time + ex.hold_time; ++k) {
    if (k % steps_per_control == 0) {
      Pose x;
      // Pose from the motor angles, stretched by the commanded tensions (thesis footnote 9); when
      // the lengths disagree by > 1 mm RMS (tension transients) the last pose is kept.
      if (estimator.estimate(sim.state().motor_angle, cmd.f, model.homeBlocks(), x) !=
          ForwardStatus::Converged)
        ++r.stale_poses;
      r.max_pose_error = std::max(r.max_pose_error, (x - sim.state().pose).norm());
      FieldOutput field;
      ex.wall.evaluate(Vec2(x[0], x[1]), Vec2::Zero(), field);
      const ForceControlStatus st = force.cycle(
          x, model.homeBlocks(), planarForceWrench(model.motion(), field.force), 0.0, cmd);
      EXPECT_NE(st, ForceControlStatus::Infeasible);
      tau = cmd.torque;
      // What the cables exert now (the simulator's tensions), against the wall force.
      const SimulatorOutputs& out = sim.outputs();
      const Wrench& F = out.cable_wrench;
      r.max_tension = std::max(r.max_tension, out.tension.maxCoeff());
      if (field.distance <= 0 && x[0] > 0.005) {
        r.free_max_force = std::max(r.free_max_force, F.norm());
        r.free_min_tension = std::min(r.free_min_tension, out.tension.minCoeff());
      }
      stats.add({field.force, Vec2(F[0], F[1]), field.distance, cmd.f_ideal.maxCoeff()});
    }
    const double t = sim.state().time;
    const Vec2 p(sim.state().pose[0], sim.state().pose[1]);
    const Vec2 v(sim.state().twist[0], sim.state().twist[1]);
    const SimulatorStatus ss =
        sim.step(tau, planarForceWrench(model.motion(), ex.handForce(t, p, v)));
    if (ss != SimulatorStatus::Ok) {
      ADD_FAILURE() << "simulator: " << toString(ss) << " at t = " << t;
      break;
    }
  }
  r.saturated_samples = stats.saturatedSamples();
  r.unsaturated_wall_samples = stats.unsaturatedSamples();
  r.unsat_max_angle_error = stats.unsaturatedMaxAngleError();
  r.sat_mean_angle_error = stats.saturatedMeanAngleError();
  r.sat_mean_ratio = stats.saturatedMeanRatio();
  r.max_ideal_tension = stats.maxIdealTension();
  return r;
}

}  // namespace

TEST(ControlWallExperiment, ScalingKeepsTheForceDirectionClampingDoesNot) {
  const WallRun clamp = runWallExperiment(SaturationMode::Clamp);
  const WallRun scale = runWallExperiment(SaturationMode::ScaleAboutBase);
  for (const WallRun* r : {&clamp, &scale}) {
    // Fig. 5.18 upper: before the wall F = 0 with taut cables (f >= f_min up to the dynamics).
    EXPECT_LT(r->free_max_force, 1.0);
    EXPECT_GT(r->free_min_tension, 3.0);
    // Inside the wall, below saturation: F orthogonal to the boundary, phi = pi / 6.
    EXPECT_GT(r->unsaturated_wall_samples, 50);
    EXPECT_LT(r->unsat_max_angle_error, 0.02);
    // The required force saturates a cable (Fig. 5.17, dashed ideal tensions above f_max).
    EXPECT_GT(r->saturated_samples, 100);
    EXPECT_GT(r->max_ideal_tension, 110.0);
    // Pose from the motor angles with the elongation compensation: within 3 mm throughout (the
    // commanded tensions lag the simulated ones; the simulator's linear law differs from the
    // logarithmic one of (5.21) by 0.8 mm on a 0.6 m cable at 100 N).
    EXPECT_LT(r->max_pose_error, 3e-3);
    EXPECT_LT(r->stale_poses, 1500);  // of 5300 cycles
  }
  // Uncontrolled saturation: smaller force, turned away from pi / 6 (F_sat of Fig. 5.18).
  EXPECT_LT(clamp.sat_mean_ratio, 0.97);
  EXPECT_GT(std::abs(clamp.sat_mean_angle_error), 0.01);
  // Scaling: the direction is kept (Fig. 5.18 lower), the magnitude reduced, tensions <= f_max.
  EXPECT_LT(std::abs(scale.sat_mean_angle_error), 0.004);
  EXPECT_LT(std::abs(scale.sat_mean_angle_error), 0.25 * std::abs(clamp.sat_mean_angle_error));
  EXPECT_LT(scale.sat_mean_ratio, 0.97);
  EXPECT_LT(scale.max_tension, 103.0);  // simulated tensions: f_max up to the dynamics
  RecordProperty("clamp_angle_error_deg",
                 std::to_string(clamp.sat_mean_angle_error * 180 / std::numbers::pi));
  RecordProperty("scale_angle_error_deg",
                 std::to_string(scale.sat_mean_angle_error * 180 / std::numbers::pi));
  std::printf(
      "clamp: angle %+.3f deg ratio %.3f max f %.1f N (ideal %.1f N), %d samples; pose err %.2f "
      "mm, %d stale\n",
      clamp.sat_mean_angle_error * 180 / std::numbers::pi, clamp.sat_mean_ratio, clamp.max_tension,
      clamp.max_ideal_tension, clamp.saturated_samples, clamp.max_pose_error * 1e3,
      clamp.stale_poses);
  std::printf("scale: angle %+.3f deg ratio %.3f max f %.1f N, %d samples; unsat err %.3f deg\n",
              scale.sat_mean_angle_error * 180 / std::numbers::pi, scale.sat_mean_ratio,
              scale.max_tension, scale.saturated_samples,
              scale.unsat_max_angle_error * 180 / std::numbers::pi);
}

TEST(ControlWallExperiment, WithoutElongationCompensationThePoseIsOffByTheStretch) {
  const WallRun raw = runWallExperiment(SaturationMode::ScaleAboutBase, false);
  EXPECT_GT(raw.max_pose_error, 5e-3);  // tens of N on EA = 1960 N cables: millimetres
}
