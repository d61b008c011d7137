// The camera: images in and out, the calibration file, projection, chessboard calibration and the
// rigid-transform fit (docs/vision.md).
#include "cablekit/device/camera.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "opencv_bridge.hpp"

namespace cablekit {

namespace detail {

Image toImage(const cv::Mat& m) {
  cv::Mat src = m;
  if (m.depth() != CV_8U) m.convertTo(src, CV_8U);
  if (src.channels() == 4) cv::cvtColor(src, src, cv::COLOR_BGRA2BGR);
  if (src.channels() == 2) throw Error("two-channel images are not supported");
  Image im;
  im.width = src.cols;
  im.height = src.rows;
  im.channels = src.channels();
  im.pixels.resize(static_cast<size_t>(im.width) * static_cast<size_t>(im.height) *
                   static_cast<size_t>(im.channels));
  cv::Mat dst = asMat(im);
  src.copyTo(dst);
  return im;
}

void toRvecTvec(const RigidTransform& t, cv::Vec3d& rvec, cv::Vec3d& tvec) {
  cv::Matx33d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = t.rotation(i, j);
  cv::Rodrigues(r, rvec);
  tvec = cv::Vec3d(t.translation.x(), t.translation.y(), t.translation.z());
}

RigidTransform fromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  RigidTransform t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t.rotation(i, j) = r(i, j);
  t.translation = Vec3(tvec[0], tvec[1], tvec[2]);
  return t;
}

}  // namespace detail

namespace {

using detail::asMat;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool validDistortionCount(size_t n) {
  return n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

}  // namespace

Image readImage(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(fmt::format("{}: cannot open image (no such file)", path));
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("{}: cannot read image: {}", path, e.what()));
  }
  if (m.empty())
    throw Error(
        fmt::format("{}: not an image OpenCV can read (PNG, JPEG, BMP, PPM, TIFF...)", path));
  return detail::toImage(m);
}

void writeImage(const Image& image, const std::string& path) {
  if (image.empty() || (image.channels != 1 && image.channels != 3) ||
      image.pixels.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height) *
                                 static_cast<size_t>(image.channels))
    throw Error(fmt::format("{}: cannot write an empty or malformed image", path));
  bool ok = false;
  try {
    ok = cv::imwrite(path, asMat(image));
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("{}: cannot write image: {}", path, e.what()));
  }
  if (!ok)
    throw Error(
        fmt::format("{}: cannot write image (unknown extension or unwritable folder)", path));
}

double rotationAngle(const Mat3& a, const Mat3& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

std::string CameraModel::validate() const {
  if (width <= 0 || height <= 0) return "image_width and image_height must be > 0";
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0))
    return "camera_matrix: focal lengths fx, fy must be finite and > 0";
  if (!(std::isfinite(cx) && std::isfinite(cy))) return "camera_matrix: principal point not finite";
  if (!validDistortionCount(distortion.size()))
    return fmt::format("distortion_coefficients: {} values; expected 0, 4, 5, 8, 12 or 14",
                       distortion.size());
  for (double k : distortion)
    if (!std::isfinite(k)) return "distortion_coefficients: not finite";
  const Mat3& r = camera_to_frame.rotation;
  if (!r.allFinite() || !camera_to_frame.translation.allFinite())
    return "camera_to_frame: not finite";
  if ((r.transpose() * r - Mat3::Identity()).norm() > 1e-6 || r.determinant() < 0)
    return "camera_to_frame: the rotation part is not a rotation";
  return {};
}

