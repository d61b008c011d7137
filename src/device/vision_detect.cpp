// Finding the marker and its pose (docs/vision.md): the paper's red-square detection (Fig. 13:
// HSV colour segmentation, greyscale, contours, centroid), sub-pixel edges, the confidence, the
// ArUco second target, the triangle-similarity method (8)-(11) and solvePnP.
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cablekit/device/vision.hpp"
#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "opencv_bridge.hpp"
#include "vision_internal.hpp"

namespace cablekit {

namespace {

using detail::asMat;

struct DictName {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
};
const DictName kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// The canonical name of a dictionary ("4x4_50" -> "DICT_4X4_50"), or empty.
std::string canonicalDictionary(const std::string& name) {
  std::string u = upper(name);
  if (!u.starts_with("DICT_")) u = "DICT_" + u;
  for (const DictName& d : kDictionaries)
    if (upper(d.name) == u) return d.name;
  return {};
}

/// Bilinear sample of a CV_8UC3 image at (x, y) (OpenCV pixel centres); false outside.
bool sample(const cv::Mat& img, double x, double y, Vec3& out) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows) return false;
  const double fx = x - x0, fy = y - y0;
  const auto* r0 = img.ptr<cv::Vec3b>(y0);
  const auto* r1 = img.ptr<cv::Vec3b>(y0 + 1);
  for (int c = 0; c < 3; ++c)
    out[c] = (1 - fy) * ((1 - fx) * r0[x0][c] + fx * r0[x0 + 1][c]) +
             fy * ((1 - fx) * r1[x0][c] + fx * r1[x0 + 1][c]);
  return true;
}

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Corners in the image's clockwise order (y down), the one nearest the top-left first.
std::array<Vec2, 4> orderCorners(const std::vector<Vec2>& p) {
  Vec2 c = Vec2::Zero();
  for (const Vec2& q : p) c += q;
  c /= static_cast<double>(p.size());
  std::vector<Vec2> s = p;
  std::sort(s.begin(), s.end(), [&](const Vec2& a, const Vec2& b) {
    return std::atan2(a.y() - c.y(), a.x() - c.x()) < std::atan2(b.y() - c.y(), b.x() - c.x());
  });
  size_t first = 0;
  double best = -1e300;
  for (size_t i = 0; i < s.size(); ++i) {
    const double score = -(s[i] - c).x() - (s[i] - c).y();  // along (-1, -1)
    if (score > best) {
      best = score;
      first = i;
    }
  }
  std::array<Vec2, 4> out;
  for (size_t k = 0; k < 4; ++k) out[k] = s[(first + k) % 4];
  return out;
}

/// Intersection of lines p + t d and q + s e.
Vec2 intersect(const Vec2& p, const Vec2& d, const Vec2& q, const Vec2& e) {
  const double den = cross2(d, e);
  if (std::abs(den) < 1e-12) return 0.5 * (p + q);
  return p + d * (cross2(q - p, e) / den);
}

/// What the edge refinement measured.
struct EdgeStats {
  double contrast = 1e9;    // smallest over the edges: |inside - outside| / noise
  double rms = 0;           // RMS of the edge points about their lines (px)
  double surround = 0;      // largest difference between the edges' outside colours
  double corner_sigma = 0;  // standard deviation of a corner from the lines' scatter (px)
  bool clipped = false;     // an edge whose every channel with contrast the sensor clipped
  bool ok = false;
};

constexpr int kPasses = 3;
constexpr double kWideWindow = 4.0, kNarrowWindow = 2.5;  // px each side of the edge
constexpr double kClipHigh = 250, kClipLow = 3;  // a band mean this near 255 or 0 is clipped
constexpr double kCornerSigmaFloor = 0.01;       // px

/// One edge of the quad: from a, along d, outward normal n.
struct EdgeFrame {
  Vec2 a, d, n;
  double len = 0, margin = 0;
};

/// Mean colours just inside and just outside an edge, and the noise inside along their
/// difference. Sampled beyond the blur (a blurred edge would pull them toward each other and
/// shrink every offset alike): inside `band` px deep, outside 5.5 to 6.5 px out.
struct EdgeColours {
  Vec3 in = Vec3::Zero(), out = Vec3::Zero();
  double noise = 0;
  bool ok = false;
};

EdgeColours edgeColours(const cv::Mat& img, const EdgeFrame& e, double band) {
  EdgeColours c;
  std::vector<Vec3> ins;
  int nout = 0;
  for (double t = e.margin; t <= e.len - e.margin; t += 1.0) {
    const Vec2 m = e.a + t * e.d;
    Vec3 v;
    for (double o : {band - 0.5, band + 0.5})
      if (sample(img, m.x() - o * e.n.x(), m.y() - o * e.n.y(), v)) {
        c.in += v;
        ins.push_back(v);
      }
    for (double o : {kWideWindow + 1.5, kWideWindow + 2.5})
      if (sample(img, m.x() + o * e.n.x(), m.y() + o * e.n.y(), v)) {
        c.out += v;
        ++nout;
      }
  }
  if (ins.size() < 3 || nout < 3) return c;
  c.in /= static_cast<double>(ins.size());
  c.out /= nout;
  const Vec3 diff = c.in - c.out;
  if (diff.squaredNorm() < 1.0) return c;
  const Vec3 dir = diff.normalized();
  double var = 0;
  for (const Vec3& v : ins) var += std::pow(dir.dot(v - c.in), 2);
  c.noise = std::sqrt(var / static_cast<double>(ins.size()));
  c.ok = true;
  return c;
}

