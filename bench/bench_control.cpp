// Control benchmarks: one torque-mode control cycle of Sophia-3 (pose from the motor angles with
// elongation compensation, force field, minimum-norm tensions, saturation scaling, torques) and one
// joint-space cycle of Ennaiem's robot. Issue 5 target: the torque-mode cycle <= 5 us.
#include <benchmark/benchmark.h>

#include <vector>

#include "cablekit/cablekit.hpp"
#include "cablekit/control/drives.hpp"
#include "cablekit/control/force_control.hpp"
#include "cablekit/control/force_field.hpp"
#include "cablekit/control/joint_pid.hpp"
#include "cablekit/control/pose_estimator.hpp"
#include "cablekit/kinematics/elongation.hpp"

using namespace cablekit;

namespace {

/// Motor angles and tensions of Sophia-3 along the 5.7 reaching path (85 mm to -15 mm, y = 0),
/// computed with the controller itself so that the wall saturates cable 1 at the end.
struct Samples {
  std::vector<CableVector> q, f;
};

Samples section57Samples(const RobotModel& m, const DriveMap& d, ForceController& fc, int n) {
  Samples s;
  KinematicsData k(m);
  VirtualWall wall;
  for (int i = 0; i < n; ++i) {
    Pose x(2);
    x << 0.085 - 0.1 * i / (n - 1), 0.0;
    FieldOutput fo;
    wall.evaluate(Vec2(x[0], x[1]), Vec2::Zero(), fo);
    ForceCommand c;
    fc.cycle(x, m.homeBlocks(), planarForceWrench(m.motion(), fo.force), 0.0, c);
    inverseKinematics(m, x, k, kLengthsOnly);
    CableVector q(3);
    for (int j = 0; j < 3; ++j)
      q[j] = d.motorAngle(j, cableRestLength(m.cable(j), k.length[j], c.f[j]));
    s.q.push_back(q), s.f.push_back(c.f);
  }
  return s;
}

template <bool Tunnel>
void torqueModeCycle(benchmark::State& state, PoseEstimatorMethod method) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  ForceControlOptions fo;
  fo.f_min = CableVector::Constant(3, 5.0), fo.f_max = CableVector::Constant(3, 100.0);
  ForceController fc(m, d, fo);
  PoseEstimatorOptions po;
  po.method = method;
  PoseEstimator est(m, d, po);
  const Samples s = section57Samples(m, d, fc, 101);
  VirtualWall wall;
  ForceTunnelParameters tp;
  EllipticalForceTunnel tunnel(tp);
  tunnel.startTask(Vec2(0.085, 0), Vec2(-0.015, 0));
  Pose x(2);
  x << 0.085, 0.0;
  est.reset(x);
  ForceCommand cmd;
  FieldOutput field;
  size_t i = 0, dir = 1;
  int scaled = 0;
  for (auto _ : state) {
    est.estimate(s.q[i], s.f[i], m.homeBlocks(), x);  // 5.6.1-5.6.2
    if constexpr (Tunnel) {
      tunnel.update(1e-3, Vec2(x[0], x[1]), field);  // 5.6.4
    } else {
      wall.evaluate(Vec2(x[0], x[1]), Vec2::Zero(), field);  // 5.7
    }
    const ForceControlStatus st =
        fc.cycle(x, m.homeBlocks(), planarForceWrench(m.motion(), field.force), 0.2, cmd);
    scaled += st == ForceControlStatus::Scaled;
    benchmark::DoNotOptimize(cmd.torque.data());
    // Walk back and forth along the path so the warm start moves as in a real loop.
    if (i + dir >= s.q.size() || (dir == static_cast<size_t>(-1) && i == 0)) dir = -dir;
    i += dir;
  }
  state.counters["scaled_fraction"] =
      benchmark::Counter(static_cast<double>(scaled) / static_cast<double>(state.iterations()));
}

void BM_Control_TorqueMode_Sophia3_Wall_LM(benchmark::State& st) {
  torqueModeCycle<false>(st, PoseEstimatorMethod::LevenbergMarquardt);
}
void BM_Control_TorqueMode_Sophia3_Wall_Involute(benchmark::State& st) {
  torqueModeCycle<false>(st, PoseEstimatorMethod::Involute);
}
void BM_Control_TorqueMode_Sophia3_Tunnel_LM(benchmark::State& st) {
  torqueModeCycle<true>(st, PoseEstimatorMethod::LevenbergMarquardt);
}

void BM_Control_JointPid_Ennaiem_FigureEight(benchmark::State& state) {
  const RobotModel m = loadRobot("ennaiem");
  const DriveMap d(m);
  JointControlOptions jo;
  jo.gains.kp = 1.0, jo.gains.ki = 1.0, jo.gains.kd = 0.01;
  JointPositionController ctl(m, d, jo);
  const Trajectory traj = figureEight();
  TrajectoryState ref;
  JointCommand cmd;
  const CableVector q = CableVector::Zero(4), qd = CableVector::Zero(4);
  double t = 0;
  int hint = 0;
  for (auto _ : state) {
    traj.evaluate(t, ref, hint);
    ctl.cycle(ref, m.homeBlocks(), 0.0, q, qd, 1e-3, cmd);  // IK, inverse dynamics, tensions, PID
    benchmark::DoNotOptimize(cmd.torque.data());
    t += 1e-3;
    if (t > traj.endTime()) t = 0, hint = 0;
  }
}

void BM_Control_EllipseDistance(benchmark::State& state) {
  const Ellipse e = Ellipse::fromFoci(Vec2(0, 0), Vec2(0.1, 0.02), 0.02);
  double a = 0;
  for (auto _ : state) {
    a += 0.001;
    const Vec2 p(0.05 + 0.08 * std::cos(a), 0.01 + 0.05 * std::sin(3 * a));
    benchmark::DoNotOptimize(nearestPointOnEllipse(e, p).distance);
  }
}

}  // namespace

BENCHMARK(BM_Control_TorqueMode_Sophia3_Wall_LM);
BENCHMARK(BM_Control_TorqueMode_Sophia3_Wall_Involute);
BENCHMARK(BM_Control_TorqueMode_Sophia3_Tunnel_LM);
BENCHMARK(BM_Control_JointPid_Ennaiem_FigureEight);
BENCHMARK(BM_Control_EllipseDistance);