CameraModel loadCameraFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(fmt::format("{}: cannot open camera file (no such file)", path));
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      throw Error(fmt::format("{}: cannot open camera file", path));
  } catch (const cv::Exception& e) {
    throw Error(
        fmt::format("{}: not an OpenCV FileStorage file (YAML, XML or JSON): {}", path, e.err));
  }
  CameraModel c;
  c.name = path;
  try {
    auto need = [&](const char* key) {
      cv::FileNode n = fs[key];
      if (n.empty())
        throw Error(
            fmt::format("{}: key '{}' missing (an OpenCV calibration file has "
                        "camera_matrix, distortion_coefficients, image_width, image_height)",
                        path, key));
      return n;
    };
    cv::FileNode w = need("image_width"), h = need("image_height");
    if (!w.isInt() || !h.isInt())
      throw Error(fmt::format("{}: image_width and image_height must be whole numbers", path));
    c.width = static_cast<int>(w);
    c.height = static_cast<int>(h);
    cv::Mat k;
    need("camera_matrix") >> k;
    if (k.rows != 3 || k.cols != 3)
      throw Error(fmt::format("{}: camera_matrix must be a 3x3 matrix (!!opencv-matrix)", path));
    k.convertTo(k, CV_64F);
    c.fx = k.at<double>(0, 0);
    c.fy = k.at<double>(1, 1);
    c.cx = k.at<double>(0, 2);
    c.cy = k.at<double>(1, 2);
    if (std::abs(k.at<double>(0, 1)) > 1e-9 * c.fx)
      throw Error(
          fmt::format("{}: camera_matrix: a skewed camera (K[0][1] != 0) is not supported", path));
    cv::Mat d;
    need("distortion_coefficients") >> d;
    d.convertTo(d, CV_64F);
    c.distortion.assign(d.begin<double>(), d.end<double>());
    if (!fs["camera_to_frame"].empty()) {
      cv::Mat t;
      fs["camera_to_frame"] >> t;
      if (t.rows != 4 || t.cols != 4)
        throw Error(fmt::format("{}: camera_to_frame must be a 4x4 matrix (m)", path));
      t.convertTo(t, CV_64F);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) c.camera_to_frame.rotation(i, j) = t.at<double>(i, j);
        c.camera_to_frame.translation[i] = t.at<double>(i, 3);
      }
    }
    if (!fs["avg_reprojection_error"].empty())
      c.rms_error = static_cast<double>(fs["avg_reprojection_error"]);
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("{}: malformed camera file: {}", path, e.err));
  }
  if (const std::string why = c.validate(); !why.empty())
    throw Error(fmt::format("{}: {}", path, why));
  return c;
}

void saveCameraFile(const CameraModel& c, const std::string& path) {
  if (const std::string why = c.validate(); !why.empty())
    throw Error(fmt::format("{}: cannot save camera: {}", path, why));
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::WRITE))
      throw Error(fmt::format("{}: cannot write camera file", path));
    fs << "image_width" << c.width << "image_height" << c.height;
    fs << "camera_matrix" << cv::Mat(detail::cameraMatrix(c));
    std::vector<double> d = c.distortion;
    if (d.empty()) d.assign(5, 0.0);
    fs << "distortion_coefficients" << cv::Mat(d).reshape(1, static_cast<int>(d.size()));
    cv::Mat t = cv::Mat::eye(4, 4, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) t.at<double>(i, j) = c.camera_to_frame.rotation(i, j);
      t.at<double>(i, 3) = c.camera_to_frame.translation[i];
    }
    fs << "camera_to_frame" << t;
    if (c.rms_error >= 0) fs << "avg_reprojection_error" << c.rms_error;
    fs.release();
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("{}: cannot write camera file: {}", path, e.err));
  }
}

std::vector<std::string> builtinCameraNames() {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dataDirectory("cameras")))
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

CameraModel loadCamera(const std::string& nameOrPath) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string l = lower(nameOrPath);
  const bool looksLikePath = nameOrPath.find('/') != std::string::npos || l.ends_with(".yaml") ||
                             l.ends_with(".yml") || l.ends_with(".xml") || l.ends_with(".json");
  if (looksLikePath || fs::is_regular_file(nameOrPath, ec)) return loadCameraFile(nameOrPath);
  const auto names = builtinCameraNames();
  if (std::find(names.begin(), names.end(), nameOrPath) == names.end())
    throw Error(fmt::format(
        "unknown camera '{}'{}; built-in cameras: {}; or give a path to an "
        "OpenCV calibration file (.yaml)",
        nameOrPath,
        names.empty() ? "" : fmt::format(" (did you mean '{}'?)", closestName(nameOrPath, names)),
        detail::commaList(names)));
  CameraModel c = loadCameraFile(dataDirectory("cameras") + "/" + nameOrPath + ".yaml");
  c.name = nameOrPath;
  return c;
}

