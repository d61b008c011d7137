// cablekit vision: the vision pose source of CUBE^2 (docs/vision.md): locate the marker in an
// image (the paper's similarity method or solvePnP), render what the camera sees of a robot,
// calibrate a camera from chessboard images, render a calibration set, and sweep the workspace
// with rendered frames for the pipeline's accuracy, and watch a camera or a video frame by frame.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cablekit/cablekit.hpp"
#include "cablekit/device/camera_pose_source.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "format.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

const char* kDefaultCamera = "cube2_webcam";

struct VisionArgs {
  std::string image, camera = kDefaultCamera, marker = "red-square", method = "pnp", home_image,
                     robot, out, board, distractor, occlusion, pose;
  std::vector<std::string> images;
  double size_mm = 70, home_distance_mm = 1080, d_mm = 148;
  double noise = 0, blur = 0, light = 1, motion_blur = 0, motion_angle_deg = 0;
  bool json = false, mm_deg = false, no_frame = false, no_cables = false, no_platform = false;
  bool no_orientations = false, no_subpixel = false;
  unsigned long long seed = 1;
  int views = 12, distortion_terms = 5, poses = 200, burst = 1, hidden = 20;
  std::string video;  ///< watch: a V4L2 device index or a VideoCapture path or pattern.
  long frames = 0;    ///< watch: frames to read (0: until the capture ends).
  double max_noise = 5, max_blur = 1.5, min_light = 0.35, max_light = 1.6;
};

/// An image file, the error naming the option.
Image readImageFor(const std::string& path, const std::string& option) {
  try {
    return readImage(path);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", option, e.what()));
  }
}

CameraModel cameraFor(const std::string& cam) {
  try {
    return loadCamera(cam);
  } catch (const Error& e) {
    throw Error(fmt::format("--camera: {}", e.what()));
  }
}

MarkerSpec markerFor(const VisionArgs& a) {
  if (!(std::isfinite(a.size_mm) && a.size_mm > 0))
    throw Error(fmt::format("--size-mm: {} must be > 0 (the marker's side in mm)", a.size_mm));
  return parseMarker(a.marker, a.size_mm / 1000, "--marker");
}

