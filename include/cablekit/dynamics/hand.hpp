// The patient's hand as a scripted external wrench on the platform (issue 5): none, a
// spring-damper pulling toward the hand's own target, a push (force pulse), a hold. The wrench is
// in the motion pattern's wrench coordinates (platform.hpp) and acts at the pose reference point,
// where the handle is. Equations: docs/dynamics.md "Patient's hand". wrench() is real-time.
#pragma once

#include <limits>
#include <string>

#include "cablekit/dynamics/platform.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// What the hand does; every behaviour acts only for start_time <= t < end_time.
struct HandOptions {
  enum class Type {
    None,          ///< No wrench.
    SpringDamper,  ///< w = K e(target, x) - D xi: the hand pulls toward its own target.
    Push,          ///< w = push sin(pi (t - start) / (end - start)): a half-sine force pulse.
    Hold,          ///< SpringDamper toward the pose the platform had at start_time.
  };
  Type type = Type::None;
  double start_time = 0.0;                                    ///< s.
  double end_time = std::numeric_limits<double>::infinity();  ///< s; finite for Push.
  Pose target;  ///< SpringDamper: the hand's target pose (pattern coordinates).
  /// Diagonal stiffness per twist coordinate (N/m for translations, N m/rad for rotations); empty:
  /// 300 N/m and 3 N m/rad for SpringDamper (a relaxed arm), 2000 N/m and 20 N m/rad for Hold.
  Pose stiffness;
  /// Diagonal damping per twist coordinate (N s/m, N m s/rad); empty: 10 N s/m, 0.1 N m s/rad.
  Pose damping;
  Wrench push;  ///< Push: peak wrench (pattern wrench coordinates).
  /// Empty when valid for the robot, otherwise what is wrong.
  std::string validate(const RobotModel& model) const;
};
/// "none", "spring_damper", "push", "hold".
const char* toString(HandOptions::Type t);

/// Pose error of target relative to x in twist coordinates: translation p_t - p; the angle
/// difference wrapped to (-pi, pi] (1R2T); the rotation vector of R_t R^T (3R3T) and its x_b, y_b
/// components (2R3T). Zero-size for a wrong-size input.
void poseError(MotionPattern m, const Pose& target, const Pose& x, Twist& e) noexcept;

/// A scripted hand; holds the options and, for Hold, the captured pose.
class Hand {
 public:
  /// Checks the options against the robot (throws cablekit::Error naming what is wrong).
  Hand(const RobotModel& model, HandOptions options = {});
  /// The hand's wrench at time t on a platform at pose x with twist xi (zero outside the active
  /// window). Hold captures x at its first call with t >= start_time.
  void wrench(double t, const Pose& x, const Twist& xi, Wrench& w) noexcept;
  /// Forgets the captured Hold pose.
  void reset() noexcept { held_ = false; }
  /// The options with the defaults filled in.
  const HandOptions& options() const { return opt_; }

 private:
  MotionPattern motion_;
  HandOptions opt_;
  Pose hold_pose_;
  bool held_ = false;
  Twist e_;
};

}  // namespace cablekit
