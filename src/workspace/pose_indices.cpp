// The named pose indices (include/cablekit/workspace/pose_indices.hpp).
#include "cablekit/workspace/pose_indices.hpp"

#include <algorithm>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "cablekit/error.hpp"
#include "cablekit/indices/indices.hpp"
#include "cablekit/indices/power.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/statics/tension_distribution.hpp"
#include "cablekit/statics/wrench_closure.hpp"
#include "cablekit/statics/wrench_set.hpp"

namespace cablekit {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

PoseIndexSettings poseIndexSettings(const RobotModel& m) {
  PoseIndexSettings s;
  s.f_min.resize(m.numCables()), s.f_max.resize(m.numCables());
  for (int i = 0; i < m.numCables(); ++i)
    s.f_min[i] = m.cable(i).f_min, s.f_max[i] = m.cable(i).f_max;
  s.wrench = Wrench::Zero(m.dof());
  s.box = Wrench::Zero(m.dof());
  return s;
}

const std::vector<std::string>& poseIndexNames() {
  static const std::vector<std::string> names = {
      "closure",  "feasible", "tension", "capacity", "angle", "condition", "dexterity",
      "inertial", "power",    "iF",      "iM",       "iI",    "stiffness"};
  return names;
}

std::vector<PoseIndex> poseIndices(const PoseIndexSettings& s) {
  auto indices = [s](const RobotModel& m, const KinematicsData& k, ManipulabilityIndices& mi) {
    thread_local WrenchSetWorkspace ws;
    return availableWrenchSet(k.A, s.f_min, s.f_max, ws) == WrenchSetStatus::Ok &&
           manipulabilityIndices(ws, forceDimensions(m.motion()), mi) == WrenchSetStatus::Ok;
  };
  return {
      {"closure", "wrench closure (1 = yes)",
       [](const RobotModel&, const Pose&, const KinematicsData& k, double* o) {
         o[0] = wrenchClosure(k.A).closed() ? 1.0 : kNaN;
       }},
      {"feasible", "tensions within [f_min, f_max] exert --wrench (1 = yes)",
       [s](const RobotModel&, const Pose&, const KinematicsData& k, double* o) {
         MinimumNormResult r;
         minimumNormTensions(k.A, s.wrench, s.f_min, s.f_max, TensionOptions{}, r);
         o[0] = r.ok() ? 1.0 : kNaN;
       }},
      {"tension", "largest minimum-norm tension for --wrench [N]",
       [s](const RobotModel&, const Pose&, const KinematicsData& k, double* o) {
         MinimumNormResult r;
         minimumNormTensions(k.A, s.wrench, s.f_min, s.f_max, TensionOptions{}, r);
         o[0] = r.ok() ? r.f.maxCoeff() : kNaN;
       }},
      {"capacity", "capacity margin of the box --wrench +- --box [N, N m]",
       [s](const RobotModel&, const Pose&, const KinematicsData& k, double* o) {
         thread_local WrenchSetWorkspace ws;
         o[0] = availableWrenchSet(k.A, s.f_min, s.f_max, ws) == WrenchSetStatus::Ok
                    ? capacityMarginBox(ws, s.wrench, s.box)
                    : kNaN;
       }},
      {"angle", "smallest cable-platform angle [deg] (Ennaiem 9)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         o[0] = smallestCablePlatformAngle(m, k) / kDeg;
       }},
      {"condition", "1/cond(A) of the structure matrix",
       [](const RobotModel&, const Pose&, const KinematicsData& k, double* o) {
         Eigen::JacobiSVD<StructureMatrix> svd(k.A);
         const auto sv = svd.singularValues();
         o[0] = sv[0] > 0 ? sv[sv.size() - 1] / sv[0] : 0.0;
       }},
      {"dexterity", "dexterity 1/cond(A_bar) (thesis 2.13-2.16)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         double v;
         o[0] = dexterity(m, k, DexterityOptions{}, v) == IndexStatus::Ok ? v : kNaN;
       }},
      {"inertial", "inertial isotropy 1/cond(Lambda_bar) (thesis 2.20-2.25)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         double v;
         o[0] = inertialIsotropy(m, k, InertiaOptions{}, v) == IndexStatus::Ok ? v : kNaN;
       }},
      {"power", "power dissipation P/P_min (thesis 2.4-2.7)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         PowerDissipation p;
         o[0] = powerDissipation(m, k, PowerOptions{}, p) == PowerStatus::Ok ? p.ratio : kNaN;
       }},
      {"iF", "isotropic force iF [N] (thesis 2.3, f_min <= f <= f_max)",
       [indices](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         ManipulabilityIndices mi;
         o[0] = indices(m, k, mi) ? mi.force : kNaN;
       }},
      {"iM", "isotropic moment iM [N m] (thesis 2.3, f_min <= f <= f_max)",
       [indices](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         ManipulabilityIndices mi;
         o[0] = indices(m, k, mi) && forceDimensions(m.motion()) < m.dof() ? mi.moment : kNaN;
       }},
      {"iI", "force-moment coupling iI (thesis 2.3, f_min <= f <= f_max)",
       [indices](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         ManipulabilityIndices mi;
         o[0] = indices(m, k, mi) ? mi.coupling : kNaN;
       }},
      {"stiffness", "stiffness ratio lambda_min/lambda_max of K (Ennaiem 12)",
       [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
         double v;
         o[0] = stiffnessRatio(m, k, StiffnessOptions{}, v) == IndexStatus::Ok ? v : kNaN;
       }},
  };
}

std::string unknownPoseIndex(const std::string& name) {
  const auto& names = poseIndexNames();
  if (std::find(names.begin(), names.end(), name) != names.end()) return {};
  return fmt::format("unknown index '{}' (did you mean '{}'?); available: {}", name,
                     closestName(name, names), fmt::join(names, ", "));
}

PoseIndex poseIndex(const std::string& name, const PoseIndexSettings& s) {
  if (const std::string why = unknownPoseIndex(name); !why.empty()) throw Error(why);
  for (PoseIndex& p : poseIndices(s))
    if (p.name == name) return std::move(p);
  throw Error("pose index '" + name + "' is listed but not built");  // unreachable
}

}  // namespace cablekit