json vec(const Vec3& v) {
  return json::array({v.x(), v.y(), v.z()});
}
json vec(const Vec2& v) {
  return json::array({v.x(), v.y()});
}
json corners(const std::array<Vec2, 4>& c) {
  json j = json::array();
  for (const Vec2& p : c) j.push_back(vec(p));
  return j;
}
json rotation(const Mat3& r) {
  return toJson(r);
}
/// Rotation vector (axis times angle, rad), OpenCV's rvec.
Vec3 rotationVector(const Mat3& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

bool hasExtrinsics(const CameraModel& c) {
  return !(c.camera_to_frame.rotation.isIdentity(0) && c.camera_to_frame.translation.isZero(0));
}

int cmdLocate(const VisionArgs& a) {
  const CameraModel cam = cameraFor(a.camera);
  const MarkerSpec marker0 = markerFor(a);
  if (a.method != "pnp" && a.method != "similarity")
    throw Error(
        fmt::format("--method: '{}' is not a method; expected similarity or pnp", a.method));
  const Image im = readImageFor(a.image, "IMAGE");
  if (im.width != cam.width || im.height != cam.height)
    throw Error(fmt::format("IMAGE: {} is {}x{} px but camera '{}' is calibrated for {}x{}",
                            a.image, im.width, im.height, cam.name, cam.width, cam.height));
  std::optional<RobotModel> robot;
  MarkerSpec marker = marker0;
  DetectorOptions det;
  if (!a.robot.empty()) {
    robot.emplace(loadRobot(a.robot));
    marker.marker_to_platform = defaultMarkerMount(*robot);
    det = detectorFor(*robot, cam, marker);
  }
  det.subpixel = !a.no_subpixel;
  const MarkerDetection d = detectMarker(im, marker, det);
  json j = {{"image", a.image},
            {"camera", cam.name},
            {"marker", toString(marker)},
            {"size_mm", a.size_mm},
            {"method", a.method},
            {"found", d.found},
            {"reason", d.found ? json(nullptr) : json(d.reason)}};
  bool found = d.found;
  std::string text;
  if (d.found) {
    j["centroid_px"] = vec(d.centroid);
    j["width_px"] = d.width_px;
    j["corners_px"] = corners(d.corners);
    j["confidence"] = d.confidence;
    j["scores"] = {{"area", d.area_score},
                   {"squareness", d.squareness_score},
                   {"contrast", d.contrast_score},
                   {"fit", d.fit_score}};
  }
  if (d.found && a.method == "similarity") {
    if (a.home_image.empty())
      throw Error(
          "--method similarity: --home-image IMG is needed (the marker at the home "
          "position, eq. (9))");
    if (!(a.home_distance_mm > 0))
      throw Error("--home-distance-mm: must be > 0 (bZ_hp, camera to marker at home)");
    const Image homeIm = readImageFor(a.home_image, "--home-image");
    const MarkerDetection hd = detectMarker(homeIm, marker, det);
    if (!hd.found)
      throw Error(
          fmt::format("--home-image: {}: the marker is not found: {}", a.home_image, hd.reason));
    const SimilarityHome h =
        similarityHome(hd, marker.size, a.home_distance_mm / 1000, Vec2(cam.cx, cam.cy));
    const SimilarityResult r = locateSimilarity(d, h, a.d_mm / 1000);
    j["position"] = vec(r.camera_position);
    j["rotation"] = nullptr;
    j["similarity"] = {{"focal_px", h.focal_px},
                       {"home_width_px", h.width_px},
                       {"home_distance", h.distance},
                       {"X_a", r.X_a},
                       {"Y_a", r.Y_a},
                       {"Z_cp", r.Z_cp},
                       {"Z_b", r.Z_b},
                       {"d", a.d_mm / 1000}};
    if (hasExtrinsics(cam)) j["displacement_frame"] = vec(similarityDisplacement(cam, h, r));
    text = fmt::format(
        "marker found at centroid ({}, {}) px, {} px wide, confidence {}\n"
        "similarity: C_f = {} px (home: {} px at {} mm)\n"
        "  (8)  0X_a = {} mm, 0Y_a = {} mm\n  (10) bZ_cp = {} mm\n  (11) 0Z_b = {} mm\n"
        "position in the camera frame: ({}, {}, {}) mm\n",
        num(d.centroid.x(), 6), num(d.centroid.y(), 6), num(d.width_px, 5), num(d.confidence, 3),
        num(h.focal_px, 6), num(h.width_px, 5), num(a.home_distance_mm, 6), num(r.X_a * 1e3, 5),
        num(r.Y_a * 1e3, 5), num(r.Z_cp * 1e3, 6), num(r.Z_b * 1e3, 5),
        num(r.camera_position.x() * 1e3, 5), num(r.camera_position.y() * 1e3, 5),
        num(r.camera_position.z() * 1e3, 6));
  } else if (d.found) {
    MarkerLocation loc;
    if (robot) {
      loc = locatePlatform(*robot, cam, marker, d, det);
    } else {
      loc = locateMarker(cam, marker, d, det, markerFacingCamera());
    }
    found = loc.found;
    j["found"] = loc.found;
    j["reason"] = loc.found ? json(nullptr) : json(loc.reason);
    if (loc.pose.ok) {
      const RigidTransform& t = loc.pose.marker_to_camera;
      j["position"] = vec(t.translation);
      j["rotation"] = rotation(t.rotation);
      j["rotation_vector"] = vec(rotationVector(t.rotation));
      j["corners_px"] = corners(loc.detection.corners);
      j["confidence"] = loc.confidence;
      j["reprojection_error_px"] = loc.pose.reprojection_error;
      j["ambiguous"] = loc.pose.ambiguous;
      j["rotation_std"] = loc.pose.rotation_std;
      j["position_std"] = loc.pose.position_std;
      j["alternative"] = {{"position", vec(loc.pose.alternative.translation)},
                          {"rotation", rotation(loc.pose.alternative.rotation)},
                          {"reprojection_error_px", loc.pose.alternative_error}};
      if (hasExtrinsics(cam)) {
        const RigidTransform f = cam.camera_to_frame * t;
        j["position_frame"] = vec(f.translation);
        j["rotation_frame"] = rotation(f.rotation);
      }
      if (robot && loc.found) j["platform"] = poseJson(*robot, loc.platform);
      text = fmt::format(
          "marker {} at centroid ({}, {}) px, {} px wide, confidence {}\n"
          "pnp (IPPE square): position ({}, {}, {}) mm in the camera frame, rotation vector "
          "({}, {}, {}) deg, reprojection error {} px{}\n"
          "  uncertainty (1 std): position {} mm, rotation {} deg\n",
          loc.found ? "found" : "rejected", num(d.centroid.x(), 6), num(d.centroid.y(), 6),
          num(d.width_px, 5), num(loc.confidence, 3), num(t.translation.x() * 1e3, 5),
          num(t.translation.y() * 1e3, 5), num(t.translation.z() * 1e3, 6),
          num(rotationVector(t.rotation).x() / kDeg, 4),
          num(rotationVector(t.rotation).y() / kDeg, 4),
          num(rotationVector(t.rotation).z() / kDeg, 4), num(loc.pose.reprojection_error, 3),
          loc.pose.ambiguous ? " (ambiguous: the mirror tilt fits about as well)" : "",
          num(loc.pose.position_std * 1e3, 3), num(loc.pose.rotation_std / kDeg, 3));
      if (robot && loc.found) text += fmt::format("platform: {}\n", poseText(*robot, loc.platform));
      if (!loc.found) text += fmt::format("not found: {}\n", loc.reason);
    } else {
      text = fmt::format("not found: {}\n", loc.reason);
    }
  }
  if (!d.found) text = fmt::format("not found: {}\n", d.reason);
  if (a.json)
    printJson(j);
  else
    fmt::print("{}", text);
  return found ? 0 : 1;
}

std::vector<double> numbers(const std::string& text, const std::string& option, size_t n) {
  const std::vector<double> v = parseList(text, option);
  if (v.size() != n)
    throw Error(fmt::format("{}: {} numbers expected, got {}", option, n, v.size()));
  return v;
}

Distractor parseDistractor(const std::string& text) {
  const std::string form = "disc:X,Y,DIAMETER or rect:X,Y,W,H[,ANGLE_DEG] (px)";
  const size_t colon = text.find(':');
  if (colon == std::string::npos)
    throw Error(fmt::format("--distractor: '{}' is not a distractor; expected {}", text, form));
  const std::string kind = text.substr(0, colon);
  const std::vector<double> v = parseList(text.substr(colon + 1), "--distractor");
  Distractor d;
  if (kind == "disc" && v.size() == 3) {
    d.shape = Distractor::Shape::Disc;
    d.centre = Vec2(v[0], v[1]);
    d.size = Vec2(v[2], v[2]);
  } else if (kind == "rect" && (v.size() == 4 || v.size() == 5)) {
    d.shape = Distractor::Shape::Rectangle;
    d.centre = Vec2(v[0], v[1]);
    d.size = Vec2(v[2], v[3]);
    d.angle = v.size() == 5 ? v[4] * kDeg : 0.0;
  } else {
    throw Error(fmt::format("--distractor: '{}' is not a distractor; expected {}", text, form));
  }
  if (!(d.size.x() > 0 && d.size.y() > 0))
    throw Error(fmt::format("--distractor: '{}': sizes must be > 0", text));
  return d;
}

RenderOptions renderOptions(const VisionArgs& a) {
  RenderOptions o;
  o.noise = a.noise;
  o.blur = a.blur;
  o.light = a.light;
  o.motion_blur = a.motion_blur;
  o.motion_angle = a.motion_angle_deg * kDeg;
  o.seed = a.seed;
  o.frame = !a.no_frame;
  o.cables = !a.no_cables;
  o.platform = !a.no_platform;
  if (!a.occlusion.empty()) {
    const auto v = numbers(a.occlusion, "--occlusion", 4);
    o.occlusion = {v[0], v[1], v[2], v[3]};
  }
  if (!a.distractor.empty()) o.distractors.push_back(parseDistractor(a.distractor));
  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw Error(what);
  };
  check(std::isfinite(a.noise) && a.noise >= 0 && a.noise <= 255,
        "--noise: must be within 0 to 255 (grey levels)");
  check(std::isfinite(a.blur) && a.blur >= 0 && a.blur <= 50,
        "--blur: must be within 0 to 50 (px)");
  check(std::isfinite(a.light) && a.light >= 0, "--light: must be >= 0 (a gain: 1 nominal)");
  check(std::isfinite(a.motion_blur) && a.motion_blur >= 0 && a.motion_blur <= 100,
        "--motion-blur: must be within 0 to 100 (px)");
  return o;
}

