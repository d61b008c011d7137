// The vision pipeline of CUBE^2 (issue 13, docs/vision.md): the synthetic camera's exact
// picture, the paper's method (8)-(11) and its figures, the calibration file, chessboard
// calibration, solvePnP with both IPPE solutions, ArUco, the camera-to-frame fit.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "cablekit/cablekit.hpp"
#include "vision_rig.hpp"

using namespace cablekit;
namespace fs = std::filesystem;

namespace {

using test::cube2;
using test::kDeg;
using test::redSquare;

/// Best match of detected corners to the truth over the square's four relabellings (px).
double cornerError(const MarkerDetection& d, const RenderTruth& t) {
  double best = 1e300;
  for (size_t k = 0; k < 4; ++k) {
    double m = 0;
    for (size_t j = 0; j < 4; ++j) m = std::max(m, (d.corners[(j + k) % 4] - t.corners[j]).norm());
    best = std::min(best, m);
  }
  return best;
}

fs::path scratchDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("cablekit-vision-" + name + "-" + std::to_string(getpid()));
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST(VisionCamera, BuiltInCube2WebcamIsThePapersSetUp) {
  const CameraModel c = loadCamera("cube2_webcam");
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_NEAR(c.fx, 42.49 * 1080 / 70, 0.01);  // C_f of (9), corrected (docs/vision.md)
  ASSERT_EQ(c.distortion.size(), 5u);
  // 1080 mm above the marker at home, looking down (camera z = -Z of the frame).
  const RigidTransform home =
      platformTransform(cube2(), cube2().home()) * redSquare().marker_to_platform;
  const Vec3 inCamera = c.camera_to_frame.inverse().apply(home.translation);
  EXPECT_NEAR(inCamera.z(), 1.080, 1e-12);
  EXPECT_NEAR(c.camera_to_frame.rotation.col(2).dot(Vec3::UnitZ()), -1.0, 1e-12);
  EXPECT_TRUE(c.validate().empty());
}

TEST(VisionCamera, FileStorageRoundTripKeepsEveryValue) {
  CameraModel c = loadCamera("cube2_webcam");
  c.rms_error = 0.123;
  c.camera_to_frame.rotation =
      Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  c.camera_to_frame.translation = Vec3(0.1, -0.2, 1.3);
  const fs::path dir = scratchDir("roundtrip");
  for (const char* ext : {".yaml", ".xml", ".json"}) {
    const std::string path = (dir / (std::string("cam") + ext)).string();
    saveCameraFile(c, path);
    const CameraModel r = loadCamera(path);
    EXPECT_DOUBLE_EQ(r.fx, c.fx) << ext;
    EXPECT_DOUBLE_EQ(r.cy, c.cy) << ext;
    EXPECT_EQ(r.distortion, c.distortion) << ext;
    EXPECT_DOUBLE_EQ(r.rms_error, 0.123) << ext;
    EXPECT_LT((r.camera_to_frame.rotation - c.camera_to_frame.rotation).norm(), 1e-15) << ext;
    EXPECT_LT((r.camera_to_frame.translation - c.camera_to_frame.translation).norm(), 1e-15);
  }
  // The standard keys, as OpenCV's calibration sample writes them.
  std::ifstream in(dir / "cam.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key :
       {"camera_matrix", "distortion_coefficients", "image_width", "image_height"})
    EXPECT_NE(text.find(key), std::string::npos) << key;
  fs::remove_all(dir);
}

TEST(VisionCamera, BadFilesAreNamedWithTheMissingKey) {
  const fs::path dir = scratchDir("bad");
  const std::string path = (dir / "nokey.yaml").string();
  {
    std::ofstream out(path);
    out << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  }
  try {
    loadCamera(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("camera_matrix"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadCamera((dir / "missing.yaml").string()), Error);
  try {
    loadCamera("cube2_webcm");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'cube2_webcam'"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(VisionRender, TheSquareIsFilledWithItsExactArea) {
  // No distortion, nothing but the square on the background: the red coverage summed over the
  // pixels is the area of the projected corners' polygon.
  CameraModel c = loadCamera("cube2_webcam");
  c.distortion.clear();
  RenderOptions o;
  o.frame = o.cables = o.platform = false;
  Pose x = cube2().home();
  x[5] = 17 * kDeg;  // yawed, so the edges cross the pixels at every phase
  x[0] = 0.0123;
  RenderTruth t;
  const Image im = renderScene(cube2(), x, c, {redSquare()}, o, &t);
  ASSERT_TRUE(t.in_view);
  const Image bg = renderScene(cube2(), x, c, {}, o);
  double coverage = 0;
  for (int y = 0; y < im.height; ++y)
    for (int xx = 0; xx < im.width; ++xx) {
      const double red = im.at(xx, y, 2) - bg.at(xx, y, 2);
      coverage += red / (205.0 - bg.at(xx, y, 2));
    }
  double area = 0;
  for (size_t k = 0; k < 4; ++k) {
    const Vec2& a = t.corners[k];
    const Vec2& b = t.corners[(k + 1) % 4];
    area += 0.5 * (a.x() * b.y() - b.x() * a.y());
  }
  EXPECT_NEAR(coverage, std::abs(area), 0.5) << "area " << area;  // 8-bit rounding only
}

TEST(VisionRender, CornersAreRecoveredToAHundredthOfAPixelThroughTheDistortion) {
  const CameraModel c = loadCamera("cube2_webcam");
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  double worst = 0;
  for (int i = 0; i < 12; ++i) {
    Pose x(6);
    for (int k = 0; k < 6; ++k)
      x[k] = cube2().workspaceMin()[k] +
             u(rng) * (cube2().workspaceMax()[k] - cube2().workspaceMin()[k]);
    RenderTruth t;
    const Image im = renderScene(cube2(), x, c, {redSquare()}, {}, &t);
    const MarkerDetection d = detectRedSquare(im);
    ASSERT_TRUE(d.found) << d.reason;
    worst = std::max(worst, cornerError(d, t));
  }
  EXPECT_LT(worst, 0.015);
}

TEST(VisionRender, NoiseBlurAndLightAreApplied) {
  const CameraModel c = loadCamera("cube2_webcam");
  RenderOptions o;
  const Image clean = renderScene(cube2(), cube2().home(), c, {redSquare()}, o);
  o.noise = 5;
  const Image noisy = renderScene(cube2(), cube2().home(), c, {redSquare()}, o);
  double s = 0, s2 = 0;
  size_t n = 0;
  for (size_t i = 0; i < clean.pixels.size(); ++i) {
    if (clean.pixels[i] < 20 || clean.pixels[i] > 235) continue;  // away from clipping
    const double d = double(noisy.pixels[i]) - clean.pixels[i];
    s += d;
    s2 += d * d;
    ++n;
  }
  EXPECT_NEAR(s / n, 0, 0.05);
  EXPECT_NEAR(std::sqrt(s2 / n - (s / n) * (s / n)), 5.0, 0.1);
  o.noise = 0;
  o.light = 0.5;
  const Image dim = renderScene(cube2(), cube2().home(), c, {redSquare()}, o);
  EXPECT_NEAR(dim.at(5, 5, 1), 0.5 * clean.at(5, 5, 1), 1.0);
  EXPECT_THROW(
      {
        RenderOptions bad;
        bad.noise = -1;
        renderScene(cube2(), cube2().home(), c, {redSquare()}, bad);
      },
      Error);
}

TEST(VisionPaper, FocalLengthFromTheHomeFigures) {
  // Sec. 6: L = 70 mm, bZ_hp = 1080 mm, P = 42.49 px, C_f = 650.1. Eq. (9) as printed,
  // C_f / L = bZ_hp / P, gives C_f = L bZ_hp / P = 1779.2 (and (10) would not invert it); the
  // triangle similarity of [34] and (10) need C_f = P bZ_hp / L = 655.56 px, 0.84 % above the
  // paper's 650.1 (which would put the marker at 1071.0 mm, or make it 42.14 px wide).
  EXPECT_NEAR(0.070 * 1.080 / 42.49, 1.7792e-3, 1e-7);  // (9) as printed, in m: not 650.1
  const double cf = similarityFocal(42.49, 1.080, 0.070);
  EXPECT_NEAR(cf, 655.56, 0.01);
  EXPECT_NEAR((cf - 650.1) / 650.1, 0.0084, 0.0001);
  EXPECT_NEAR(650.1 * 0.070 / 42.49, 1.0710, 0.0001);  // (10) with the paper's C_f at home
  // (10) inverts (9): the home distance back.
  MarkerDetection d;
  d.found = true;
  d.width_px = 42.49;
  const SimilarityHome h = similarityHome(d, 0.070, 1.080, Vec2(320, 240));
  EXPECT_NEAR(locateSimilarity(d, h, 0.148).Z_cp, 1.080, 1e-12);
}

TEST(VisionPaper, HomeImageShowsTheMarkerAt42Point49Pixels) {
  const CameraModel c = loadCamera("cube2_webcam");
  const MarkerDetection d = detectRedSquare(renderScene(cube2(), cube2().home(), c, {redSquare()}));
  ASSERT_TRUE(d.found) << d.reason;
  EXPECT_NEAR(d.width_px, 42.49, 0.02);
  EXPECT_NEAR(similarityFocal(d.width_px, 1.080, 0.070), c.fx, 0.3);
}

TEST(VisionPaper, EquationsEightToElevenGiveTheDisplacementWithThePrintedSigns) {
  // The paper's camera (looking down, image x along -X): moving the end-effector by (dx, dy, dz)
  // gives 0X_a = dx, 0Y_a = dy, 0Z_b = dz + d/2.
  const CameraModel c = loadCamera("cube2_webcam");
  const MarkerSpec m = redSquare();
  const MarkerDetection home = detectRedSquare(renderScene(cube2(), cube2().home(), c, {m}));
  ASSERT_TRUE(home.found);
  const SimilarityHome h = similarityHome(home, 0.070, 1.080, Vec2(c.cx, c.cy));
  const double d = 0.148;
  for (const Vec3& move :
       {Vec3(0.05, 0, 0), Vec3(0, -0.04, 0), Vec3(0, 0, 0.06), Vec3(-0.03, 0.02, -0.05)}) {
    Pose x = cube2().home();
    x.head<3>() += move;
    const MarkerDetection now = detectRedSquare(renderScene(cube2(), x, c, {m}));
    ASSERT_TRUE(now.found);
    const SimilarityResult r = locateSimilarity(now, h, d);
    EXPECT_NEAR(r.X_a, move.x(), 5e-4) << move.transpose();
    EXPECT_NEAR(r.Y_a, move.y(), 5e-4) << move.transpose();
    EXPECT_NEAR(r.Z_b - d / 2, move.z(), 0.002 * 1.08) << move.transpose();
    EXPECT_LT((similarityDisplacement(c, h, r) - Vec3(r.X_a, r.Y_a, r.Z_b - d / 2)).norm(), 1e-12);
  }
}

TEST(VisionPaper, ThePapersPolygonModeUsesTheContourAndMinAreaRect) {
  const CameraModel c = loadCamera("cube2_webcam");
  DetectorOptions o;
  o.subpixel = false;
  const MarkerDetection d =
      detectRedSquare(renderScene(cube2(), cube2().home(), c, {redSquare()}), o);
  ASSERT_TRUE(d.found) << d.reason;
  EXPECT_NEAR(d.width_px, 42.49, 1.0);  // whole pixels of the contour
}

TEST(VisionMarker, ParsesRedSquareAndArucoNames) {
  EXPECT_EQ(parseMarker("red-square", 0.07).kind, MarkerSpec::Kind::RedSquare);
  const MarkerSpec a = parseMarker("aruco:4x4_50:7", 0.05);
  EXPECT_EQ(a.kind, MarkerSpec::Kind::Aruco);
  EXPECT_EQ(a.dictionary, "DICT_4X4_50");
  EXPECT_EQ(a.id, 7);
  EXPECT_EQ(toString(a), "aruco:DICT_4X4_50:7");
  EXPECT_EQ(parseMarker("aruco:DICT_APRILTAG_36h11:3", 0.05).dictionary, "DICT_APRILTAG_36h11");
  for (const char* bad :
       {"blue-circle", "aruco:4X4_50", "aruco:4X4_51:1", "aruco:4X4_50:50", "aruco:4X4_50:x"})
    EXPECT_THROW(parseMarker(bad, 0.05), Error) << bad;
  try {
    parseMarker("aruco:DICT_4X4_5O:1", 0.05);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'DICT_4X4_50'"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(arucoDictionaryNames().size(), 21u);
}

TEST(VisionMarker, ParsesBoards) {
  const ChessboardSpec b = parseBoard("chessboard:9x6:25");
  EXPECT_EQ(b.cols, 9);
  EXPECT_EQ(b.rows, 6);
  EXPECT_DOUBLE_EQ(b.square, 0.025);
  for (const char* bad : {"chessboard:9x6", "charuco:9x6:25", "chessboard:9x9:25",
                          "chessboard:9x6:-1", "chessboard:9x6:25mm"})
    EXPECT_THROW(parseBoard(bad), Error) << bad;
}

TEST(VisionPose, IppeGivesBothSolutionsAndTheLowerErrorWins) {
  const CameraModel c = loadCamera("cube2_webcam");
  const MarkerSpec m = redSquare();
  Pose x = cube2().home();
  x << 0.04, -0.03, 0.02, 8 * kDeg, -6 * kDeg, 5 * kDeg;
  RenderTruth t;
  const Image im = renderScene(cube2(), x, c, {m}, {}, &t);
  const MarkerLocation loc = locatePlatform(cube2(), c, m, detectRedSquare(im));
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_FALSE(loc.pose.ambiguous);
  EXPECT_LT(loc.pose.reprojection_error, 0.01);
  EXPECT_GT(loc.pose.alternative_error, 5 * loc.pose.reprojection_error);
  // The mirror solution tilts the other way.
  EXPECT_GT(rotationAngle(loc.pose.alternative.rotation, t.marker_to_camera.rotation), 5 * kDeg);
  EXPECT_LT(rotationAngle(loc.pose.marker_to_camera.rotation, t.marker_to_camera.rotation),
            0.1 * kDeg);
  EXPECT_LT((loc.pose.marker_to_camera.translation - t.marker_to_camera.translation).norm(), 2e-4);
  // The platform's pose in the robot's coordinates.
  EXPECT_LT((loc.platform.head<3>() - x.head<3>()).norm(), 3e-4);
  EXPECT_LT((loc.platform.tail<3>() - x.tail<3>()).norm(), 0.15 * kDeg);
}

TEST(VisionPose, FrontoParallelNoiseIsReportedAmbiguousAndTheMirrorIsChosenByThePrior) {
  const CameraModel c = loadCamera("cube2_webcam");
  const MarkerSpec m = redSquare();
  RenderOptions o;
  o.noise = 5;
  o.seed = 3;
  RenderTruth t;
  const Image im = renderScene(cube2(), cube2().home(), c, {m}, o, &t);
  MarkerDetection d = detectRedSquare(im);
  ASSERT_TRUE(d.found);
  const Mat3 prior = expectedMarkerRotation(cube2(), c, m, cube2().home());
  orientMarkerCorners(d, c, m.size, prior);
  const MarkerPose p = solveMarkerPose(d, c, m.size, prior);
  ASSERT_TRUE(p.ok);
  EXPECT_TRUE(p.ambiguous);  // a square seen face-on: the image cannot tell the two tilts apart
  EXPECT_LE(rotationAngle(p.marker_to_camera.rotation, prior),
            rotationAngle(p.alternative.rotation, prior));
}

TEST(VisionPose, TheSquaresFourLabellingsAreResolvedTowardThePrior) {
  const CameraModel c = loadCamera("cube2_webcam");
  const MarkerSpec m = redSquare();
  for (double yaw : {-10.0, 0.0, 10.0}) {
    Pose x = cube2().home();
    x[5] = yaw * kDeg;
    const MarkerLocation loc =
        locatePlatform(cube2(), c, m, detectRedSquare(renderScene(cube2(), x, c, {m})));
    ASSERT_TRUE(loc.found);
    EXPECT_NEAR(loc.platform[5], yaw * kDeg, 0.05 * kDeg) << yaw;
  }
}

TEST(VisionAruco, SecondTargetIsFoundByIdAndLocated) {
  const CameraModel c = loadCamera("cube2_webcam");
  MarkerSpec a = parseMarker("aruco:DICT_4X4_50:7", 0.07);
  a.marker_to_platform = defaultMarkerMount(cube2());
  Pose x = cube2().home();
  x << -0.05, 0.03, 0.04, -7 * kDeg, 5 * kDeg, 20 * kDeg;
  RenderOptions o;
  o.noise = 2;
  o.blur = 0.7;
  RenderTruth t;
  const Image im = renderScene(cube2(), x, c, {a}, o, &t);
  const MarkerDetection d = detectAruco(im, a);
  ASSERT_TRUE(d.found) << d.reason;
  EXPECT_LT(cornerError(d, t), 0.1);
  // ArUco's corners come in the marker's own order: no relabelling needed.
  for (size_t k = 0; k < 4; ++k) EXPECT_LT((d.corners[k] - t.corners[k]).norm(), 0.1) << k;
  const MarkerLocation loc = locatePlatform(cube2(), c, a, d);
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_LT((loc.platform.head<3>() - x.head<3>()).norm(), 2e-3);
  EXPECT_NEAR(loc.platform[5], x[5], 0.3 * kDeg);
  // Another id is not this marker.
  MarkerSpec other = a;
  other.id = 8;
  const MarkerDetection none = detectAruco(im, other);
  EXPECT_FALSE(none.found);
  EXPECT_NE(none.reason.find("none with id 8"), std::string::npos) << none.reason;
  // Nor is the red square's detector fooled by it.
  EXPECT_FALSE(detectRedSquare(im).found);
}

TEST(VisionCalibration, ChessboardsRecoverTheCamera) {
  const CameraModel truth = loadCamera("cube2_webcam");
  const ChessboardSpec b = parseBoard("chessboard:9x6:25");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Image> images;
  for (int i = 0; i < 12; ++i) {
    RigidTransform t;
    t.rotation = (Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()) *
                  Eigen::AngleAxisd(0.5 * u(rng), Vec3::UnitX()) *
                  Eigen::AngleAxisd(0.5 * u(rng), Vec3::UnitY()) *
                  Eigen::AngleAxisd(0.3 * u(rng), Vec3::UnitZ()))
                     .toRotationMatrix();
    const Vec3 centre(4 * b.square, 2.5 * b.square, 0);
    t.translation = Vec3(0.12 * u(rng), 0.08 * u(rng), 0.55 + 0.15 * u(rng)) - t.rotation * centre;
    RenderOptions o;
    o.noise = 2;
    o.blur = 0.5;
    o.seed = static_cast<unsigned long long>(i + 1);
    images.push_back(renderChessboard(truth, b, t, o));
  }
  images.push_back(renderScene(cube2(), cube2().home(), truth, {redSquare()}));  // no board in it
  const CameraCalibration cal = calibrateCamera(images, b);
  EXPECT_EQ(cal.used.size(), 12u);
  EXPECT_LT(cal.rms, 0.1);
  EXPECT_NEAR(cal.camera.fx, truth.fx, 0.001 * truth.fx);
  EXPECT_NEAR(cal.camera.fy, truth.fy, 0.001 * truth.fy);
  EXPECT_NEAR(cal.camera.cx, truth.cx, 1.0);
  EXPECT_NEAR(cal.camera.cy, truth.cy, 1.0);
  EXPECT_NEAR(cal.camera.distortion[0], truth.distortion[0], 0.01);
  // The two cameras map rays to pixels alike over the middle of the image.
  double worst = 0;
  for (int y = 120; y <= 360; y += 40)
    for (int x = 160; x <= 480; x += 40) {
      const Vec2 n = undistortPixels(truth, {Vec2(x, y)})[0];
      worst = std::max(worst,
                       (projectPoints(cal.camera, {Vec3(n.x(), n.y(), 1)})[0] - Vec2(x, y)).norm());
    }
  EXPECT_LT(worst, 1.0);  // mostly the principal point's error, which camera_to_frame absorbs
  // Too few boards, or images of two sizes: errors that say so.
  EXPECT_THROW(calibrateCamera({images.back()}, b), Error);
  CameraModel small = truth;
  small.width = 320;
  small.height = 240;
  small.fx = small.fy = 330;
  small.cx = 160;
  small.cy = 120;
  std::vector<Image> mixed = {images[0], renderScene(cube2(), cube2().home(), small, {})};
  try {
    calibrateCamera(mixed, b, {}, {"a.png", "b.png"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("b.png"), std::string::npos) << e.what();
  }
}

TEST(VisionCalibration, KabschRecoversARigidTransform) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  RigidTransform t;
  t.rotation = Eigen::AngleAxisd(2.1, Vec3(g(rng), g(rng), g(rng)).normalized()).toRotationMatrix();
  t.translation = Vec3(0.3, -1.2, 0.8);
  std::vector<Vec3> a, b;
  for (int i = 0; i < 20; ++i) {
    a.emplace_back(0.1 * g(rng), 0.1 * g(rng), 0.1 * g(rng));
    b.push_back(t.apply(a.back()) + 1e-5 * Vec3(g(rng), g(rng), g(rng)));
  }
  double rms = 0;
  const RigidTransform f = fitRigidTransform(a, b, &rms);
  EXPECT_LT(rotationAngle(f.rotation, t.rotation), 1e-3 * kDeg * 100);
  EXPECT_LT((f.translation - t.translation).norm(), 1e-5);
  EXPECT_NEAR(rms, 1e-5 * std::sqrt(3.0), 5e-6);
  EXPECT_NEAR(f.rotation.determinant(), 1.0, 1e-12);
  // Mirrored points still give a rotation (the reflection guard), and collinear ones an error.
  std::vector<Vec3> m;
  for (const Vec3& p : a) m.emplace_back(-p.x(), p.y(), p.z());
  EXPECT_NEAR(fitRigidTransform(a, m).rotation.determinant(), 1.0, 1e-12);
  EXPECT_THROW(fitRigidTransform({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)},
                                 {Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 2, 0)}),
               Error);
  EXPECT_THROW(fitRigidTransform({Vec3(0, 0, 0)}, {Vec3(0, 0, 0)}), Error);
}

TEST(VisionCalibration, CameraToFrameFromAFewKnownPoses) {
  // The camera is not where the file says: 3 cm off and turned by 2 deg. Eight known poses
  // (the box's corners, as a jig or the calibrated robot would put the end-effector) seen by
  // the camera, each a burst of 8 frames, give the transform back.
  const CameraModel nominal = loadCamera("cube2_webcam");
  CameraModel real = nominal;
  real.camera_to_frame.rotation =
      Eigen::AngleAxisd(2 * kDeg, Vec3(0.3, -0.8, 0.5).normalized()).toRotationMatrix() *
      real.camera_to_frame.rotation;
  real.camera_to_frame.translation += Vec3(0.02, -0.015, 0.03);
  const MarkerSpec m = redSquare();
  std::vector<Pose> poses;
  std::vector<RigidTransform> seen;
  for (int corner = 0; corner < 8; ++corner) {
    Pose x = cube2().home();
    for (int k = 0; k < 3; ++k) x[k] = (corner >> k) & 1 ? 0.07 : -0.07;
    std::vector<MarkerDetection> burst;
    for (int f = 0; f < 8; ++f) {
      RenderOptions o;
      o.noise = 3;
      o.blur = 0.8;
      o.seed = static_cast<unsigned long long>(100 * corner + f + 1);
      burst.push_back(detectRedSquare(renderScene(cube2(), x, real, {m}, o)));
    }
    const MarkerLocation loc = locatePlatform(cube2(), nominal, m, averageDetections(burst));
    ASSERT_TRUE(loc.found) << loc.reason;
    poses.push_back(x);
    seen.push_back(loc.pose.marker_to_camera);
  }
  double rms = 0;
  const RigidTransform fit = calibrateCameraToFrame(cube2(), m, poses, seen, &rms);
  EXPECT_LT(rms, 5e-4);
  EXPECT_LT(rotationAngle(fit.rotation, real.camera_to_frame.rotation), 0.1 * kDeg);
  EXPECT_LT((fit.translation - real.camera_to_frame.translation).norm(), 2e-3);
  // With the fitted transform the platform is found where it is.
  CameraModel calibrated = nominal;
  calibrated.camera_to_frame = fit;
  Pose x = cube2().home();
  x << 0.03, 0.05, -0.02, 0, 0, 0;
  const MarkerLocation loc =
      locatePlatform(cube2(), calibrated, m, detectRedSquare(renderScene(cube2(), x, real, {m})));
  ASSERT_TRUE(loc.found);
  EXPECT_LT((loc.platform.head<3>() - x.head<3>()).norm(), 1e-3);
}

TEST(VisionBurst, AveragingFramesCutsTheNoiseAndAMovingMarkerIsRefused) {
  const CameraModel c = loadCamera("cube2_webcam");
  const MarkerSpec m = redSquare();
  RenderTruth t;
  std::vector<MarkerDetection> frames;
  double single = 0;
  for (int f = 0; f < 16; ++f) {
    RenderOptions o;
    o.noise = 5;
    o.seed = static_cast<unsigned long long>(f + 1);
    frames.push_back(detectRedSquare(renderScene(cube2(), cube2().home(), c, {m}, o, &t)));
    ASSERT_TRUE(frames.back().found);
    single += cornerError(frames.back(), t) / 16;
  }
  const MarkerDetection mean = averageDetections(frames);
  ASSERT_TRUE(mean.found);
  EXPECT_LT(cornerError(mean, t), 0.6 * single);
  Pose moved = cube2().home();
  moved[0] = 0.005;
  frames.push_back(detectRedSquare(renderScene(cube2(), moved, c, {m})));
  const MarkerDetection refused = averageDetections(frames);
  EXPECT_FALSE(refused.found);
  EXPECT_NE(refused.reason.find("moved"), std::string::npos) << refused.reason;
}
