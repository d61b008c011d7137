// A camera for the vision pose source (docs/vision.md): images, the pinhole model with OpenCV's
// distortion, its calibration file (OpenCV FileStorage: camera_matrix, distortion_coefficients,
// image_width, image_height), chessboard calibration and the camera-to-frame transform fitted
// from a few known poses. OpenCV stays in the sources: this header is plain Eigen.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cablekit/types.hpp"

namespace cablekit {

/// An 8-bit image, rows top to bottom, channels interleaved: 3 = BGR (OpenCV's order), 1 = grey.
struct Image {
  int width = 0, height = 0, channels = 3;
  std::vector<std::uint8_t> pixels;  ///< width * height * channels bytes.

  bool empty() const noexcept { return width <= 0 || height <= 0 || pixels.empty(); }
  /// Byte of channel c at column x, row y (no bounds check).
  std::uint8_t at(int x, int y, int c = 0) const noexcept {
    return pixels[(static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) *
                      static_cast<size_t>(channels) +
                  static_cast<size_t>(c)];
  }
};

/// Reads PNG, JPEG, BMP, PPM... (OpenCV imgcodecs) as BGR; throws cablekit::Error naming the file.
Image readImage(const std::string& path);
/// Writes an image, the format from the extension; throws cablekit::Error naming the file.
void writeImage(const Image& image, const std::string& path);

/// A rigid transform p' = rotation p + translation (m).
struct RigidTransform {
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();

  Vec3 apply(const Vec3& p) const { return rotation * p + translation; }
  RigidTransform inverse() const {
    return {rotation.transpose(), -(rotation.transpose() * translation)};
  }
  /// (this * b).apply(p) == apply(b.apply(p)).
  RigidTransform operator*(const RigidTransform& b) const {
    return {rotation * b.rotation, rotation * b.translation + translation};
  }
};

/// Angle of the rotation between a and b (rad).
double rotationAngle(const Mat3& a, const Mat3& b);

/// A pinhole camera with OpenCV's distortion model, and where it sits on the robot.
struct CameraModel {
  std::string name;               ///< Where it came from (file or built-in name).
  int width = 640, height = 480;  ///< Image size (px).
  double fx = 600, fy = 600;      ///< Focal lengths (px).
  double cx = 319.5, cy = 239.5;  ///< Principal point (px; pixel centres at whole numbers).
  /// k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]]: 0, 4, 5, 8, 12 or 14 values.
  std::vector<double> distortion;
  /// Camera frame to the robot's frame: p_frame = camera_to_frame.apply(p_camera). The camera
  /// frame is OpenCV's: x right and y down in the image, z along the optical axis.
  RigidTransform camera_to_frame;
  double rms_error = -1;  ///< Calibration's RMS reprojection error (px), -1 when unknown.

  /// Empty when usable, otherwise what is wrong.
  std::string validate() const;
};

/// Loads a camera from an OpenCV FileStorage YAML (or XML/JSON) file: camera_matrix (3x3),
/// distortion_coefficients, image_width, image_height, and optionally camera_to_frame (4x4, m)
/// and avg_reprojection_error. Throws cablekit::Error naming the file and the key.
CameraModel loadCameraFile(const std::string& path);
/// Writes a camera in that format (the extension picks YAML, XML or JSON); throws on failure.
void saveCameraFile(const CameraModel& camera, const std::string& path);
/// Names of the built-in cameras (data/cameras/*.yaml), sorted.
std::vector<std::string> builtinCameraNames();
/// CAM as a built-in name ("cube2_webcam") or, when it names a file or ends in .yaml/.yml/.xml/
/// .json, a path.
CameraModel loadCamera(const std::string& nameOrPath);

/// Image points of points given in the camera frame (m); points at z <= 0 give NaN.
std::vector<Vec2> projectPoints(const CameraModel& camera, const std::vector<Vec3>& camera_points);
/// The normalised, undistorted image coordinates (x/z, y/z) of pixels.
std::vector<Vec2> undistortPixels(const CameraModel& camera, const std::vector<Vec2>& pixels);

/// A chessboard: cols x rows inner corners, squares of side `square` (m).
struct ChessboardSpec {
  int cols = 9, rows = 6;
  double square = 0.025;
};
/// Parses "chessboard:COLSxROWS:SQUARE_MM" (inner corners; e.g. chessboard:9x6:25); throws
/// naming `option` and the expected form.
ChessboardSpec parseBoard(const std::string& text, const std::string& option = "--board");
/// The board's inner corners in its own frame (m, z = 0), row by row, as OpenCV orders them.
std::vector<Vec3> chessboardCorners(const ChessboardSpec& board);

/// Result of calibrateCamera.
struct CameraCalibration {
  CameraModel camera;               ///< The intrinsics found (camera_to_frame: identity).
  double rms = 0;                   ///< RMS reprojection error over every corner (px).
  std::vector<double> view_errors;  ///< Per used image: RMS reprojection error (px).
  std::vector<int> used;            ///< Indices of the images the board was found in.
  std::vector<RigidTransform> board_to_camera;  ///< Per used image: the board's pose.
};
/// Options of calibrateCamera.
struct CalibrationOptions {
  int distortion_terms = 5;      ///< 5: k1 k2 p1 p2 k3; 4: without k3; 8: the rational model.
  bool fix_aspect = false;       ///< fx = fy.
  bool zero_tangential = false;  ///< p1 = p2 = 0.
  int min_views = 3;             ///< Fewer images with the board found: cablekit::Error.
};
/// Finds the board in every image (cv::findChessboardCornersSB, then the classic detector and
/// cornerSubPix) and calibrates
/// (cv::calibrateCamera). `names` name the images in errors. Throws cablekit::Error when the
/// images differ in size or too few show the board.
CameraCalibration calibrateCamera(const std::vector<Image>& images, const ChessboardSpec& board,
                                  const CalibrationOptions& options = {},
                                  const std::vector<std::string>& names = {});

/// The rigid transform T minimising sum |T from_i - to_i|^2 (Kabsch / Umeyama without scale);
/// rms: the residual's RMS (m). Throws cablekit::Error with fewer than 3 points or when they are
/// collinear.
RigidTransform fitRigidTransform(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                                 double* rms = nullptr);

}  // namespace cablekit