int cmdRender(const VisionArgs& a) {
  const RobotModel r = loadRobot(a.robot);
  const CameraModel cam = cameraFor(a.camera);
  MarkerSpec marker = markerFor(a);
  marker.marker_to_platform = defaultMarkerMount(r);
  const Pose x = a.pose.empty() ? r.home() : readPose(r, a.pose, a.mm_deg, "--pose");
  warnIfOutsideBox(r, x, a.mm_deg, "--pose");
  const RenderOptions o = renderOptions(a);
  RenderTruth t;
  const Image im = renderScene(r, x, cam, {marker}, o, &t);
  try {
    writeImage(im, a.out);
  } catch (const Error& e) {
    throw Error(fmt::format("--out: {}", e.what()));
  }
  if (a.json) {
    printJson({{"robot", r.name()},
               {"camera", cam.name},
               {"pose", poseJson(r, x)},
               {"marker", toString(marker)},
               {"file", a.out},
               {"in_view", t.in_view},
               {"corners_px", corners(t.corners)},
               {"centre_px", vec(t.centre)},
               {"marker_position", vec(t.marker_to_camera.translation)},
               {"marker_rotation", rotation(t.marker_to_camera.rotation)}});
    return 0;
  }
  fmt::print("{} at {} as camera {} sees it: wrote {} ({}x{} px)\n", r.name(), poseText(r, x),
             cam.name, a.out, im.width, im.height);
  fmt::print("marker {}: centre ({}, {}) px, at ({}, {}, {}) mm in the camera frame{}\n",
             toString(marker), num(t.centre.x(), 6), num(t.centre.y(), 6),
             num(t.marker_to_camera.translation.x() * 1e3, 5),
             num(t.marker_to_camera.translation.y() * 1e3, 5),
             num(t.marker_to_camera.translation.z() * 1e3, 6), t.in_view ? "" : " (not in view)");
  return 0;
}

