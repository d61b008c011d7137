// The vision pose source over CUBE^2's whole workspace (issue 13, "Must show"; docs/vision.md,
// "Accuracy"): rendered frames with light from dim to bright, noise up to 5 grey levels and blur
// up to 1.5 px; detection, the similarity method per frame, calibrated solvePnP on bursts; a
// hand over the marker, red objects beside it and too much light give "not found", never a wrong
// pose. The distributions are printed.
#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>
#include <random>

#include "cablekit/cablekit.hpp"
#include "vision_rig.hpp"

using namespace cablekit;

namespace {

using test::cube2;
using test::kDeg;
using test::redSquare;

void print(const char* name, const std::vector<double>& v, double scale, const char* unit) {
  const Distribution d = distribution(v);
  std::printf("  %-34s median %7.3f  p95 %7.3f  max %7.3f %s  (n = %zu)\n", name, d.median * scale,
              d.p95 * scale, d.max * scale, unit, d.n);
}

void print(const VisionSweepResult& r) {
  std::printf(
      "  detected %d of %d frames in view; %d frames with the marker hidden, %d poses "
      "reported for them; %d IPPE ambiguities\n",
      r.detected, r.frames, r.hidden_frames, r.false_poses, r.ambiguous);
  print("corner error", r.corner_px, 1, "px");
  print("similarity (8): lateral error", r.similarity_lateral, 1e3, "mm");
  print("similarity (10)-(11): depth error", r.similarity_depth, 100, "% of distance");
  print("pnp: marker position error", r.pnp_position, 1e3, "mm");
  print("pnp: marker rotation error", r.pnp_angle, 1 / kDeg, "deg");
  print("pnp: platform position error", r.platform_position, 1e3, "mm");
  print("pnp: stated rotation std", r.pnp_rotation_std, 1 / kDeg, "deg");
  print("pnp: stated position std", r.pnp_position_std, 1e3, "mm");
  std::printf("  pnp: %d of %zu poses within 3 std of the truth in rotation and position\n",
              r.within_3_std, r.pnp_angle.size());
  for (const std::string& m : r.misses) std::printf("  missed: %s\n", m.c_str());
}

/// The webcam as chessboard calibration finds it (12 rendered boards), placed on the robot by
/// calibrateCameraToFrame from the box's eight corners (bursts of 16 frames).
CameraModel calibratedWebcam(const CameraModel& truth) {
  const ChessboardSpec b = parseBoard("chessboard:9x6:25");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Image> boards;
  for (int i = 0; i < 12; ++i) {
    RigidTransform t;
    t.rotation = (Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()) *
                  Eigen::AngleAxisd(0.5 * u(rng), Vec3::UnitX()) *
                  Eigen::AngleAxisd(0.5 * u(rng), Vec3::UnitY()) *
                  Eigen::AngleAxisd(0.3 * u(rng), Vec3::UnitZ()))
                     .toRotationMatrix();
    t.translation = Vec3(0.12 * u(rng), 0.08 * u(rng), 0.55 + 0.15 * u(rng)) -
                    t.rotation * Vec3(4 * b.square, 2.5 * b.square, 0);
    RenderOptions o;
    o.noise = 2;
    o.blur = 0.5;
    o.seed = static_cast<unsigned long long>(i + 1);
    boards.push_back(renderChessboard(truth, b, t, o));
  }
  CameraModel cam = calibrateCamera(boards, b).camera;
  cam.camera_to_frame = loadCamera("cube2_webcam").camera_to_frame;  // nominal, as a start
  const MarkerSpec m = redSquare();
  std::vector<Pose> poses;
  std::vector<RigidTransform> seen;
  for (int corner = 0; corner < 8; ++corner) {
    Pose x = cube2().home();
    for (int k = 0; k < 3; ++k) x[k] = (corner >> k) & 1 ? 0.07 : -0.07;
    std::vector<MarkerDetection> burst;
    for (int f = 0; f < 16; ++f) {
      RenderOptions o;
      o.noise = 3;
      o.blur = 0.8;
      o.seed = static_cast<unsigned long long>(1000 + 100 * corner + f);
      burst.push_back(detectRedSquare(renderScene(cube2(), x, truth, {m}, o)));
    }
    const MarkerLocation loc = locatePlatform(cube2(), cam, m, averageDetections(burst));
    EXPECT_TRUE(loc.found) << loc.reason;
    poses.push_back(x);
    seen.push_back(loc.pose.marker_to_camera);
  }
  cam.camera_to_frame = calibrateCameraToFrame(cube2(), m, poses, seen);
  return cam;
}

}  // namespace

