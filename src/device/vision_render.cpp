// The synthetic camera (docs/vision.md, "The synthetic camera"): the robot's frame, cables and
// end-effector with its marker as a pinhole camera with distortion sees them. Every shape is a
// set of planar polygons in the robot's frame; their edges are subdivided, projected with
// cv::projectPoints (so distortion bends them) and filled with their exact area coverage by an
// accumulation rasteriser (signed areas per cell, summed along each row), then the light gain,
// blur and sensor noise are applied.
#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "cablekit/device/vision.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "opencv_bridge.hpp"
#include "vision_internal.hpp"

namespace cablekit {

namespace {

// Colours (BGR, 0-255, at light gain 1).
const Vec3 kBackground(112, 122, 131);    // the floor under the frame
const Vec3 kFrameBar(176, 178, 174);      // aluminium profiles
const Vec3 kCable(232, 232, 226);         // Dyneema
const Vec3 kPlatformBody(188, 186, 180);  // 3D-printed ABS
// The plate the marker is stuck on: light grey, so that neither side of the marker's edges
// saturates in the blue and green channels up to a light gain of 1.6 (docs/vision.md,
// "Lighting"); an ArUco's is white.
const Vec3 kPlate(150, 152, 152);
const Vec3 kWhitePlate(226, 228, 228);
const Vec3 kRed(45, 35, 205);     // the red square
const Vec3 kInk(28, 28, 30);      // ArUco's black
const Vec3 kSkin(124, 152, 214);  // a hand

constexpr double kNear = 0.01;  // m: nearer parts of a polygon are clipped away

/// Exact-coverage polygon filler over an image (the accumulation rasteriser of font-rs, R.
/// Levien 2016): each edge adds the signed area it leaves in every cell of its rows; a running
/// sum along the row gives each pixel's coverage. Rows remember the span they touched, so the cost
/// follows the polygons' area, not the image's.
class Rasterizer {
 public:
  Rasterizer(int w, int h)
      : w_(w),
        h_(h),
        a_(static_cast<size_t>(w + 2) * static_cast<size_t>(h), 0.f),
        lo_(static_cast<size_t>(h), INT_MAX),
        hi_(static_cast<size_t>(h), -1) {}

  /// Adds a closed polygon in OpenCV pixel coordinates (pixel centres at whole numbers), clipped
  /// to the image. Polygons of one shape must not overlap (their coverages add up).
  void add(const std::vector<Vec2>& poly) {
    if (poly.size() < 3) return;
    // Buffer coordinates: pixel i covers [i, i + 1).
    std::vector<Vec2> p;
    p.reserve(poly.size());
    for (const Vec2& q : poly) {
      if (!q.allFinite()) return;
      p.emplace_back(q.x() + 0.5, q.y() + 0.5);
    }
    clip(p, 0, 0.0, false);
    clip(p, 0, static_cast<double>(w_), true);
    clip(p, 1, 0.0, false);
    clip(p, 1, static_cast<double>(h_), true);
    if (p.size() < 3) return;
    // One winding for every polygon, so coverages of neighbours add instead of cancelling.
    double area = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec2& a = p[i];
      const Vec2& b = p[(i + 1) % p.size()];
      area += a.x() * b.y() - b.x() * a.y();
    }
    if (area < 0) std::reverse(p.begin(), p.end());
    for (size_t i = 0; i < p.size(); ++i) line(p[i], p[(i + 1) % p.size()]);
  }

  /// Blends colour into the float BGR image by the coverage so far, then clears.
  void composite(cv::Mat& img, const Vec3& bgr) {
    const float c0 = static_cast<float>(bgr[0]), c1 = static_cast<float>(bgr[1]),
                c2 = static_cast<float>(bgr[2]);
    for (int y = 0; y < h_; ++y) {
      const size_t yi = static_cast<size_t>(y);
      if (hi_[yi] < 0) continue;
      float* row = &a_[yi * static_cast<size_t>(w_ + 2)];
      auto* px = img.ptr<cv::Vec3f>(y);
      const int end = std::min(hi_[yi], w_ - 1);
      float acc = 0.f;
      for (int x = std::max(0, lo_[yi]); x <= end; ++x) {
        acc += row[x];
        const float alpha = std::min(1.f, std::abs(acc));
        if (alpha > 1e-6f) {
          cv::Vec3f& v = px[x];
          v[0] += alpha * (c0 - v[0]);
          v[1] += alpha * (c1 - v[1]);
          v[2] += alpha * (c2 - v[2]);
        }
      }
      std::fill(row + std::max(0, lo_[yi]), row + std::min(hi_[yi] + 2, w_ + 2), 0.f);
      lo_[yi] = INT_MAX;
      hi_[yi] = -1;
    }
  }