int cmdCalibrate(const VisionArgs& a) {
  if (a.images.empty()) throw Error("IMAGES: give the chessboard images");
  const ChessboardSpec b = parseBoard(a.board, "--board");
  std::vector<Image> ims;
  for (const std::string& p : a.images) ims.push_back(readImageFor(p, "IMAGES"));
  CalibrationOptions co;
  co.distortion_terms = a.distortion_terms;
  if (a.distortion_terms != 4 && a.distortion_terms != 5 && a.distortion_terms != 8)
    throw Error("--distortion-terms: 4 (k1 k2 p1 p2), 5 (and k3) or 8 (the rational model)");
  const CameraCalibration cal = calibrateCamera(ims, b, co, a.images);
  CameraModel cam = cal.camera;
  cam.name = a.out;
  try {
    saveCameraFile(cam, a.out);
  } catch (const Error& e) {
    throw Error(fmt::format("--out: {}", e.what()));
  }
  std::vector<std::string> unused;
  for (size_t i = 0; i < a.images.size(); ++i)
    if (std::find(cal.used.begin(), cal.used.end(), static_cast<int>(i)) == cal.used.end())
      unused.push_back(a.images[i]);
  if (a.json) {
    json views = json::array();
    for (size_t k = 0; k < cal.used.size(); ++k)
      views.push_back(
          {{"image", a.images[static_cast<size_t>(cal.used[k])]}, {"rms_px", cal.view_errors[k]}});
    printJson({{"file", a.out},
               {"rms_px", cal.rms},
               {"image_width", cam.width},
               {"image_height", cam.height},
               {"camera_matrix", {{cam.fx, 0, cam.cx}, {0, cam.fy, cam.cy}, {0, 0, 1}}},
               {"distortion_coefficients", cam.distortion},
               {"views", views},
               {"board_not_found", unused}});
    return 0;
  }
  fmt::print(
      "calibrated from {} of {} images ({}x{} board of {} mm squares): RMS reprojection "
      "error {} px\n",
      cal.used.size(), a.images.size(), b.cols, b.rows, num(b.square * 1e3, 4), num(cal.rms, 3));
  fmt::print("  fx {} px, fy {} px, cx {} px, cy {} px\n  distortion {}\n", num(cam.fx, 7),
             num(cam.fy, 7), num(cam.cx, 6), num(cam.cy, 6), fmt::join(cam.distortion, ", "));
  for (const std::string& u : unused) fmt::print("  board not found in {}\n", u);
  fmt::print("wrote {}\n", a.out);
  return 0;
}