/// The edge's offset along its normal as a line e0 + e1 t (t along the edge from e.a), by the
/// integral of the normalised profile over [-w, w] on lines across the edge 1 px apart: the
/// integral less w is the offset, unbiased for any symmetric blur and for pixels that average
/// the scene over their area. A robust straight-line fit through the offsets (points beyond three
/// robust sigmas dropped: a cable or a finger across the edge); rms: of all points about it.
bool integralLine(const cv::Mat& img, const EdgeFrame& e, const EdgeColours& col, double w,
                  double& e0, double& e1, double& rms, double& endVariance) {
  const Vec3 c = col.in - col.out;
  const double c2 = c.squaredNorm();
  std::vector<Vec2> pts;  // (t, offset)
  const double step = 0.25;
  for (double t = e.margin; t <= e.len - e.margin; t += 1.0) {
    const Vec2 m = e.a + t * e.d;
    double integral = 0;
    bool inside = true;
    for (double u = -w; u <= w + 1e-9; u += step) {
      Vec3 v;
      if (!sample(img, m.x() + u * e.n.x(), m.y() + u * e.n.y(), v)) {
        inside = false;
        break;
      }
      const double sv = c.dot(v - col.out) / c2;
      const double wt = (std::abs(u + w) < 1e-9 || std::abs(u - w) < 1e-9) ? 0.5 : 1.0;
      integral += wt * sv * step;
    }
    if (inside) pts.emplace_back(t, integral - w);
  }
  if (pts.size() < 3) return false;
  std::vector<char> use(pts.size(), 1);
  e0 = e1 = 0;
  for (int it = 0; it < 3; ++it) {
    double s0 = 0, st1 = 0, stt = 0, se = 0, ste = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!use[i]) continue;
      const double t = pts[i].x(), o = pts[i].y();
      s0 += 1;
      st1 += t;
      stt += t * t;
      se += o;
      ste += t * o;
    }
    const double den = s0 * stt - st1 * st1;
    if (s0 < 3 || std::abs(den) < 1e-12) break;
    e1 = (s0 * ste - st1 * se) / den;
    e0 = (se - e1 * st1) / s0;
    std::vector<double> r;
    for (const Vec2& p : pts) r.push_back(std::abs(p.y() - e0 - e1 * p.x()));
    std::vector<double> rs = r;
    std::nth_element(rs.begin(), rs.begin() + static_cast<long>(rs.size() / 2), rs.end());
    const double mad = std::max(0.02, 1.4826 * rs[rs.size() / 2]);
    for (size_t i = 0; i < pts.size(); ++i) use[i] = r[i] <= 3.0 * mad;
  }
  double sumsq = 0;
  for (const Vec2& p : pts) sumsq += std::pow(p.y() - e0 - e1 * p.x(), 2);
  rms = std::sqrt(sumsq / static_cast<double>(pts.size()));
  // The line's variance at its ends (the corners), from the scatter of its points.
  double tm = 0;
  for (const Vec2& p : pts) tm += p.x() / static_cast<double>(pts.size());
  double stt = 0;
  for (const Vec2& p : pts) stt += (p.x() - tm) * (p.x() - tm);
  const double n = static_cast<double>(pts.size());
  endVariance =
      rms * rms * (1 / n + 0.5 * (tm * tm + (e.len - tm) * (e.len - tm)) / std::max(stt, 1e-12));
  return true;
}