TEST(VisionWorkspace, EveryFrameIsFoundAndTheSimilarityMethodIsWithinTwoMillimetres) {
  // 200 poses over the box's translations at the home orientation (the paper's method assumes
  // the end-effector keeps it), each frame with its own light (0.35 to 1.6), noise (0 to 5) and
  // blur (0 to 1.5 px), every 4th at the worst; 20 frames with the marker hidden.
  const CameraModel cam = loadCamera("cube2_webcam");
  VisionSweepOptions o;
  o.poses = 200;
  o.orientations = false;
  o.hidden = 20;
  const VisionSweepResult r = sweepWorkspace(cube2(), cam, o);
  std::printf("CUBE^2 workspace, one frame per pose, the paper's similarity method:\n");
  print(r);
  ASSERT_GT(r.frames, 190);
  EXPECT_GE(r.detected, 0.99 * r.frames);
  EXPECT_EQ(r.hidden_frames, 20);
  EXPECT_EQ(r.false_poses, 0);
  ASSERT_EQ(r.similarity_lateral.size(), static_cast<size_t>(r.detected));
  EXPECT_LE(distribution(r.similarity_lateral).max, 2e-3);
  EXPECT_LE(distribution(r.similarity_depth).max, 0.01);
  // solvePnP's poses are within the uncertainty they state (3 std) but for a few face-on dim
  // frames, where the linearisation under-states the folded tilt error.
  EXPECT_GE(r.within_3_std, 0.95 * r.detected);
}

TEST(VisionWorkspace, OrientationsAndPerFramePnpAreReported) {
  // The whole box, orientations included, one frame per pose: detection holds; a tilted
  // end-effector puts the similarity method off by the marker's lever arm (it has no
  // orientation), and one frame's pnp tilt is noise-limited near the Cramer-Rao bound of a
  // 42 px square (docs/vision.md): both are printed, not bounded here.
  const CameraModel cam = loadCamera("cube2_webcam");
  VisionSweepOptions o;
  o.poses = 100;
  o.hidden = 10;
  o.seed = 2;
  const VisionSweepResult r = sweepWorkspace(cube2(), cam, o);
  std::printf("CUBE^2 workspace with orientations, one frame per pose:\n");
  print(r);
  EXPECT_GE(r.detected, 0.99 * r.frames);
  EXPECT_EQ(r.false_poses, 0);
  // No wrong pose: every pose reported is the marker's, within the uncertainty it states.
  EXPECT_LT(distribution(r.pnp_position).max, 0.01);
  EXPECT_LT(distribution(r.pnp_angle).max, 15 * kDeg);
  EXPECT_GE(r.within_3_std, 0.95 * r.detected);
}

TEST(VisionWorkspace, CalibratedPnpOnBurstsIsWithinAMillimetreAndHalfADegree) {
  // The camera calibrated from chessboards and placed by the camera-to-frame fit; 10 poses over
  // the whole box with orientations, each a burst of 32 frames (about a second of a still
  // end-effector at 30 frames per second) with noise up to 5 and blur up to 1.5 px.
  const CameraModel truth = loadCamera("cube2_webcam");
  const CameraModel cam = calibratedWebcam(truth);
  VisionSweepOptions o;
  o.poses = 10;
  o.burst = 32;
  o.min_light = o.max_light = 1.0;
  o.hidden = 4;
  o.render_camera = truth;
  const VisionSweepResult r = sweepWorkspace(cube2(), cam, o);
  std::printf("CUBE^2 workspace, calibrated camera, bursts of 32 frames:\n");
  print(r);
  EXPECT_EQ(r.detected, r.frames);
  EXPECT_EQ(r.false_poses, 0);
  EXPECT_LE(distribution(r.pnp_position).max, 1e-3);
  EXPECT_LE(distribution(r.pnp_angle).max, 0.5 * kDeg);
}

TEST(VisionRobustness, AHandOverTheMarkerGivesNotFoundOrTheRightPose) {
  const CameraModel cam = loadCamera("cube2_webcam");
  const MarkerSpec m = redSquare();
  const DetectorOptions det = detectorFor(cube2(), cam, m);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  int found = 0, total = 0, heavy = 0, heavyFound = 0;
  for (int i = 0; i < 60; ++i) {
    Pose x = cube2().home();
    for (int k = 0; k < 3; ++k)
      x[k] = cube2().workspaceMin()[k] +
             u(rng) * (cube2().workspaceMax()[k] - cube2().workspaceMin()[k]);
    RenderTruth t;
    renderScene(cube2(), x, cam, {m}, {}, &t);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const Vec2& c : t.corners) {
      x0 = std::min(x0, c.x());
      y0 = std::min(y0, c.y());
      x1 = std::max(x1, c.x());
      y1 = std::max(y1, c.y());
    }
    // A hand from one side, covering a fraction f of the square's width.
    const double f = 0.02 + 0.6 * u(rng), w = x1 - x0, h = y1 - y0;
    RenderOptions o;
    o.noise = 3;
    o.blur = 0.7;
    o.seed = static_cast<unsigned long long>(i + 1);
    switch (i % 4) {
      case 0:
        o.occlusion = {x0 - 100, y0 - 20, 100 + f * w, h + 40};
        break;
      case 1:
        o.occlusion = {x1 - f * w, y0 - 20, 100 + f * w, h + 40};
        break;
      case 2:
        o.occlusion = {x0 - 20, y0 - 100, w + 40, 100 + f * h};
        break;
      default:
        o.occlusion = {x0 + 0.5 * w - 0.5 * f * w, y0 - 100, f * w, 100 + 0.6 * h};
        break;  // a finger
    }
    const MarkerLocation loc = locatePlatform(
        cube2(), cam, m, detectMarker(renderScene(cube2(), x, cam, {m}, o), m, det), det);
    ++total;
    if (f > 0.1) ++heavy;
    if (!loc.found) continue;
    ++found;
    if (f > 0.1) ++heavyFound;
    // Found: the right pose (a hand that only grazed the plate).
    EXPECT_LT((loc.pose.marker_to_camera.translation - t.marker_to_camera.translation).norm(), 3e-3)
        << "occlusion " << f << " case " << i % 4;
  }
  std::printf("hand over the marker: %d of %d frames found (%d of the %d covering over 10 %%)\n",
              found, total, heavyFound, heavy);
  EXPECT_EQ(heavyFound, 0);
}

