// Moving pulley-block set-points (block_control.hpp).
#include "cablekit/control/block_control.hpp"

#include <algorithm>
#include <cmath>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/blocks.hpp"

namespace cablekit {

std::string BlockTrackingOptions::validate() const {
  if (!(max_speed > 0)) return "max_speed must be > 0 (m/s or rad/s, may be infinite)";
  return {};
}

const char* toString(BlockStatus s) {
  switch (s) {
    case BlockStatus::Tracking:
      return "tracking";
    case BlockStatus::AtLimit:
      return "at guide limit";
    case BlockStatus::RateLimited:
      return "rate limited";
    case BlockStatus::NonFinite:
      return "non-finite input";
    case BlockStatus::WrongSize:
      return "wrong size";
  }
  return "unknown";
}

BlockTracker::BlockTracker(const RobotModel& model, const BlockTrackingOptions& options)
    : model_(model), opt_(options), s_(model.homeBlocks()) {
  if (const std::string e = opt_.validate(); !e.empty())
    throw Error("BlockTracker options for robot '" + model.name() + "': " + e);
}

void BlockTracker::reset(const BlockVector& s) noexcept {
  if (s.size() == model_.numBlocks() && s.allFinite()) s_ = s;
}

BlockStatus BlockTracker::cycle(const Pose& x, double dt, BlockVector& s) noexcept {
  s = s_;
  if (x.size() != model_.dof()) return BlockStatus::WrongSize;
  if (!x.allFinite() || !std::isfinite(dt) || dt <= 0) return BlockStatus::NonFinite;
  const BlockVector target = trackingBlocks(model_, x);  // (3.24a), clipped to the travel
  BlockStatus status = BlockStatus::Tracking;
  for (int k = 0; k < model_.numBlocks(); ++k) {
    const Block& b = model_.blocks()[static_cast<size_t>(k)];
    const Guide& g = b.guide;
    const double step = std::min(opt_.max_speed, b.max_speed) * dt;
    if (target[k] <= g.min || target[k] >= g.max) status = BlockStatus::AtLimit;
    const double next = std::clamp(target[k], s_[k] - step, s_[k] + step);
    if (next != target[k]) status = BlockStatus::RateLimited;
    s_[k] = next;
  }
  s = s_;
  return status;
}

}  // namespace cablekit
