// The fault rules (fault_monitor.hpp, docs/safety.md "Fault rules").
#include "cablekit/device/fault_monitor.hpp"

#include <cmath>

#include "cablekit/control/force_control.hpp"

namespace cablekit {

FaultMonitor::FaultMonitor(const RobotModel& model, const DriveMap& drives)
    : model_(model), drives_(drives), dev_(model.device()), kin_(model) {
  last_counts_.setZero(model.numCables());
  tension_.setZero(model.numCables());
}

void FaultMonitor::reset() noexcept {
  same_counts_.fill(0), stale_.fill(0);
  slack_time_.fill(0.0), follow_time_.fill(0.0), block_follow_time_.fill(0.0);
  has_last_ = false;
  pose_count_ = 0;
  speed_ = force_ = 0.0;
}

int FaultMonitor::check(const SensorReadings& r, const MonitorInput& in, long cycle,
                        std::array<FaultEvent, kFaultKinds>& out) noexcept {
  const int n = model_.numCables();
  const FaultThresholds& th = dev_.faults;
  const DeviceLimits& lim = dev_.limits;
  const double period = 1.0 / dev_.control_rate;
  const double dt = has_last_ ? r.time - last_time_ : period;
  int count = 0;
  std::uint32_t seen = 0;
  auto emit = [&](FaultKind k, int cable, double value, double threshold) {
    const std::uint32_t bit = 1u << static_cast<int>(k);
    if ((seen & bit) || count >= static_cast<int>(out.size())) return;  // one per kind
    seen |= bit;
    out[static_cast<size_t>(count++)] = {k, cable, cycle, r.time, value, threshold};
  };
  const bool sized = r.motor_angle.size() == n && r.encoder_counts.size() == n &&
                     r.motor_speed.size() == n && r.motor_torque.size() == n;
  if (!sized) {  // a backend that delivers no sample of this robot: every drive is lost
    emit(FaultKind::DriveLost, -1, 0.0, static_cast<double>(th.drive_lost_cycles));
    return count;
  }

  if (r.emergency_button) emit(FaultKind::EmergencyButton, -1, 1.0, 0.5);
  for (size_t k = 0; k < dev_.sensors.limits.size(); ++k)
    if (((r.limit & ~in.limits_leaving) >> k) & 1u)
      emit(FaultKind::LimitSwitch, static_cast<int>(k), 1.0, 0.5);
  const double deadline = period * (1.0 + th.watchdog_overrun);
  if ((has_last_ && dt > deadline) || in.late) emit(FaultKind::Watchdog, -1, dt, deadline);

  for (int i = 0; i < n; ++i) {
    stale_[static_cast<size_t>(i)] =
        r.fresh[static_cast<size_t>(i)] ? 0 : stale_[static_cast<size_t>(i)] + 1;
    if (stale_[static_cast<size_t>(i)] >= th.drive_lost_cycles)
      emit(FaultKind::DriveLost, i, stale_[static_cast<size_t>(i)], th.drive_lost_cycles);
  }

  // Encoders: zero variance of the last counts in torque mode (thesis 5.4.1.3); following error
  // in position mode (CiA 402 0x6065 window for 0x6066 time), in metres of cable.
  for (int i = 0; i < n; ++i) {
    auto& same = same_counts_[static_cast<size_t>(i)];
    const bool unchanged = has_last_ && r.encoder_counts[i] == last_counts_[i];
    same = in.drives_enabled && in.torque_mode && unchanged ? same + 1 : 0;
    if (th.encoder_window > 0 && same + 1 >= th.encoder_window)  // a window of equal samples
      emit(FaultKind::EncoderDisconnected, i, same + 1, th.encoder_window);
    auto& ft = follow_time_[static_cast<size_t>(i)];
    double e = 0.0;
    if (in.following_error.size() == n) {
      const Winch& w = drives_.winch(i);
      e = std::abs(in.following_error[i]) * w.drum_radius / w.gear_ratio;
    }
    ft = in.drives_enabled && e > th.following_error ? ft + dt : 0.0;
    if (ft >= th.following_error_time)
      emit(FaultKind::EncoderDisconnected, i, e, th.following_error);
  }
  for (Eigen::Index k = 0; k < in.block_following_error.size() && k < kMaxCables; ++k) {
    auto& ft = block_follow_time_[static_cast<size_t>(k)];
    const double e = std::abs(in.block_following_error[k]);
    ft = in.drives_enabled && e > th.following_error ? ft + dt : 0.0;
    if (ft >= th.following_error_time)
      emit(FaultKind::EncoderDisconnected, n + static_cast<int>(k), e, th.following_error);
  }

  // Tensions from the drives' actual torques (static: f = G tau / r); slack below f_min / 2.
  for (int i = 0; i < n; ++i) {
    const double f = drives_.tension(i, r.motor_torque[i]);
    // Low-pass of time constant faults.tension_filter: torque ripple, the currents of DC motors.
    // A stale sample (the drive lost) brings nothing new: the estimate holds.
    const double a = th.tension_filter > 0 && has_last_ ? dt / (th.tension_filter + dt) : 1.0;
    if (r.fresh[static_cast<size_t>(i)] || !has_last_) tension_[i] += a * (f - tension_[i]);
    auto& st = slack_time_[static_cast<size_t>(i)];
    const double low = 0.5 * lim.f_min[i];
    st = in.drives_enabled && in.tensions_settled && tension_[i] < low ? st + dt : 0.0;
    if (st >= th.slack_time) emit(FaultKind::CableSlack, i, tension_[i], low);
  }

  // A drive pulling far beyond the tension limit (any state with the drives enabled).
  if (in.drives_enabled)
    for (int i = 0; i < n; ++i)
      if (tension_[i] > 1.5 * lim.f_max[i])
        emit(FaultKind::OverForce, i, tension_[i], 1.5 * lim.f_max[i]);

  // A motor running free (torque mode), or lengths no pose explains (thesis 5.4.1.3).
  if (in.drives_enabled && in.torque_mode)
    for (int i = 0; i < n; ++i)
      if (std::abs(r.motor_speed[i]) / drives_.winch(i).gear_ratio > th.free_run_speed)
        emit(FaultKind::CableBroken, i, std::abs(r.motor_speed[i]) / drives_.winch(i).gear_ratio,
             th.free_run_speed);
  if (in.calibrated && (!in.pose_ok || in.fk_residual > th.fk_residual))
    emit(FaultKind::CableBroken, -1, in.fk_residual, th.fk_residual);

  for (int i = 0; i < n; ++i)
    if (std::abs(r.motor_speed[i]) > lim.max_motor_speed)
      emit(FaultKind::OverSpeed, i, std::abs(r.motor_speed[i]), lim.max_motor_speed);

  const int nt = translationDof(model_.motion());
  if (in.calibrated && in.pose_ok && in.pose.size() == model_.dof()) {
    // Speed over the last kSpeedWindow samples: a one-sample difference of quantised encoders is
    // noisy (CUBE^2: 9.8 um of cable per count, 10 mm/s per count and cycle).
    const size_t head = static_cast<size_t>(pose_count_ % kSpeedWindow);
    if (pose_count_ >= kSpeedWindow) {
      const Pose& old = window_[head];
      const double span = r.time - window_time_[head];
      double d2 = 0.0;
      for (int i = 0; i < nt; ++i) d2 += (in.pose[i] - old[i]) * (in.pose[i] - old[i]);
      speed_ = span > 0 ? std::sqrt(d2) / span : 0.0;
      if (speed_ > lim.max_speed) emit(FaultKind::OverSpeed, -1, speed_, lim.max_speed);
    }
    window_[head] = in.pose;
    window_time_[head] = r.time;
    ++pose_count_;
    for (int i = 0; i < in.pose.size(); ++i) {
      const double margin = i < nt ? th.workspace_margin : th.workspace_margin_angle;
      const double out =
          std::max(lim.workspace_min[i] - in.pose[i], in.pose[i] - lim.workspace_max[i]);
      if (out > margin) {
        emit(FaultKind::WorkspaceExit, -1, out, margin);
        break;
      }
    }
    // Interaction force: the cable wrench beyond what holds the weight (translations).
    if (in.drives_enabled &&
        inverseKinematics(model_, in.pose, in.blocks, kin_, kStructure) == KinematicsStatus::Ok) {
      Wrench g;
      gravityCompensation(model_, in.pose, model_.planeTilt(), g);
      double f2 = 0.0;
      for (int k = 0; k < nt; ++k) {
        const double fk = kin_.A.row(k).dot(tension_) - g[k];
        f2 += fk * fk;
      }
      force_ = std::sqrt(f2);
      if (force_ > lim.max_interaction_force)
        emit(FaultKind::OverForce, -1, force_, lim.max_interaction_force);
    }
  } else {
    pose_count_ = 0;
  }

  // A trolley deep inside a proximity switch's zone that stays silent (thesis 5.4.1.3).
  if (in.homed)
    for (size_t k = 0; k < dev_.sensors.proximity.size(); ++k) {
      const ProximitySwitch& p = dev_.sensors.proximity[k];
      if (p.block >= in.blocks.size()) continue;
      const double inside = 0.5 * p.width - std::abs(in.blocks[p.block] - p.position);
      if (inside > th.proximity_margin && !((r.proximity >> k) & 1u))
        emit(FaultKind::ProximitySwitch, static_cast<int>(k), inside, th.proximity_margin);
    }

  last_counts_ = r.encoder_counts;
  last_time_ = r.time;
  has_last_ = true;
  return count;
}

}  // namespace cablekit