 private:
  /// Sutherland-Hodgman against one side of the window: keep coordinate axis >= v (or <= v).
  static void clip(std::vector<Vec2>& p, int axis, double v, bool upper) {
    if (p.empty()) return;
    std::vector<Vec2> out;
    out.reserve(p.size() + 4);
    auto inside = [&](const Vec2& q) { return upper ? q[axis] <= v : q[axis] >= v; };
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec2& a = p[i];
      const Vec2& b = p[(i + 1) % p.size()];
      const bool ia = inside(a), ib = inside(b);
      if (ia) out.push_back(a);
      if (ia != ib) {
        const double t = (v - a[axis]) / (b[axis] - a[axis]);
        Vec2 q = a + t * (b - a);
        q[axis] = v;
        out.push_back(q);
      }
    }
    p.swap(out);
  }

  void touch(int y, int x0, int x1) {
    const size_t yi = static_cast<size_t>(y);
    lo_[yi] = std::min(lo_[yi], x0);
    hi_[yi] = std::max(hi_[yi], x1);
  }

  // font-rs's draw_line: the signed area of the edge's trapezoids, per cell, into a_.
  void line(const Vec2& q0, const Vec2& q1) {
    if (std::abs(q0.y() - q1.y()) < 1e-12) return;
    const double dir = q0.y() < q1.y() ? 1.0 : -1.0;
    const Vec2& p0 = q0.y() < q1.y() ? q0 : q1;
    const Vec2& p1 = q0.y() < q1.y() ? q1 : q0;
    const double dxdy = (p1.x() - p0.x()) / (p1.y() - p0.y());
    double x = p0.x();
    const int y0 = std::max(0, static_cast<int>(std::floor(p0.y())));
    const int y1 = std::min(h_, static_cast<int>(std::ceil(p1.y())));
    const size_t stride = static_cast<size_t>(w_ + 2);
    for (int y = y0; y < y1; ++y) {
      float* row = &a_[static_cast<size_t>(y) * stride];
      const double dy =
          std::min(static_cast<double>(y + 1), p1.y()) - std::max(static_cast<double>(y), p0.y());
      const double xnext = x + dxdy * dy;
      const double d = dy * dir;
      const double xa = std::min(x, xnext), xb = std::max(x, xnext);
      const double xaf = std::floor(xa);
      const int xai = std::clamp(static_cast<int>(xaf), 0, w_);
      const double xbc = std::ceil(xb);
      const int xbi = std::clamp(static_cast<int>(xbc), 0, w_ + 1);
      if (xbi <= xai + 1) {
        const double xmf = 0.5 * (x + xnext) - xaf;
        row[xai] += static_cast<float>(d - d * xmf);
        row[xai + 1] += static_cast<float>(d * xmf);
        touch(y, xai, xai + 1);
      } else {
        const double s = 1.0 / (xb - xa);
        const double x0f = xa - xaf;
        const double a0 = 0.5 * s * (1.0 - x0f) * (1.0 - x0f);
        const double x1f = xb - xbc + 1.0;
        const double am = 0.5 * s * x1f * x1f;
        row[xai] += static_cast<float>(d * a0);
        if (xbi == xai + 2) {
          row[xai + 1] += static_cast<float>(d * (1.0 - a0 - am));
        } else {
          const double a1 = s * (1.5 - x0f);
          row[xai + 1] += static_cast<float>(d * (a1 - a0));
          for (int xi = xai + 2; xi < xbi - 1; ++xi) row[xi] += static_cast<float>(d * s);
          const double a2 = a1 + (xbi - xai - 3) * s;
          row[xbi - 1] += static_cast<float>(d * (1.0 - a2 - am));
        }
        row[xbi] += static_cast<float>(d * am);
        touch(y, xai, xbi);
      }
      x = xnext;
    }
  }