std::vector<Vec2> projectPoints(const CameraModel& camera, const std::vector<Vec3>& p) {
  std::vector<Vec2> out(p.size(), Vec2::Constant(std::numeric_limits<double>::quiet_NaN()));
  std::vector<cv::Point3d> in;
  std::vector<size_t> idx;
  in.reserve(p.size());
  for (size_t i = 0; i < p.size(); ++i)
    if (p[i].z() > 1e-9 && p[i].allFinite()) {
      in.emplace_back(p[i].x(), p[i].y(), p[i].z());
      idx.push_back(i);
    }
  if (in.empty()) return out;
  std::vector<cv::Point2d> img;
  cv::projectPoints(in, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), detail::cameraMatrix(camera),
                    detail::distortion(camera), img);
  for (size_t k = 0; k < idx.size(); ++k) out[idx[k]] = Vec2(img[k].x, img[k].y);
  return out;
}

std::vector<Vec2> undistortPixels(const CameraModel& camera, const std::vector<Vec2>& px) {
  std::vector<Vec2> out;
  if (px.empty()) return out;
  std::vector<cv::Point2d> in;
  in.reserve(px.size());
  for (const Vec2& q : px) in.emplace_back(q.x(), q.y());
  std::vector<cv::Point2d> n;
  // Iterated to convergence: the renderer relies on it for exact edges.
  cv::undistortPoints(in, n, detail::cameraMatrix(camera), detail::distortion(camera),
                      cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  out.reserve(n.size());
  for (const auto& q : n) out.emplace_back(q.x, q.y);
  return out;
}

ChessboardSpec parseBoard(const std::string& text, const std::string& option) {
  const std::string form = "chessboard:COLSxROWS:SQUARE_MM (inner corners, e.g. chessboard:9x6:25)";
  const std::string l = lower(text);
  const std::string head = "chessboard:";
  if (!l.starts_with(head))
    throw Error(fmt::format("{}: '{}' is not a board; expected {}", option, text, form));
  const std::string rest = l.substr(head.size());
  int cols = 0, rows = 0;
  double square = 0;
  char x = 0, colon = 0;
  int consumed = 0;
  if (std::sscanf(rest.c_str(), "%d%c%d%c%lf%n", &cols, &x, &rows, &colon, &square, &consumed) !=
          5 ||
      x != 'x' || colon != ':' || static_cast<size_t>(consumed) != rest.size())
    throw Error(fmt::format("{}: '{}' is not a board; expected {}", option, text, form));
  if (cols < 2 || rows < 2 || cols > 100 || rows > 100)
    throw Error(
        fmt::format("{}: '{}': a chessboard needs 2 to 100 inner corners each way", option, text));
  if (cols == rows)
    throw Error(
        fmt::format("{}: '{}': a square board ({}x{}) has no unique orientation; use "
                    "different numbers of columns and rows",
                    option, text, cols, rows));
  if (!(std::isfinite(square) && square > 0))
    throw Error(fmt::format("{}: '{}': the square size (mm) must be > 0", option, text));
  return {cols, rows, square * 1e-3};
}

std::vector<Vec3> chessboardCorners(const ChessboardSpec& b) {
  std::vector<Vec3> p;
  p.reserve(static_cast<size_t>(b.cols * b.rows));
  for (int r = 0; r < b.rows; ++r)
    for (int c = 0; c < b.cols; ++c) p.emplace_back(c * b.square, r * b.square, 0.0);
  return p;
}

CameraCalibration calibrateCamera(const std::vector<Image>& images, const ChessboardSpec& board,
                                  const CalibrationOptions& o,
                                  const std::vector<std::string>& names) {
  auto nameOf = [&](size_t i) {
    return i < names.size() ? names[i] : fmt::format("image {}", i + 1);
  };
  if (o.distortion_terms != 4 && o.distortion_terms != 5 && o.distortion_terms != 8)
    throw Error("calibration: distortion_terms must be 4, 5 or 8");
  if (images.empty()) throw Error("calibration: no images");
  const cv::Size size(images[0].width, images[0].height);
  std::vector<cv::Point3f> object;
  for (const Vec3& p : chessboardCorners(board))
    object.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f);
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> corners;
  CameraCalibration out;
  for (size_t i = 0; i < images.size(); ++i) {
    const Image& im = images[i];
    if (im.empty()) throw Error(fmt::format("{}: empty image", nameOf(i)));
    if (im.width != size.width || im.height != size.height)
      throw Error(fmt::format("{}: {}x{} px, but {} is {}x{}: calibrate images of one size",
                              nameOf(i), im.width, im.height, nameOf(0), size.width, size.height));
    cv::Mat grey;
    if (im.channels == 3)
      cv::cvtColor(asMat(im), grey, cv::COLOR_BGR2GRAY);
    else
      grey = asMat(im);
    // The classic detector and cornerSubPix give the most accurate corners, but the classic
    // detector may take seconds on an image without this board (a wrong --board); the sector-
    // based one (Duda and Frese 2018) says in a tenth of a second whether it is there.
    std::vector<cv::Point2f> c;
    const cv::Size pattern(board.cols, board.rows);
    if (!cv::findChessboardCornersSB(grey, pattern, c, cv::CALIB_CB_NORMALIZE_IMAGE)) continue;
    std::vector<cv::Point2f> classic;
    if (cv::findChessboardCorners(grey, pattern, classic,
                                  cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      cv::cornerSubPix(
          grey, classic, cv::Size(5, 5), cv::Size(-1, -1),
          cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
      c = std::move(classic);
    }
    corners.push_back(std::move(c));
    objects.push_back(object);
    out.used.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(corners.size()) < o.min_views)
    throw Error(
        fmt::format("calibration: the {}x{} board was found in {} of {} images; at least {} "
                    "are needed (check --board: inner corners, columns x rows)",
                    board.cols, board.rows, corners.size(), images.size(), o.min_views));
  int flags = 0;
  if (o.distortion_terms == 4) flags |= cv::CALIB_FIX_K3;
  if (o.distortion_terms == 8) flags |= cv::CALIB_RATIONAL_MODEL;
  if (o.fix_aspect) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (o.zero_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F), d;
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    out.rms = cv::calibrateCamera(
        objects, corners, size, k, d, rvecs, tvecs, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("calibration failed: {}", e.err));
  }
  CameraModel& c = out.camera;
  c.width = size.width;
  c.height = size.height;
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
  const int nd = o.distortion_terms;
  c.distortion.assign(static_cast<size_t>(nd), 0.0);
  for (int i = 0; i < nd && i < static_cast<int>(d.total()); ++i)
    c.distortion[static_cast<size_t>(i)] = d.at<double>(i);
  c.rms_error = out.rms;
  for (size_t v = 0; v < corners.size(); ++v) {
    std::vector<cv::Point2f> proj;
    cv::projectPoints(objects[v], rvecs[v], tvecs[v], k, d, proj);
    double s = 0;
    for (size_t j = 0; j < proj.size(); ++j) {
      const cv::Point2f e = proj[j] - corners[v][j];
      s += e.dot(e);
    }
    out.view_errors.push_back(std::sqrt(s / static_cast<double>(proj.size())));
    out.board_to_camera.push_back(
        detail::fromRvecTvec(cv::Vec3d(rvecs[v].ptr<double>()), cv::Vec3d(tvecs[v].ptr<double>())));
  }
  return out;
}

RigidTransform fitRigidTransform(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                                 double* rms) {
  if (from.size() != to.size())
    throw Error(fmt::format("rigid transform: {} points against {}", from.size(), to.size()));
  if (from.size() < 3)
    throw Error(fmt::format("rigid transform: {} point pairs; at least 3 are needed", from.size()));
  const double n = static_cast<double>(from.size());
  Vec3 ma = Vec3::Zero(), mb = Vec3::Zero();
  for (size_t i = 0; i < from.size(); ++i) {
    ma += from[i];
    mb += to[i];
  }
  ma /= n;
  mb /= n;
  Mat3 h = Mat3::Zero();
  for (size_t i = 0; i < from.size(); ++i) h += (from[i] - ma) * (to[i] - mb).transpose();
  // Kabsch: the cross-covariance's SVD; the reflection guard keeps det R = +1 (Umeyama 1991).
  Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec3 sv = svd.singularValues();
  if (!(sv[1] > 1e-9 * std::max(1e-12, sv[0])))
    throw Error(
        "rigid transform: the points are collinear (or coincide): the rotation is not "
        "determined; use at least 3 poses that do not lie on one line");
  Mat3 s = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) s(2, 2) = -1;
  RigidTransform t;
  t.rotation = svd.matrixV() * s * svd.matrixU().transpose();
  t.translation = mb - t.rotation * ma;
  if (rms) {
    double e = 0;
    for (size_t i = 0; i < from.size(); ++i) e += (t.apply(from[i]) - to[i]).squaredNorm();
    *rms = std::sqrt(e / n);
  }
  return t;
}

}  // namespace cablekit