/// The quad's corners by a least-squares fit of its blurred picture to the pixels around its
/// four edges, corners included: each pixel's colour, projected on the inside-outside
/// difference of the channels the sensor did not clip, modelled as O + (I - O) prod_k Phi(d_k /
/// s) with d_k its distance inside edge k (a square under a Gaussian blur; the pixel's area is
/// taken into s). Parameters: the 8 corner coordinates, s, I and O; Gauss-Newton with
/// Levenberg-Marquardt damping from the integral lines, Huber weights at 2.5 noise sigmas (a
/// speck or a cable end). The integral lines leave out the corners' neighbourhoods and weigh the
/// flat parts of a profile like its slope; this uses everything, weighted by the model's slope:
/// it gets near the Cramer-Rao bound. Returns false (q untouched) when it does not converge
/// near the start.
bool fitQuadModel(const cv::Mat& img, std::array<Vec2, 4>& q, const Vec3& dir, const Vec3& ref,
                  double I, double O, double band) {
  // Orientation: inside to the left or right of each edge.
  double area2 = 0;
  for (size_t k = 0; k < 4; ++k) area2 += cross2(q[k], q[(k + 1) % 4]);
  const double sgn = area2 > 0 ? 1.0 : -1.0;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Vec2& c : q) {
    x0 = std::min(x0, c.x());
    y0 = std::min(y0, c.y());
    x1 = std::max(x1, c.x());
    y1 = std::max(y1, c.y());
  }
  const int ix0 = std::max(0, static_cast<int>(std::floor(x0 - band - 1)));
  const int iy0 = std::max(0, static_cast<int>(std::floor(y0 - band - 1)));
  const int ix1 = std::min(img.cols - 1, static_cast<int>(std::ceil(x1 + band + 1)));
  const int iy1 = std::min(img.rows - 1, static_cast<int>(std::ceil(y1 + band + 1)));
  struct Px {
    Vec2 p;
    double v;
  };
  std::vector<Px> px;
  auto dist = [&](const std::array<Vec2, 4>& c, size_t k, const Vec2& p) {
    const Vec2 e = c[(k + 1) % 4] - c[k];
    return sgn * cross2(e, p - c[k]) / e.norm();
  };
  for (int y = iy0; y <= iy1; ++y) {
    const auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = ix0; x <= ix1; ++x) {
      const Vec2 p(x, y);
      double dmin = 1e300;
      for (size_t k = 0; k < 4; ++k) dmin = std::min(dmin, dist(q, k, p));
      if (dmin < -band || dmin > band) continue;
      px.push_back({p, dir.dot(Vec3(row[x][0], row[x][1], row[x][2]) - ref)});
    }
  }
  constexpr int np = 9;  // corners (8), s
  if (px.size() < 8 * np) return false;
  Eigen::Matrix<double, np, 1> th;
  for (size_t k = 0; k < 4; ++k) th.segment<2>(static_cast<Eigen::Index>(2 * k)) = q[k];
  th[8] = 0.8;
  const double sqrt2pi = std::sqrt(2 * std::numbers::pi);
  auto corners = [&](const Eigen::Matrix<double, np, 1>& t) {
    std::array<Vec2, 4> c;
    for (size_t k = 0; k < 4; ++k) c[k] = t.segment<2>(static_cast<Eigen::Index>(2 * k));
    return c;
  };
  // Residuals, their Huber weights and the normal equations at t.
  double huber = 1e300;
  auto evaluate = [&](const Eigen::Matrix<double, np, 1>& t, Eigen::Matrix<double, np, np>* jtj,
                      Eigen::Matrix<double, np, 1>* jtr, std::vector<double>* res) {
    const std::array<Vec2, 4> c = corners(t);
    const double s = t[8];
    // Edge k: d = sgn cross(e, p - a) / |e|, with a = c[k], e = c[k+1] - c[k].
    std::array<Vec2, 4> e, nrm;
    std::array<double, 4> len;
    for (size_t k = 0; k < 4; ++k) {
      e[k] = c[(k + 1) % 4] - c[k];
      len[k] = e[k].norm();
      nrm[k] = sgn * Vec2(-e[k].y(), e[k].x()) / len[k];  // d = nrm . (p - a)
    }
    double cost = 0;
    if (jtj) {
      jtj->setZero();
      jtr->setZero();
    }
    Eigen::Matrix<double, np, 1> j;
    for (const Px& p : px) {
      // Each edge's factor: the step blurred by the Gaussian and averaged over the pixel (a unit
      // box across the edge): B(d) = s (G(z+) - G(z-)), G(z) = z Phi(z) + phi(z), z+- = (d +-
      // 1/2) / s; dB/dd = Phi(z+) - Phi(z-), dB/ds = phi(z+) - phi(z-).
      std::array<double, 4> d, cdf, dBdd, dBds;
      double A = 1;
      for (size_t k = 0; k < 4; ++k) {
        d[k] = nrm[k].dot(p.p - c[k]);
        const double zp = (d[k] + 0.5) / s, zm = (d[k] - 0.5) / s;
        const double cp = 0.5 * std::erfc(-zp / std::numbers::sqrt2);
        const double cm = 0.5 * std::erfc(-zm / std::numbers::sqrt2);
        const double fp = std::exp(-0.5 * zp * zp) / sqrt2pi;
        const double fm = std::exp(-0.5 * zm * zm) / sqrt2pi;
        cdf[k] = s * ((zp * cp + fp) - (zm * cm + fm));
        dBdd[k] = cp - cm;
        dBds[k] = fp - fm;
        A *= cdf[k];
      }
      const double m = O + (I - O) * A;
      const double r = m - p.v;
      const double w = std::abs(r) <= huber ? 1.0 : huber / std::abs(r);
      cost += w * r * r;
      if (res) res->push_back(r);
      if (!jtj) continue;
      j.setZero();
      double dAds = 0;
      for (size_t k = 0; k < 4; ++k) {
        double others = 1;
        for (size_t i = 0; i < 4; ++i)
          if (i != k) others *= cdf[i];
        const double dAdd = others * dBdd[k];  // dA / d d_k
        dAds += others * dBds[k];
        // d_k = nrm . (p - a): with respect to a = c[k] and b = c[k+1] (numerically exact
        // closed forms: the normal turns with the edge).
        const Vec2 w0 = p.p - c[k];
        const double t0 = e[k].dot(w0) / (len[k] * len[k]);  // where p projects on the edge
        // Moving b by db moves the line about a: dd = -(t0) nrm . db; moving a: -(1 - t0).
        const Vec2 ga = -(1 - t0) * nrm[k], gb = -t0 * nrm[k];
        j.segment<2>(static_cast<Eigen::Index>(2 * k)) += (I - O) * dAdd * ga;
        j.segment<2>(static_cast<Eigen::Index>(2 * ((k + 1) % 4))) += (I - O) * dAdd * gb;
      }
      j[8] = (I - O) * dAds;
      *jtj += w * j * j.transpose();
      *jtr += w * j * r;
    }
    return cost;
  };
  // Noise from a first evaluation, then the Huber threshold.
  std::vector<double> res;
  evaluate(th, nullptr, nullptr, &res);
  for (double& r : res) r = std::abs(r);
  std::nth_element(res.begin(), res.begin() + static_cast<long>(res.size() / 2), res.end());
  const double noise0 = std::max(0.5, 1.4826 * res[res.size() / 2]);
  huber = 2.5 * noise0;
  Eigen::Matrix<double, np, np> jtj;
  Eigen::Matrix<double, np, 1> jtr;
  double cost = evaluate(th, &jtj, &jtr, nullptr);
  double lambda = 1e-3;
  const Eigen::Matrix<double, np, 1> start = th;
  for (int it = 0; it < 8; ++it) {
    Eigen::Matrix<double, np, np> a = jtj;
    a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
    const Eigen::Matrix<double, np, 1> step = a.ldlt().solve(-jtr);
    Eigen::Matrix<double, np, 1> next = th + step;
    next[8] = std::clamp(next[8], 0.05, 5.0);
    const double c1 = evaluate(next, nullptr, nullptr, nullptr);
    if (c1 < cost) {
      th = next;
      lambda = std::max(1e-9, 0.3 * lambda);
      const bool done = step.head<8>().cwiseAbs().maxCoeff() < 1e-3;
      cost = evaluate(th, &jtj, &jtr, nullptr);
      if (done) break;
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  if (!th.allFinite() || (th - start).head<8>().cwiseAbs().maxCoeff() > 1.5) return false;
  q = corners(th);
  return true;
}

/// Refines the four edges of a quad (the red square on its white plate, an ArUco's black
/// border) to sub-pixel lines and intersects them: integralLine on every edge, a wide window
/// first to centre the lines and then a narrower one (less noise; what it truncates of a
/// symmetric blur cancels once centred). border: depth (px) of the inside band that has the inside
/// colour (the red square's half side; an ArUco's one cell).
EdgeStats refineQuad(const cv::Mat& img, std::array<Vec2, 4>& q, double border) {
  EdgeStats st;
  const double band = std::min(5.0, 0.5 * border);
  for (int pass = 0; pass < kPasses; ++pass) {
    double side = 0;
    for (size_t k = 0; k < 4; ++k) side += (q[(k + 1) % 4] - q[k]).norm() / 4;
    const double w = std::clamp(border - 2.0, 1.5, pass == 0 ? kWideWindow : kNarrowWindow);
    std::array<Vec2, 4> p0, dir;
    std::array<Vec3, 4> outside, inside;
    double sumsq = 0, cornerVar = 0;
    Vec2 centre = Vec2::Zero();
    for (const Vec2& c : q) centre += c / 4.0;
    st.contrast = 1e9;
    for (size_t k = 0; k < 4; ++k) {
      EdgeFrame e;
      e.a = q[k];
      const Vec2 b = q[(k + 1) % 4];
      e.len = (b - e.a).norm();
      if (e.len < 4) return st;
      e.d = (b - e.a) / e.len;
      e.n = Vec2(e.d.y(), -e.d.x());
      if (e.n.dot(0.5 * (e.a + b) - centre) < 0) e.n = -e.n;
      e.margin = std::min(5.5, 0.3 * e.len);
      const EdgeColours col = edgeColours(img, e, band);
      if (!col.ok) return st;
      outside[k] = col.out;
      inside[k] = col.in;
      st.contrast = std::min(st.contrast, (col.in - col.out).norm() / std::max(col.noise, 0.5));
      // The channels the sensor clipped on a side of the edge are left out of the profile: a
      // clipped side moves the integral's edge toward it, by up to a pixel. When every channel
      // with contrast is clipped the edge's position is lost (the unclipped level is unknown):
      // the detection reports it and is not trusted.
      EdgeColours use = col;
      for (int c = 0; c < 3; ++c)
        if (std::max(col.in[c], col.out[c]) >= kClipHigh ||
            std::min(col.in[c], col.out[c]) <= kClipLow)
          use.in[c] = use.out[c] = 0;
      const bool clipped = (use.in - use.out).norm() < 20;
      if (clipped) use = col;
      st.clipped = st.clipped || clipped;
      double e0 = 0, e1 = 0, rms = 0, endVar = 0;
      if (!integralLine(img, e, use, w, e0, e1, rms, endVar)) return st;
      sumsq += rms * rms;
      cornerVar += 2 * endVar / 4;  // a corner: two lines' ends
      p0[k] = e.a + e0 * e.n;
      dir[k] = (e.d + e1 * e.n).normalized();
    }
    std::array<Vec2, 4> r;
    for (size_t k = 0; k < 4; ++k) {
      const size_t prev = (k + 3) % 4;
      r[k] = intersect(p0[prev], dir[prev], p0[k], dir[k]);
    }
    // A refinement that moved a corner by more than a few pixels found something else.
    for (size_t k = 0; k < 4; ++k)
      if ((r[k] - q[k]).norm() > std::max(3.0, 0.2 * side)) return st;
    q = r;
    st.rms = std::sqrt(sumsq / 4);
    // At least a hundredth of a pixel: on noise-free frames the corners still err by that much
    // (8-bit levels without noise to dither them, the fit's approximations), which the lines'
    // scatter cannot see.
    st.corner_sigma = std::max(kCornerSigmaFloor, std::sqrt(cornerVar));
    st.surround = 0;
    for (size_t i = 0; i < 4; ++i)
      for (size_t j = i + 1; j < 4; ++j)
        st.surround = std::max(st.surround, (outside[i] - outside[j]).norm());
    st.ok = true;
    if (pass + 1 < kPasses || st.clipped || st.rms > 0.35) continue;
    // The channels clipped on no edge, projected on the mean inside-outside difference.
    Vec3 in = Vec3::Zero(), out = Vec3::Zero();
    for (size_t k = 0; k < 4; ++k) {
      in += inside[k] / 4;
      out += outside[k] / 4;
    }
    Vec3 c = in - out;
    for (int ch = 0; ch < 3; ++ch)
      for (size_t k = 0; k < 4; ++k)
        if (std::max(inside[k][ch], outside[k][ch]) >= kClipHigh ||
            std::min(inside[k][ch], outside[k][ch]) <= kClipLow)
          c[ch] = 0;
    if (c.norm() < 20) continue;
    // corner_sigma stays the lines': a covariance from the fit's residuals understated the
    // errors of dim frames and of the model's approximations (3 sigma held for 92 % of the
    // frames, not 99 %); the lines' is conservative for the fit (97 %).
    std::array<Vec2, 4> fitted = q;
    const Vec3 u = c.normalized();
    if (fitQuadModel(img, fitted, u, out, u.dot(in - out), 0.0, std::min(3.5, band))) q = fitted;
  }
  return st;
}

double clamp01(double v) {
  return std::clamp(v, 0.0, 1.0);
}

double polygonArea(const std::array<Vec2, 4>& q) {
  double a = 0;
  for (size_t i = 0; i < 4; ++i) a += cross2(q[i], q[(i + 1) % 4]);
  return 0.5 * std::abs(a);
}

Vec2 polygonCentroid(const std::array<Vec2, 4>& q) {
  double a = 0;
  Vec2 c = Vec2::Zero();
  for (size_t i = 0; i < 4; ++i) {
    const double w = cross2(q[i], q[(i + 1) % 4]);
    a += w;
    c += w * (q[i] + q[(i + 1) % 4]);
  }
  return c / (3.0 * a);
}

/// Fills the geometric scores and the confidence of a detection from its corners.
void score(MarkerDetection& d, const DetectorOptions& o, const EdgeStats& e, bool refined) {
  double lmin = 1e300, lmax = 0, lsum = 0, amax = 0;
  for (size_t k = 0; k < 4; ++k) {
    const Vec2 a = d.corners[k], b = d.corners[(k + 1) % 4], c = d.corners[(k + 3) % 4];
    const double l = (b - a).norm();
    lmin = std::min(lmin, l);
    lmax = std::max(lmax, l);
    lsum += l;
    const double cosang = (b - a).normalized().dot((c - a).normalized());
    amax = std::max(
        amax, std::abs(std::acos(std::clamp(cosang, -1.0, 1.0)) * 180 / std::numbers::pi - 90));
  }
  d.width_px = lsum / 4;
  d.area_px = polygonArea(d.corners);
  const double ratio = lmax / std::max(lmin, 1e-9);
  d.squareness_score = std::min(clamp01(1 - (ratio - 1) / (o.max_side_ratio - 1)),
                                clamp01(1 - amax / o.max_corner_angle));
  if (d.width_px < o.min_width || d.width_px > o.max_width)
    d.area_score = 0;
  else if (o.expected_width > 0)
    d.area_score = clamp01(1 - std::abs(d.width_px / o.expected_width - 1) / o.width_tolerance);
  else
    d.area_score = 1;
  if (refined) {
    d.contrast = e.contrast;
    d.edge_rms = e.rms;
    d.contrast_score = clamp01((e.contrast - o.min_contrast) / o.min_contrast);
    d.fit_score = e.surround > o.max_surround_difference
                      ? 0.0
                      : clamp01(1 - (e.rms / o.max_edge_rms) * (e.rms / o.max_edge_rms));
    d.saturated = e.clipped;
    d.corner_sigma = e.corner_sigma;
    if (e.clipped) d.fit_score = 0;
  } else {
    d.contrast_score = d.fit_score = 1;
  }
  d.confidence = d.area_score * d.squareness_score * d.contrast_score * d.fit_score;
}

/// Why a candidate's confidence is low, for "not found" messages.
std::string weakest(const MarkerDetection& d, const DetectorOptions& o) {
  if (d.area_score <= 0)
    return fmt::format(
        "a red quadrilateral of side {:.1f} px, outside {}", d.width_px,
        o.expected_width > 0
            ? fmt::format("{:.1f} px +-{:.0f} %", o.expected_width, 100 * o.width_tolerance)
            : fmt::format("{:.0f} to {:.0f} px", o.min_width, o.max_width));
  const double m = std::min({d.area_score, d.squareness_score, d.contrast_score, d.fit_score});
  if (m == d.squareness_score) return "a red quadrilateral that is not square";
  if (m == d.contrast_score)
    return fmt::format("a red square of too low contrast ({:.1f} x the noise)", d.contrast);
  if (d.saturated)
    return "a red square on a surround the sensor clipped (too much light for the exposure): its "
           "edges cannot be located";
  if (m == d.fit_score)
    return "a red square whose edges are broken or bordered by something else (occluded?)";
  return fmt::format("a red square of side {:.1f} px, far from the expected {:.1f} px", d.width_px,
                     o.expected_width);
}

}  // namespace