  int w_, h_;
  std::vector<float> a_;
  std::vector<int> lo_, hi_;
};

/// A set of non-overlapping planar polygons of one colour, at one depth in the painter's order.
struct Shape {
  std::vector<std::vector<Vec3>> polygons;  // camera frame (m)
  Vec3 colour;
  double depth = 0;  // distance of its reference point from the camera (m)
};

/// Keeps the part of a polygon with z >= kNear (camera frame).
std::vector<Vec3> clipNear(const std::vector<Vec3>& p) {
  std::vector<Vec3> out;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3& a = p[i];
    const Vec3& b = p[(i + 1) % p.size()];
    const bool ia = a.z() >= kNear, ib = b.z() >= kNear;
    if (ia) out.push_back(a);
    if (ia != ib) out.push_back(a + (kNear - a.z()) / (b.z() - a.z()) * (b - a));
  }
  return out;
}

/// Projects every shape's polygons in one cv::projectPoints call, edges subdivided every ~3 px
/// when the camera distorts (a straight edge's image is then curved).
std::vector<std::vector<std::vector<Vec2>>> projectShapes(const CameraModel& cam,
                                                          const std::vector<Shape>& shapes) {
  const bool distorts =
      std::any_of(cam.distortion.begin(), cam.distortion.end(), [](double k) { return k != 0; });
  std::vector<cv::Point3d> pts;
  std::vector<std::vector<size_t>> counts(shapes.size());
  for (size_t s = 0; s < shapes.size(); ++s) {
    for (const auto& poly0 : shapes[s].polygons) {
      const std::vector<Vec3> poly = clipNear(poly0);
      size_t n = 0;
      for (size_t i = 0; i < poly.size(); ++i) {
        const Vec3& a = poly[i];
        const Vec3& b = poly[(i + 1) % poly.size()];
        int k = 1;
        if (distorts) {
          const double len = std::hypot(cam.fx * (a.x() / a.z() - b.x() / b.z()),
                                        cam.fy * (a.y() / a.z() - b.y() / b.z()));
          k = std::clamp(static_cast<int>(std::ceil(len / 3.0)), 1, 256);
        }
        for (int j = 0; j < k; ++j) {
          const Vec3 q = a + (static_cast<double>(j) / k) * (b - a);
          pts.emplace_back(q.x(), q.y(), q.z());
        }
        n += static_cast<size_t>(k);
      }
      counts[s].push_back(n);
    }
  }
  std::vector<cv::Point2d> img;
  if (!pts.empty())
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), detail::cameraMatrix(cam),
                      detail::distortion(cam), img);
  std::vector<std::vector<std::vector<Vec2>>> out(shapes.size());
  size_t k = 0;
  for (size_t s = 0; s < shapes.size(); ++s)
    for (size_t n : counts[s]) {
      std::vector<Vec2> poly;
      poly.reserve(n);
      for (size_t j = 0; j < n; ++j, ++k) poly.emplace_back(img[k].x, img[k].y);
      out[s].push_back(std::move(poly));
    }
  return out;
}

/// A flat quad of width w along the segment a-b (camera frame), turned to face the camera.
std::vector<Vec3> ribbon(const Vec3& a, const Vec3& b, double w) {
  const Vec3 d = b - a;
  Vec3 side = d.cross(0.5 * (a + b));
  if (side.norm() < 1e-12) side = d.unitOrthogonal();
  side = 0.5 * w * side.normalized();
  return {a - side, b - side, b + side, a + side};
}

