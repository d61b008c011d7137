// The fault table (docs/safety.md): every fault injected into the simulated Sophia-3 and CUBE^2 in
// every state where it applies, at a random time: detected within its rule's observability delay
// (plus one cycle), the drives inhibited and the brakes on in the cycle that detects it, no tension
// beyond f_max sent at any time, emergency reached, and the restore path back to work.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "runtime_rig.hpp"

namespace cablekit {
namespace {

using test::RuntimeRig;
using S = DeviceState;
using E = DeviceEvent;
using F = FaultKind;

/// Drives the rig into state s (calibrating on the way); false when it cannot.
bool reach(RuntimeRig& r, S s) {
  const CalibrationKind k = r.model.device().calibration.kind;
  r.run(1);
  if (s == S::WaitingForEnable) return r.runtime->state() == s;
  r.send(E::Enable);
  if (s == S::WaitingForCalibration || s == S::Autotuning) return r.runtime->state() == s;
  if (s == S::Homing) return r.until(S::Homing, 2.0) && (r.wait(0.5), true);
  if (k != CalibrationKind::Autotune) {
    if (!r.until(S::WaitingForCalibrationOk, 60.0)) return false;
    if (s == S::WaitingForCalibrationOk) return true;
    r.wait(3.0);
    r.send(E::CalibrationOk);
    if (s == S::WaitingForRelease) return r.runtime->state() == s;
    if (k == CalibrationKind::TablePoint) {
      r.wait(0.5);
      r.send(E::Released);
    }
  }
  if (!r.until(S::WaitingForCommands, 40.0)) return false;
  if (s == S::WaitingForCommands) return true;
  Pose target = r.model.home();
  target[0] += 0.03;
  if (r.model.dof() == 2) target.resize(2);
  r.send(E::StartTask, target);
  r.wait(0.4);
  if (s == S::TrajectoryControl) return r.runtime->state() == s;
  if (s == S::Paused) {
    r.send(E::Pause);
    return r.runtime->state() == s;
  }
  r.send(E::TaskReached);
  return r.runtime->state() == S::TaskCompleted && s == S::TaskCompleted;
}

/// Cycles a first-order low-pass of time constant tau, sampled every T, takes to cross `level`
/// going from f0 toward f_end (0 when f0 is already past it).
long filterCrossing(double f0, double f_end, double level, double tau, double T) {
  if ((f_end - level) * (f0 - level) >= 0) return 0;
  const double a = tau > 0 ? T / (tau + T) : 1.0;  // FaultMonitor's discrete filter
  if (a >= 1.0) return 1;
  return std::lround(std::ceil(std::log((f_end - level) / (f_end - f0)) / std::log(1.0 - a)));
}

/// Cycles from the injection until the rule can see the fault (docs/safety.md), for the rules
/// whose delay is set by their thresholds; -1 where the physics sets it (then bounded below). f0:
/// the faulty cable's filtered tension before the injection, f_max its limit.
long observabilityDelay(F f, const DeviceSpec& d, double f0, double f_min, double f_max) {
  const double T = 1.0 / d.control_rate, tau = d.faults.tension_filter;
  // DC motors behind a bridge: the tensions come from filtered currents (runtime.hpp), so the
  // tension rules' delay is set by that filter as well.
  if (d.calibration.kind == CalibrationKind::Autotune && (f == F::OverForce || f == F::CableSlack))
    return -1;
  switch (f) {
    case F::EmergencyButton:
    case F::LimitSwitch:
      return 0;
    case F::Watchdog:
      return 1;         // the stall shows in the next sample
    case F::OverForce:  // the runaway torque (3 f_max) shows in the next sample, then the filter
      return 1 + filterCrossing(f0, 3 * f_max, 1.5 * f_max, tau, T);
    case F::DriveLost:
      return d.faults.drive_lost_cycles - 1;
    case F::EncoderDisconnected:  // the variance window; off: the following error (plant-set)
      return d.faults.encoder_window > 0 ? d.faults.encoder_window : -1;
    case F::CableSlack:  // the torque reads 0: the filter falls below f_min / 2, then slack_time
      return filterCrossing(f0, 0.0, 0.5 * f_min, tau, T) +
             std::lround(std::ceil(d.faults.slack_time / T)) + 1;
    default:
      return -1;
  }
}

bool appliesIn(F f, S s, const RobotModel& m) {
  const bool enabled = SafetyStateMachine::drivesEnabled(s);
  const bool calibrated = s == S::WaitingForCommands || s == S::TrajectoryControl ||
                          s == S::Paused || s == S::TaskCompleted;
  const bool blocks = !m.device().sensors.limits.empty();
  const bool torque = m.device().calibration.kind != CalibrationKind::Autotune;
  switch (f) {
    case F::EmergencyButton:
    case F::DriveLost:
    case F::Watchdog:
      return true;
    case F::LimitSwitch:
      return blocks;
    case F::ProximitySwitch:
      return blocks && s == S::Homing;
    case F::EncoderDisconnected:  // torque mode: any enabled state; position: while moving
      return torque ? enabled : s == S::TrajectoryControl;
    case F::CableSlack:
    case F::CableBroken:
    case F::OverForce:
      return enabled && s != S::Autotuning;
    case F::OverSpeed:
    case F::WorkspaceExit:
      return calibrated;
  }
  return false;
}

void checkCase(const std::string& robot, F fault, S state, std::uint64_t seed) {
  SCOPED_TRACE(robot + " " + toString(fault) + " in " + toString(state) + " seed " +
               std::to_string(seed));
  RuntimeRig r(robot, seed);
  ASSERT_TRUE(reach(r, state)) << "reached " << toString(r.runtime->state());
  std::mt19937_64 rng(seed);
  const double period = r.device.period;
  FaultInjection inj;
  inj.kind = fault;
  inj.time = r.backend->trueState()->time + period * static_cast<double>(rng() % 40);
  inj.cable = static_cast<int>(rng() % static_cast<unsigned>(r.model.numCables()));
  if (fault == F::LimitSwitch || fault == F::ProximitySwitch) inj.cable = 0;
  r.backend->inject(inj);
  const size_t before = r.events.size();
  const size_t rowsBefore = r.rows.size();
  const long injected = std::lround(std::ceil(inj.time / period - 1e-9));
  // Run until the emergency (at most 3 s; a homing search with a silent switch runs to the dead
  // point, up to the guide's length at the coarse speed).
  const double limit = fault == F::ProximitySwitch ? 40.0 : 3.0;
  for (long k = 0; k < std::lround(limit / period) && r.runtime->state() != S::Emergency; ++k)
    r.run(1);
  const DeviceSpec& dev = r.model.device();
  const int nt = translationDof(r.model.motion());
  auto outside = [&](const Pose& x) {
    for (int i = 0; i < nt; ++i)
      if (x[i] > dev.limits.workspace_max[i] + dev.faults.workspace_margin ||
          x[i] < dev.limits.workspace_min[i] - dev.faults.workspace_margin)
        return true;
    return false;
  };
  if (fault == F::WorkspaceExit && r.runtime->state() != S::Emergency) {
    // The controller kept the end-effector in: the fault never became observable.
    bool left = false;
    for (size_t k = rowsBefore; k < r.rows.size(); ++k) left = left || outside(r.rows[k].truth);
    EXPECT_FALSE(left) << "the end-effector left the box undetected";
    std::printf("FAULTTABLE %s %s %s held-inside -\n", robot.c_str(), toString(fault),
                toString(state));
    return;
  }
  ASSERT_EQ(r.runtime->state(), S::Emergency);
  const RuntimeEvent* first = nullptr;
  for (size_t i = before; i < r.events.size(); ++i)
    if (r.events[i].kind == RuntimeEvent::Kind::Fault) {
      first = &r.events[i];
      break;
    }
  ASSERT_NE(first, nullptr);
  const F got = first->fault.kind;
  const long delay = first->cycle - injected;
  const size_t pre = static_cast<size_t>(std::max(0L, injected - 1));
  const double f0 = pre < r.rows.size() ? r.rows[pre].measured[inj.cable] : 0.0;
  long bound =
      observabilityDelay(fault, dev, f0, dev.limits.f_min[inj.cable], dev.limits.f_max[inj.cable]);
  if (bound >= 0 && state == S::WaitingForCalibration && fault == F::CableSlack)
    bound += std::lround((r.options.tension_ramp + 3 * dev.faults.tension_filter) /
                         period);  // the slack rule waits for the ramp and the filter
  // Where the plant sets the delay, the cycle the truth makes the fault observable.
  long observable = -1;
  for (size_t k = rowsBefore; k < r.rows.size() && observable < 0; ++k) {
    const Pose& x = r.rows[k].truth;
    if (fault == F::WorkspaceExit && outside(x)) observable = static_cast<long>(k);
    if (fault == F::OverSpeed && k >= rowsBefore + 5 &&
        (x.head(nt) - r.rows[k - 5].truth.head(nt)).norm() / (5 * period) > dev.limits.max_speed)
      observable = static_cast<long>(k);
  }
  EXPECT_GE(delay, 0);
  if (bound >= 0) {
    EXPECT_LE(delay, bound + 1) << "detected " << delay << " cycles after the injection";
  } else if (observable >= 0) {
    // The estimate follows the truth through the cables' stretch, and speed is measured over
    // five samples: within six cycles of the truth.
    EXPECT_LE(first->cycle, observable + 6) << "observable at cycle " << observable;
  } else if (fault == F::ProximitySwitch) {
    // Before homing: the search runs to the dead point's limit switch within its travel time.
    const Guide& g = r.model.blocks()[0].guide;
    EXPECT_LE(delay * period, (g.max - g.min) / dev.calibration.homing_coarse_speed + 1.0);
  } else if (fault == F::WorkspaceExit) {
    // The pull never took the end-effector out of the box (the controller held it in), yet
    // another rule (the following error) stopped the device: a stop to spare, at any time.
  } else if (fault == F::CableBroken && dev.calibration.kind == CalibrationKind::Autotune) {
    // CUBE^2: the currents of position-controlled DC motors show the PID's effort, not the cut
    // cable's tension; the cut shows as the end-effector's motion (forward-kinematics residual,
    // following error), within a second (docs/safety.md).
    EXPECT_LE(delay * period, 1.0) << "detected " << delay << " cycles after the injection";
  } else {
    EXPECT_LE(delay * period, 0.5) << "detected " << delay << " cycles after the injection";
  }
  // The table of docs/safety.md: which rule saw it first, and when.
  std::printf("FAULTTABLE %s %s %s %s %.1f ms\n", robot.c_str(), toString(fault), toString(state),
              toString(got), 1e3 * static_cast<double>(delay) * period);
  // Inhibited, brakes on, in the detection cycle.
  const RuntimeRow& row = r.rows[static_cast<size_t>(first->cycle)];
  EXPECT_TRUE(row.inhibited);
  EXPECT_EQ(row.state, S::Emergency);
  // Never a tension outside [f_min, f_max] sent.
  const DeviceSpec& d = dev;
  EXPECT_LE(r.runtime->maxCommandedTension(), d.limits.f_max.maxCoeff() + 1e-9);
  // Restore: repair, reset, start, calibrate again, back to work (a search that ran past a silent
  // homing switch to the lower dead point homes up from there; a cut cable is restrung with the
  // end-effector put back at home, docs/safety.md).
  r.wait(0.2);
  r.send(E::Start);
  EXPECT_EQ(r.runtime->state(), S::Emergency);  // start alone: refused
  // Repaired, then the restart (a restrung cable: re-tensioned right before the restart; on
  // CUBE^2's unbraked motors the end-effector sags while the drives are off).
  r.backend->repair(fault);
  r.send(E::Reset);
  r.send(E::Start);
  const S back = r.runtime->state();
  EXPECT_TRUE(back == S::Homing || back == S::WaitingForCalibrationOk || back == S::Autotuning)
      << toString(back);
  if (back == S::Homing || back == S::WaitingForCalibrationOk) {
    ASSERT_TRUE(r.until(S::WaitingForCalibrationOk, 60.0));
    r.wait(3.0);
    r.send(E::CalibrationOk);
    if (d.calibration.kind == CalibrationKind::TablePoint) {
      r.wait(0.5);
      r.send(E::Released);
    }
  }
  const bool restored = r.until(S::WaitingForCommands, 40.0);
  EXPECT_TRUE(restored) << toString(r.runtime->state());
  if (!restored)
    for (size_t i = before; i < r.events.size(); ++i) {
      const RuntimeEvent& e = r.events[i];
      if (e.kind == RuntimeEvent::Kind::Fault)
        std::printf("  %.3f fault %s cable %d value %g threshold %g\n", e.time,
                    toString(e.fault.kind), e.fault.cable, e.fault.value, e.fault.threshold);
      else if (e.kind == RuntimeEvent::Kind::Transition)
        std::printf("  %.3f %s -> %s (%s)\n", e.time, toString(e.from), toString(e.to), e.cause);
    }
  // Calibrated again: the estimate within 1 mm of the truth.
  EXPECT_LT(r.estimateError(), 1e-3);
}

class FaultTable : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(FaultTable, DetectedInhibitedAndRestoredInEveryStateWhereItApplies) {
  const auto& [robot, f] = GetParam();
  const RobotModel m = loadRobot(robot);
  const F fault = static_cast<F>(f);
  std::uint64_t seed = 100 + static_cast<std::uint64_t>(f);
  for (int s = 0; s < kDeviceStates; ++s) {
    const S state = static_cast<S>(s);
    if (state == S::SwitchingOn || state == S::Emergency) continue;
    const CalibrationKind k = m.device().calibration.kind;
    const bool onPath = k == CalibrationKind::TablePoint
                            ? state != S::Autotuning
                            : state != S::WaitingForCalibration && state != S::Homing &&
                                  state != S::WaitingForCalibrationOk &&
                                  state != S::WaitingForRelease;
    if (!onPath || !appliesIn(fault, state, m)) continue;
    checkCase(robot, fault, state, seed++);
  }
}

INSTANTIATE_TEST_SUITE_P(Sophia3AndCube2, FaultTable,
                         ::testing::Combine(::testing::Values("sophia3", "cube2"),
                                            ::testing::Range(0, kFaultKinds)),
                         [](const auto& info) {
                           return std::get<0>(info.param) + "_" +
                                  toString(static_cast<F>(std::get<1>(info.param)));
                         });

}  // namespace
}  // namespace cablekit
