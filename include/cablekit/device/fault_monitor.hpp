// The fault rules of the runtime (thesis 5.4.1.3, 4.11; SAFETY.md), checked every cycle on the
// sample, the pose estimate and what was commanded. Each rule, its threshold (the device
// description's `faults` and `limits`) and its observability delay are listed in docs/safety.md.
// check() is real-time.
#pragma once

#include <array>
#include <cstdint>

#include "cablekit/control/drives.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/drive_io.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/session/faults.hpp"

namespace cablekit {

/// What the monitor knows of this cycle besides the sample.
struct MonitorInput {
  bool drives_enabled = false;  ///< Drives were enabled during the last period.
  /// The tensions have had time to build up since the drives were enabled (the slack rule waits).
  bool tensions_settled = true;
  bool torque_mode = true;   ///< The motors are driven in torque mode (else position/voltage).
  bool calibrated = false;   ///< Encoders calibrated: the pose estimate is meaningful.
  bool homed = false;        ///< The block axes are homed: their coordinates are meaningful.
  bool pose_ok = false;      ///< The pose estimate of this cycle converged.
  Pose pose;                 ///< Estimated pose.
  double fk_residual = 0.0;  ///< RMS residual of that estimate (m).
  BlockVector blocks;        ///< Block coordinates (homed frame).
  /// Position-mode following error per motor (rad; motors under joint control), empty: none.
  CableVector following_error;
  BlockVector block_following_error;  ///< Block axes: reading - set-point (m or rad).
  bool late = false;                  ///< The loop woke past its deadline (wall-clock runs).
  /// Bit k: limit switch k is on for a known reason and being left (homing off a dead point).
  std::uint32_t limits_leaving = 0;
};

/// One detection.
struct FaultEvent {
  FaultKind kind = FaultKind::EmergencyButton;
  int cable = -1;          ///< Cable, drive or switch index; -1: none.
  long cycle = 0;          ///< Cycle of the detection.
  double time = 0.0;       ///< Sample time (s).
  double value = 0.0;      ///< The measured quantity that crossed its threshold.
  double threshold = 0.0;  ///< The threshold.
};

/// Checks every rule each cycle; one per runtime.
class FaultMonitor {
 public:
  /// Thresholds from the robot's device description; drives for the torque-to-tension map.
  FaultMonitor(const RobotModel& model, const DriveMap& drives);
  /// Forgets the history (counters, windows), e.g. after a restore from emergency.
  void reset() noexcept;
  /// Checks the rules on sample r; writes up to out.size() detections and returns how many.
  /// Real-time.
  int check(const SensorReadings& r, const MonitorInput& in, long cycle,
            std::array<FaultEvent, kFaultKinds>& out) noexcept;
  /// Estimated interaction force of the last check (N): |A f - gravity compensation|, translation.
  double interactionForce() const noexcept { return force_; }
  /// Estimated end-effector speed of the last check (m/s).
  double speed() const noexcept { return speed_; }
  /// Tension estimates of the last check (N): G tau / r from the drives' actual torques.
  const CableVector& tensions() const noexcept { return tension_; }

 private:
  const RobotModel& model_;
  const DriveMap& drives_;
  DeviceSpec dev_;
  KinematicsData kin_;
  CountVector last_counts_;
  std::array<int, kMaxCables> same_counts_{}, stale_{};
  std::array<double, kMaxCables> slack_time_{}, follow_time_{};
  std::array<double, kMaxCables> block_follow_time_{};
  CableVector tension_;
  static constexpr long kSpeedWindow = 5;  // samples the speed is measured over
  std::array<Pose, kSpeedWindow> window_{};
  std::array<double, kSpeedWindow> window_time_{};
  long pose_count_ = 0;
  double last_time_ = 0.0, speed_ = 0.0, force_ = 0.0;
  bool has_last_ = false;
};

}  // namespace cablekit