int cmdBoards(const VisionArgs& a) {
  const CameraModel cam = cameraFor(a.camera);
  const ChessboardSpec b = parseBoard(a.board, "--board");
  if (a.views < 1 || a.views > 1000) throw Error("--views: 1 to 1000");
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (!fs::is_directory(a.out, ec))
    throw Error(fmt::format("--out: cannot create folder {}", a.out));
  RenderOptions o = renderOptions(a);
  std::vector<std::string> files;
  const auto poses = calibrationBoardPoses(cam, b, a.views, a.seed);
  for (size_t i = 0; i < poses.size(); ++i) {
    o.seed = a.seed + i;
    const std::string f = (fs::path(a.out) / fmt::format("board_{:02d}.png", i + 1)).string();
    writeImage(renderChessboard(cam, b, poses[i], o), f);
    files.push_back(f);
  }
  if (a.json) {
    printJson({{"camera", cam.name}, {"files", files}});
    return 0;
  }
  fmt::print("wrote {} chessboard images as camera {} sees them to {}\n", files.size(), cam.name,
             a.out);
  return 0;
}

int cmdSweep(const VisionArgs& a) {
  const RobotModel r = loadRobot(a.robot);
  const CameraModel cam = cameraFor(a.camera);
  VisionSweepOptions o;
  o.poses = a.poses;
  o.burst = a.burst;
  o.orientations = !a.no_orientations;
  o.max_noise = a.max_noise;
  o.max_blur = a.max_blur;
  o.min_light = a.min_light;
  o.max_light = a.max_light;
  o.hidden = a.hidden;
  o.seed = a.seed;
  o.marker = markerFor(a);
  if (a.poses < 1 || a.poses > 1000000) throw Error("--poses: 1 to 1000000");
  if (a.burst < 1 || a.burst > 1000) throw Error("--burst: 1 to 1000");
  const VisionSweepResult s = sweepWorkspace(r, cam, o);
  struct Row {
    const char* key;
    const char* name;
    const std::vector<double>* v;
    double scale;
    const char* unit;
  };
  const std::vector<Row> rows = {
      {"corner_px", "corner error", &s.corner_px, 1, "px"},
      {"similarity_lateral_mm", "similarity (8): lateral error", &s.similarity_lateral, 1e3, "mm"},
      {"similarity_depth_percent", "similarity (10)-(11): depth error", &s.similarity_depth, 100,
       "%"},
      {"pnp_position_mm", "pnp: marker position error", &s.pnp_position, 1e3, "mm"},
      {"pnp_angle_deg", "pnp: marker rotation error", &s.pnp_angle, 1 / kDeg, "deg"},
      {"platform_position_mm", "pnp: platform position error", &s.platform_position, 1e3, "mm"},
      {"pnp_rotation_std_deg", "pnp: stated rotation std", &s.pnp_rotation_std, 1 / kDeg, "deg"},
      {"pnp_position_std_mm", "pnp: stated position std", &s.pnp_position_std, 1e3, "mm"}};
  if (a.json) {
    json j = {{"robot", r.name()},
              {"camera", cam.name},
              {"frames", s.frames},
              {"detected", s.detected},
              {"hidden_frames", s.hidden_frames},
              {"false_poses", s.false_poses},
              {"ambiguous", s.ambiguous},
              {"within_3_std", s.within_3_std},
              {"misses", s.misses}};
    for (const Row& row : rows) {
      const Distribution d = distribution(*row.v);
      j[row.key] = {{"median", d.median * row.scale},
                    {"p95", d.p95 * row.scale},
                    {"max", d.max * row.scale},
                    {"n", d.n}};
    }
    printJson(j);
    return 0;
  }
  fmt::print(
      "{} with camera {}: {} poses{}, bursts of {} frame(s), noise up to {}, blur up to {} "
      "px, light {} to {}\n",
      r.name(), cam.name, a.poses, o.orientations ? " (orientations included)" : "", a.burst,
      num(a.max_noise, 3), num(a.max_blur, 3), num(a.min_light, 3), num(a.max_light, 3));
  fmt::print(
      "detected {} of {} in view ({}%); marker hidden in {} frames, a pose reported for {}; "
      "{} IPPE ambiguities\n",
      s.detected, s.frames, num(s.frames ? 100.0 * s.detected / s.frames : 0, 4), s.hidden_frames,
      s.false_poses, s.ambiguous);
  fmt::print("  {:<36} {:>10} {:>10} {:>10}\n", "", "median", "p95", "max");
  for (const Row& row : rows) {
    const Distribution d = distribution(*row.v);
    fmt::print("  {:<36} {:>10} {:>10} {:>10} {}\n", row.name, num(d.median * row.scale, 4),
               num(d.p95 * row.scale, 4), num(d.max * row.scale, 4), row.unit);
  }
  fmt::print("  pnp: {} of {} poses within 3 std of the truth in rotation and position\n",
             s.within_3_std, s.pnp_angle.size());
  for (const std::string& m : s.misses) fmt::print("  missed {}\n", m);
  return 0;
}

