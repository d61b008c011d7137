// Moving pulley-block control (Sophia-3, thesis 5.4 "Controllo Vite", (3.24)): each block's
// position set-point tracks the end-effector so that its cable stays orthogonal to the guide
// (trackingBlocks), limited in speed, for drives in position mode.
#pragma once

#include <limits>
#include <string>

#include "cablekit/model/robot_model.hpp"

namespace cablekit {

/// Options of BlockTracker.
struct BlockTrackingOptions {
  /// Highest set-point speed of each block (m/s for lines, rad/s for arcs), below the block's own
  /// max_speed (the robot's block data) when lower; infinite: the block's.
  double max_speed = std::numeric_limits<double>::infinity();
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Outcome of one block-tracking cycle.
enum class BlockStatus {
  Tracking,     ///< Set-points at the orthogonal-cable coordinates (3.24).
  AtLimit,      ///< Some block clipped at the end of its guide.
  RateLimited,  ///< Some block limited by max_speed (still catching up).
  NonFinite,    ///< Pose or dt not finite (or dt <= 0): set-points held.
  WrongSize,    ///< Pose of the wrong size: set-points held.
};
/// Readable name of a status.
const char* toString(BlockStatus s);

/// Position-mode block controller; the model must outlive it.
class BlockTracker {
 public:
  /// Throws cablekit::Error on invalid options; set-points start at home.
  explicit BlockTracker(const RobotModel& model, const BlockTrackingOptions& options = {});
  /// Restarts from block coordinates s (e.g. after homing the block axis).
  void reset(const BlockVector& s) noexcept;
  /// Set-points for pose x after a period dt. Real-time.
  BlockStatus cycle(const Pose& x, double dt, BlockVector& s) noexcept;
  /// The current set-points.
  const BlockVector& setPoints() const { return s_; }

 private:
  const RobotModel& model_;
  BlockTrackingOptions opt_;
  BlockVector s_;
};

}  // namespace cablekit