namespace detail {

cv::Ptr<cv::aruco::Dictionary> arucoDictionary(const std::string& name) {
  const std::string canon = canonicalDictionary(name);
  for (const DictName& d : kDictionaries)
    if (canon == d.name) return cv::aruco::getPredefinedDictionary(d.id);
  std::vector<std::string> names = arucoDictionaryNames();
  throw Error(fmt::format("unknown ArUco dictionary '{}' (did you mean '{}'?); OpenCV's: {}", name,
                          closestName(upper(name), names), detail::commaList(names)));
}

}  // namespace detail

std::vector<std::string> arucoDictionaryNames() {
  std::vector<std::string> n;
  for (const DictName& d : kDictionaries) n.emplace_back(d.name);
  return n;
}

std::string toString(const MarkerSpec& m) {
  if (m.kind == MarkerSpec::Kind::RedSquare) return "red-square";
  return fmt::format("aruco:{}:{}", m.dictionary, m.id);
}

MarkerSpec parseMarker(const std::string& text, double size, const std::string& option) {
  const std::string forms = "red-square or aruco:DICT:ID (e.g. aruco:DICT_4X4_50:7)";
  if (!(std::isfinite(size) && size > 0))
    throw Error(fmt::format("{}: the marker size must be > 0 (m)", option));
  MarkerSpec m;
  m.size = size;
  std::string l = text;
  for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (l == "red-square" || l == "red_square" || l == "red") return m;
  if (!l.starts_with("aruco:"))
    throw Error(fmt::format("{}: '{}' is not a marker; expected {}", option, text, forms));
  const std::string rest = text.substr(6);
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos)
    throw Error(fmt::format("{}: '{}': the ArUco id is missing; expected {}", option, text, forms));
  const std::string dict = rest.substr(0, colon), id = rest.substr(colon + 1);
  const std::string canon = canonicalDictionary(dict);
  if (canon.empty()) {
    std::vector<std::string> names = arucoDictionaryNames();
    throw Error(fmt::format("{}: unknown ArUco dictionary '{}' (did you mean '{}'?); OpenCV's: {}",
                            option, dict, closestName(upper(dict), names),
                            detail::commaList(names)));
  }
  m.kind = MarkerSpec::Kind::Aruco;
  m.dictionary = canon;
  size_t used = 0;
  int v = -1;
  try {
    v = std::stoi(id, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != id.size() || id.empty() || v < 0)
    throw Error(
        fmt::format("{}: '{}': the ArUco id '{}' is not a whole number >= 0", option, text, id));
  const int count = detail::arucoDictionary(canon)->bytesList.rows;
  if (v >= count)
    throw Error(fmt::format("{}: '{}': {} has ids 0 to {}", option, text, canon, count - 1));
  m.id = v;
  return m;
}

