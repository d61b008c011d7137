// Checks of a trajectory against a robot: workspace box, inverse kinematics, static tensions.
#include "cablekit/statics/exercise_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "../trajectory/trajectory_detail.hpp"
#include "cablekit/error.hpp"
#include "cablekit/statics/tension_distribution.hpp"

namespace cablekit {

std::string ExerciseCheckOptions::validate() const {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz))
    return fmt::format("rate_hz must be > 0, got {}", rate_hz);
  if (!(tolerance >= 0)) return "tolerance must be >= 0";
  return {};
}

std::string ExerciseCheck::failure() const {
  if (outside_workspace > 0)
    return fmt::format("leaves the workspace box at t = {:.3f} s ({})", first_outside_time,
                       first_outside_coordinate);
  if (ik_failures > 0)
    return fmt::format("has no inverse kinematics at t = {:.3f} s", first_ik_failure_time);
  if (tension_failures > 0)
    return fmt::format("needs tensions outside [f_min, f_max] at t = {:.3f} s",
                       first_tension_failure_time);
  return {};
}

ExerciseCheck checkExercise(const RobotModel& model, const Trajectory& tr,
                            const ExerciseCheckOptions& o) {
  if (const std::string e = o.validate(); !e.empty()) throw Error("exercise check: " + e);
  if (tr.empty()) throw Error("exercise check: the trajectory is empty");
  if (tr.motion() != model.motion())
    throw Error(fmt::format("exercise '{}' has motion pattern {} but robot '{}' is {}",
                            tr.info().name, shortName(tr.motion()), model.name(),
                            shortName(model.motion())));
  ExerciseCheck r;
  const int n = model.numCables(), d = model.dof();
  const auto names = poseCoordinateNames(model.motion());
  r.min_length = CableVector::Constant(n, std::numeric_limits<double>::infinity());
  r.max_length = CableVector::Constant(n, -std::numeric_limits<double>::infinity());
  r.min_tension = r.min_length;
  r.max_tension = r.max_length;
  CableVector fmin(n), fmax(n);
  for (int i = 0; i < n; ++i) fmin[i] = model.cable(i).f_min, fmax[i] = model.cable(i).f_max;
  KinematicsData kd(model);
  MinimumNormResult tres;
  TrajectoryState st;
  int hint = 0;
  const Vec3 g = model.effectiveGravity();
  const double mass = model.platform().mass;
  for (double t : detail::checkTimes(tr, o.rate_hz)) {
    tr.evaluate(t, st, hint);
    ++r.samples;
    for (int k = 0; k < d; ++k) {
      if (st.pose[k] < model.workspaceMin()[k] - o.tolerance ||
          st.pose[k] > model.workspaceMax()[k] + o.tolerance) {
        if (r.outside_workspace == 0) {
          r.first_outside_time = t;
          r.first_outside_coordinate = names[static_cast<size_t>(k)];
        }
        ++r.outside_workspace;
        break;
      }
    }
    const KinematicsStatus ks =
        inverseKinematics(model, st.pose, kd, o.tensions ? kStructure : kLengthsOnly);
    if (ks != KinematicsStatus::Ok || !kd.length.allFinite()) {
      if (r.ik_failures == 0) {
        r.first_ik_failure_time = t;
        r.first_ik_status = ks;
      }
      ++r.ik_failures;
      continue;
    }
    r.min_length = r.min_length.cwiseMin(kd.length);
    r.max_length = r.max_length.cwiseMax(kd.length);
    if (!o.tensions) continue;
    // Cables balance gravity (thesis 5.46): w = -(m g, (R c) x m g) in the pattern's coordinates.
    const Vec3 F = mass * g, Mo = (kd.rotation * model.platform().com).cross(F);
    Wrench w(d);
    switch (model.motion()) {
      case MotionPattern::PlanarPoint:
        w << F.x(), F.y();
        break;
      case MotionPattern::PlanarRigid:
        w << F.x(), F.y(), Mo.z();
        break;
      case MotionPattern::SpatialPoint:
        w << F;
        break;
      case MotionPattern::SpatialAxis:
        w << F, Mo.dot(kd.rotation.col(0)), Mo.dot(kd.rotation.col(1));
        break;
      case MotionPattern::SpatialRigid:
        w << F, Mo;
        break;
    }
    // On the row space: a rank-deficient A (CUBE^2 at zero orientation has rank 5) has dependent
    // rows; the wrench must lie in its range.
    double dropped = 0.0;
    rowSpaceNearestTensions(kd.A, -w, fmin, fmax, CableVector::Zero(n), TensionOptions{}, 1e-9,
                            tres, dropped);
    if (dropped > 1e-9 * std::max(1.0, w.norm())) tres.status = TensionStatus::Infeasible;
    if (!tres.ok()) {
      if (r.tension_failures == 0) r.first_tension_failure_time = t;
      ++r.tension_failures;
      continue;
    }
    r.min_tension = r.min_tension.cwiseMin(tres.f);
    r.max_tension = r.max_tension.cwiseMax(tres.f);
  }
  return r;
}

}  // namespace cablekit