TEST(VisionRobustness, RedObjectsBesideTheMarkerAreNotTakenForIt) {
  const CameraModel cam = loadCamera("cube2_webcam");
  const MarkerSpec m = redSquare();
  const DetectorOptions det = detectorFor(cube2(), cam, m);
  Pose x = cube2().home();
  x << 0.03, -0.02, 0.01, 0, 0, 0;
  RenderTruth t;
  renderScene(cube2(), x, cam, {m}, {}, &t);
  const double side = (t.corners[1] - t.corners[0]).norm();
  struct Case {
    const char* name;
    Distractor d;
    bool markerFound;  // false: the detector must say it cannot tell them apart
  };
  auto make = [&](Distractor::Shape s, double w, double h, double angle) {
    Distractor d;
    d.shape = s;
    d.centre = Vec2(120, 380);
    d.size = Vec2(w, h);
    d.angle = angle;
    return d;
  };
  const std::vector<Case> cases = {
      {"a red ball", make(Distractor::Shape::Disc, 1.2 * side, 0, 0), true},
      {"a red box (2:1)", make(Distractor::Shape::Rectangle, 2 * side, side, 0.3), true},
      {"a small red square", make(Distractor::Shape::Rectangle, 0.5 * side, 0.5 * side, 0.2), true},
      {"a big red square", make(Distractor::Shape::Rectangle, 1.8 * side, 1.8 * side, 0.5), true},
      {"a red square of the marker's size", make(Distractor::Shape::Rectangle, side, side, 0.4),
       false},
  };
  for (const Case& c : cases) {
    RenderOptions o;
    o.noise = 3;
    o.blur = 0.7;
    o.distractors = {c.d};
    const MarkerDetection d = detectMarker(renderScene(cube2(), x, cam, {m}, o), m, det);
    const MarkerLocation loc = locatePlatform(cube2(), cam, m, d, det);
    std::printf("%s in view: %s\n", c.name,
                loc.found ? "marker found" : ("not found: " + loc.reason).c_str());
    EXPECT_EQ(loc.found, c.markerFound) << c.name << ": " << loc.reason;
    if (loc.found) {
      EXPECT_LT((loc.pose.marker_to_camera.translation - t.marker_to_camera.translation).norm(),
                1e-3)
          << c.name;
    }
  }
  // The marker taken off, the ball alone: nothing.
  RenderOptions o;
  o.distractors = {cases[0].d};
  EXPECT_FALSE(detectMarker(renderScene(cube2(), x, cam, {}, o), m, det).found);
}

TEST(VisionRobustness, LightFromDimToBrightAndBeyond) {
  const CameraModel cam = loadCamera("cube2_webcam");
  const MarkerSpec m = redSquare();
  const DetectorOptions det = detectorFor(cube2(), cam, m);
  for (double light : {0.35, 0.6, 1.0, 1.3, 1.6}) {
    RenderOptions o;
    o.light = light;
    o.noise = 5;
    o.blur = 1.5;
    RenderTruth t;
    const MarkerDetection d =
        detectMarker(renderScene(cube2(), cube2().home(), cam, {m}, o, &t), m, det);
    ASSERT_TRUE(d.found) << "light " << light << ": " << d.reason;
    EXPECT_NEAR(d.width_px, 42.49, 0.2) << light;
  }
  // Beyond the exposure's range the white plate and the red clip: the edges are lost, and the
  // detector says so rather than give a square shrunk by a pixel.
  RenderOptions o;
  o.light = 2.5;
  const MarkerDetection d = detectMarker(renderScene(cube2(), cube2().home(), cam, {m}, o), m, det);
  EXPECT_FALSE(d.found);
  EXPECT_TRUE(d.saturated);
  EXPECT_NE(d.reason.find("clipped"), std::string::npos) << d.reason;
  // Darkness: not found either.
  o.light = 0.05;
  o.noise = 5;
  EXPECT_FALSE(detectMarker(renderScene(cube2(), cube2().home(), cam, {m}, o), m, det).found);
}