/// A regular polygon approximating a disc of radius r in the plane of frame t (camera frame).
std::vector<Vec3> disc(const RigidTransform& t, double r, double z = 0, int n = 72) {
  std::vector<Vec3> p;
  p.reserve(static_cast<size_t>(n));
  // Circumscribed radius so the polygon's area equals the disc's.
  const double rr = r * std::sqrt((2 * std::numbers::pi / n) / std::sin(2 * std::numbers::pi / n));
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    p.push_back(t.apply(Vec3(rr * std::cos(a), rr * std::sin(a), z)));
  }
  return p;
}

/// Convex hull (counter-clockwise) of 2-D points, monotone chain.
std::vector<Vec2> hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Vec2> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

/// The marker's own shape (red square, or the black cells of the ArUco code).
Shape markerShape(const MarkerSpec& m, const RigidTransform& marker_to_camera) {
  Shape s;
  const double h = m.size / 2;
  if (m.kind == MarkerSpec::Kind::RedSquare) {
    std::vector<Vec3> q;
    for (const Vec3& c : detail::markerCorners(m.size)) q.push_back(marker_to_camera.apply(c));
    s.polygons.push_back(std::move(q));
    s.colour = kRed;
  } else {
    const cv::Ptr<cv::aruco::Dictionary> dict = detail::arucoDictionary(m.dictionary);
    if (m.id < 0 || m.id >= dict->bytesList.rows)
      throw Error(fmt::format("ArUco id {} is not in {} (ids 0 to {})", m.id, m.dictionary,
                              dict->bytesList.rows - 1));
    const int n = dict->markerSize + 2;
    cv::Mat bits;
    cv::aruco::drawMarker(dict, m.id, n, bits, 1);
    const double cell = m.size / n;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        if (bits.at<std::uint8_t>(r, c) > 127) continue;
        // Row r runs down the image of the marker, i.e. along -y of its frame.
        const double x0 = -h + c * cell, x1 = x0 + cell, y0 = h - r * cell, y1 = y0 - cell;
        s.polygons.push_back(
            {marker_to_camera.apply(Vec3(x0, y0, 0)), marker_to_camera.apply(Vec3(x1, y0, 0)),
             marker_to_camera.apply(Vec3(x1, y1, 0)), marker_to_camera.apply(Vec3(x0, y1, 0))});
      }
    s.colour = kInk;
  }
  s.depth = marker_to_camera.translation.norm();
  return s;
}

/// Quantiles of the standard normal distribution at (i + 1/2) / 4096, i = 0..4095.
const std::vector<float>& gaussianQuantiles() {
  static const std::vector<float> table = [] {
    std::vector<float> t(4096);
    for (size_t i = 0; i < t.size(); ++i) {
      const double p = (static_cast<double>(i) + 0.5) / 4096.0;
      // Solve Phi(x) = p by Newton's method on 0.5 erfc(-x / sqrt 2).
      double x = 0;
      for (int it = 0; it < 60; ++it) {
        const double fx = 0.5 * std::erfc(-x / std::numbers::sqrt2) - p;
        const double d = std::exp(-0.5 * x * x) / std::sqrt(2 * std::numbers::pi);
        const double step = fx / std::max(d, 1e-300);
        x -= std::clamp(step, -1.0, 1.0);
        if (std::abs(step) < 1e-13) break;
      }
      t[i] = static_cast<float>(x);
    }
    return t;
  }();
  return table;
}

