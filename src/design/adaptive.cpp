#include "cablekit/design/adaptive.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "cablekit/error.hpp"
#include "cablekit/indices/indices.hpp"
#include "cablekit/kinematics/blocks.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/statics/wrench_set.hpp"

namespace cablekit {

namespace {

constexpr double kPi = std::numbers::pi;
const double kSqrt3 = std::sqrt(3.0);
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void requireRatio(double k, const char* what) {
  if (!(k >= 0 && k <= 1))
    throw Error(fmt::format("{}: k = F_REQ / i_F,max must lie in [0, 1], got {}", what, k));
}

/// A length in mm for the robot file, shortest round-trip form.
std::string mm(double metres) {
  return fmt::format("{}", metres * 1e3);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Closed forms

double maxIsotropicForce(double f_max) {
  return kSqrt3 / 2 * f_max;
}  // (3.6)

double forceRatio(double f_req, double f_max) {
  return f_req / maxIsotropicForce(f_max);
}

double maxTensionForRatio(double f_req, double k) {
  return 2 * f_req / (kSqrt3 * k);
}

double traditionalCriticalForceRatio(double rho) {
  if (!(rho >= 0 && rho <= 0.5))
    throw Error(fmt::format("(3.7): r/R must lie in [0, 1/2] (the inscribed circle), got {}", rho));
  return (1 - 2 * rho) / (rho * rho - rho + 1);
}

double traditionalRadiusRatio(double k) {
  requireRatio(k, "(3.8)");
  // (1/2 - 1/k) + sqrt(1/k^2 - 3/4) = 1/2 - 3k / (4 (1 + sqrt(1 - 3k^2/4))): no cancellation at
  // small k, and the value 1/2 at k = 0.
  return 0.5 - 3 * k / (4 * (1 + std::sqrt(1 - 0.75 * k * k)));
}

double traditionalAreaRatio(double k) {
  const double rho = traditionalRadiusRatio(k);
  return kPi * rho * rho / (3 * kSqrt3 / 4);  // disc over the triangle of circumradius R
}

SemiAdaptiveRatios semiAdaptiveRatios(double k) {
  requireRatio(k, "semi-adaptive design (3.21)");
  SemiAdaptiveRatios s;
  const double q = std::sqrt(4 - 3 * k * k);    // 2 |cos chi_REQ|
  s.chi_req = kPi - std::asin(kSqrt3 * k / 2);  // (3.14b)
  const double tan_chi = -kSqrt3 * k / q;       // (3.23): -3k / sqrt(12 - 9k^2)
  const double sec_chi = -2 / q;                // (3.23)
  // (3.23) cot(chi/2) = (2 - q) / (k sqrt 3) = k sqrt 3 / (2 + q) (no 0/0 at k = 0).
  s.cot_half_chi = kSqrt3 * k / (2 + q);
  s.alpha = (2 + sec_chi) * (tan_chi - sec_chi);  // (3.21a)
  s.h_over_l = s.cot_half_chi / 2 + s.alpha;      // (3.22)
  s.centre = {1.0, -(s.cot_half_chi + s.alpha)};  // (3.21c)
  // Trapezium of bases 2L and 2 r_REQ and height 2H.
  s.area_ratio = kPi * s.alpha * s.alpha / (2 * s.h_over_l * (1 + s.alpha));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Designs

const char* toString(AdaptiveDesignType t) {
  switch (t) {
    case AdaptiveDesignType::Traditional:
      return "traditional";
    case AdaptiveDesignType::Triangular:
      return "triangular";
    case AdaptiveDesignType::Circular:
      return "circular";
    case AdaptiveDesignType::SemiAdaptive:
      return "semi-adaptive";
  }
  return "?";
}

std::optional<AdaptiveDesignType> parseAdaptiveDesignType(const std::string& s) {
  for (AdaptiveDesignType t : kAdaptiveDesignTypes)
    if (s == toString(t)) return t;
  return std::nullopt;
}

std::string AdaptiveRequirement::validate(AdaptiveDesignType type) const {
  if (!(r_req > 0) || !std::isfinite(r_req))
    return fmt::format("r_REQ must be a positive length (m), got {}", r_req);
  if (!(f_req > 0) || !std::isfinite(f_req))
    return fmt::format("F_REQ must be a positive force (N), got {}", f_req);
  const bool fully = type == AdaptiveDesignType::Triangular || type == AdaptiveDesignType::Circular;
  if (f_max != 0) {
    if (!(f_max > 0) || !std::isfinite(f_max))
      return fmt::format("f_max must be a positive force (N), got {}", f_max);
    const double kk = forceRatio(f_req, f_max);
    if (fully && kk > 1 + 1e-12)
      return fmt::format(
          "f_max = {} N gives i_F,max = {} N < F_REQ = {} N: the {} design needs f_max >= "
          "2 F_REQ / sqrt 3 = {} N",
          f_max, maxIsotropicForce(f_max), f_req, toString(type), maxTensionForRatio(f_req, 1));
    if (!fully && !(kk < 1))
      return fmt::format(
          "f_max = {} N gives k = F_REQ / i_F,max = {} >= 1: the {} design needs f_max > "
          "2 F_REQ / sqrt 3 = {} N",
          f_max, kk, toString(type), maxTensionForRatio(f_req, 1));
    return {};
  }
  if (fully) return {};
  if (!(k > 0 && k < 1))
    return fmt::format(
        "the {} design needs k = F_REQ / i_F,max in (0, 1) or f_max > 2 F_REQ / sqrt 3, got "
        "k = {}",
        toString(type), k);
  return {};
}

AdaptiveDesign adaptiveDesign(AdaptiveDesignType type, const AdaptiveRequirement& q) {
  if (const std::string e = q.validate(type); !e.empty())
    throw Error(fmt::format("{} design: {}", toString(type), e));
  AdaptiveDesign d;
  d.type = type;
  d.r_req = q.r_req;
  d.f_req = q.f_req;
  const bool fully = type == AdaptiveDesignType::Triangular || type == AdaptiveDesignType::Circular;
  if (q.f_max > 0) {
    d.f_max = q.f_max;
    d.k = forceRatio(q.f_req, q.f_max);
  } else {
    d.k = fully ? 1.0 : q.k;
    d.f_max = maxTensionForRatio(q.f_req, d.k);  // f_max,OPT = 2 F_REQ / sqrt 3 when fully
  }
  d.i_f_max = maxIsotropicForce(d.f_max);
  const double r = q.r_req, a_us = kPi * r * r;
  switch (type) {
    case AdaptiveDesignType::Traditional:
      d.size_ratio = traditionalRadiusRatio(d.k);  // (3.8)
      d.R = r / d.size_ratio;
      d.area_total = 3 * kSqrt3 / 4 * d.R * d.R;
      break;
    case AdaptiveDesignType::Triangular:
      d.R = std::sqrt(2.0) * r;  // R_opt,T: the guide ends
      d.size_ratio = r / d.R;
      d.area_total = 4.5 * r * r;  // hexagon spanned by the three guides
      d.guides = 3;
      d.guide_length = 2 * r;
      break;
    case AdaptiveDesignType::Circular:
      d.R = r;  // R_opt,C
      d.size_ratio = 1;
      d.area_total = a_us;
      d.guides = 1;
      d.guide_length = 2 * kPi * r;
      break;
    case AdaptiveDesignType::SemiAdaptive: {
      const SemiAdaptiveRatios s = semiAdaptiveRatios(d.k);
      d.chi_req = s.chi_req;
      d.size_ratio = s.alpha;
      d.L = r / s.alpha;       // (3.21b)
      d.H = s.h_over_l * d.L;  // (3.22)
      d.area_total = 2 * d.H * (d.L + r);
      d.guides = 1;
      d.guide_length = 2 * r;
      break;
    }
  }
  d.area_ratio = a_us / d.area_total;
  return d;
}

std::string adaptiveDesignYaml(const AdaptiveDesign& d, const std::string& name) {
  const std::string nm = name.empty() ? std::string("design-") + toString(d.type) : name;
  const double r = d.r_req, box = 0.7 * r;  // workspace box inside the required disc
  std::string y;
  auto line = [&y](const std::string& s) { y += s + "\n"; };
  const char* what = "";
  const char* source = "";
  switch (d.type) {
    case AdaptiveDesignType::Traditional:
      what = "traditional design: fixed exits at the vertices of an equilateral triangle";
      source = "Zanotto thesis 3.2.1, Fig. 3.2a, eqs (3.6)-(3.8); 3.2.4";
      break;
    case AdaptiveDesignType::Triangular:
      what = "fully-adaptive triangular design: three blocks on 2 r_REQ straight guides";
      source = "Zanotto thesis 3.2.2, Fig. 3.5a, eq. (3.10); 3.2.4";
      break;
    case AdaptiveDesignType::Circular:
      what = "fully-adaptive circular design: three blocks on one circular guide";
      source = "Zanotto thesis 3.2.2, Fig. 3.5b, eq. (3.11); 3.2.4";
      break;
    case AdaptiveDesignType::SemiAdaptive:
      what = "semi-adaptive design: two fixed upper exits, one lower block on a straight guide";
      source = "Zanotto thesis 3.2.3, Fig. 3.6a, eqs (3.21)-(3.24); 3.2.4";
      break;
  }
  line(fmt::format("# {} (cablekit design adaptive).", what));
  line(fmt::format("# r_REQ = {} mm, F_REQ = {} N, k = F_REQ / i_F,max = {}, f_max = {} N.", mm(r),
                   d.f_req, d.k, d.f_max));
  if (d.type == AdaptiveDesignType::SemiAdaptive)
    line(fmt::format("# L = {} mm, H = {} mm, chi_REQ = {} rad.", mm(d.L), mm(d.H), d.chi_req));
  else
    line(fmt::format("# R = {} mm.", mm(d.R)));
  line("# Frame: origin at the centre of the required disc; f_min = 0 (thesis 3.2).");
  if (d.type == AdaptiveDesignType::Circular)
    line(
        "# The blocks follow thesis (3.11) (adaptiveBlocks in the library); trackingBlocks alone\n"
        "# puts all three at the end-effector's polar angle.");
  line("name: " + nm);
  line(fmt::format("description: \"{} (r_REQ {} mm, F_REQ {} N, f_max {:.4g} N)\"", what, mm(r),
                   d.f_req, d.f_max));
  line(fmt::format("source: \"{}\"", source));
  line("motion: planar_point");
  line("gravity: [0, 0, -9.81]");
  line("platform: {mass: 0.5}");
  line("home_mm_deg: [0, 0]");
  line(fmt::format("workspace: {{min_mm_deg: [{}, {}], max_mm_deg: [{}, {}]}}", mm(-box), mm(-box),
                   mm(box), mm(box)));
  line(fmt::format("defaults: {{f_min: 0, f_max: {}}}", d.f_max));
  // Entry directions at the centre: -90, 30, 150 deg (cable 1 at the bottom, 1 -> 2 -> 3 CCW).
  const std::array<Vec2, 3> dir{Vec2(0, -1), Vec2(kSqrt3 / 2, 0.5), Vec2(-kSqrt3 / 2, 0.5)};
  const std::array<int, 3> deg{-90, 30, 150};
  switch (d.type) {
    case AdaptiveDesignType::Traditional:
      line("cables:");
      for (int i = 0; i < 3; ++i)
        line(fmt::format("  - {{name: p{}, exit: {{type: eyelet, point_mm: [{}, {}]}}}}", i + 1,
                         mm(d.R * dir[static_cast<size_t>(i)].x()),
                         mm(d.R * dir[static_cast<size_t>(i)].y())));
      break;
    case AdaptiveDesignType::Triangular:
      // Guide i is tangent to the disc at r n_i, along t_i = n_i turned by +90 deg.
      line("blocks:");
      for (int i = 0; i < 3; ++i) {
        const Vec2 n = dir[static_cast<size_t>(i)];
        line(fmt::format(
            "  - {{name: g{}, guide: {{type: line, origin_mm: [{}, {}], direction: [{}, {}], "
            "min_mm: {}, max_mm: {}}}, home: 0}}",
            i + 1, mm(r * n.x()), mm(r * n.y()), -n.y(), n.x(), mm(-r), mm(r)));
      }
      line("cables:");
      for (int i = 0; i < 3; ++i)
        line(fmt::format("  - {{name: p{}, exit: {{type: eyelet, point: [0, 0], block: g{}}}}}",
                         i + 1, i + 1));
      break;
    case AdaptiveDesignType::Circular:
      line("blocks:");
      for (int i = 0; i < 3; ++i)
        line(fmt::format(
            "  - {{name: b{}, guide: {{type: arc, centre: [0, 0], radius_mm: {}, start: [1, 0], "
            "min_deg: -180, max_deg: 180}}, home_deg: {}}}",
            i + 1, mm(d.R), deg[static_cast<size_t>(i)]));
      line("cables:");
      for (int i = 0; i < 3; ++i)
        line(fmt::format("  - {{name: p{}, exit: {{type: eyelet, point: [0, 0], block: b{}}}}}",
                         i + 1, i + 1));
      break;
    case AdaptiveDesignType::SemiAdaptive: {
      // Thesis frame: P3 = 0, P2 = (2L, 0), C_REQ = L (1, -(cot(chi/2) + alpha)) (3.21c); here the
      // origin is C_REQ, so the exits sit at y = (cot(chi/2) + alpha) L and the guide (2H below
      // them) is tangent to the disc at y = -r_REQ.
      const SemiAdaptiveRatios s = semiAdaptiveRatios(d.k);
      const double top = (s.cot_half_chi + s.alpha) * d.L;
      line("blocks:");
      line(fmt::format(
          "  - {{name: lower, guide: {{type: line, origin_mm: [0, {}], direction: [1, 0], min_mm: "
          "{}, max_mm: {}}}, home: 0}}",
          mm(-r), mm(-r), mm(r)));
      line("cables:");
      line("  - {name: p1, exit: {type: eyelet, point: [0, 0], block: lower}}");
      line(fmt::format("  - {{name: p2, exit: {{type: eyelet, point_mm: [{}, {}]}}}}", mm(d.L),
                       mm(top)));
      line(fmt::format("  - {{name: p3, exit: {{type: eyelet, point_mm: [{}, {}]}}}}", mm(-d.L),
                       mm(top)));
      break;
    }
  }
  return y;
}

RobotModel adaptiveDesignModel(const AdaptiveDesign& design) {
  return loadRobotFromString(adaptiveDesignYaml(design),
                             std::string("<design ") + toString(design.type) + ">");
}

BlockVector adaptiveBlocks(AdaptiveDesignType type, const RobotModel& model,
                           const Pose& x) noexcept {
  if (type != AdaptiveDesignType::Circular || model.numBlocks() != 3 || x.size() < 2 ||
      !x.allFinite())
    return trackingBlocks(model, x);
  const Guide& g0 = model.blocks()[0].guide;
  if (g0.type != Guide::Type::Arc) return trackingBlocks(model, x);
  // (3.11): P = O + rho (cos phi, sin phi); theta_1 = phi, theta_2,3 = phi +- (2 pi/3 - asin(..)).
  const Vec3 d = Vec3(x[0], x[1], 0) - g0.origin;
  const double rho = std::hypot(d.x(), d.y());
  double phi;
  if (rho > 1e-12 * g0.radius) {
    phi = std::atan2(d.y(), d.x());
  } else {  // the centre: any phi; keep the home configuration of block 1
    const Vec3 h = g0.position(model.blocks()[0].home) - g0.origin;
    phi = std::atan2(h.y(), h.x());
  }
  const double a = std::asin(std::min(1.0, kSqrt3 * rho / (2 * g0.radius)));
  const std::array<double, 3> theta{phi, phi + 2 * kPi / 3 - a, phi - 2 * kPi / 3 + a};
  BlockVector s = model.homeBlocks();
  for (int k = 0; k < 3; ++k) {
    const Guide& g = model.blocks()[static_cast<size_t>(k)].guide;
    if (g.type != Guide::Type::Arc) return trackingBlocks(model, x);
    const double t = theta[static_cast<size_t>(k)];
    const Vec3 dir(std::cos(t), std::sin(t), 0);
    double q = std::atan2(dir.dot(g.axis.cross(g.direction)), dir.dot(g.direction));
    while (q < g.min && q + 2 * kPi <= g.max) q += 2 * kPi;
    while (q > g.max && q - 2 * kPi >= g.min) q -= 2 * kPi;
    s[k] = std::clamp(q, g.min, g.max);
  }
  return s;
}

GridResult adaptiveForceGrid(const AdaptiveDesign& design, const RobotModel& model,
                             const GridSpec& spec, const GridOptions& options) {
  if (model.dof() != 2 || model.numCables() != 3)
    throw Error(fmt::format(
        "adaptiveForceGrid: robot '{}' is not a 3-cable planar point design (2 DOF, 3 cables)",
        model.name()));
  GridSpec g = spec;
  const AdaptiveDesignType type = design.type;
  const bool own_blocks = type == AdaptiveDesignType::Circular;
  // The circular design's blocks follow (3.11), which trackingBlocks does not know: evaluateGrid
  // runs with the blocks at home and the function redoes the kinematics with adaptiveBlocks.
  g.track_blocks = !own_blocks;
  CableVector lo(3), hi(3);
  for (int i = 0; i < 3; ++i) lo[i] = model.cable(i).f_min, hi[i] = model.cable(i).f_max;
  const double ifmax = design.i_f_max;
  auto f = [=](const RobotModel& m, const Pose& x, const KinematicsData& kin, double* out) {
    thread_local WrenchSetWorkspace ws;
    out[0] = out[1] = kNaN;
    const KinematicsData* k = &kin;
    std::optional<KinematicsData> mine;
    if (own_blocks) {
      mine.emplace(m);
      if (inverseKinematics(m, x, adaptiveBlocks(type, m, x), *mine, kStructure) !=
          KinematicsStatus::Ok)
        return;
      k = &*mine;
    }
    ManipulabilityIndices mi;
    if (availableWrenchSet(k->A, lo, hi, ws) != WrenchSetStatus::Ok ||
        manipulabilityIndices(ws, 2, mi) != WrenchSetStatus::Ok)
      return;
    out[0] = mi.force;
    out[1] = mi.force / ifmax;
  };
  return evaluateGrid(model, g, {"iF", "iF_over_iF_max"}, f, options);
}

std::vector<Vec2> theoreticalWorkspace(const RobotModel& model) {
  if (!isPlanar(model.motion()))
    throw Error(fmt::format("theoretical workspace: robot '{}' is not planar", model.name()));
  std::vector<Vec2> pts;
  for (const Cable& c : model.cables()) {
    const Vec3 e = c.exit.point;
    if (c.exit.block < 0) {
      pts.emplace_back(e.x(), e.y());
      continue;
    }
    const Guide& g = model.blocks()[static_cast<size_t>(c.exit.block)].guide;
    const int n = g.type == Guide::Type::Line
                      ? 2
                      : 2 + static_cast<int>(std::ceil((g.max - g.min) / (0.25 * kPi / 180)));
    for (int j = 0; j < n; ++j) {
      const Vec3 p = g.position(g.min + (g.max - g.min) * j / (n - 1)) + e;
      pts.emplace_back(p.x(), p.y());
    }
  }
  // Andrew's monotone chain.
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vec2> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k > 1 ? k - 1 : k);
  return hull;
}

double polygonArea(const std::vector<Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return a / 2;
}

bool insideConvexPolygon(const std::vector<Vec2>& p, const Vec2& q) {
  if (p.size() < 3) return false;
  const double scale = (p[0] - p[p.size() / 2]).norm();
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2 e = p[(i + 1) % p.size()] - p[i];
    const Vec2 w = q - p[i];
    if (e.x() * w.y() - e.y() * w.x() < -1e-12 * scale * e.norm()) return false;
  }
  return true;
}

std::vector<AdaptiveDiagramRow> adaptiveDesignDiagram(int samples) {
  if (samples < 2) throw Error(fmt::format("design diagram: need >= 2 samples, got {}", samples));
  std::vector<AdaptiveDiagramRow> rows;
  rows.reserve(static_cast<size_t>(samples));
  for (int j = 0; j < samples; ++j) {
    AdaptiveDiagramRow w;
    w.k = static_cast<double>(j) / (samples - 1);
    w.traditional_r_over_R = traditionalRadiusRatio(w.k);
    w.traditional_area_ratio = traditionalAreaRatio(w.k);
    const SemiAdaptiveRatios s = semiAdaptiveRatios(w.k);
    w.semi_r_over_L = s.alpha;
    w.semi_h_over_l = s.h_over_l;
    w.semi_area_ratio = s.area_ratio;
    rows.push_back(w);
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// 3-DOF square design

RobotModel squareDexterityModel(double L, double r) {
  if (!(L > 0) || !std::isfinite(L) || !(r > 0) || !(r < 0.146 * L))
    throw Error(fmt::format(
        "square dexterity design: need half side L > 0 and platform radius 0 < r < 0.146 L (the "
        "platform must clear the pulleys over the disc of radius L), got L = {}, r = {}",
        L, r));
  // The Feriba-3 layout (data/robots/feriba3.yaml) scaled: cables 1..4 from the upper-right
  // corner counter-clockwise, winding alternately ccw and cw so that c_i = +-r alternate.
  std::string y = fmt::format(
      "name: square-dexterity\n"
      "description: \"4-cable 3-DOF square design of thesis 3.3.1 (half side {} mm, r {} mm)\"\n"
      "source: \"Zanotto thesis 3.3.1, Fig. 3.7a; Feriba-3 layout of 2.5.1\"\n"
      "motion: planar_rigid\n"
      "platform: {{mass: 0.5}}\n"
      "workspace: {{min_mm_deg: [{}, {}, -60], max_mm_deg: [{}, {}, 60]}}\n"
      "defaults: {{f_min: 0, f_max: 1}}\ncables:\n",
      mm(L), mm(r), mm(-L / 2), mm(-L / 2), mm(L / 2), mm(L / 2));
  const std::array<std::array<int, 2>, 4> corner{{{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}};
  const std::array<int, 4> ref{315, 225, 135, 45};
  for (size_t i = 0; i < 4; ++i) {
    const bool ccw = i % 2 == 0;
    y += fmt::format(
        "  - name: c{}\n    exit: {{type: pulley, centre_mm: [{}, {}], radius_mm: {}, axis: [0, 0, "
        "{}], reference_deg: {}}}\n    attachment: {{type: circle, radius_mm: {}, sense: {}, "
        "reference_deg: {}}}\n",
        i + 1, mm(corner[i][0] * L), mm(corner[i][1] * L), mm(r), ccw ? 1 : -1, ref[i], mm(r),
        ccw ? "ccw" : "cw", ref[i]);
  }
  return loadRobotFromString(y, "<square dexterity design>");
}

namespace {

/// The unit square design (L = 1) and its scratch, for the diagram's many evaluations.
class SquareDexterity {
 public:
  SquareDexterity() : model_(squareDexterityModel(1.0, kRadius)), kin_(model_) {}
  /// kappa(A_bar)^-1 at (x, y), theta = 0 (the cables do not depend on theta).
  double at(double x, double y) {
    Pose p(3);
    p << x, y, 0.0;
    double v = kNaN;
    if (inverseKinematics(model_, p, kin_, kStructure) != KinematicsStatus::Ok) return kNaN;
    DexterityOptions o;
    o.characteristic_length = std::sqrt(2.0) * kRadius;  // (2.16) with |c_i| = r
    if (dexterity(model_, kin_, o, v) != IndexStatus::Ok) return kNaN;
    return v;
  }
  /// Minimum on the arc of radius rho, 0 <= phi <= pi/4.
  double arcMinimum(double rho, const SquareDexterityOptions& o) {
    if (rho <= 0) return at(0, 0);
    const int n = std::max(3, o.arc_samples);
    auto f = [&](double phi) { return at(rho * std::cos(phi), rho * std::sin(phi)); };
    const double h = kPi / 4 / (n - 1);
    int best = 0;
    double fbest = f(0);
    for (int j = 1; j < n; ++j)
      if (const double v = f(j * h); v < fbest) fbest = v, best = j;
    // Golden-section search on the bracket around the best sample.
    double a = std::max(0, best - 1) * h, b = std::min(n - 1, best + 1) * h;
    const double g = (std::sqrt(5.0) - 1) / 2;
    double c = b - g * (b - a), d = a + g * (b - a), fc = f(c), fd = f(d);
    while (b - a > o.tolerance) {
      if (fc < fd) {
        b = d, d = c, fd = fc, c = b - g * (b - a), fc = f(c);
      } else {
        a = c, c = d, fc = fd, d = a + g * (b - a), fd = f(d);
      }
    }
    return std::min({fbest, fc, fd});
  }

 private:
  static constexpr double kRadius = 0.05;
  RobotModel model_;
  KinematicsData kin_;
};

void requireOptions(const SquareDexterityOptions& o) {
  if (o.arc_samples < 3 || !(o.tolerance > 0))
    throw Error(fmt::format(
        "square dexterity design: need arc_samples >= 3 and tolerance > 0, got {} and {}",
        o.arc_samples, o.tolerance));
}

}  // namespace

double squareDesignMinDexterity(double rho, const SquareDexterityOptions& o) {
  requireOptions(o);
  if (!(rho >= 0 && rho <= 1))
    throw Error(fmt::format("square dexterity design: r_REQ/L must lie in [0, 1], got {}", rho));
  SquareDexterity s;
  return s.arcMinimum(rho, o);
}

double squareDesignRadiusRatio(double kappa, const SquareDexterityOptions& o) {
  requireOptions(o);
  SquareDexterity s;
  const double lowest = s.arcMinimum(1.0, o);
  if (!(kappa >= lowest && kappa <= 1))
    throw Error(fmt::format(
        "square dexterity design: kappa_REQ^-1 must lie in [{:.6f}, 1] (the minimum at r_REQ = L "
        "and the isotropic value), got {}",
        lowest, kappa));
  double a = 0, b = 1;  // min dexterity >= kappa at a, < kappa beyond b (or b = 1)
  if (lowest >= kappa) return 1.0;
  while (b - a > o.tolerance) {
    const double m = (a + b) / 2;
    (s.arcMinimum(m, o) >= kappa ? a : b) = m;
  }
  return (a + b) / 2;
}

double squareDesignAreaRatio(double rho) {
  return kPi * rho * rho / 4;
}

std::vector<DexterityDiagramRow> squareDexterityDiagram(int samples,
                                                        const SquareDexterityOptions& o) {
  requireOptions(o);
  if (samples < 2)
    throw Error(fmt::format("dexterity diagram: need >= 2 samples, got {}", samples));
  SquareDexterity s;
  std::vector<DexterityDiagramRow> rows;
  rows.reserve(static_cast<size_t>(samples));
  for (int j = 0; j < samples; ++j) {
    DexterityDiagramRow w;
    w.r_over_L = static_cast<double>(j) / (samples - 1);
    w.kappa_min = s.arcMinimum(w.r_over_L, o);
    w.area_ratio = squareDesignAreaRatio(w.r_over_L);
    rows.push_back(w);
  }
  return rows;
}

}  // namespace cablekit