int cmdWatch(const VisionArgs& a) {
  if (a.frames < 0) throw Error(fmt::format("--frames {}: must be >= 0 (0: to the end)", a.frames));
  const RobotModel r = loadRobot(a.robot.empty() ? "cube2" : a.robot);
  CameraPoseOptions o;
  o.device = a.video;
  o.camera = a.camera;
  o.marker = markerFor(a);
  std::optional<CameraFrameLocator> loc;
  try {
    loc.emplace(r, o);
  } catch (const Error& e) {
    throw Error(fmt::format("SPEC: {}", e.what()));
  }
  if (!a.json) {
    fmt::print("watching {} with camera {} for {} on {}{}\n", a.video, loc->camera().name,
               toString(o.marker), r.name(),
               loc->controls().empty() ? "" : fmt::format(" (controls: {})", loc->controls()));
  }
  CameraPose p;
  double t0 = -1;
  while ((a.frames == 0 || p.frames < a.frames) && loc->next(p)) {
    if (t0 < 0) t0 = p.capture_time;
    const double t = p.capture_time - t0;
    if (a.json) {
      const json j = {{"frame", p.frame},
                      {"t", t},
                      {"found", p.found},
                      {"platform", p.found ? poseJson(r, p.platform) : json(nullptr)},
                      {"confidence", p.confidence},
                      {"reason", p.found ? json(nullptr) : json(std::string(p.reason.data()))}};
      printJsonLine(j);
    } else if (p.found) {
      fmt::print("frame {:>5}  t={:>8.3f} s  {}  confidence {}\n", p.frame, t,
                 poseText(r, p.platform), num(p.confidence, 3));
    } else {
      fmt::print("frame {:>5}  t={:>8.3f} s  not found: {}\n", p.frame, t, p.reason.data());
    }
  }
  if (a.json) {
    const json j = {{"summary",
                     {{"frames", p.frames},
                      {"located", p.located},
                      {"not_found", p.not_found},
                      {"ended", p.ended},
                      {"controls", loc->controls()}}}};
    printJsonLine(j);
  } else {
    fmt::print("{} frames, {} located, {} not found{}\n", p.frames, p.located, p.not_found,
               p.ended ? " (the capture ended)" : "");
  }
  return p.located > 0 ? 0 : 1;
}