MarkerDetection detectRedSquare(const Image& image, const DetectorOptions& o) {
  MarkerDetection best;
  if (image.empty() || image.channels != 3) {
    best.reason = "not a colour image: the red square needs BGR pixels";
    return best;
  }
  const cv::Mat bgr = asMat(image);
  // Step 2 of Fig. 13: colour identification, HSV thresholds around red (hue wraps at 180).
  cv::Mat hsv, lo, hi, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(0, o.min_saturation, o.min_value),
              cv::Scalar(o.hue_tolerance, 255, 255), lo);
  cv::inRange(hsv, cv::Scalar(180 - o.hue_tolerance, o.min_saturation, o.min_value),
              cv::Scalar(180, 255, 255), hi);
  cv::bitwise_or(lo, hi, mask);
  // The greyscale picture of the red regions (Fig. 14b) and their contours (Fig. 14c).
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<MarkerDetection> found;
  std::string reason = "no red region in view";
  bool saturated = false;
  const double minArea = 0.5 * o.min_width * o.min_width;
  for (const auto& c : contours) {
    const double area = cv::contourArea(c);
    if (area < minArea || area > 2.0 * o.max_width * o.max_width) continue;
    ++best.candidates;
    std::vector<cv::Point> approx;
    cv::approxPolyDP(c, approx, 0.04 * cv::arcLength(c, true), true);
    if (approx.size() != 4 || !cv::isContourConvex(approx)) {
      reason = fmt::format(
          "a red region of {:.0f} px^2 that is not a quadrilateral "
          "(a different object, or the marker partly hidden)",
          area);
      continue;
    }
    MarkerDetection d;
    const cv::Moments mo = cv::moments(c);
    d.centroid = Vec2(mo.m10 / mo.m00, mo.m01 / mo.m00);  // Fig. 14c: the contour's centroid
    std::vector<Vec2> pts;
    for (const cv::Point& p : approx) pts.emplace_back(p.x, p.y);
    d.corners = orderCorners(pts);
    EdgeStats e;
    if (o.subpixel) {
      e = refineQuad(bgr, d.corners, 0.5 * std::sqrt(area));
      if (!e.ok) {
        reason = "a red quadrilateral whose edges could not be measured (cut by the image border?)";
        continue;
      }
      d.centroid = polygonCentroid(d.corners);
    } else {
      // The contour's own polygon: the centroid stays the moments' and P is minAreaRect's width.
      const cv::RotatedRect rr = cv::minAreaRect(c);
      score(d, o, e, false);
      d.width_px = 0.5 * (rr.size.width + rr.size.height);
      d.area_px = area;
      if (d.confidence >= o.min_confidence)
        found.push_back(d);
      else
        reason = weakest(d, o);
      continue;
    }
    score(d, o, e, true);
    saturated = saturated || d.saturated;
    // The red region fills the square it outlines (a notch: a finger across it).
    if (area < 0.85 * d.area_px) {
      d.fit_score *= clamp01((area / d.area_px - 0.7) / 0.15);
      d.confidence = d.area_score * d.squareness_score * d.contrast_score * d.fit_score;
    }
    if (d.confidence >= o.min_confidence)
      found.push_back(d);
    else
      reason = weakest(d, o);
  }
  if (found.empty()) {
    best.reason = reason;
    best.saturated = saturated;
    return best;
  }
  std::sort(found.begin(), found.end(), [](const MarkerDetection& a, const MarkerDetection& b) {
    return a.confidence > b.confidence;
  });
  const int candidates = best.candidates;
  if (found.size() > 1 && found[1].confidence > 0.67 * found[0].confidence) {
    best.reason = fmt::format(
        "{} red squares in view that fit equally well (confidence {:.2f} and "
        "{:.2f}): give the expected width or remove the other",
        found.size(), found[0].confidence, found[1].confidence);
    return best;
  }
  best = found[0];
  best.found = true;
  best.candidates = candidates;
  return best;
}

