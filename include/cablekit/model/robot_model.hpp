// RobotModel: the immutable description of a cable robot (DESIGN.md, layer `model`).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cablekit/model/device.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// Motion pattern of the platform; pose coordinates are listed in docs/robot-format.md.
enum class MotionPattern {
  PlanarPoint,   ///< 2T: (x, y).
  PlanarRigid,   ///< 1R2T: (x, y, theta), theta about +z.
  SpatialPoint,  ///< 3T: (x, y, z).
  SpatialAxis,   ///< 2R3T: (x, y, z, alpha, beta), R = Rx(alpha) Ry(beta), free spin about body z.
  SpatialRigid,  ///< 3R3T: (x, y, z, roll, pitch, yaw), R = Rz(yaw) Ry(pitch) Rx(roll).
};

/// Degrees of freedom of a motion pattern.
constexpr int dof(MotionPattern m) {
  switch (m) {
    case MotionPattern::PlanarPoint:
      return 2;
    case MotionPattern::PlanarRigid:
      return 3;
    case MotionPattern::SpatialPoint:
      return 3;
    case MotionPattern::SpatialAxis:
      return 5;
    case MotionPattern::SpatialRigid:
      return 6;
  }
  return 0;
}
/// True for the two planar patterns (all geometry lies in the frame's xy plane).
constexpr bool isPlanar(MotionPattern m) {
  return m == MotionPattern::PlanarPoint || m == MotionPattern::PlanarRigid;
}
/// Number of translational coordinates (2 or 3), which come first in a pose.
int translationDof(MotionPattern m);
/// Short name of the pattern: "2T", "1R2T", "3T", "2R3T", "3R3T".
const char* shortName(MotionPattern m);
/// Long name used in robot files: "planar_point", "planar_rigid", ...
const char* fileName(MotionPattern m);
/// Names of the pose coordinates, in order ("x", "y", "theta", ...).
std::vector<std::string> poseCoordinateNames(MotionPattern m);
/// Parses a short or long name; std::nullopt when unknown.
std::optional<MotionPattern> parseMotionPattern(const std::string& s);

/// A straight or circular guide along which a pulley-block moves (thesis ch. 3-4).
struct Guide {
  enum class Type { Line, Arc };
  Type type = Type::Line;
  Vec3 origin = Vec3::Zero();  ///< Line: position at s = 0. Arc: centre of the circle.
  Vec3 direction =
      Vec3::UnitX();          ///< Line: unit direction of increasing s. Arc: unit vector to s = 0.
  Vec3 axis = Vec3::UnitZ();  ///< Arc: unit axis; s is the angle (rad) about it.
  double radius = 0.0;        ///< Arc: radius (m).
  double min = 0.0;           ///< Lowest block coordinate (m for lines, rad for arcs).
  double max = 0.0;           ///< Highest block coordinate.

  /// Block position at coordinate s.
  Vec3 position(double s) const;
  /// Derivative of the block position with respect to s.
  Vec3 tangent(double s) const;
};

/// A moving pulley-block: its coordinate is an extra input of the robot (thesis ch. 3).
struct Block {
  std::string name;   ///< Unique name.
  Guide guide;        ///< Where it can move.
  double home = 0.0;  ///< Coordinate at the home configuration.
  /// Speed limit of the block's axis (m/s on lines, rad/s on arcs); infinite: none.
  double max_speed = std::numeric_limits<double>::infinity();
  /// Acceleration limit of the block's axis (m/s^2 or rad/s^2); infinite: none.
  double max_acceleration = std::numeric_limits<double>::infinity();
};

/// How a cable leaves the frame.
struct FrameExit {
  enum class Type {
    Eyelet,        ///< Fixed exit point.
    Pulley,        ///< Pulley with a fixed plane; the cable leaves it tangentially.
    SwivelPulley,  ///< Pulley that swivels about the axis of the incoming cable (spatial robots).
  };
  Type type = Type::Eyelet;
  Vec3 point = Vec3::Zero();  ///< Eyelet point, pulley centre, or swivel point (where the cable
                              ///< meets the swivel axis); relative to the block if block >= 0.
  double radius = 0.0;        ///< Pulley radius (m).
  Vec3 axis = Vec3::UnitZ();  ///< Pulley: the cable winds counter-clockwise about this axis on its
                              ///< way to the platform. Swivel: direction of the incoming cable.
  Vec3 reference = Vec3::UnitX();  ///< Pulley: direction from the centre at which the wrap angle
                                   ///< (and so the wrapped length) is zero.
  int block = -1;                  ///< Index of the carrying block, or -1 when fixed to the frame.
};

/// Where a cable meets the platform.
struct Attachment {
  enum class Type {
    Point,   ///< A point fixed in the platform frame.
    Circle,  ///< The cable winds around a circle of the platform (planar robots, Feriba-3).
  };
  Type type = Type::Point;
  Vec3 point = Vec3::Zero();  ///< Point, or circle centre, in the platform frame.
  double radius = 0.0;        ///< Circle radius (m).
  bool ccw = true;  ///< Circle: the cable keeps winding counter-clockwise (about +z) onto it.
  double reference = 0.0;  ///< Circle: angle in the platform frame where the cable is fixed (rad).
};

/// An elastic element in series with the cable (thesis 4.6.2, 5.27).
struct SeriesSpring {
  double stiffness = 0.0;    ///< k (N/m).
  double free_length = 0.0;  ///< L0 (m).
};

