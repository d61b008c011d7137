// Dynamics benchmarks: inverse dynamics at one pose (with and without the inverse kinematics that
// feeds it), one simulator step, and one control period of the runner (10 physics steps at
// 10 kHz, sensors and a joint-space PD at 1 kHz, the hand's spring-damper). Issue 5 targets: a
// planar robot at 10 kHz physics >= 200x real time (step <= 0.5 us), a 6-cable spatial robot
// >= 50x (step <= 2 us); the real-time factor is reported as the counter "rtf" (simulated
// seconds per wall second).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "cablekit/cablekit.hpp"
#include "cablekit/dynamics/platform.hpp"
#include "cablekit/dynamics/run.hpp"
#include "cablekit/dynamics/simulator.hpp"

using namespace cablekit;

namespace {

const RobotModel& robot(const std::string& name) {
  static const RobotModel sophia = loadRobot("sophia3");
  static const RobotModel ennaiem = loadRobot("ennaiem");
  static const RobotModel cube2 = loadRobot("cube2");
  static const RobotModel spatial8 = [] {
    RobotSpec s =
        loadRobotFile(std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/spatial8.yaml").spec();
    s.gravity = Vec3(0, 0, -9.81);
    return RobotModel(s);
  }();
  if (name == "sophia3") return sophia;
  if (name == "ennaiem") return ennaiem;
  if (name == "cube2") return cube2;
  return spatial8;
}

using bench::poses;

/// Inverse dynamics w = M a + c - w_g at 256 poses; with_ik adds the rotation/structure call.
void inverseDynamicsBench(benchmark::State& state, const RobotModel& r, bool with_ik) {
  const auto xs = poses(r, 256);
  const int d = r.dof();
  std::vector<KinematicsData> kins;
  for (const Pose& x : xs) {
    kins.emplace_back(r);
    inverseKinematics(r, x, kins.back());
  }
  KinematicsData kin(r);
  Twist xi(d), a(d);
  for (int k = 0; k < d; ++k) xi[k] = 0.3 - 0.1 * k, a[k] = 1.0 + 0.2 * k;
  const Vec3 g = r.effectiveGravity();
  const Wrench w_ext = Wrench::Zero(d);
  Wrench w;
  size_t i = 0;
  for (auto _ : state) {
    const size_t j = i++ & 255;
    if (with_ik) {
      inverseKinematics(r, xs[j], kin, kStructure);
      benchmark::DoNotOptimize(inverseDynamics(r, kin, xi, a, g, w_ext, w));
    } else {
      benchmark::DoNotOptimize(inverseDynamics(r, kins[j], xi, a, g, w_ext, w));
    }
    benchmark::DoNotOptimize(w.data());
  }
}

void BM_InverseDynamics_2T(benchmark::State& s) {
  inverseDynamicsBench(s, robot("sophia3"), false);
}
void BM_InverseDynamics_1R2T(benchmark::State& s) {
  inverseDynamicsBench(s, robot("ennaiem"), false);
}
void BM_InverseDynamics_3R3T(benchmark::State& s) {
  inverseDynamicsBench(s, robot("spatial8"), false);
}
void BM_InverseDynamicsWithIK_1R2T(benchmark::State& s) {
  inverseDynamicsBench(s, robot("ennaiem"), true);
}
void BM_InverseDynamicsWithIK_3R3T_8cables(benchmark::State& s) {
  inverseDynamicsBench(s, robot("spatial8"), true);
}

/// One simulator step with servo-held motors around pretensioned cables (the platform moves).
void stepBench(benchmark::State& state, const RobotModel& r) {
  const int n = r.numCables(), d = r.dof();
  Simulator sim(r);
  sim.reset(r.home(), CableVector::Constant(n, 5.0));
  const CableVector q_ref = sim.state().motor_angle;
  CableVector tau(n);
  const Wrench w_ext = Wrench::Zero(d);
  // Motor PD of 300 rad/s bandwidth on each drum with the holding torque as feed-forward.
  CableVector ff(n), kp(n), kd(n);
  for (int i = 0; i < n; ++i) {
    const double G = r.cable(i).winch.gear_ratio, I = sim.drumInertia(i);
    ff[i] = 5.0 * sim.drumRadius(i) / G, kp[i] = I * 9e4 / (G * G), kd[i] = 2 * I * 300 / (G * G);
  }
  SimulatorState start = sim.state();
  start.pose[0] += 2e-3;  // off equilibrium, so the platform moves
  sim.setState(start);
  long steps = 0;
  for (auto _ : state) {
    for (int i = 0; i < n; ++i)
      tau[i] = ff[i] + kp[i] * (sim.state().motor_angle[i] - q_ref[i]) +
               kd[i] * sim.state().motor_speed[i];
    if (sim.step(tau, w_ext) != SimulatorStatus::Ok) {
      state.SkipWithError("simulator step failed");
      break;
    }
    ++steps;
  }
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(steps) * sim.options().time_step,
                                             benchmark::Counter::kIsRate);
}

void BM_SimulatorStep_2T_3cables(benchmark::State& s) {
  stepBench(s, robot("sophia3"));
}
void BM_SimulatorStep_1R2T_4cables(benchmark::State& s) {
  stepBench(s, robot("ennaiem"));
}
void BM_SimulatorStep_3R3T_6cables(benchmark::State& s) {
  stepBench(s, robot("cube2"));
}
void BM_SimulatorStep_3R3T_8cables(benchmark::State& s) {
  stepBench(s, robot("spatial8"));
}

/// The runner for one control period per iteration: sensors sampled, a PD on the encoder angles
/// and their backward-difference speeds writes torques (or PWM duties for CUBE^2's gear-motors),
/// held for 10 physics steps while the hand pulls toward a point 1 cm from home.
void runnerBench(benchmark::State& state, const RobotModel& r, DriveMode mode) {
  const int n = r.numCables();
  SimulatorOptions so;
  so.cable_damping_time = 1e-3;
  if (mode == DriveMode::Voltage) so.winch_inertia_if_unknown = 5e-3;
  Simulator sim(r, so);
  sim.reset(r.home(), CableVector::Constant(n, 5.0));
  const CableVector q_ref = sim.state().motor_angle;
  CableVector ff(n), kp(n), kd(n);
  const DcMotor& dc = so.dc_motor;
  for (int i = 0; i < n; ++i) {
    const double G = r.cable(i).winch.gear_ratio, I = sim.drumInertia(i);
    if (mode == DriveMode::Torque) {
      ff[i] = 5.0 * sim.drumRadius(i) / G, kp[i] = I * 1e4 / (G * G), kd[i] = 2 * I * 100 / (G * G);
    } else {
      ff[i] =
          5.0 * sim.drumRadius(i) * dc.resistance / (G * dc.torque_constant * dc.supply_voltage);
      kp[i] = 0.002, kd[i] = 0.0;
    }
  }
  SensorOptions sen;
  sen.counts_per_turn_if_unknown = 64;
  HandOptions hand;
  hand.type = HandOptions::Type::SpringDamper;
  hand.target = r.home();
  hand.target[0] += 0.01;
  Runner run(sim, RunOptions{}, sen, hand);
  const auto pd = [&](const SensorReadings& in, DriveCommand& out) {
    out.mode = mode;
    for (int i = 0; i < n; ++i)
      out.value[i] = ff[i] + kp[i] * (in.motor_angle[i] - q_ref[i]) + kd[i] * in.motor_speed[i];
  };
  long cycles = 0;
  for (auto _ : state) {
    if (run.cycle(pd) != SimulatorStatus::Ok) {
      state.SkipWithError("runner cycle failed");
      break;
    }
    ++cycles;
  }
  state.counters["rtf"] =
      benchmark::Counter(static_cast<double>(cycles) * 1e-3, benchmark::Counter::kIsRate);
}

void BM_Runner_2T_3cables(benchmark::State& s) {
  runnerBench(s, robot("sophia3"), DriveMode::Torque);
}
void BM_Runner_1R2T_4cables(benchmark::State& s) {
  runnerBench(s, robot("ennaiem"), DriveMode::Torque);
}
void BM_Runner_3R3T_6cables_voltage(benchmark::State& s) {
  runnerBench(s, robot("cube2"), DriveMode::Voltage);
}

}  // namespace

BENCHMARK(BM_InverseDynamics_2T);
BENCHMARK(BM_InverseDynamics_1R2T);
BENCHMARK(BM_InverseDynamics_3R3T);
BENCHMARK(BM_InverseDynamicsWithIK_1R2T);
BENCHMARK(BM_InverseDynamicsWithIK_3R3T_8cables);
BENCHMARK(BM_SimulatorStep_2T_3cables);
BENCHMARK(BM_SimulatorStep_1R2T_4cables);
BENCHMARK(BM_SimulatorStep_3R3T_6cables);
BENCHMARK(BM_SimulatorStep_3R3T_8cables);
BENCHMARK(BM_Runner_2T_3cables);
BENCHMARK(BM_Runner_1R2T_4cables);
BENCHMARK(BM_Runner_3R3T_6cables_voltage);
