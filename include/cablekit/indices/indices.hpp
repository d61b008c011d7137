// Performance indices at a pose: dexterity, inertial isotropy, cable stiffness, Ennaiem's criteria
// (thesis ch. 2; Ennaiem (9)-(13)). Every call takes a KinematicsData already filled by
// inverseKinematics at the pose; all are noexcept and allocation-free.
//
// Coordinates. A's rows are the pattern's wrench coordinates (docs/kinematics.md); the matrices
// here (Lambda, K) are expressed in the dual twist coordinates xi, with d xi = S(x) dx. For the
// planar patterns and 3T, S = I and twist = pose rate, as in the thesis. Rotational rows/columns
// are normalised by a characteristic length L: D = diag(1, .., 1, 1/L, .., 1/L) (thesis (2.13)).
#pragma once

#include <span>

#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// Outcome of an index call; on failure the outputs are set to zero (or NaN for scalars).
enum class IndexStatus {
  Ok,           ///< Outputs valid.
  WrongSize,    ///< An input has the wrong size for the robot.
  BadOption,    ///< A length or stiffness option is not finite and positive where required.
  RigidCable,   ///< A cable has neither EA nor a series spring: its stiffness is infinite.
  Unsupported,  ///< The geometric stiffness term is not available for this exit/attachment/pattern.
  Kinematics,   ///< inverseKinematics failed at one of the poses (ennaiemCriteria).
};
/// Readable name of a status.
const char* toString(IndexStatus s);

// ---------------------------------------------------------------------------------------------
// Dexterity (thesis 2.3)

/// Characteristic length of A: thesis (2.16) L_A^2 = (2/n) sum c_i^2, generalised to
/// L_A^2 = t ||A_rot||_F^2 / (r ||A_trans||_F^2) (t, r translational and rotational DOF: the traces
/// of the isotropy condition A_bar A_bar^T = sigma^2 I); 1 when the pattern has no rotation.
double characteristicLength(const RobotModel& model, const KinematicsData& data) noexcept;
/// Ennaiem (10): J_h = J diag(1, 1, 2/(c sqrt 2)), i.e. L = c / sqrt(2) for a square of side c.
double ennaiemCharacteristicLength(double platform_side) noexcept;

/// Options of dexterity().
struct DexterityOptions {
  /// L_A (m). <= 0: thesis (2.16) at the current pose (characteristicLength). The thesis' Table 2.1
  /// uses the design constant of (2.26), i.e. (2.16) at the isotropic pose.
  double characteristic_length = 0.0;
};

/// A_bar = D_A A, thesis (2.13); L must be > 0.
IndexStatus normalizedStructureMatrix(const RobotModel& model, const KinematicsData& data,
                                      double characteristic_length,
                                      StructureMatrix& A_bar) noexcept;
/// Dexterity kappa(A_bar)^-1 = sigma_min / sigma_max of A_bar, thesis (2.13)-(2.16) (Ennaiem's
/// sigma_min/sigma_max of J_h in (13) with L = c/sqrt 2).
IndexStatus dexterity(const RobotModel& model, const KinematicsData& data,
                      const DexterityOptions& options, double& value) noexcept;

// ---------------------------------------------------------------------------------------------
// Inertial isotropy (thesis 2.4)

/// Pulley-block mass perceived at the cable, j = I_p / r_p^2 (thesis (2.20)): winch.inertia /
/// winch.drum_radius^2 (0 when the drum radius is unknown).
double reflectedWinchMass(const Cable& cable) noexcept;
/// Platform mass matrix about the pose reference point in twist coordinates: thesis (2.19)
/// diag(m, m, I_G) for the centred planar case, in general [m I, -m[c]x; m[c]x, I_w - m[c]x^2]
/// with c = R com, I_w = R I R^T, reduced to the pattern.
void platformMassMatrix(const RobotModel& model, const KinematicsData& data, DofMatrix& M) noexcept;
/// Cartesian mass matrix Lambda = M + A diag(j_i) A^T, thesis (2.20) (j_i per cable).
void cartesianMassMatrix(const RobotModel& model, const KinematicsData& data,
                         DofMatrix& Lambda) noexcept;
/// L_Lambda at the current pose, thesis (2.24) generalised with the traces of (2.23):
/// L^2 = t (tr M_rot + sum j_i |a_rot,i|^2) / (r (tr M_trans + sum j_i |a_trans,i|^2)).
double inertialCharacteristicLength(const RobotModel& model, const KinematicsData& data) noexcept;
/// L_Lambda from a design L_A, thesis (2.25) generalised: with mean j and sum |u_i|^2 = n,
/// L^2 = (tr M_rot / r + j n L_A^2 / t) / (tr M_trans / t + j n / t), M at the identity rotation.
double inertialCharacteristicLength(const RobotModel& model, double characteristic_length) noexcept;

/// Options of inertialIsotropy().
struct InertiaOptions {
  /// L_Lambda (m). <= 0: (2.24) at the current pose. Table 2.1 uses (2.25) with L_A of (2.26).
  double characteristic_length = 0.0;
};
/// Lambda_bar = D Lambda D, thesis (2.21).
IndexStatus normalizedMassMatrix(const RobotModel& model, const KinematicsData& data,
                                 double characteristic_length, DofMatrix& Lambda_bar) noexcept;
