// Shared by the vision sources (renderer and detector): the marker's corners in its own frame and
// the ArUco dictionaries by name.
#pragma once

#include <array>
#include <opencv2/aruco.hpp>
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

}  // namespace cablekit::detail
