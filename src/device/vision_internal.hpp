// Shared by the vision sources (renderer, detector, pose sources): the marker's corners in its own
// frame, the ArUco dictionaries by name, a pose source's set-up and its per-frame pipeline.
#pragma once

#include <array>
#include <opencv2/aruco.hpp>
#include <optional>
#include <string>

#include "cablekit/device/vision.hpp"

namespace cablekit::detail {

/// The marker's corners in its frame (m, z = 0), in solvePnP's IPPE_SQUARE order.
inline std::array<Vec3, 4> markerCorners(double size) {
  const double h = size / 2;
  return {Vec3(-h, h, 0), Vec3(h, h, 0), Vec3(h, -h, 0), Vec3(-h, -h, 0)};
}

/// The predefined dictionary called `name` ("DICT_4X4_50", any case, "DICT_" optional); throws
/// cablekit::Error listing the names.
cv::Ptr<cv::aruco::Dictionary> arucoDictionary(const std::string& name);

/// True for the identity transform (a marker mount left unset).
inline bool isIdentity(const RigidTransform& t) {
  return t.translation.isZero(0) && t.rotation.isIdentity(0);
}

/// A pose source's camera (loaded and validated: errors name `who` and the camera), its marker
/// (on defaultMarkerMount when left at identity) and the detector's thresholds for the robot.
void setUpPoseSource(const RobotModel& robot, const std::string& camera_name, const char* who,
                     CameraModel& camera, MarkerSpec& marker, DetectorOptions& detector);
/// One frame of a pose source: detectMarker, then locatePlatform with `prior` (the marker's
/// previous rotation, updated when found); the reason says why not found.
MarkerLocation locateFrame(const RobotModel& robot, const CameraModel& camera,
                           const MarkerSpec& marker, const DetectorOptions& detector,
                           const Image& image, std::optional<Mat3>& prior);

}  // namespace cablekit::detail
