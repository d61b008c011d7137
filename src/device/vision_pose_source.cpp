#include "cablekit/device/vision_pose_source.hpp"

#include <exception>

#include "cablekit/error.hpp"
#include "vision_internal.hpp"

namespace cablekit {

VisionPoseSource::VisionPoseSource(const RobotModel& robot, const VisionPoseSourceOptions& options)
    : robot_(robot),
      camera_(loadCamera(options.camera)),
      marker_(options.marker),
      render_(options.render),
      seed_(options.render.seed) {
  if (const std::string e = camera_.validate(); !e.empty())
    throw Error("vision pose source: camera " + options.camera + ": " + e);
  if (detail::isIdentity(marker_.marker_to_platform))
    marker_.marker_to_platform = defaultMarkerMount(robot);
  detector_ = detectorFor(robot, camera_, marker_);
}

bool VisionPoseSource::measure(const SimulatorState& truth, Pose& measured) noexcept {
  ++frames_;
  try {
    render_.seed = seed_ + static_cast<unsigned long long>(frames_);
    const Image im = renderScene(robot_, truth.pose, camera_, {marker_}, render_);
    const MarkerDetection d = detectMarker(im, marker_, detector_);
    const MarkerLocation loc = locatePlatform(robot_, camera_, marker_, d, detector_, prior_);
    if (!loc.found) {
      reason_ = loc.reason.empty() ? d.reason : loc.reason;
      return false;
    }
    reason_.clear();
    prior_ = loc.pose.marker_to_camera.rotation;
    measured = loc.platform;
    ++found_;
    return true;
  } catch (const std::exception& e) {
    ++failures_;
    try {
      reason_ = e.what();
    } catch (...) {  // no memory for the reason: the frame is lost all the same
    }
    return false;
  }
}

}  // namespace cablekit
