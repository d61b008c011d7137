// Rigid-platform dynamics in the motion pattern's twist coordinates (Ennaiem (5)-(6); thesis
// (2.17)-(2.20), (5.46)). Equations and coordinates: docs/dynamics.md. Every call is noexcept and
// allocation-free; the KinematicsData arguments must come from inverseKinematics at the pose.
//
// Equation of motion:  M(x) xi' + c(x, xi) = A f + w_gravity + w_external,
// with xi = S(x) dx/dt the twist (the dual of the wrench rows of A), M the mass matrix about the
// pose reference point and c the centrifugal and gyroscopic terms.
#pragma once

#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// A twist in the pattern's twist coordinates: (vx, vy) for 2T, (vx, vy, wz) for 1R2T, (vx, vy,
/// vz) for 3T, (v, w.x_b, w.y_b) for 2R3T, (v, w) for 3R3T; v of the pose reference point, w in
/// the frame.
using Twist = Pose;

/// Outcome of a dynamics call; on failure the outputs are zero.
enum class DynamicsStatus {
  Ok,         ///< Outputs valid.
  WrongSize,  ///< An input has the wrong size for the robot.
  NonFinite,  ///< An input is NaN or infinite.
  Singular,   ///< Singular mass matrix (massless platform) or pose-rate map (pitch at +-pi/2).
};
/// Readable name of a status.
const char* toString(DynamicsStatus s);

/// Gravity in the frame for a table tilted by `tilt` (rad) about the frame x axis, thesis (5.46):
/// Rx(-tilt) g; tiltedGravity(model, model.planeTilt()) == model.effectiveGravity().
Vec3 tiltedGravity(const RobotModel& model, double tilt) noexcept;

/// xi = S(x) dx/dt (S from poseRateMap).
DynamicsStatus twistFromPoseRate(MotionPattern m, const Pose& x, const Pose& xdot,
                                 Twist& xi) noexcept;
/// dx/dt = S(x)^-1 xi; Singular at cos(pitch) = 0 (3R3T) or cos(beta) = 0 (2R3T).
DynamicsStatus poseRateFromTwist(MotionPattern m, const Pose& x, const Twist& xi,
                                 Pose& xdot) noexcept;

/// d xi / dt = S(x) x'' + S'(x, x') x' (the twist rate of a pose-coordinate trajectory).
DynamicsStatus twistRateFromPoseAcceleration(MotionPattern m, const Pose& x, const Pose& xdot,
                                             const Pose& xddot, Twist& a) noexcept;

/// Centrifugal and gyroscopic term c of Ennaiem (5) generalised to an offset centre of mass:
/// E^T [m w x (w x r); w x I_w w + r x (m w x (w x r))], r = R com, I_w = R I R^T, plus for 2R3T
/// the turning of the body axes E^T M_6 E' xi (docs/dynamics.md).
void coriolisTerm(const RobotModel& model, const Mat3& R, const Twist& xi, Wrench& c) noexcept;
/// Gravity wrench on the platform about the reference point: E^T [m g; r x m g], r = R com
/// (Ennaiem (5) f_g; on a tilted table its in-plane part is thesis (5.46)).
void gravityWrench(const RobotModel& model, const Mat3& R, const Vec3& gravity, Wrench& w) noexcept;

/// The terms of the equation of motion at one state.
struct PlatformTerms {
  DofMatrix M;     ///< Mass matrix (indices' platformMassMatrix; thesis (2.19) in general form).
  Wrench c;        ///< coriolisTerm.
  Wrench gravity;  ///< gravityWrench.
};
/// M, c and the gravity wrench at the pose of kin with twist xi.
DynamicsStatus platformTerms(const RobotModel& model, const KinematicsData& kin, const Twist& xi,
                             const Vec3& gravity, PlatformTerms& out) noexcept;

/// Inverse dynamics, Ennaiem (5) solved for J^T T: the wrench the cables must exert,
/// w = M a + c - w_gravity - w_external (a = d xi / dt).
DynamicsStatus inverseDynamics(const RobotModel& model, const KinematicsData& kin, const Twist& xi,
                               const Twist& a, const Vec3& gravity, const Wrench& w_external,
                               Wrench& w_cables) noexcept;
/// Forward dynamics: a = M^-1 (w_cables + w_gravity + w_external - c).
DynamicsStatus forwardDynamics(const RobotModel& model, const KinematicsData& kin, const Twist& xi,
                               const Wrench& w_cables, const Vec3& gravity,
                               const Wrench& w_external, Twist& a) noexcept;

/// Kinetic energy 1/2 xi^T M xi.
double kineticEnergy(const RobotModel& model, const KinematicsData& kin, const Twist& xi) noexcept;
/// Gravity potential -m g . (p + R com) of the platform at pose x (zero at the frame origin).
double gravityPotential(const RobotModel& model, const Pose& x, const Vec3& gravity) noexcept;

}  // namespace cablekit
