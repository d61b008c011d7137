// Between cablekit's plain image and camera types and OpenCV's (vision sources only: OpenCV's
// headers stay out of the public ones).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cablekit/device/camera.hpp"

namespace cablekit::detail {

/// An OpenCV header on the image's pixels (no copy; CV_8UC1 or CV_8UC3).
inline cv::Mat asMat(Image& im) {
  return cv::Mat(im.height, im.width, im.channels == 1 ? CV_8UC1 : CV_8UC3, im.pixels.data());
}
inline cv::Mat asMat(const Image& im) {
  return cv::Mat(im.height, im.width, im.channels == 1 ? CV_8UC1 : CV_8UC3,
                 const_cast<std::uint8_t*>(im.pixels.data()));
}
/// A copy of an 8-bit, 1- or 3-channel matrix (4 channels: alpha dropped).
Image toImage(const cv::Mat& m);

/// The 3x3 camera matrix.
inline cv::Matx33d cameraMatrix(const CameraModel& c) {
  return cv::Matx33d(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}
/// The distortion coefficients (an empty matrix when there are none).
inline cv::Mat distortion(const CameraModel& c) {
  if (c.distortion.empty()) return cv::Mat();
  return cv::Mat(c.distortion, true).reshape(1, 1);
}
/// Rotation vector and translation of a transform.
void toRvecTvec(const RigidTransform& t, cv::Vec3d& rvec, cv::Vec3d& tvec);
RigidTransform fromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec);

/// "a, b, c". (Not fmt::join: with assertions on, as the allocation test builds the device
/// sources, GCC 12 reports a false -Wstringop-overflow inside fmt's string formatter.)
inline std::string commaList(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) {
    if (!s.empty()) s += ", ";
    s += x;
  }
  return s;
}

}  // namespace cablekit::detail
