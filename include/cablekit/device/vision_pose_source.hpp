// The simulated device's camera in the loop (docs/vision.md, "Autotuning"): each frame of the
// true state rendered through a camera (the built-in cube2_webcam by default), the marker found
// (detectMarker) and the platform's pose estimated (locatePlatform), as the pose source of a
// SimulatedBackend (PoseSourceKind::Vision).
#pragma once

#include <string>

#include "cablekit/device/camera.hpp"
#include "cablekit/device/vision.hpp"
#include "cablekit/session/backend.hpp"

namespace cablekit {

/// Settings of the camera in the loop.
struct VisionPoseSourceOptions {
  std::string camera = "cube2_webcam";  ///< Built-in name or calibration file (loadCamera).
  MarkerSpec marker;                    ///< The marker; its mount defaultMarkerMount at identity.
  /// The scene: a webcam in room light by default (noise 2 grey levels, defocus 0.5 px); the
  /// noise seed advances with every frame.
  RenderOptions render = [] {
    RenderOptions r;
    r.noise = 2.0;
    r.blur = 0.5;
    return r;
  }();
};

/// Renders, detects and locates one frame per call: a SimulatedPoseSource. Each frame allocates
/// and takes a few milliseconds, so it belongs in lockstep simulations (or a camera thread), not
/// in a hardware control cycle.
class VisionPoseSource final : public SimulatedPoseSource {
 public:
  /// The robot (must outlive the source) and the settings; throws cablekit::Error naming a bad
  /// camera or marker.
  VisionPoseSource(const RobotModel& robot, const VisionPoseSourceOptions& options = {});

  /// One frame of the true state: the platform's pose when the marker is found. Never throws
  /// (a failure of the pipeline is a frame without a pose, counted in failures()).
  bool measure(const SimulatorState& truth, Pose& measured) noexcept override;

  /// The scene of the following frames (hide the marker, add a red object, change the light).
  RenderOptions& scene() noexcept { return render_; }
  /// The camera in use.
  const CameraModel& camera() const noexcept { return camera_; }
  /// Frames rendered, frames with a pose, frames whose pipeline threw.
  long frames() const noexcept { return frames_; }
  long found() const noexcept { return found_; }
  long failures() const noexcept { return failures_; }
  /// Why the last frame gave no pose (empty when it did).
  const std::string& lastReason() const noexcept { return reason_; }

 private:
  const RobotModel& robot_;
  CameraModel camera_;
  MarkerSpec marker_;
  DetectorOptions detector_;
  RenderOptions render_;
  unsigned long long seed_ = 1;
  std::optional<Mat3> prior_;  // the marker's last rotation in the camera
  long frames_ = 0, found_ = 0, failures_ = 0;
  std::string reason_;
};

}  // namespace cablekit
