// Assist-as-needed force fields for planar robots: the elliptical force tunnel with its virtual
// time (thesis 5.6.4, (5.30)-(5.38)) and the straight elastic virtual wall of the experiment of
// thesis 5.7. Forces are what the field exerts on the hand (N, frame x-y); update() is real-time.
#pragma once

#include <numbers>
#include <string>

#include "cablekit/control/ellipse.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// Outcome of one force-field cycle.
enum class FieldStatus {
  Free,        ///< Inside the tunnel or outside the wall: zero force.
  Wall,        ///< Beyond the boundary: elastic force toward it.
  Completed,   ///< Tunnel: virtual time reached `time` (the force is still computed).
  NotStarted,  ///< Tunnel: no task started: zero force.
  NonFinite,   ///< Position or time step not finite (or dt < 0): zero force, state unchanged.
};
/// Readable name of a status.
const char* toString(FieldStatus s);

/// The therapist's parameters of one reaching task (thesis 5.6.4).
struct ForceTunnelParameters {
  double wall_stiffness = 1e3;  ///< Stiffness of the elastic tunnel wall (N/m).
  double time = 4.0;            ///< Virtual time at which P_i reaches the target (s).
  double delay1 = 2.0;          ///< Virtual time at which P_f reaches the target (s), (5.30a).
  double delay2 = 1.0;          ///< Virtual time at which P_i starts moving (s), (5.30b).
  double r = 0.02;              ///< Radius of the start and end circles (m): a = r + c.
  /// Time distortion M of (5.31) once the hand is within reach_radius of the target before
  /// `time` (the thesis increases M but gives no value; 1 disables the speed-up).
  double early_reach_distortion = 3.0;
  double reach_radius = 0.01;  ///< Distance to the target that counts as reached (m).
  /// Empty when valid, otherwise what is wrong (0 < delay1 <= time, 0 <= delay2 < time, ...).
  std::string validate() const;
};

/// The force field's output of one cycle.
struct FieldOutput {
  Vec2 force = Vec2::Zero();  ///< On the hand (N).
  double distance = 0.0;      ///< Distance to the boundary (m; > 0 only beyond it).
  Vec2 foot = Vec2::Zero();   ///< Nearest boundary point.
};

/// Elliptical force tunnel of thesis 5.6.4: foci P_i, P_f move from the start to the target on the
/// virtual time et (5.32); outside the ellipse (a = r + c) the hand feels k d toward the nearest
/// point of the ellipse (exact foot point, ellipse.hpp); inside, nothing.
class EllipticalForceTunnel {
 public:
  /// Throws cablekit::Error when the parameters are invalid.
  explicit EllipticalForceTunnel(const ForceTunnelParameters& parameters);

  /// Starts a reaching task from `start` (the hand's position, 5.19) to `target`; et = 0, M = 1.
  /// Real-time (use nextPolygonTarget, exercises.hpp, to chain tasks along a polygon).
  void startTask(const Vec2& start, const Vec2& target) noexcept;
  /// Advances the virtual time by M dt (5.31, integrated so that a change of M does not make the
  /// foci jump) and returns the field at hand position p.
  FieldStatus update(double dt, const Vec2& p, FieldOutput& out) noexcept;
  /// Foci at virtual time et, (5.30)-(5.32), with P_i held at the target after `time`.
  void foci(double et, Vec2& p_i, Vec2& p_f) const noexcept;
  /// The tunnel at the current virtual time.
  Ellipse ellipse() const noexcept;
  /// Virtual time et (s).
  double virtualTime() const noexcept { return et_; }
  /// Current time distortion M.
  double timeDistortion() const noexcept { return M_; }
  /// Sets M (> 0, e.g. from a performance measure); ignored when not finite or <= 0.
  void setTimeDistortion(double M) noexcept;
  /// The parameters.
  const ForceTunnelParameters& parameters() const { return p_; }

 private:
  ForceTunnelParameters p_;
  Vec2 start_ = Vec2::Zero(), target_ = Vec2::Zero();
  double et_ = 0.0, M_ = 1.0;
  bool started_ = false;
};

/// A straight, perfectly elastic virtual wall (thesis 5.7): the boundary line through `point` at
/// polar angle `angle`; the solid side is the left of the line's direction (cos, sin) when
/// solid_on_left. Beyond the line by d the hand feels k d along the normal out of the wall.
struct VirtualWall {
  Vec2 point = Vec2::Zero();                ///< A point of the boundary (m).
  double angle = 2 * std::numbers::pi / 3;  ///< Polar angle of the boundary (rad); 5.7: 2 pi / 3.
  double stiffness = 1e4;                   ///< k (N/m); 5.7: 10 N/mm.
  double damping = 0.0;                     ///< Optional damping inside the wall (N s/m); 0 in 5.7.
  bool solid_on_left = true;  ///< 5.7: the wall fills the left region (x < 0 on the x axis).
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
  /// Unit normal pointing out of the wall, into the free side (5.7: polar angle pi / 6).
  Vec2 outwardNormal() const noexcept;
  /// Force at hand position p moving at velocity v (damping only while inside).
  FieldStatus evaluate(const Vec2& p, const Vec2& v, FieldOutput& out) const noexcept;
};

}  // namespace cablekit