/// Light, blur and noise on the float image, then 8 bits.
Image finish(cv::Mat& f, const RenderOptions& o) {
  if (o.light != 1.0) f *= o.light;
  if (o.motion_blur > 0.5) {
    const int n = static_cast<int>(std::ceil(o.motion_blur)) | 1;
    cv::Mat k = cv::Mat::zeros(n, n, CV_32F);
    const Vec2 d(std::cos(o.motion_angle), std::sin(o.motion_angle));
    // A line of length motion_blur through the kernel's centre, sampled finely.
    const int samples = 8 * n;
    for (int i = 0; i < samples; ++i) {
      const double t = (i + 0.5) / samples - 0.5;
      const double x = (n - 1) / 2.0 + t * o.motion_blur * d.x();
      const double y = (n - 1) / 2.0 + t * o.motion_blur * d.y();
      const int xi = static_cast<int>(std::floor(x)), yi = static_cast<int>(std::floor(y));
      const double fx = x - xi, fy = y - yi;
      auto add = [&](int c, int r, double w) {
        if (c >= 0 && r >= 0 && c < n && r < n) k.at<float>(r, c) += static_cast<float>(w);
      };
      add(xi, yi, (1 - fx) * (1 - fy));
      add(xi + 1, yi, fx * (1 - fy));
      add(xi, yi + 1, (1 - fx) * fy);
      add(xi + 1, yi + 1, fx * fy);
    }
    k /= cv::sum(k)[0];
    cv::filter2D(f, f, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  }
  if (o.blur > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), o.blur, o.blur, cv::BORDER_REPLICATE);
  Image im;
  im.width = f.cols;
  im.height = f.rows;
  im.channels = 3;
  im.pixels.resize(static_cast<size_t>(f.cols) * static_cast<size_t>(f.rows) * 3);
  if (o.noise <= 0) {
    cv::Mat out = detail::asMat(im);
    f.convertTo(out, CV_8UC3);  // rounds and saturates at 0 and 255
    return im;
  }
  // Sensor noise, then 8 bits: Gaussian samples drawn as quantiles of a 12-bit uniform index
  // (Gaussian to 1/4096 in probability, tails to 3.5 sigma) from a table that stays in the L1
  // cache: cv::RNG's normal fill costs more than the rest of a frame.
  const float* g = gaussianQuantiles().data();
  const std::uint32_t key = static_cast<std::uint32_t>(o.seed * 0x9E3779B97F4A7C15ull >> 32) ^
                            static_cast<std::uint32_t>(o.seed);
  const float sigma = static_cast<float>(o.noise);
  std::uint8_t* dst = im.pixels.data();
  const size_t n = im.pixels.size();
  const float* src = f.ptr<float>(0);  // continuous: made by the renderer
  for (size_t i = 0; i < n; ++i) {
    // A counter-based hash (murmur3's finaliser of the index and the seed): no carried state, so
    // the loop vectorises.
    std::uint32_t h = static_cast<std::uint32_t>(i) * 0x9E3779B9u ^ key;
    h ^= h >> 16;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13;
    h *= 0xC2B2AE35u;
    h ^= h >> 16;
    const float v = src[i] + sigma * g[h >> 20];
    dst[i] = static_cast<std::uint8_t>(std::clamp(v, 0.f, 255.f) + 0.5f);  // rounds (v >= 0)
  }
  return im;
}

void checkOptions(const RenderOptions& o) {
  if (!(std::isfinite(o.light) && o.light >= 0))
    throw Error(fmt::format("render: light gain {} must be >= 0", o.light));
  if (!(std::isfinite(o.noise) && o.noise >= 0 && o.noise <= 255))
    throw Error(fmt::format("render: noise {} must be within 0 to 255 grey levels", o.noise));
  if (!(std::isfinite(o.blur) && o.blur >= 0 && o.blur <= 50))
    throw Error(fmt::format("render: blur {} must be within 0 to 50 px", o.blur));
  if (!(std::isfinite(o.motion_blur) && o.motion_blur >= 0 && o.motion_blur <= 100))
    throw Error(fmt::format("render: motion blur {} must be within 0 to 100 px", o.motion_blur));
}

}  // namespace

RigidTransform platformTransform(const RobotModel& robot, const Pose& x) {
  if (x.size() != robot.dof())
    throw Error(fmt::format("pose of {} values for robot '{}' ({} coordinates)", x.size(),
                            robot.name(), robot.dof()));
  RigidTransform t;
  t.rotation = rotationMatrix(robot.motion(), x);
  switch (robot.motion()) {
    case MotionPattern::PlanarPoint:
    case MotionPattern::PlanarRigid:
      t.translation = Vec3(x[0], x[1], 0);
      break;
    default:
      t.translation = Vec3(x[0], x[1], x[2]);
  }
  return t;
}

RigidTransform defaultMarkerMount(const RobotModel& robot) {
  double top = 0;
  bool any = false;
  for (const Cable& c : robot.cables()) {
    top = any ? std::max(top, c.attachment.point.z()) : c.attachment.point.z();
    any = true;
  }
  RigidTransform t;
  t.translation = Vec3(0, 0, std::max(0.0, top));
  return t;
}

