#include "cablekit/workspace/comparison.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "cablekit/error.hpp"
#include "cablekit/indices/indices.hpp"
#include "cablekit/indices/power.hpp"
#include "cablekit/statics/wrench_set.hpp"

namespace cablekit {

const std::vector<std::string>& planarComparisonNames() {
  static const std::vector<std::string> n = {"iF", "iM", "iI", "P", "dexterity", "inertial"};
  return n;
}

PlanarComparisonSetup planarComparisonSetup(const RobotModel& r) {
  if (r.motion() != MotionPattern::PlanarRigid)
    throw Error(
        fmt::format("comparison: robot '{}' is {}; the comparison of thesis 2.5 is for planar "
                    "rigid (1R2T) robots",
                    r.name(), fileName(r.motion())));
  PlanarComparisonSetup s;
  // The layout's side l (extent of the exits), the reference circle of radius l/4 about their
  // centre, the attachment radius r of the normalisation iM,max = 2 r f_max (thesis 2.5.4.1).
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const Cable& c : r.cables()) {
    lo = lo.cwiseMin(c.exit.point.head<2>()), hi = hi.cwiseMax(c.exit.point.head<2>());
    s.attachment_radius =
        std::max(s.attachment_radius, c.attachment.type == Attachment::Type::Circle
                                          ? c.attachment.radius
                                          : c.attachment.point.norm());
  }
  s.side = (hi - lo).maxCoeff();
  s.centre = {0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y())};
  s.reference_radius = s.side / 4;
  s.f_max = r.cable(0).f_max;
  KinematicsData home(r);
  Pose x0 = r.home();
  x0[0] = s.centre[0], x0[1] = s.centre[1];
  if (inverseKinematics(r, x0, home) != KinematicsStatus::Ok)
    throw Error(
        fmt::format("comparison: robot '{}': no kinematics at the layout centre", r.name()));
  // L_A is the design constant (2.26): (2.16) at an isotropic pose of the layout when there is
  // one (Feriba-3: the centre; CDHD: (0, +-122.5) mm, found on a coarse grid), else at the
  // centre (the CDDR, which is nowhere isotropic).
  GridSpec coarse;  // the layout's square less a 10 % band along its edges
  coarse.lo = {s.centre[0] - 0.4 * s.side, s.centre[1] - 0.4 * s.side, 0};
  coarse.hi = {s.centre[0] + 0.4 * s.side, s.centre[1] + 0.4 * s.side, 0};
  coarse.points = {101, 101, 1};
  coarse.base = x0;
  const GridResult local = evaluateGrid(
      r, coarse, {"dexterity", "L"},
      [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
        double v = 0;
        o[0] = dexterity(m, k, DexterityOptions{}, v) == IndexStatus::Ok ? v : std::nan("");
        o[1] = characteristicLength(m, k);
      });
  double best = -1;
  s.characteristic_length = characteristicLength(r, home);
  for (int i = 0; i < coarse.size(); ++i)
    if (std::isfinite(local.at(i, 0)) && local.at(i, 0) > best + 1e-12)
      best = local.at(i, 0), s.characteristic_length = local.at(i, 1);
  s.inertial_length = inertialCharacteristicLength(r, s.characteristic_length);  // (2.25)
  return s;
}

PoseFunction planarComparisonIndices(const PlanarComparisonSetup& s, bool reference_only) {
  return
      [s, reference_only](const RobotModel& m, const Pose& x, const KinematicsData& k, double* o) {
        for (int c = 0; c < 6; ++c) o[c] = std::numeric_limits<double>::quiet_NaN();
        if (reference_only &&
            std::hypot(x[0] - s.centre[0], x[1] - s.centre[1]) > s.reference_radius * (1 + 1e-12))
          return;
        thread_local WrenchSetWorkspace ws;
        const CableVector flo = CableVector::Zero(m.numCables());  // footnote 1 of 2.1
        CableVector fhi(m.numCables());
        for (int i = 0; i < m.numCables(); ++i) fhi[i] = m.cable(i).f_max;
        ManipulabilityIndices mi;
        if (availableWrenchSet(k.A, flo, fhi, ws) == WrenchSetStatus::Ok &&
            manipulabilityIndices(ws, forceDimensions(m.motion()), mi) == WrenchSetStatus::Ok) {
          const ManipulabilityMaxima mx = planarCrpmIndexMaxima(s.f_max, s.attachment_radius);
          o[0] = mi.force / mx.force, o[1] = mi.moment / mx.moment, o[2] = mi.coupling;
        }
        PowerOptions po;
        po.bound_ratio = 10;  // Table 2.1: f_max = 10 f_min
        PowerDissipation pd;
        if (powerDissipation(m, k, po, pd) == PowerStatus::Ok) o[3] = pd.ratio;
        double v = 0;
        if (dexterity(m, k, DexterityOptions{s.characteristic_length}, v) == IndexStatus::Ok)
          o[4] = v;
        if (inertialIsotropy(m, k, InertiaOptions{s.inertial_length}, v) == IndexStatus::Ok)
          o[5] = v;
      };
}

GridSpec planarComparisonSpec(const RobotModel& model, const PlanarComparisonSetup& s, int points,
                              double theta) {
  if (points < 2 || points > 5001)
    throw Error(fmt::format("comparison: {} grid points per side is outside [2, 5001]", points));
  GridSpec g;
  g.lo = {s.centre[0] - s.side / 2, s.centre[1] - s.side / 2, 0};
  g.hi = {s.centre[0] + s.side / 2, s.centre[1] + s.side / 2, 0};
  g.points = {points, points, 1};
  g.base = model.home();
  g.base[2] = theta;
  return g;
}

GridResult planarComparisonGrid(const RobotModel& model, const PlanarComparisonSetup& s, int points,
                                double theta, bool reference_only, const GridOptions& options) {
  return evaluateGrid(model, planarComparisonSpec(model, s, points, theta), planarComparisonNames(),
                      planarComparisonIndices(s, reference_only), options);
}

std::vector<std::pair<std::string, std::array<double, 4>>> thesisTable21(const std::string& robot) {
  if (robot == "feriba3")
    return {{"iF", {1.00, 0.65, 0.78, 0.08}},        {"iM", {1.00, 0.62, 0.77, 0.09}},
            {"iI", {0.65, 0.59, 0.62, 0.01}},        {"P", {2.42, 1.00, 1.74, 0.36}},
            {"dexterity", {1.00, 0.79, 0.85, 0.05}}, {"inertial", {1.00, 0.69, 0.78, 0.07}}};
  if (robot == "cddr")
    return {{"iF", {0.96, 0.50, 0.73, 0.10}},        {"iM", {0.99, 0.47, 0.70, 0.12}},
            {"iI", {0.64, 0.56, 0.60, 0.02}},        {"P", {3.97, 1.00, 1.95, 0.65}},
            {"dexterity", {0.75, 0.70, 0.73, 0.02}}, {"inertial", {0.68, 0.60, 0.65, 0.02}}};
  if (robot == "cdhd")
    return {{"iF", {0.94, 0.34, 0.68, 0.14}},        {"iM", {0.81, 0.28, 0.53, 0.12}},
            {"iI", {0.67, 0.54, 0.60, 0.03}},        {"P", {7.55, 1.00, 2.46, 1.26}},
            {"dexterity", {0.84, 0.58, 0.67, 0.06}}, {"inertial", {0.78, 0.45, 0.57, 0.07}}};
  return {};
}

}  // namespace cablekit
