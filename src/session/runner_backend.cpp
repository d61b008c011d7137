// The Runner's simulated robot behind the drive interface (runner_backend.hpp).
#include "cablekit/session/runner_backend.hpp"

#include <algorithm>
#include <cmath>

#include "cablekit/error.hpp"

namespace cablekit {

FollowingHand::FollowingHand(const Trajectory& path, double stiffness, double damping,
                             double cycle_time)
    : path_(path),
      k_(stiffness),
      d_(damping),
      cycle_(cycle_time),
      nt_(translationDof(path.motion())) {}

void FollowingHand::add(const SimulatorState& s, Wrench& w) noexcept {
  double t = s.time;
  if (cycle_ > 0) t -= cycle_ * std::floor(t / cycle_);
  path_.evaluate(path_.startTime() + t, ref_, hint_);
  for (int i = 0; i < nt_; ++i) w[i] += k_ * (ref_.pose[i] - s.pose[i]) - d_ * s.twist[i];
}

SimulatorOptions plantOptions(const RobotModel& model, SimulatorOptions o) {
  o.viscous_friction = 1e-4;
  o.cable_damping_time = 4e-2;
  SimulatorOptions probe = o;
  probe.cable_damping_time = 0.0;
  try {
    Simulator sim(model, probe);
    CableVector f(model.numCables());
    for (int i = 0; i < f.size(); ++i) f[i] = model.cable(i).f_min;
    sim.reset(model.home(), f, model.homeBlocks());
    const double h = probe.time_step, wh = sim.stiffestModeTimesStep();
    if (wh > 0) o.cable_damping_time = std::min(4e-2, 0.5 * h / (wh * wh));
  } catch (const Error&) {  // no taut state at home: the undamped bound is not known; keep 40 ms
  }
  return o;
}

RunnerBackend::RunnerBackend(Simulator& sim, const RunOptions& run, const SensorOptions& sensors,
                             HandOptions hand, ExtraWrench* extra)
    : sim_(sim),
      runner_(sim, run, sensors, std::move(hand)),
      extra_(extra),
      period_(run.control_period) {}

BackendStatus RunnerBackend::read(SensorReadings& r) noexcept {
  r = runner_.sample();
  return BackendStatus::Ok;
}

BackendStatus RunnerBackend::write(const DriveCommand& c) noexcept {
  runner_.command(c);
  return BackendStatus::Ok;
}

BackendStatus RunnerBackend::advance() noexcept {
  const SimulatorStatus s =
      extra_ ? runner_.advance([this](const SimulatorState& st, Wrench& w) { extra_->add(st, w); })
             : runner_.advance([](const SimulatorState&, Wrench&) {});
  if (s != SimulatorStatus::Ok) {
    if (status_ == SimulatorStatus::Ok) status_ = s;
    return BackendStatus::Failed;
  }
  return BackendStatus::Ok;
}

}  // namespace cablekit