Image renderScene(const RobotModel& robot, const Pose& x, const CameraModel& cam,
                  const std::vector<MarkerSpec>& markers, const RenderOptions& o,
                  RenderTruth* truth) {
  if (const std::string why = cam.validate(); !why.empty())
    throw Error(fmt::format("render: camera {}: {}", cam.name, why));
  checkOptions(o);
  const RigidTransform frame_to_camera = cam.camera_to_frame.inverse();
  const RigidTransform platform = platformTransform(robot, x);
  const RigidTransform platform_to_camera = frame_to_camera * platform;
  std::vector<Shape> shapes;
  auto depthOf = [&](const Vec3& frame_point) { return frame_to_camera.apply(frame_point).norm(); };

  KinematicsData kin(robot);
  const bool kinOk = inverseKinematics(robot, x, kin, kStructure) == KinematicsStatus::Ok;
  const int n = robot.numCables();

  if (o.frame && kinOk) {
    // Bars: between exits one above the other, and around the exits of one height.
    std::vector<std::pair<Vec3, Vec3>> bars;
    std::vector<Vec3> exits;
    for (int i = 0; i < n; ++i) exits.push_back(kin.exit_point.col(i));
    for (size_t i = 0; i < exits.size(); ++i)
      for (size_t j = i + 1; j < exits.size(); ++j)
        if ((exits[i] - exits[j]).head<2>().norm() < 1e-6 && (exits[i] - exits[j]).norm() > 1e-6)
          bars.emplace_back(exits[i], exits[j]);
    std::vector<double> levels;
    for (const Vec3& e : exits)
      if (std::none_of(levels.begin(), levels.end(),
                       [&](double z) { return std::abs(z - e.z()) < 1e-6; }))
        levels.push_back(e.z());
    for (double z : levels) {
      std::vector<Vec2> ring;
      for (const Vec3& e : exits)
        if (std::abs(e.z() - z) < 1e-6) ring.push_back(e.head<2>());
      const std::vector<Vec2> h = hull(ring);
      if (h.size() < 3) continue;
      for (size_t k = 0; k < h.size(); ++k)
        bars.emplace_back(Vec3(h[k].x(), h[k].y(), z),
                          Vec3(h[(k + 1) % h.size()].x(), h[(k + 1) % h.size()].y(), z));
    }
    for (const auto& [a, b] : bars) {
      Shape s;
      s.polygons.push_back(ribbon(frame_to_camera.apply(a), frame_to_camera.apply(b), 0.02));
      s.colour = kFrameBar;
      s.depth = depthOf(0.5 * (a + b));
      shapes.push_back(std::move(s));
    }
  }
  if (o.cables && kinOk)
    for (int i = 0; i < n; ++i) {
      const Vec3 a = kin.exit_point.col(i), b = kin.attach_point.col(i);
      Shape s;
      s.polygons.push_back(ribbon(frame_to_camera.apply(a), frame_to_camera.apply(b), 0.002));
      s.colour = kCable;
      s.depth = depthOf(0.5 * (a + b));
      shapes.push_back(std::move(s));
    }
  if (o.platform) {
    // The platform's body: the hull of the attachments of each height (CUBE^2's two triangles),
    // 5 mm inside the marker's plane at most.
    std::vector<double> levels;
    for (const Cable& c : robot.cables())
      if (std::none_of(levels.begin(), levels.end(),
                       [&](double z) { return std::abs(z - c.attachment.point.z()) < 1e-6; }))
        levels.push_back(c.attachment.point.z());
    for (double z : levels) {
      std::vector<Vec2> ring;
      for (const Cable& c : robot.cables())
        if (std::abs(c.attachment.point.z() - z) < 1e-6)
          ring.push_back(c.attachment.point.head<2>());
      const std::vector<Vec2> h = hull(ring);
      if (h.size() < 3) continue;
      Shape s;
      std::vector<Vec3> poly;
      for (const Vec2& q : h)
        poly.push_back(platform_to_camera.apply(Vec3(q.x(), q.y(), z - 0.005)));
      s.polygons.push_back(std::move(poly));
      s.colour = kPlatformBody;
      s.depth = depthOf(platform.apply(Vec3(0, 0, z - 0.005)));
      shapes.push_back(std::move(s));
    }
  }
  for (const MarkerSpec& m : markers) {
    const RigidTransform marker_to_camera = platform_to_camera * m.marker_to_platform;
    const Vec3 centre = platform.apply(m.marker_to_platform.translation);
    if (o.platform) {
      Shape plate;
      plate.polygons.push_back(
          disc(marker_to_camera, 0.5 * std::sqrt(2.0) * m.size + 0.15 * m.size, -0.0005));
      plate.colour = m.kind == MarkerSpec::Kind::RedSquare ? kPlate : kWhitePlate;
      plate.depth = depthOf(centre) + 0.0005;
      shapes.push_back(std::move(plate));
    }
    Shape s = markerShape(m, marker_to_camera);
    s.depth = depthOf(centre);
    shapes.push_back(std::move(s));
  }
  // Far to near (the painter's order); a stable sort keeps a plate under its marker.
  std::stable_sort(shapes.begin(), shapes.end(),
                   [](const Shape& a, const Shape& b) { return a.depth > b.depth; });
  const auto projected = projectShapes(cam, shapes);

  cv::Mat f(cam.height, cam.width, CV_32FC3,
            cv::Scalar(kBackground[0], kBackground[1], kBackground[2]));
  Rasterizer r(cam.width, cam.height);
  // Red objects in view lie on the floor, under the robot.
  for (const Distractor& d : o.distractors) {
    std::vector<Vec2> p;
    const Eigen::Rotation2Dd rot(d.angle);
    if (d.shape == Distractor::Shape::Disc) {
      const int k = 96;
      const double rr = 0.5 * d.size.x() *
                        std::sqrt((2 * std::numbers::pi / k) / std::sin(2 * std::numbers::pi / k));
      for (int i = 0; i < k; ++i) {
        const double a = 2 * std::numbers::pi * i / k;
        p.push_back(d.centre + rr * Vec2(std::cos(a), std::sin(a)));
      }
    } else {
      const Vec2 h = 0.5 * d.size;
      for (const Vec2& c :
           {Vec2(-h.x(), -h.y()), Vec2(h.x(), -h.y()), Vec2(h.x(), h.y()), Vec2(-h.x(), h.y())})
        p.push_back(d.centre + rot * c);
    }
    r.add(p);
    r.composite(f, Vec3(d.bgr[0], d.bgr[1], d.bgr[2]));
  }
  for (size_t s = 0; s < shapes.size(); ++s) {
    for (const auto& poly : projected[s]) r.add(poly);
    r.composite(f, shapes[s].colour);
  }
  if (o.occlusion[2] > 0 && o.occlusion[3] > 0) {
    const double x0 = o.occlusion[0], y0 = o.occlusion[1];
    const double x1 = x0 + o.occlusion[2], y1 = y0 + o.occlusion[3];
    // Pixel (i, j) covers [i - 0.5, i + 0.5): the rectangle's edges in those coordinates.
    r.add({Vec2(x0 - 0.5, y0 - 0.5), Vec2(x1 - 0.5, y0 - 0.5), Vec2(x1 - 0.5, y1 - 0.5),
           Vec2(x0 - 0.5, y1 - 0.5)});
    r.composite(f, kSkin);
  }

  if (truth && !markers.empty()) {
    const MarkerSpec& m = markers.front();
    truth->platform_to_frame = platform;
    truth->marker_to_camera = platform_to_camera * m.marker_to_platform;
    std::vector<Vec3> pc;
    for (const Vec3& c : detail::markerCorners(m.size))
      pc.push_back(truth->marker_to_camera.apply(c));
    pc.push_back(truth->marker_to_camera.translation);
    const std::vector<Vec2> px = projectPoints(cam, pc);
    bool in = true;
    for (int k = 0; k < 4; ++k) {
      truth->corners[static_cast<size_t>(k)] = px[static_cast<size_t>(k)];
      const Vec2& q = px[static_cast<size_t>(k)];
      in = in && q.allFinite() && q.x() >= 0 && q.y() >= 0 && q.x() <= cam.width - 1 &&
           q.y() <= cam.height - 1;
    }
    truth->centre = px[4];
    // Facing the camera: the marker's normal points back toward it.
    const Vec3 normal = truth->marker_to_camera.rotation.col(2);
    truth->in_view = in && normal.dot(truth->marker_to_camera.translation) < 0;
  }
  return finish(f, o);
}