/// Inertial isotropy kappa(Lambda_bar)^-1 = lambda_min / lambda_max, thesis (2.21)-(2.25).
IndexStatus inertialIsotropy(const RobotModel& model, const KinematicsData& data,
                             const InertiaOptions& options, double& value) noexcept;

// ---------------------------------------------------------------------------------------------
// Stiffness

/// Options of the stiffness calls.
struct StiffnessOptions {
  /// > 0: the same axial stiffness k (N/m) for every cable instead of the model's (for rigid
  /// cables, or Ennaiem's C2 where only the shape of K matters).
  double uniform_stiffness = 0.0;
  /// Add the geometric (tension-dependent) term K_g(f) (needs tensions; straight cables only).
  bool geometric = false;
  /// Normalising length of the rotational rows/columns of K (m); <= 0: no normalisation.
  double characteristic_length = 0.0;
};

/// Cable stiffness k_i: 1/k = l_i/EA + 1/k_spring (elastic cable of length l_i in series with its
/// spring), l_i = data.length; uniform_stiffness overrides. RigidCable when neither exists.
IndexStatus cableStiffnesses(const RobotModel& model, const KinematicsData& data,
                             const StiffnessOptions& options, CableVector& k) noexcept;
/// Cable stiffness matrix K = A diag(k) A^T (+ K_g(f) with options.geometric), in twist
/// coordinates: the wrench the cables add for a twist displacement d xi is dW = -K d xi, i.e.
/// dW/dx = -K S. K_g = -(dA/dxi) f at fixed tensions; for a cable of free length L, unit vector u
/// and world arm r (attachment - reference point), P = I - u u^T:
///   K_g,i = (f_i/L) [P, P[r]x^T; [r]x P, [r]x P [r]x^T] - f_i [0, 0; 0, [u]x [r]x]
/// (not symmetric away from moment equilibrium); x is the pose of data. Geometric term only for
/// point attachments with eyelets, or fixed pulleys in planar patterns (the tangent point moves
/// along u, so L is the free length); not for 2R3T, swivel pulleys or platform circles.
IndexStatus stiffnessMatrix(const RobotModel& model, const Pose& x, const KinematicsData& data,
                            const CableVector& tensions, const StiffnessOptions& options,
                            DofMatrix& K) noexcept;
/// Same without tensions and pose (options.geometric must be false).
IndexStatus stiffnessMatrix(const RobotModel& model, const KinematicsData& data,
                            const StiffnessOptions& options, DofMatrix& K) noexcept;
/// lambda_min / lambda_max of the (symmetric part of the, normalised) K, Ennaiem (12).
IndexStatus stiffnessRatio(const RobotModel& model, const KinematicsData& data,
                           const StiffnessOptions& options, double& value) noexcept;

// ---------------------------------------------------------------------------------------------
// Ennaiem's criteria (9)-(13)

/// Platform edge vector per cable (platform frame, one column per cable), Ennaiem (9):
/// m1 = -m4 = B1B4, m2 = -m3 = B2B3 on their square.
using PlatformEdges = UnitVectors;
/// Cable-platform angles alpha_i = acos(u_i . R m_i / |m_i|), Ennaiem (9), u_i from the platform
/// toward the frame; returns the smallest (NaN on a size error).
double cablePlatformAngles(const RobotModel& model, const KinematicsData& data,
                           const PlatformEdges& edges, CableVector& alpha) noexcept;
/// Smallest angle (rad) between a cable and a platform side at its attachment, Ennaiem (9) with
/// the sides taken as both edges of the attachments' convex hull meeting at each attachment (so
/// the value is conservative); NaN unless planar with at least three distinct attachments.
double smallestCablePlatformAngle(const RobotModel& model, const KinematicsData& data) noexcept;
/// C1 = (1/n) sum_i mean_j T_i(j) / max_j T_i(j), Ennaiem (11); tensions: one row per cable, one
/// column per trajectory point. NaN when empty.
double tensionCriterion(const Eigen::Ref<const Eigen::MatrixXd>& tensions) noexcept;

/// Options of ennaiemCriteria().
struct EnnaiemOptions {
  double platform_side = 0.1;  ///< c of (10) (m); L = c/sqrt(2) for J_h and K.
  StiffnessOptions stiffness;  ///< k_i for C2; its characteristic_length <= 0 means c/sqrt(2).
};
/// Criteria over a trajectory.
struct EnnaiemCriteria {
  double c1 = 0.0;         ///< (11), NaN without tensions.
  double c2 = 0.0;         ///< (12): 1 - mean lambda_min/lambda_max of K.
  double c3 = 0.0;         ///< (13): 1 - mean sigma_min/sigma_max of J_h.
  double min_angle = 0.0;  ///< Smallest alpha_i of (9) over the poses (NaN without edges).
  int failed_pose = -1;    ///< Pose where a call failed, or -1.
};
/// C1-C3 and the smallest cable-platform angle along poses (blocks at home); tensions may have
/// zero columns, edges may be null. scratch is overwritten.
IndexStatus ennaiemCriteria(const RobotModel& model, std::span<const Pose> poses,
                            const Eigen::Ref<const Eigen::MatrixXd>& tensions,
                            const PlatformEdges* edges, const EnnaiemOptions& options,
                            KinematicsData& scratch, EnnaiemCriteria& out) noexcept;

}  // namespace cablekit
