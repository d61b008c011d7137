// Measures over a session record (session/measures.hpp; docs/simulate.md "Measures").
#include "cablekit/session/measures.hpp"

#include <algorithm>
#include <array>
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

std::string RunLimits::validate(int n) const {
  std::string e;
  auto need = [&](bool ok, const char* what) {
    if (!ok) e += std::string(e.empty() ? "" : "; ") + what;
  };
  need(max_position_error > 0, "max_position_error must be > 0");
  need(max_orientation_error > 0, "max_orientation_error must be > 0");
  need(std::isfinite(slack_tension) && slack_tension >= 0, "slack_tension must be finite and >= 0");
  need(std::isnan(slack_time) || slack_time >= 0, "slack_time must be >= 0 (or NaN)");
  need(std::isfinite(tension_margin) && tension_margin >= 0,
       "tension_margin must be finite and >= 0");
  need(f_max.size() == 0 || (f_max.size() == n && (f_max.array() > 0).all()),
       "f_max needs one value > 0 per cable, or none");
  need(std::isnan(workspace_margin) || workspace_margin >= 0,
       "workspace_margin must be >= 0 (or NaN)");
  need(std::isnan(workspace_margin_angle) || workspace_margin_angle >= 0,
       "workspace_margin_angle must be >= 0 (or NaN)");
  return e;
}

const char* toString(RunFindingKind k) {
  switch (k) {
    case RunFindingKind::NonFinite:
      return "non_finite";
    case RunFindingKind::PositionDiverged:
      return "position_diverged";
    case RunFindingKind::OrientationDiverged:
      return "orientation_diverged";
    case RunFindingKind::OutsideWorkspace:
      return "outside_workspace";
    case RunFindingKind::SlackCable:
      return "slack_cable";
    case RunFindingKind::AboveMaxTension:
      return "above_max_tension";
  }
  return "unknown";
}

RunVerdict judgeRun(const RobotModel& model, const SessionRecord& r, const RunLimits& limits) {
  const int d = model.dof(), n = model.numCables();
  if (const std::string bad = limits.validate(n); !bad.empty()) throw Error("RunLimits: " + bad);
  const RecordChannel &t = need(r, "t"), &ref = need(r, "reference"), &sim = need(r, "simulated"),
                      &f = need(r, "tension");
  const MotionPattern m = model.motion();
  if (ref.width() != d || sim.width() != d || f.width() != n)
    throw Error("judgeRun: the record's pose or tension channels do not fit robot " + model.name());
  const FaultThresholds& dev = model.device().faults;
  const double slack_time = std::isnan(limits.slack_time) ? dev.slack_time : limits.slack_time;
  const double margin_t =
      std::isnan(limits.workspace_margin) ? dev.workspace_margin : limits.workspace_margin;
  const double margin_r = std::isnan(limits.workspace_margin_angle) ? dev.workspace_margin_angle
                                                                    : limits.workspace_margin_angle;
  CableVector f_max(n);
  for (int i = 0; i < n; ++i)
    f_max[i] = limits.f_max.size() ? limits.f_max[i] : model.cable(i).f_max;
  const int nt = translationDof(m);
  constexpr int kinds = static_cast<int>(RunFindingKind::AboveMaxTension) + 1;
  std::array<RunFinding, kinds> found{};
  std::array<long, kinds> run{}, last{};  // current stretch length, last row seen (-2: none)
  last.fill(-2);
  const double period = r.rows() > 1 ? r.at(1, t, 0) - r.at(0, t, 0) : 0.0;
  // Counts row k for `kind`; the first row keeps index i, and `worst` the largest (or smallest)
  // value v; `longest` the longest unbroken stretch of rows.
  auto note = [&](RunFindingKind kind, long k, int i, double v, bool larger) {
    const auto c = static_cast<size_t>(kind);
    RunFinding& x = found[c];
    run[c] = last[c] == k - 1 ? run[c] + 1 : 1;
    last[c] = k;
    x.longest = std::max(x.longest, static_cast<double>(run[c]) * period);
    if (x.rows++ == 0) {
      x.kind = kind, x.first_row = k, x.first_time = r.at(k, t, 0), x.index = i, x.worst = v;
    } else if (larger ? v > x.worst : v < x.worst) {
      x.worst = v;
    }
  };
  const Pose &lo = model.workspaceMin(), &hi = model.workspaceMax();
  for (long k = 0; k < r.rows(); ++k) {
    const Pose xr = r.pose(k, ref), xs = r.pose(k, sim);
    CableVector tension(n);
    for (int i = 0; i < n; ++i) tension[i] = r.at(k, f, i);
    if (!xs.allFinite() || !tension.allFinite()) {
      note(RunFindingKind::NonFinite, k, -1, 0.0, true);
      continue;
    }
    const PoseError e = poseError(m, xr, xs);
    if (const double ep = e.position.norm(); ep > limits.max_position_error)
      note(RunFindingKind::PositionDiverged, k, -1, ep, true);
    if (const double eo = e.orientation.norm(); eo > limits.max_orientation_error)
      note(RunFindingKind::OrientationDiverged, k, -1, eo, true);
    int outside = -1;
    double excess = 0.0;
    for (int c = 0; c < d; ++c) {
      const double x = std::max(lo[c] - xs[c], xs[c] - hi[c]);
      if (x > (c < nt ? margin_t : margin_r) && x > excess) outside = c, excess = x;
    }
    if (outside >= 0) note(RunFindingKind::OutsideWorkspace, k, outside, excess, true);
    int slack = -1, above = -1;
    double above_ratio = 0.0;
    for (int i = 0; i < n; ++i) {
      if (slack < 0 && tension[i] <= limits.slack_tension) slack = i;
      if (tension[i] > (1 + limits.tension_margin) * f_max[i] &&
          tension[i] / f_max[i] > above_ratio)
        above = i, above_ratio = tension[i] / f_max[i];
    }
    if (slack >= 0) note(RunFindingKind::SlackCable, k, slack, tension.minCoeff(), false);
    if (above >= 0) note(RunFindingKind::AboveMaxTension, k, above, tension.maxCoeff(), true);
  }
  RunVerdict v;
  for (const RunFinding& x : found) {
    if (x.rows == 0) continue;
    // Slack shorter than the device's slack rule allows is a note (a 1-2 ms snap), not a failure.
    const bool brief = x.kind == RunFindingKind::SlackCable && x.longest < slack_time - 1e-12;
    (brief ? v.notes : v.findings).push_back(x);
  }
  return v;
}

}  // namespace cablekit