/// Winch between the motor and the cable, with the motor's physical limits.
struct Winch {
  double drum_radius = 0.0;  ///< Radius on which the cable is wound (m); 0 when unknown.
  double gear_ratio = 1.0;   ///< Motor turns per drum turn.
  int counts_per_turn = 0;   ///< Encoder counts per motor turn (0 when unknown).
  double inertia = 0.0;      ///< Rotor plus drum inertia reflected to the drum (kg m^2).
  /// Peak torque the motor delivers (N m at the motor shaft); infinite: unlimited.
  double max_torque = std::numeric_limits<double>::infinity();
  /// Highest motor speed (rad/s at the motor shaft); infinite: unlimited.
  double max_speed = std::numeric_limits<double>::infinity();
  /// Holding torque of the motor's brake (N m at the motor shaft); infinite: an ideal brake.
  double brake_torque = std::numeric_limits<double>::infinity();
};

/// One cable with its routing, limits and drive.
struct Cable {
  std::string name;                    ///< Unique name.
  FrameExit exit;                      ///< Frame side.
  Attachment attachment;               ///< Platform side.
  double f_min = 0.0;                  ///< Lowest admissible tension (N).
  double f_max = 0.0;                  ///< Highest admissible tension (N).
  double ea = 0.0;                     ///< Axial stiffness E*A (N); 0 means inextensible.
  std::optional<SeriesSpring> spring;  ///< Spring in series, if any.
  Winch winch;                         ///< Drive data.
};

/// Inertial data of the platform.
struct Platform {
  double mass = 0.0;            ///< kg.
  Vec3 com = Vec3::Zero();      ///< Centre of mass in the platform frame (m).
  Mat3 inertia = Mat3::Zero();  ///< Inertia about the centre of mass, platform frame (kg m^2).
};

/// Everything needed to build a RobotModel; RobotModel::RobotModel validates it.
struct RobotSpec {
  std::string name;
  std::string description;
  std::string source;  ///< Where the data come from.
  MotionPattern motion = MotionPattern::PlanarPoint;
  std::vector<Cable> cables;
  std::vector<Block> blocks;
  Platform platform;
  Vec3 gravity = Vec3::Zero();  ///< Gravity acceleration in the frame (m/s^2), tilt not included.
  double plane_tilt = 0.0;      ///< Tilt of a planar table about the frame x axis (rad), 5.46.
  Pose home;                    ///< Home pose.
  Pose workspace_min;           ///< Lower corner of the pose box used for sampling.
  Pose workspace_max;           ///< Upper corner of the pose box used for sampling.
  /// The device description (`device:` in the file); none: defaults from the cables and box.
  std::optional<DeviceSpec> device;
};

/// Actuation class by cable count n against DOF m (Ming & Higuchi): IRPM n <= m, CRPM n = m + 1,
/// RRPM n > m + 1.
enum class ActuationClass { IRPM, CRPM, RRPM };
/// Name "IRPM", "CRPM" or "RRPM".
const char* toString(ActuationClass c);

/// Derived geometry for the kinematics fast path: set when every cable runs straight from a fixed
/// eyelet to a platform point (no pulleys, circles or blocks). Rows are x, y, z; columns cables.
struct StraightCableGeometry {
  bool all_straight = false;
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor, 3, kMaxCables>
      exits;  ///< Frame points.
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor, 3, kMaxCables>
      attachments;  ///< Platform points.
};

/// An immutable cable robot. Build once, share between threads.
class RobotModel {
 public:
  /// Validates spec and builds the model; throws cablekit::Error naming the offending item.
  explicit RobotModel(RobotSpec spec);

  const std::string& name() const { return s_.name; }
  const std::string& description() const { return s_.description; }
  const std::string& source() const { return s_.source; }
  MotionPattern motion() const { return s_.motion; }
  int dof() const { return cablekit::dof(s_.motion); }
  int numCables() const { return static_cast<int>(s_.cables.size()); }
  int numBlocks() const { return static_cast<int>(s_.blocks.size()); }
  const std::vector<Cable>& cables() const { return s_.cables; }
  const Cable& cable(int i) const { return s_.cables[static_cast<size_t>(i)]; }
  const std::vector<Block>& blocks() const { return s_.blocks; }
  const Platform& platform() const { return s_.platform; }
  /// Gravity in the frame including the table tilt (thesis 5.46).
  Vec3 effectiveGravity() const;
  const Vec3& gravity() const { return s_.gravity; }
  double planeTilt() const { return s_.plane_tilt; }
  const Pose& home() const { return s_.home; }
  /// Block coordinates at home.
  BlockVector homeBlocks() const;
  const Pose& workspaceMin() const { return s_.workspace_min; }
  const Pose& workspaceMax() const { return s_.workspace_max; }
  ActuationClass actuationClass() const;
  /// Index of the cable called name, or -1.
  int cableIndex(const std::string& name) const;
  /// The spec the model was built from.
  const RobotSpec& spec() const { return s_; }
  /// Derived data for the straight-cable fast path of inverseKinematics.
  const StraightCableGeometry& straightCables() const { return straight_; }
  /// The device description with every default filled in (limits sized to the cables, box).
  const DeviceSpec& device() const { return device_; }
  /// True when the robot file has a `device:` section.
  bool hasDevice() const { return s_.device.has_value(); }

 private:
  RobotSpec s_;
  DeviceSpec device_;
  StraightCableGeometry straight_;
};

}  // namespace cablekit