MarkerDetection detectAruco(const Image& image, const MarkerSpec& marker,
                            const DetectorOptions& o) {
  MarkerDetection d;
  if (image.empty()) {
    d.reason = "empty image";
    return d;
  }
  const cv::Ptr<cv::aruco::Dictionary> dict = detail::arucoDictionary(marker.dictionary);
  cv::Mat grey;
  const cv::Mat m = asMat(image);
  if (image.channels == 3)
    cv::cvtColor(m, grey, cv::COLOR_BGR2GRAY);
  else
    grey = m;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  cv::aruco::detectMarkers(grey, dict, corners, ids, params);
  std::vector<size_t> mine;
  for (size_t i = 0; i < ids.size(); ++i)
    if (ids[i] == marker.id) mine.push_back(i);
  d.candidates = static_cast<int>(ids.size());
  if (mine.empty()) {
    d.reason = ids.empty()
                   ? fmt::format("no {} marker in view", marker.dictionary)
                   : fmt::format("{} marker(s) in view, none with id {}", ids.size(), marker.id);
    return d;
  }
  if (mine.size() > 1) {
    d.reason = fmt::format("{} markers with id {} in view", mine.size(), marker.id);
    return d;
  }
  for (size_t k = 0; k < 4; ++k) d.corners[k] = Vec2(corners[mine[0]][k].x, corners[mine[0]][k].y);
  // ArUco's order is the marker's own (top-left, top-right, bottom-right, bottom-left of its
  // picture), the IPPE_SQUARE order; the edge refinement keeps it.
  EdgeStats e;
  bool refined = false;
  if (o.subpixel && image.channels == 3) {
    std::array<Vec2, 4> q = d.corners;
    const int cells = dict->markerSize + 2;
    double side = 0;
    for (size_t k = 0; k < 4; ++k) side += (q[(k + 1) % 4] - q[k]).norm() / 4;
    e = refineQuad(m, q, side / cells);
    if (e.ok) {
      d.corners = q;
      refined = true;
    }
  }
  score(d, o, e, refined);
  d.centroid = polygonCentroid(d.corners);
  if (d.confidence < o.min_confidence) {
    d.reason = weakest(d, o);
    return d;
  }
  d.found = true;
  return d;
}

MarkerDetection detectMarker(const Image& image, const MarkerSpec& marker,
                             const DetectorOptions& o) {
  return marker.kind == MarkerSpec::Kind::RedSquare ? detectRedSquare(image, o)
                                                    : detectAruco(image, marker, o);
}

MarkerDetection averageDetections(const std::vector<MarkerDetection>& frames,
                                  const DetectorOptions& o, double max_motion) {
  MarkerDetection out;
  if (frames.empty()) {
    out.reason = "no frames";
    return out;
  }
  for (size_t f = 0; f < frames.size(); ++f)
    if (!frames[f].found) {
      out.reason = fmt::format("frame {} of {}: {}", f + 1, frames.size(), frames[f].reason);
      return out;
    }
  std::vector<std::array<Vec2, 4>> aligned;
  for (const MarkerDetection& d : frames) {
    size_t best = 0;
    double bestE = 1e300;
    for (size_t k = 0; k < 4; ++k) {
      double e = 0;
      for (size_t j = 0; j < 4; ++j)
        e += (d.corners[(j + k) % 4] - frames[0].corners[j]).squaredNorm();
      if (e < bestE) {
        bestE = e;
        best = k;
      }
    }
    std::array<Vec2, 4> c;
    for (size_t j = 0; j < 4; ++j) c[j] = d.corners[(j + best) % 4];
    aligned.push_back(c);
  }
  out = frames[0];
  for (size_t j = 0; j < 4; ++j) {
    out.corners[j].setZero();
    for (const auto& c : aligned) out.corners[j] += c[j] / static_cast<double>(aligned.size());
  }
  for (const auto& c : aligned)
    for (size_t j = 0; j < 4; ++j)
      if ((c[j] - out.corners[j]).norm() > max_motion) {
        MarkerDetection moved;
        moved.reason = fmt::format(
            "the marker moved during the {} frames (a corner by {:.2f} px "
            "from the mean, more than {:.2f} px)",
            frames.size(), (c[j] - out.corners[j]).norm(), max_motion);
        return moved;
      }
  double lsum = 0;
  for (size_t k = 0; k < 4; ++k) lsum += (out.corners[(k + 1) % 4] - out.corners[k]).norm();
  out.width_px = lsum / 4;
  out.area_px = polygonArea(out.corners);
  out.centroid = polygonCentroid(out.corners);
  double var = 0;
  for (const MarkerDetection& d : frames) {
    out.confidence = std::min(out.confidence, d.confidence);
    var += d.corner_sigma * d.corner_sigma;
  }
  const double n = static_cast<double>(frames.size());
  // The mean of n: 1/sqrt(n) of one frame's noise; not of the floor, which is no noise.
  out.corner_sigma = std::max(kCornerSigmaFloor, std::sqrt(var / n / n));
  out.found = out.confidence >= o.min_confidence;
  if (!out.found) out.reason = "low confidence";
  return out;
}

DetectorOptions detectorFor(const RobotModel& robot, const CameraModel& camera,
                            const MarkerSpec& marker) {
  DetectorOptions o;
  const int dof = robot.dof();
  double zmin = 1e300, zmax = 0;
  const RigidTransform frame_to_camera = camera.camera_to_frame.inverse();
  for (int corner = 0; corner <= (1 << dof); ++corner) {
    Pose x = robot.home();
    if (corner < (1 << dof))
      for (int k = 0; k < dof; ++k)
        x[k] = (corner >> k) & 1 ? robot.workspaceMax()[k] : robot.workspaceMin()[k];
    const Vec3 c =
        (frame_to_camera * platformTransform(robot, x) * marker.marker_to_platform).translation;
    if (c.z() <= 0) continue;
    zmin = std::min(zmin, c.z());
    zmax = std::max(zmax, c.z());
  }
  if (zmax > 0) {
    const double f = 0.5 * (camera.fx + camera.fy);
    o.min_width = std::max(o.min_width, 0.85 * f * marker.size / zmax);
    o.max_width = 1.15 * f * marker.size / zmin;
  }
  return o;
}