Image renderChessboard(const CameraModel& cam, const ChessboardSpec& b,
                       const RigidTransform& board_to_camera, const RenderOptions& o) {
  if (const std::string why = cam.validate(); !why.empty())
    throw Error(fmt::format("render: camera {}: {}", cam.name, why));
  checkOptions(o);
  // Inner corners (c, r) at (c s, r s): squares from -1 to cols (x) and -1 to rows (y), the
  // board's white margin one square beyond.
  const double s = b.square;
  std::vector<Shape> shapes(2);
  shapes[0].colour = Vec3(235, 235, 232);
  shapes[0].polygons.push_back({board_to_camera.apply(Vec3(-2 * s, -2 * s, 0)),
                                board_to_camera.apply(Vec3((b.cols + 1) * s, -2 * s, 0)),
                                board_to_camera.apply(Vec3((b.cols + 1) * s, (b.rows + 1) * s, 0)),
                                board_to_camera.apply(Vec3(-2 * s, (b.rows + 1) * s, 0))});
  shapes[1].colour = Vec3(25, 25, 25);
  for (int r = -1; r < b.rows; ++r)
    for (int c = -1; c < b.cols; ++c) {
      if (((r + c) & 1) != 0) continue;
      const double x0 = c * s, y0 = r * s;
      shapes[1].polygons.push_back({board_to_camera.apply(Vec3(x0, y0, 0)),
                                    board_to_camera.apply(Vec3(x0 + s, y0, 0)),
                                    board_to_camera.apply(Vec3(x0 + s, y0 + s, 0)),
                                    board_to_camera.apply(Vec3(x0, y0 + s, 0))});
    }
  const auto projected = projectShapes(cam, shapes);
  cv::Mat f(cam.height, cam.width, CV_32FC3,
            cv::Scalar(kBackground[0], kBackground[1], kBackground[2]));
  Rasterizer r(cam.width, cam.height);
  for (size_t k = 0; k < shapes.size(); ++k) {
    for (const auto& poly : projected[k]) r.add(poly);
    r.composite(f, shapes[k].colour);
  }
  return finish(f, o);
}

