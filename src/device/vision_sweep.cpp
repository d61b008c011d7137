// The accuracy sweep of the vision pipeline over a robot's workspace (docs/vision.md,
// "Accuracy"): rendered frames with random light, noise and blur, the pipeline's answers against
// the renderer's ground truth, and frames with the marker hidden that must give no pose.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "cablekit/device/vision.hpp"
#include "cablekit/error.hpp"
#include "vision_internal.hpp"

namespace cablekit {

namespace {

/// Corner error of a detection against the truth, over the square's relabellings.
double cornerError(const MarkerDetection& d, const RenderTruth& t, std::vector<double>& out) {
  size_t best = 0;
  double bestE = 1e300;
  for (size_t k = 0; k < 4; ++k) {
    double e = 0;
    for (size_t j = 0; j < 4; ++j) e += (d.corners[(j + k) % 4] - t.corners[j]).squaredNorm();
    if (e < bestE) {
      bestE = e;
      best = k;
    }
  }
  double m = 0;
  for (size_t j = 0; j < 4; ++j) {
    const double e = (d.corners[(j + best) % 4] - t.corners[j]).norm();
    out.push_back(e);
    m = std::max(m, e);
  }
  return m;
}

}  // namespace

Distribution distribution(std::vector<double> v) {
  Distribution d;
  d.n = v.size();
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    const double i = p * static_cast<double>(v.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(i));
    const size_t hi = std::min(v.size() - 1, lo + 1);
    return v[lo] + (i - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  d.median = q(0.5);
  d.p95 = q(0.95);
  d.max = v.back();
  return d;
}

VisionSweepResult sweepWorkspace(const RobotModel& robot, const CameraModel& camera,
                                 const VisionSweepOptions& o) {
  if (o.poses < 0 || o.burst < 1 || o.hidden < 0)
    throw Error("vision sweep: poses and hidden must be >= 0, burst >= 1");
  if (!(o.max_noise >= 0 && o.max_blur >= 0 && o.min_light > 0 && o.max_light >= o.min_light))
    throw Error("vision sweep: noise and blur must be >= 0, 0 < min light <= max light");
  const CameraModel& rcam = o.render_camera ? *o.render_camera : camera;
  MarkerSpec marker = o.marker;
  if (detail::isIdentity(marker.marker_to_platform))
    marker.marker_to_platform = defaultMarkerMount(robot);
  const DetectorOptions det = detectorFor(robot, camera, marker);
  const std::vector<MarkerSpec> markers = {marker};
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0, 1);
  unsigned long long seed = o.seed * 1000003ull;
  VisionSweepResult r;

  auto burst = [&](const Pose& x, RenderOptions ro, RenderTruth& truth) {
    std::vector<MarkerDetection> ds;
    for (int k = 0; k < o.burst; ++k) {
      ro.seed = ++seed;
      ds.push_back(detectMarker(renderScene(robot, x, rcam, markers, ro, &truth), marker, det));
    }
    return o.burst == 1 ? ds.front() : averageDetections(ds, det);
  };

  // The similarity method's home reference: a burst of 16 home frames in average conditions.
  RenderTruth homeTruth;
  std::vector<MarkerDetection> homeFrames;
  for (int k = 0; k < 16; ++k) {
    RenderOptions ro;
    ro.noise = 0.5 * o.max_noise;
    ro.blur = 0.5 * o.max_blur;
    ro.seed = ++seed;
    homeFrames.push_back(
        detectMarker(renderScene(robot, robot.home(), rcam, markers, ro, &homeTruth), marker, det));
  }
  const MarkerDetection homeDet = averageDetections(homeFrames, det);
  const bool similarity = homeDet.found && marker.kind == MarkerSpec::Kind::RedSquare;
  SimilarityHome home;
  if (similarity)
    home = similarityHome(homeDet, marker.size, homeTruth.marker_to_camera.translation.z(),
                          Vec2(camera.cx, camera.cy));
  const Vec3 homeMarker =
      (platformTransform(robot, robot.home()) * marker.marker_to_platform).translation;
  const Mat3 prior = expectedMarkerRotation(robot, camera, marker, robot.home());
  const int nt = robot.dof() >= 3 && robot.motion() != MotionPattern::PlanarRigid ? 3 : 2;
  // A pose uniform in the workspace box (its orientations too unless o.orientations is off).
  auto randomPose = [&] {
    Pose x = robot.home();
    for (int k = 0; k < robot.dof(); ++k)
      if (k < nt || o.orientations)
        x[k] =
            robot.workspaceMin()[k] + u(rng) * (robot.workspaceMax()[k] - robot.workspaceMin()[k]);
    return x;
  };

  for (int i = 0; i < o.poses; ++i) {
    const Pose x = randomPose();
    RenderOptions ro;
    const double lightLog =
        std::log(o.min_light) + u(rng) * (std::log(o.max_light) - std::log(o.min_light));
    ro.noise = o.max_noise * u(rng);
    ro.blur = o.max_blur * u(rng);
    ro.light = std::exp(lightLog);
    if (i % 4 == 0) {
      ro.noise = o.max_noise;
      ro.blur = o.max_blur;
      ro.light = (i / 4) % 2 == 0 ? o.min_light : o.max_light;
    }
    RenderTruth truth;
    const MarkerDetection d = burst(x, ro, truth);
    if (!truth.in_view) continue;
    ++r.frames;
    if (!d.found) {
      r.misses.push_back(fmt::format("pose {}: {}", i, d.reason));
      continue;
    }
    const MarkerLocation loc = locatePlatform(robot, camera, marker, d, det, prior);
    if (!loc.found) {
      r.misses.push_back(fmt::format("pose {}: {}", i, loc.reason));
      continue;
    }
    ++r.detected;
    cornerError(d, truth, r.corner_px);
    if (similarity) {
      const SimilarityResult s = locateSimilarity(d, home, 0.0);
      const Vec3 est = similarityDisplacement(camera, home, s);
      const Vec3 markerNow = (truth.platform_to_frame * marker.marker_to_platform).translation;
      const Vec3 e = est - (markerNow - homeMarker);
      r.similarity_lateral.push_back(e.head<2>().norm());
      r.similarity_depth.push_back(std::abs(e.z()) / truth.marker_to_camera.translation.z());
    }
    if (loc.pose.ambiguous) ++r.ambiguous;
    // The marker's pose in the robot's frame, through the camera's camera_to_frame: a calibrated
    // camera's own frame differs from the true one by its calibration's errors (a principal
    // point 0.6 px off turns it by 0.05 deg, 1 mm at the marker), which the camera-to-frame
    // fit takes up.
    const RigidTransform est = camera.camera_to_frame * loc.pose.marker_to_camera;
    const RigidTransform real = truth.platform_to_frame * marker.marker_to_platform;
    r.pnp_position.push_back((est.translation - real.translation).norm());
    r.pnp_angle.push_back(rotationAngle(est.rotation, real.rotation));
    r.platform_position.push_back((loc.platform.head(nt) - x.head(nt)).norm());
    r.pnp_rotation_std.push_back(loc.pose.rotation_std);
    r.pnp_position_std.push_back(loc.pose.position_std);
    if (r.pnp_angle.back() <= 3 * loc.pose.rotation_std &&
        r.pnp_position.back() <= 3 * loc.pose.position_std)
      ++r.within_3_std;
  }

  // The marker hidden: a hand over it (every other frame), or taken off with a red disc in view.
  for (int i = 0; i < o.hidden; ++i) {
    const Pose x = randomPose();
    RenderOptions ro;
    ro.noise = o.max_noise * u(rng);
    ro.blur = o.max_blur * u(rng);
    ro.seed = ++seed;
    RenderTruth truth;
    std::vector<MarkerSpec> shown = markers;
    renderScene(robot, x, rcam, markers, ro, &truth);
    if (i % 2 == 0) {
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      for (const Vec2& c : truth.corners) {
        x0 = std::min(x0, c.x());
        y0 = std::min(y0, c.y());
        x1 = std::max(x1, c.x());
        y1 = std::max(y1, c.y());
      }
      const double m = 0.25 * (x1 - x0);
      ro.occlusion = {x0 - m, y0 - m, x1 - x0 + 2 * m, y1 - y0 + 2 * m};
    } else {
      shown.clear();
      Distractor dd;
      dd.centre = truth.centre;
      dd.size = Vec2(0.8 * det.max_width, 0.8 * det.max_width);
      ro.distractors.push_back(dd);
    }
    ++r.hidden_frames;
    const Image im = renderScene(robot, x, rcam, shown, ro);
    const MarkerDetection d = detectMarker(im, marker, det);
    if (locatePlatform(robot, camera, marker, d, det, prior).found) ++r.false_poses;
  }
  return r;
}

}  // namespace cablekit