Mat3 expectedMarkerRotation(const RobotModel& robot, const CameraModel& camera,
                            const MarkerSpec& marker, const Pose& x) {
  return (camera.camera_to_frame.inverse() * platformTransform(robot, x) *
          marker.marker_to_platform)
      .rotation;
}

Mat3 markerFacingCamera() {
  Mat3 r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return r;
}

MarkerLocation locateMarker(const CameraModel& camera, const MarkerSpec& marker,
                            const MarkerDetection& detection, const DetectorOptions& o,
                            const Mat3& prior, double max_reprojection) {
  MarkerLocation out;
  out.detection = detection;
  if (!detection.found) {
    out.reason = detection.reason;
    return out;
  }
  if (marker.kind == MarkerSpec::Kind::RedSquare)
    orientMarkerCorners(out.detection, camera, marker.size, prior);
  out.pose = solveMarkerPose(out.detection, camera, marker.size, prior);
  if (!out.pose.ok) {
    out.reason = "solvePnP found no pose for the corners";
    return out;
  }
  const double e = out.pose.reprojection_error / max_reprojection;
  out.confidence = detection.confidence * clamp01(1 - e * e);
  if (out.pose.reprojection_error > max_reprojection || out.confidence < o.min_confidence) {
    out.reason = fmt::format(
        "the corners are not the image of a {:.0f} mm square under this "
        "camera (reprojection error {:.2f} px; confidence {:.2f})",
        marker.size * 1e3, out.pose.reprojection_error, out.confidence);
    return out;
  }
  out.found = true;
  return out;
}

MarkerLocation locatePlatform(const RobotModel& robot, const CameraModel& camera,
                              const MarkerSpec& marker, const MarkerDetection& detection,
                              const DetectorOptions& o, const std::optional<Mat3>& prior,
                              double max_reprojection) {
  const Mat3 expected =
      prior ? *prior : expectedMarkerRotation(robot, camera, marker, robot.home());
  MarkerLocation out = locateMarker(camera, marker, detection, o, expected, max_reprojection);
  if (out.found) out.platform = platformPose(robot, camera, marker, out.pose.marker_to_camera);
  return out;
}

double similarityFocal(double width_px, double distance, double marker_width) {
  return width_px * distance / marker_width;  // (9), in the form (10) inverts: C_f = P bZ / L
}

SimilarityHome similarityHome(const MarkerDetection& home, double marker_width, double distance,
                              const Vec2& principal) {
  if (!home.found)
    throw Error("similarity: the marker is not in the home image (" + home.reason + ")");
  if (!(marker_width > 0 && distance > 0))
    throw Error("similarity: the marker width L and the home distance bZ_hp must be > 0");
  SimilarityHome h;
  h.marker_width = marker_width;
  h.distance = distance;
  h.width_px = home.width_px;
  h.focal_px = similarityFocal(home.width_px, distance, marker_width);
  h.centroid = home.centroid;
  h.principal = principal;
  return h;
}

SimilarityResult locateSimilarity(const MarkerDetection& d, const SimilarityHome& h,
                                  double half_d) {
  SimilarityResult r;
  const double L = h.marker_width;
  r.Z_cp = h.focal_px * L / d.width_px;  // (10)
  r.camera_position = Vec3((d.centroid.x() - h.principal.x()) * L / d.width_px,
                           (d.centroid.y() - h.principal.y()) * L / d.width_px, r.Z_cp);
  // Frame a: the image's, in real-world size (L / P metres per pixel), y up.
  const double aXhp = (h.centroid.x() - h.principal.x()) * L / h.width_px;
  const double aYhp = -(h.centroid.y() - h.principal.y()) * L / h.width_px;
  const double aXcp = r.camera_position.x(), aYcp = -r.camera_position.y();
  r.X_a = aXhp - aXcp;  // (8)
  r.Y_a = aYhp - aYcp;
  r.Z_b = (h.distance - r.Z_cp) + half_d / 2;  // (11) as printed (docs/vision.md)
  return r;
}

Vec3 similarityDisplacement(const CameraModel& camera, const SimilarityHome& h,
                            const SimilarityResult& r) {
  const Vec3 home((h.centroid.x() - h.principal.x()) * h.marker_width / h.width_px,
                  (h.centroid.y() - h.principal.y()) * h.marker_width / h.width_px, h.distance);
  return camera.camera_to_frame.rotation * (r.camera_position - home);
}

void orientMarkerCorners(MarkerDetection& d, const CameraModel& camera, double size,
                         const Mat3& expected) {
  MarkerPose p = solveMarkerPose(d, camera, size, expected);
  if (!p.ok) return;
  // Relabelling corner j as old corner j + k turns the marker by -90 deg x k about its normal.
  int bestK = 0;
  double bestA = 1e300;
  for (int k = 0; k < 4; ++k) {
    const Mat3 rz = Eigen::AngleAxisd(-k * std::numbers::pi / 2, Vec3::UnitZ()).toRotationMatrix();
    const double a = rotationAngle(p.marker_to_camera.rotation * rz, expected);
    if (a < bestA) {
      bestA = a;
      bestK = k;
    }
  }
  const std::array<Vec2, 4> c = d.corners;
  for (size_t j = 0; j < 4; ++j) d.corners[j] = c[(j + static_cast<size_t>(bestK)) % 4];
}

