// Measures over a session record (session/measures.hpp; docs/simulate.md "Measures").
#include "cablekit/session/measures.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/inverse.hpp"

namespace cablekit {
namespace {

const RecordChannel& need(const SessionRecord& r, const std::string& name) {
  const RecordChannel* c = r.channel(name);
  if (!c) throw Error("session record: no channel '" + name + "'");
  return *c;
}

}  // namespace

TrackingErrors trackingErrors(MotionPattern m, const SessionRecord& r, const std::string& desired,
                              const std::string& measured) {
  const RecordChannel &d = need(r, desired), &x = need(r, measured);
  std::vector<Pose> a, b;
  a.reserve(static_cast<size_t>(r.rows())), b.reserve(static_cast<size_t>(r.rows()));
  for (long k = 0; k < r.rows(); ++k) a.push_back(r.pose(k, d)), b.push_back(r.pose(k, x));
  if (a.empty()) return {};
  return trackingErrors(m, a, b);
}

std::vector<int> restKnots(const Trajectory& traj) {
  std::vector<int> k;
  const int m = traj.size();
  auto still = [&](int i) { return traj.velocities().col(i).norm() < 1e-9; };
  for (int i = 1; i < m; ++i)
    if (still(i) && (i + 1 == m || !still(i + 1) ||
                     (traj.poses().col(i + 1) - traj.poses().col(i)).norm() > 1e-9))
      k.push_back(i);
  return k;
}

std::vector<Pose> restTargets(const Trajectory& traj) {
  std::vector<Pose> out;
  if (traj.size() == 0) return out;
  Pose last = traj.poses().col(0);
  for (int k = 1; k < traj.size(); ++k) {
    const Pose p = traj.poses().col(k);
    if (traj.velocities().col(k).norm() < 1e-9 && (p - last).norm() > 1e-6) {
      out.push_back(p);
      last = p;
    }
  }
  return out;
}

std::vector<PoseVisit> restPointVisits(const Trajectory& traj, int repeat, double period,
                                       long rows) {
  std::vector<PoseVisit> v;
  const std::vector<int> knots = restKnots(traj);
  const double T = traj.duration();
  for (int c = 0; c < repeat; ++c)
    for (size_t j = 0; j < knots.size(); ++j) {
      const double t = c * T + traj.times()[static_cast<size_t>(knots[j])] - traj.startTime();
      const long row = std::lround(t / period) - 1;  // row k is at (k + 1) period
      if (row >= 0 && row < rows)
        v.push_back({static_cast<int>(j) + 1, row, traj.poses().col(knots[j])});
    }
  return v;
}

std::vector<PoseMeasure> poseMeasures(MotionPattern m, const SessionRecord& r,
                                      const std::vector<PoseVisit>& visits,
                                      const std::string& attained) {
  const RecordChannel &x = need(r, attained), &t = need(r, "t");
  std::map<int, std::vector<const PoseVisit*>> byId;
  for (const PoseVisit& e : visits)
    if (e.row >= 0 && e.row < r.rows()) byId[e.id].push_back(&e);
  std::vector<PoseMeasure> out;
  for (const auto& [id, list] : byId) {
    if (list.size() < 2) continue;
    PoseMeasure pm;
    pm.id = id;
    pm.commanded = list.front()->commanded;
    std::vector<Pose> att;
    for (const PoseVisit* e : list) {
      att.push_back(r.pose(e->row, x));
      pm.times.push_back(r.at(e->row, t, 0));
    }
    pm.iso = iso9283(m, pm.commanded, att);
    pm.axes = axisRepeatability(m, att);
    out.push_back(std::move(pm));
  }
  return out;
}

TensionExtrema tensionExtrema(const SessionRecord& r, const std::string& channel) {
  const RecordChannel& c = need(r, channel);
  TensionExtrema e;
  if (r.rows() == 0 || c.width() == 0) return e;
  e.min = r.at(0, c, 0);
  for (long k = 0; k < r.rows(); ++k)
    for (int i = 0; i < c.width(); ++i) {
      const double f = r.at(k, c, i);
      if (f > e.max) e.max = f, e.max_cable = i;
      e.min = std::min(e.min, f);
    }
  return e;
}

BlockGuideAngle blockGuideAngle(const RobotModel& model, const SessionRecord& r,
                                const std::string& pose, const std::string& blocks) {
  BlockGuideAngle out;
  std::vector<int> cables;
  for (int i = 0; i < model.numCables(); ++i) {
    const int b = model.cable(i).exit.block;
    if (b >= 0 && model.blocks()[static_cast<size_t>(b)].guide.type == Guide::Type::Line)
      cables.push_back(i);
  }
  out.active = !cables.empty();
  if (!out.active) return out;
  const RecordChannel &x = need(r, pose), &s = need(r, blocks);
  KinematicsData kin(model);
  BlockVector blk(s.width());
  for (long k = 0; k < r.rows(); ++k) {
    for (int j = 0; j < s.width(); ++j) blk[j] = r.at(k, s, j);
    if (inverseKinematics(model, r.pose(k, x), blk, kin, kStructure) != KinematicsStatus::Ok)
      continue;
    for (int i : cables) {
      const Vec3& dir =
          model.blocks()[static_cast<size_t>(model.cable(i).exit.block)].guide.direction;
      const double c = std::abs(kin.unit_vectors.col(i).dot(dir));
      out.max_angle = std::max(out.max_angle, std::asin(std::min(1.0, c)));
    }
  }
  return out;
}

}  // namespace cablekit