std::vector<RigidTransform> calibrationBoardPoses(const CameraModel& cam, const ChessboardSpec& b,
                                                  int views, unsigned long long seed) {
  if (views < 1) throw Error("calibration boards: at least one view");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  // The board (with its one-square margin) spans (cols + 3) squares; it would fill the image's
  // width at distance fx w_board / width.
  const double wBoard = (b.cols + 3) * b.square;
  const double fill = cam.fx * wBoard / cam.width;
  const Vec3 centre(0.5 * (b.cols - 1) * b.square, 0.5 * (b.rows - 1) * b.square, 0);
  std::vector<RigidTransform> out;
  for (int i = 0; i < views; ++i) {
    RigidTransform t;
    // Facing the camera (the board's z toward it), tilted and turned.
    t.rotation = (Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()) *
                  Eigen::AngleAxisd(0.5 * u(rng), Vec3::UnitX()) *
                  Eigen::AngleAxisd(0.5 * u(rng), Vec3::UnitY()) *
                  Eigen::AngleAxisd(0.3 * u(rng), Vec3::UnitZ()))
                     .toRotationMatrix();
    const double z = fill * (1.9 + 0.4 * u(rng));
    const Vec3 at(0.15 * z * cam.width / cam.fx * u(rng), 0.15 * z * cam.height / cam.fy * u(rng),
                  z);
    t.translation = at - t.rotation * centre;
    out.push_back(t);
  }
  return out;
}

}  // namespace cablekit