MarkerPose solveMarkerPose(const MarkerDetection& d, const CameraModel& camera, double size,
                           const std::optional<Mat3>& prior, double ambiguity_ratio) {
  MarkerPose out;
  std::vector<cv::Point3d> obj;
  for (const Vec3& c : detail::markerCorners(size)) obj.emplace_back(c.x(), c.y(), c.z());
  std::vector<cv::Point2d> img;
  for (const Vec2& c : d.corners) img.emplace_back(c.x(), c.y());
  const cv::Matx33d k = detail::cameraMatrix(camera);
  const cv::Mat dist = detail::distortion(camera);
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(obj, img, k, dist, rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception&) {
    return out;
  }
  if (rvecs.empty()) return out;
  struct Sol {
    RigidTransform t;
    double err;
  };
  std::vector<Sol> sols;
  for (size_t i = 0; i < rvecs.size(); ++i) {
    cv::Mat rv = rvecs[i].clone(), tv = tvecs[i].clone();
    rv.convertTo(rv, CV_64F);
    tv.convertTo(tv, CV_64F);
    cv::solvePnPRefineLM(
        obj, img, k, dist, rv, tv,
        cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-12));
    std::vector<cv::Point2d> proj;
    cv::projectPoints(obj, rv, tv, k, dist, proj);
    double s = 0;
    for (size_t j = 0; j < 4; ++j) {
      const cv::Point2d e = proj[j] - img[j];
      s += e.dot(e);
    }
    const cv::Vec3d r3(rv.at<double>(0), rv.at<double>(1), rv.at<double>(2));
    const cv::Vec3d t3(tv.at<double>(0), tv.at<double>(1), tv.at<double>(2));
    sols.push_back({detail::fromRvecTvec(r3, t3), std::sqrt(s / 4)});
  }
  std::sort(sols.begin(), sols.end(), [](const Sol& a, const Sol& b) { return a.err < b.err; });
  out.ok = true;
  // Uncertainty: the corners' sigma through the reprojection's Jacobian with respect to a small
  // rotation about the marker's centre (camera axes) and a translation, by central differences.
  auto uncertainty = [&](const RigidTransform& t, double& rotStd, double& posStd) {
    auto project = [&](const RigidTransform& p) {
      cv::Vec3d rv, tv;
      detail::toRvecTvec(p, rv, tv);
      std::vector<cv::Point2d> q;
      cv::projectPoints(obj, rv, tv, k, dist, q);
      Eigen::Matrix<double, 8, 1> v;
      for (size_t j = 0; j < 4; ++j)
        v.segment<2>(static_cast<Eigen::Index>(2 * j)) << q[j].x, q[j].y;
      return v;
    };
    Eigen::Matrix<double, 8, 6> jac;
    for (int c = 0; c < 6; ++c) {
      const double h = c < 3 ? 1e-6 : 1e-7;
      RigidTransform a = t, b = t;
      if (c < 3) {
        a.rotation = Eigen::AngleAxisd(h, Vec3::Unit(c)).toRotationMatrix() * t.rotation;
        b.rotation = Eigen::AngleAxisd(-h, Vec3::Unit(c)).toRotationMatrix() * t.rotation;
      } else {
        a.translation[c - 3] += h;
        b.translation[c - 3] -= h;
      }
      jac.col(c) = (project(a) - project(b)) / (2 * h);
    }
    const Eigen::Matrix<double, 6, 6> info = jac.transpose() * jac;
    const Eigen::Matrix<double, 6, 6> cov =
        d.corner_sigma * d.corner_sigma *
        info.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
    const Mat3 cr = cov.topLeftCorner<3, 3>(), ct = cov.bottomRightCorner<3, 3>();
    rotStd =
        std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Mat3>(cr).eigenvalues().maxCoeff()));
    posStd =
        std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Mat3>(ct).eigenvalues().maxCoeff()));
  };
  out.marker_to_camera = sols[0].t;
  out.reprojection_error = sols[0].err;
  if (sols.size() > 1) {
    out.alternative = sols[1].t;
    out.alternative_error = sols[1].err;
    // Equally good fits (the image cannot tell the mirror tilts apart): continuity decides.
    const double floor = 1e-3;  // px: below this both are exact
    if (std::max(sols[1].err, floor) < ambiguity_ratio * std::max(sols[0].err, floor)) {
      out.ambiguous = true;
      if (prior &&
          rotationAngle(sols[1].t.rotation, *prior) < rotationAngle(sols[0].t.rotation, *prior)) {
        std::swap(out.marker_to_camera, out.alternative);
        std::swap(out.reprojection_error, out.alternative_error);
      }
    }
  } else {
    out.alternative = out.marker_to_camera;
    out.alternative_error = out.reprojection_error;
  }
  uncertainty(out.marker_to_camera, out.rotation_std, out.position_std);
  // Ambiguous: the mirror tilt is as likely; half the difference between them at least.
  if (out.ambiguous) {
    out.rotation_std = std::max(out.rotation_std, 0.5 * rotationAngle(out.marker_to_camera.rotation,
                                                                      out.alternative.rotation));
    out.position_std =
        std::max(out.position_std,
                 0.5 * (out.marker_to_camera.translation - out.alternative.translation).norm());
  }
  return out;
}

Pose platformPose(const RobotModel& robot, const CameraModel& camera, const MarkerSpec& marker,
                  const RigidTransform& marker_to_camera) {
  const RigidTransform t =
      camera.camera_to_frame * marker_to_camera * marker.marker_to_platform.inverse();
  Pose x(robot.dof());
  const Mat3& r = t.rotation;
  switch (robot.motion()) {
    case MotionPattern::SpatialPoint:
      x << t.translation;
      return x;
    case MotionPattern::SpatialRigid: {
      // R = Rz(yaw) Ry(pitch) Rx(roll) (docs/robot-format.md).
      const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
      const double roll = std::atan2(r(2, 1), r(2, 2));
      const double yaw = std::atan2(r(1, 0), r(0, 0));
      x << t.translation, roll, pitch, yaw;
      return x;
    }
    case MotionPattern::PlanarPoint:
      x << t.translation.x(), t.translation.y();
      return x;
    case MotionPattern::PlanarRigid:
      x << t.translation.x(), t.translation.y(), std::atan2(r(1, 0), r(0, 0));
      return x;
    default:
      throw Error(
          fmt::format("robot '{}': a platform pose from a marker is not available for its "
                      "motion pattern",
                      robot.name()));
  }
}

RigidTransform calibrateCameraToFrame(const RobotModel& robot, const MarkerSpec& marker,
                                      const std::vector<Pose>& poses,
                                      const std::vector<RigidTransform>& marker_to_camera,
                                      double* rms) {
  if (poses.size() != marker_to_camera.size())
    throw Error(fmt::format("camera-to-frame calibration: {} poses but {} marker poses",
                            poses.size(), marker_to_camera.size()));
  std::vector<Vec3> cam, frame;
  for (size_t i = 0; i < poses.size(); ++i) {
    cam.push_back(marker_to_camera[i].translation);
    frame.push_back((platformTransform(robot, poses[i]) * marker.marker_to_platform).translation);
  }
  return fitRigidTransform(cam, frame, rms);
}

}  // namespace cablekit
