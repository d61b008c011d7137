#include "cablekit/model/robot_model.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "cablekit/error.hpp"

namespace cablekit {

int translationDof(MotionPattern m) {
  return isPlanar(m) ? 2 : 3;
}

const char* shortName(MotionPattern m) {
  switch (m) {
    case MotionPattern::PlanarPoint:
      return "2T";
    case MotionPattern::PlanarRigid:
      return "1R2T";
    case MotionPattern::SpatialPoint:
      return "3T";
    case MotionPattern::SpatialAxis:
      return "2R3T";
    case MotionPattern::SpatialRigid:
      return "3R3T";
  }
  return "?";
}

const char* fileName(MotionPattern m) {
  switch (m) {
    case MotionPattern::PlanarPoint:
      return "planar_point";
    case MotionPattern::PlanarRigid:
      return "planar_rigid";
    case MotionPattern::SpatialPoint:
      return "spatial_point";
    case MotionPattern::SpatialAxis:
      return "spatial_axis";
    case MotionPattern::SpatialRigid:
      return "spatial_rigid";
  }
  return "?";
}

std::vector<std::string> poseCoordinateNames(MotionPattern m) {
  switch (m) {
    case MotionPattern::PlanarPoint:
      return {"x", "y"};
    case MotionPattern::PlanarRigid:
      return {"x", "y", "theta"};
    case MotionPattern::SpatialPoint:
      return {"x", "y", "z"};
    case MotionPattern::SpatialAxis:
      return {"x", "y", "z", "alpha", "beta"};
    case MotionPattern::SpatialRigid:
      return {"x", "y", "z", "roll", "pitch", "yaw"};
  }
  return {};
}

std::optional<MotionPattern> parseMotionPattern(const std::string& s) {
  for (auto m :
       {MotionPattern::PlanarPoint, MotionPattern::PlanarRigid, MotionPattern::SpatialPoint,
        MotionPattern::SpatialAxis, MotionPattern::SpatialRigid}) {
    if (s == shortName(m) || s == fileName(m)) return m;
  }
  return std::nullopt;
}

const char* toString(ActuationClass c) {
  switch (c) {
    case ActuationClass::IRPM:
      return "IRPM";
    case ActuationClass::CRPM:
      return "CRPM";
    case ActuationClass::RRPM:
      return "RRPM";
  }
  return "?";
}

Vec3 Guide::position(double s) const {
  if (type == Type::Line) return origin + s * direction;
  const Vec3 side = axis.cross(direction);
  return origin + radius * (std::cos(s) * direction + std::sin(s) * side);
}

Vec3 Guide::tangent(double s) const {
  if (type == Type::Line) return direction;
  const Vec3 side = axis.cross(direction);
  return radius * (-std::sin(s) * direction + std::cos(s) * side);
}

namespace {

bool finite(const Vec3& v) {
  return v.allFinite();
}

Vec3 unit(const Vec3& v, const std::string& where) {
  const double n = v.norm();
  if (!std::isfinite(n) || n < 1e-12) throw Error(where + ": must be a non-zero finite vector");
  return v / n;
}

void requireFinite(double v, const std::string& where) {
  if (!std::isfinite(v)) throw Error(where + ": must be a finite number");
}

}  // namespace

RobotModel::RobotModel(RobotSpec spec) : s_(std::move(spec)) {
  const std::string robot = "robot '" + s_.name + "'";
  if (s_.name.empty()) throw Error("robot: name is empty");
  const int m = cablekit::dof(s_.motion);
  const int n = static_cast<int>(s_.cables.size());
  const bool planar = isPlanar(s_.motion);
  if (n == 0) throw Error(robot + ": has no cables");
  if (n > kMaxCables)
    throw Error(fmt::format("{}: {} cables, at most {} supported", robot, n, kMaxCables));
  if (n < m) {
    throw Error(fmt::format(
        "{}: {} cables cannot control the {} DOF of motion pattern {} ({}); at least {} needed "
        "(and {} for a fully constrained robot)",
        robot, n, m, fileName(s_.motion), shortName(s_.motion), m, m + 1));
  }
  if (static_cast<int>(s_.blocks.size()) > kMaxCables)
    throw Error(fmt::format("{}: at most {} blocks supported", robot, kMaxCables));

  if (s_.home.size() == 0) s_.home = Pose::Zero(m);
  auto checkPose = [&](const Pose& p, const char* what) {
    if (p.size() != m)
      throw Error(fmt::format("{}: {} has {} coordinates, motion pattern {} needs {} ({})", robot,
                              what, p.size(), shortName(s_.motion), m,
                              fmt::join(poseCoordinateNames(s_.motion), ", ")));
    if (!p.allFinite()) throw Error(fmt::format("{}: {} has a non-finite coordinate", robot, what));
  };
  checkPose(s_.home, "home");
  checkPose(s_.workspace_min, "workspace min");
  checkPose(s_.workspace_max, "workspace max");
  const auto names = poseCoordinateNames(s_.motion);
  for (int k = 0; k < m; ++k) {
    if (!(s_.workspace_min[k] < s_.workspace_max[k]))
      throw Error(fmt::format("{}: workspace min {} ({}) must be below max ({})", robot, names[k],
                              s_.workspace_min[k], s_.workspace_max[k]));
  }
  if (!finite(s_.gravity)) throw Error(robot + ": gravity must be finite");
  requireFinite(s_.plane_tilt, robot + ": plane_tilt");
  requireFinite(s_.platform.mass, robot + ": platform mass");
  if (s_.platform.mass < 0) throw Error(robot + ": platform mass must be >= 0");
  if (!finite(s_.platform.com) || !s_.platform.inertia.allFinite())
    throw Error(robot + ": platform com and inertia must be finite");

  std::set<std::string> blockNames;
  for (size_t b = 0; b < s_.blocks.size(); ++b) {
    Block& bl = s_.blocks[b];
    const std::string where = robot + ": block '" + bl.name + "'";
    if (bl.name.empty()) throw Error(fmt::format("{}: block {} has no name", robot, b + 1));
    if (!blockNames.insert(bl.name).second) throw Error(where + ": duplicate block name");
    Guide& g = bl.guide;
    if (!finite(g.origin)) throw Error(where + ": guide origin must be finite");
    g.direction = unit(g.direction, where + ": guide direction");
    if (g.type == Guide::Type::Arc) {
      g.axis = unit(g.axis, where + ": guide axis");
      if (std::abs(g.axis.dot(g.direction)) > 1e-9)
        throw Error(where + ": guide start direction must be orthogonal to the arc axis");
      requireFinite(g.radius, where + ": guide radius");
      if (!(g.radius > 0)) throw Error(where + ": guide radius must be > 0");
    }
    requireFinite(g.min, where + ": guide min");
    requireFinite(g.max, where + ": guide max");
    if (!(g.min < g.max)) throw Error(where + ": guide min must be below max");
    if (bl.home < g.min || bl.home > g.max)
      throw Error(fmt::format("{}: home {} outside the guide travel [{}, {}]", where, bl.home,
                              g.min, g.max));
    if (!(bl.max_speed > 0)) throw Error(where + ": max_speed must be > 0 (may be infinite)");
    if (!(bl.max_acceleration > 0))
      throw Error(where + ": max_acceleration must be > 0 (may be infinite)");
    if (planar && (std::abs(g.position(bl.home).z()) > 1e-12 || std::abs(g.direction.z()) > 1e-12 ||
                   (g.type == Guide::Type::Arc && std::abs(std::abs(g.axis.z()) - 1) > 1e-12)))
      throw Error(where + ": planar robots need guides in the xy plane");
  }

  std::set<std::string> cableNames;
  for (int i = 0; i < n; ++i) {
    Cable& c = s_.cables[static_cast<size_t>(i)];
    const std::string where = fmt::format("{}: cable {} '{}'", robot, i + 1, c.name);
    if (c.name.empty()) throw Error(fmt::format("{}: cable {} has no name", robot, i + 1));
    if (!cableNames.insert(c.name).second) throw Error(where + ": duplicate cable name");
    FrameExit& e = c.exit;
    if (!finite(e.point)) throw Error(where + ": exit point must be finite");
    if (e.block < -1 || e.block >= static_cast<int>(s_.blocks.size()))
      throw Error(where + ": exit block index out of range");
    if (e.type != FrameExit::Type::Eyelet) {
      requireFinite(e.radius, where + ": pulley radius");
      if (!(e.radius > 0)) throw Error(where + ": pulley radius must be > 0");
      e.axis = unit(e.axis, where + ": pulley axis");
    }
    if (e.type == FrameExit::Type::Pulley) {
      e.reference = unit(e.reference - e.reference.dot(e.axis) * e.axis,
                         where + ": pulley reference (its part orthogonal to the axis)");
    }
    if (planar) {
      if (std::abs(e.point.z()) > 1e-12)
        throw Error(where + ": planar robots need exit points with z = 0");
      if (e.type == FrameExit::Type::SwivelPulley)
        throw Error(where + ": swivel pulleys are for spatial robots; use type: pulley");
      if (e.type == FrameExit::Type::Pulley && std::abs(std::abs(e.axis.z()) - 1.0) > 1e-12)
        throw Error(where + ": planar robots need pulley axes along z ([0,0,1] or [0,0,-1])");
    } else if (e.type == FrameExit::Type::Pulley) {
      throw Error(
          where +
          ": a fixed-plane pulley cannot follow a spatial platform; use type: swivel_pulley");
    }
    Attachment& a = c.attachment;
    if (!finite(a.point)) throw Error(where + ": attachment point must be finite");
    if (a.type == Attachment::Type::Circle) {
      if (!planar) throw Error(where + ": circle attachments need a planar motion pattern");
      requireFinite(a.radius, where + ": attachment circle radius");
      requireFinite(a.reference, where + ": attachment circle reference");
      if (!(a.radius > 0)) throw Error(where + ": attachment circle radius must be > 0");
    }
    if (s_.motion == MotionPattern::SpatialAxis && a.point.head<2>().norm() > 1e-12)
      throw Error(where +
                  ": motion pattern spatial_axis (2R3T) spins freely about the platform z axis, so "
                  "attachments must lie on it (x = y = 0)");
    if (planar && std::abs(a.point.z()) > 1e-12)
      throw Error(where + ": planar robots need attachment points with z = 0");
    requireFinite(c.f_min, where + ": f_min");
    requireFinite(c.f_max, where + ": f_max");
    if (c.f_min < 0) throw Error(fmt::format("{}: f_min = {} must be >= 0", where, c.f_min));
    if (!(c.f_min < c.f_max))
      throw Error(fmt::format("{}: f_min = {} must be below f_max = {}", where, c.f_min, c.f_max));
    requireFinite(c.ea, where + ": ea");
    if (c.ea < 0) throw Error(where + ": ea must be >= 0 (0 = inextensible)");
    if (c.spring) {
      requireFinite(c.spring->stiffness, where + ": spring stiffness");
      requireFinite(c.spring->free_length, where + ": spring free_length");
      if (!(c.spring->stiffness > 0)) throw Error(where + ": spring stiffness must be > 0");
      if (c.spring->free_length < 0) throw Error(where + ": spring free_length must be >= 0");
    }
    requireFinite(c.winch.drum_radius, where + ": winch drum_radius");
    requireFinite(c.winch.gear_ratio, where + ": winch gear_ratio");
    requireFinite(c.winch.inertia, where + ": winch inertia");
    if (c.winch.drum_radius < 0) throw Error(where + ": winch drum_radius must be >= 0");
    if (!(c.winch.gear_ratio > 0)) throw Error(where + ": winch gear_ratio must be > 0");
    if (c.winch.counts_per_turn < 0) throw Error(where + ": winch counts_per_turn must be >= 0");
    if (c.winch.inertia < 0) throw Error(where + ": winch inertia must be >= 0");
    if (!(c.winch.max_torque > 0))
      throw Error(where + ": winch max_torque must be > 0 (may be infinite)");
    if (!(c.winch.max_speed > 0))
      throw Error(where + ": winch max_speed must be > 0 (may be infinite)");
    if (!(c.winch.brake_torque > 0))
      throw Error(where + ": winch brake_torque must be > 0 (may be infinite)");
  }
  for (int k = 0; k < m; ++k) {
    if (s_.home[k] < s_.workspace_min[k] || s_.home[k] > s_.workspace_max[k])
      throw Error(fmt::format("{}: home {} = {} is outside the workspace box [{}, {}]", robot,
                              names[k], s_.home[k], s_.workspace_min[k], s_.workspace_max[k]));
  }
  straight_.all_straight = true;
  straight_.exits.resize(3, n);
  straight_.attachments.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const Cable& c = s_.cables[static_cast<size_t>(i)];
    straight_.exits.col(i) = c.exit.point;
    straight_.attachments.col(i) = c.attachment.point;
    straight_.all_straight = straight_.all_straight && c.exit.type == FrameExit::Type::Eyelet &&
                             c.exit.block < 0 && c.attachment.type == Attachment::Type::Point;
  }
  device_ = completedDevice(s_);
}

Vec3 RobotModel::effectiveGravity() const {
  // thesis (5.46): a table tilted by delta about x sees g sin(delta) along -y in its plane.
  const double d = s_.plane_tilt;
  const Eigen::AngleAxisd tilt(-d, Vec3::UnitX());
  return tilt.toRotationMatrix() * s_.gravity;
}

BlockVector RobotModel::homeBlocks() const {
  BlockVector b(numBlocks());
  for (int k = 0; k < numBlocks(); ++k) b[k] = s_.blocks[static_cast<size_t>(k)].home;
  return b;
}

ActuationClass RobotModel::actuationClass() const {
  const int n = numCables(), m = dof();
  if (n <= m) return ActuationClass::IRPM;
  if (n == m + 1) return ActuationClass::CRPM;
  return ActuationClass::RRPM;
}

int RobotModel::cableIndex(const std::string& name) const {
  for (int i = 0; i < numCables(); ++i)
    if (s_.cables[static_cast<size_t>(i)].name == name) return i;
  return -1;
}

}  // namespace cablekit