void addMarkerOptions(CLI::App* c, VisionArgs& a) {
  c->add_option("--marker", a.marker,
                "red-square (default) or aruco:DICT:ID (e.g. aruco:DICT_4X4_50:7)");
  c->add_option("--size-mm", a.size_mm, "the marker's side, mm (default 70, the paper's L)");
}

void addCameraOption(CLI::App* c, VisionArgs& a) {
  c->add_option("--camera", a.camera,
                "OpenCV calibration file (.yaml) or built-in camera (default cube2_webcam)");
}

void addRenderOptions(CLI::App* c, VisionArgs& a) {
  c->add_option("--noise", a.noise, "Gaussian sensor noise, grey levels (default 0)");
  c->add_option("--blur", a.blur, "Gaussian blur sigma, px (default 0)");
  c->add_option("--light", a.light, "light gain (default 1; dim < 1 < bright)");
  c->add_option("--seed", a.seed, "noise seed (default 1)");
}

}  // namespace

void addVisionCommands(CLI::App& app, int& rc) {
  auto a = std::make_shared<VisionArgs>();
  auto* v = app.add_subcommand("vision", "the camera pose source: locate, render, calibrate");
  v->require_subcommand(1);

  auto* locate = v->add_subcommand("locate", "find the marker in an image and its pose");
  locate->add_option("IMAGE", a->image, "the camera's image (PNG, JPEG...)")->required();
  addCameraOption(locate, *a);
  addMarkerOptions(locate, *a);
  locate->add_option("--method", a->method,
                     "pnp (default: solvePnP, IPPE square) or similarity (the paper's (8)-(11))");
  locate->add_option("--home-image", a->home_image, "similarity: the image at the home position");
  locate->add_option("--home-distance-mm", a->home_distance_mm,
                     "similarity: camera to marker at home, bZ_hp (default 1080)");
  locate->add_option("--d-mm", a->d_mm, "similarity: d of (11) (default 148, CUBE^2)");
  locate->add_option("--robot", a->robot,
                     "pnp: the robot carrying the marker: its platform's pose and size limits");
  locate->add_flag("--no-subpixel", a->no_subpixel,
                   "the paper's contour only: its moments' centroid and minAreaRect's width");
  locate->add_flag("--json", a->json, "print one JSON document (m, rad, px)");
  locate->callback([a, &rc] { rc = cmdLocate(*a); });

  auto* watch = v->add_subcommand(
      "watch", "locate the platform in every frame of a camera, a video or an image sequence");
  watch
      ->add_option("SPEC", a->video,
                   "a V4L2 device index (0: /dev/video0), a video file, or an image sequence "
                   "such as dir/frame_%04d.png")
      ->required();
  addCameraOption(watch, *a);
  addMarkerOptions(watch, *a);
  watch->add_option("--robot", a->robot, "the robot carrying the marker (default cube2)");
  watch->add_option("--frames", a->frames, "stop after N frames (default 0: to the end)");
  watch->add_flag("--json", a->json, "JSON lines: one per frame (m, rad), then a summary");
  watch->callback([a, &rc] { rc = cmdWatch(*a); });

  auto* render = v->add_subcommand("render", "draw what the camera sees of a robot at a pose");
  render->add_option("ROBOT", a->robot, "built-in robot name or .yaml file")->required();
  render->add_option("--pose", a->pose, "pose (default: home)");
  render->add_flag("--mm-deg", a->mm_deg, "--pose in mm and deg");
  addCameraOption(render, *a);
  render->add_option("--out", a->out, "the image to write (.png...)")->required();
  addMarkerOptions(render, *a);
  addRenderOptions(render, *a);
  render->add_option("--motion-blur", a->motion_blur, "motion blur length, px (default 0)");
  render->add_option("--motion-angle-deg", a->motion_angle_deg, "its direction in the image (deg)");
  render->add_option("--occlusion", a->occlusion, "a hand: X,Y,W,H (px)");
  render->add_option("--distractor", a->distractor,
                     "a red object: disc:X,Y,DIAMETER or rect:X,Y,W,H[,ANGLE_DEG] (px)");
  render->add_flag("--no-frame", a->no_frame, "leave out the frame");
  render->add_flag("--no-cables", a->no_cables, "leave out the cables");
  render->add_flag("--no-platform", a->no_platform, "leave out the end-effector's body and plate");
  render->add_flag("--json", a->json, "print the ground truth as JSON");
  render->callback([a, &rc] { rc = cmdRender(*a); });

  auto* cal = v->add_subcommand("calibrate", "calibrate a camera from chessboard images");
  cal->add_option("IMAGES", a->images, "the chessboard images")->required();
  cal->add_option("--board", a->board, "chessboard:COLSxROWS:SQUARE_MM (inner corners)")
      ->required();
  cal->add_option("--out", a->out, "the calibration file to write (.yaml)")->required();
  cal->add_option("--distortion-terms", a->distortion_terms, "4, 5 (default) or 8");
  cal->add_flag("--json", a->json, "print one JSON document");
  cal->callback([a, &rc] { rc = cmdCalibrate(*a); });

  auto* boards = v->add_subcommand("boards", "render chessboard images for a calibration");
  addCameraOption(boards, *a);
  boards->add_option("--board", a->board, "chessboard:COLSxROWS:SQUARE_MM (inner corners)")
      ->required();
  boards->add_option("--views", a->views, "how many images (default 12)");
  boards->add_option("--out", a->out, "folder for board_01.png...")->required();
  addRenderOptions(boards, *a);
  boards->add_flag("--json", a->json, "print the files as JSON");
  boards->callback([a, &rc] { rc = cmdBoards(*a); });

  auto* sweep =
      v->add_subcommand("sweep", "the pipeline's accuracy over the workspace, on rendered frames");
  sweep->add_option("ROBOT", a->robot, "built-in robot name or .yaml file")->required();
  addCameraOption(sweep, *a);
  addMarkerOptions(sweep, *a);
  sweep->add_option("--poses", a->poses, "poses in the workspace box (default 200)");
  sweep->add_option("--burst", a->burst, "frames averaged per pose (default 1)");
  sweep->add_flag("--no-orientations", a->no_orientations, "at the home orientation only");
  sweep->add_option("--max-noise", a->max_noise, "noise sigma up to (default 5)");
  sweep->add_option("--max-blur", a->max_blur, "blur sigma up to, px (default 1.5)");
  sweep->add_option("--min-light", a->min_light, "dimmest light gain (default 0.35)");
  sweep->add_option("--max-light", a->max_light, "brightest light gain (default 1.6)");
  sweep->add_option("--hidden", a->hidden, "frames with the marker hidden (default 20)");
  sweep->add_option("--seed", a->seed, "seed (default 1)");
  sweep->add_flag("--json", a->json, "print one JSON document");
  sweep->callback([a, &rc] { rc = cmdSweep(*a); });
}

}  // namespace cablekit::cli
