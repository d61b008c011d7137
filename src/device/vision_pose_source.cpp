#include "cablekit/device/vision_pose_source.hpp"

#include <exception>

#include "cablekit/error.hpp"
#include "vision_internal.hpp"

namespace cablekit {

namespace detail {

void setUpPoseSource(const RobotModel& robot, const std::string& camera_name, const char* who,
                     CameraModel& camera, MarkerSpec& marker, DetectorOptions& detector) {
  camera = loadCamera(camera_name);
  if (const std::string e = camera.validate(); !e.empty())
    throw Error(std::string(who) + ": camera " + camera_name + ": " + e);
  if (isIdentity(marker.marker_to_platform)) marker.marker_to_platform = defaultMarkerMount(robot);
  detector = detectorFor(robot, camera, marker);
}

MarkerLocation locateFrame(const RobotModel& robot, const CameraModel& camera,
                           const MarkerSpec& marker, const DetectorOptions& detector,
                           const Image& image, std::optional<Mat3>& prior) {
  const MarkerDetection d = detectMarker(image, marker, detector);
  MarkerLocation loc = locatePlatform(robot, camera, marker, d, detector, prior);
  if (loc.found)
    prior = loc.pose.marker_to_camera.rotation;
  else if (loc.reason.empty())
    loc.reason = d.reason;
  return loc;
}

}  // namespace detail

VisionPoseSource::VisionPoseSource(const RobotModel& robot, const VisionPoseSourceOptions& options)
    : robot_(robot), marker_(options.marker), render_(options.render), seed_(options.render.seed) {
  detail::setUpPoseSource(robot, options.camera, "vision pose source", camera_, marker_, detector_);
}

bool VisionPoseSource::measure(const SimulatorState& truth, Pose& measured) noexcept {
  ++frames_;
  try {
    render_.seed = seed_ + static_cast<unsigned long long>(frames_);
    const Image im = renderScene(robot_, truth.pose, camera_, {marker_}, render_);
    const MarkerLocation loc = detail::locateFrame(robot_, camera_, marker_, detector_, im, prior_);
    if (!loc.found) {
      reason_ = loc.reason;
      return false;
    }
    reason_.clear();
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
