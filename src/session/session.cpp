// Session (session.hpp): read -> controller -> tension limits -> write -> advance -> record.
#include "cablekit/session/session.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "cablekit/error.hpp"

namespace cablekit {

const char* toString(SessionStatus s) {
  switch (s) {
    case SessionStatus::Ok:
      return "ok";
    case SessionStatus::Finished:
      return "finished";
    case SessionStatus::BackendFailed:
      return "backend_failed";
    case SessionStatus::Stopped:
      return "stopped";
  }
  return "?";
}

std::string SessionOptions::validate(const RobotModel& model, double period) const {
  if (!(std::isfinite(period) && period > 0))
    return fmt::format("period {}: the backend's control period must be > 0 (s)", period);
  if (!(std::isfinite(duration) && duration >= 0))
    return fmt::format("duration {}: must be finite and >= 0 (s)", duration);
  const int n = model.numCables();
  if (f_min.size() != 0 && f_min.size() != n)
    return fmt::format("f_min: {} values for {} cables", f_min.size(), n);
  if (f_max.size() != 0 && f_max.size() != n)
    return fmt::format("f_max: {} values for {} cables", f_max.size(), n);
  for (int i = 0; i < n; ++i) {
    const double lo = f_min.size() ? f_min[i] : model.cable(i).f_min;
    const double hi = f_max.size() ? f_max[i] : model.cable(i).f_max;
    if (limits == TensionLimitMode::Clamp && !(std::isfinite(lo) && lo >= 0 && hi >= lo))
      return fmt::format("f_min, f_max: cable {} needs 0 <= f_min <= f_max, got [{}, {}] N",
                         model.cable(i).name, lo, hi);
  }
  if (!(std::isfinite(progress_interval) && progress_interval > 0))
    return fmt::format("progress_interval {}: must be > 0 (s)", progress_interval);
  return {};
}

namespace {

std::vector<std::string> named(const std::string& prefix, const std::vector<std::string>& names) {
  std::vector<std::string> v;
  for (const std::string& s : names) v.push_back(prefix + s);
  return v;
}

std::vector<std::string> cableNames(const RobotModel& m) {
  std::vector<std::string> v;
  for (int i = 0; i < m.numCables(); ++i) v.push_back(m.cable(i).name);
  return v;
}

}  // namespace

Session::Session(const RobotModel& model, const DriveMap& drives, DriveBackend& backend,
                 Controller& controller, SessionOptions options, SessionHooks* hooks)
    : model_(model),
      drives_(drives),
      backend_(backend),
      controller_(controller),
      opt_(std::move(options)),
      hooks_(hooks) {
  period_ = backend.period();
  if (const std::string e = opt_.validate(model, period_); !e.empty()) throw Error("session: " + e);
  const int n = model.numCables();
  if (drives.size() != n)
    throw Error(fmt::format("session: drive map of {} cables for robot {} of {}", drives.size(),
                            model.name(), n));
  planned_ = opt_.duration > 0 ? std::lround(opt_.duration / period_) : 0;
  f_min_.resize(n), f_max_.resize(n);
  for (int i = 0; i < n; ++i) {
    f_min_[i] = opt_.f_min.size() ? opt_.f_min[i] : model.cable(i).f_min;
    f_max_[i] = opt_.f_max.size() ? opt_.f_max[i] : model.cable(i).f_max;
  }
  // The record's channels.
  std::vector<std::string> coords;
  for (const std::string& c : poseCoordinateNames(model.motion())) coords.push_back(c);
  std::vector<std::string> blocks;
  for (const Block& b : model.blocks()) blocks.push_back(b.name);
  const bool simulated = backend.trueState() != nullptr;
  record_.addChannel("t", {"t"});
  record_.addChannel("reference", named("ref_", coords));
  if (simulated) record_.addChannel("simulated", named("sim_", coords));
  record_.addChannel("estimated", named("est_", coords));
  if (backend.trueOutputs()) record_.addChannel("tension", named("tension_", cableNames(model)));
  record_.addChannel("tension_commanded", named("tension_cmd_", cableNames(model)));
  record_.addChannel("motor_angle", named("motor_", cableNames(model)));
  record_.addChannel("block", named("block_", blocks));
  record_.addChannel("extra", opt_.extra_columns);
  record_.reserve(opt_.record ? planned_ : 0);
  t_ = record_.channel("t"), ref_ = record_.channel("reference");
  sim_ = record_.channel("simulated"), est_ = record_.channel("estimated");
  f_ = record_.channel("tension"), f_cmd_ = record_.channel("tension_commanded");
  q_ = record_.channel("motor_angle"), block_ = record_.channel("block");
  extra_ = record_.channel("extra");
  // The command before the first update: torque mode, zeros, brakes released, no block set-points.
  cmd_.value.setZero(n);
  cmd_.block.resize(0);
  limited_.setZero(n);
  reference_.setZero(model.dof());
}

bool Session::limit() noexcept {
  if (opt_.limits == TensionLimitMode::None || cmd_.inhibit) return false;
  if (cmd_.value.size() != model_.numCables()) return false;
  return limitTensions(drives_, controller_.spec().dc_motor, f_min_, f_max_, in_.motor_speed, cmd_,
                       limited_);
}

namespace {
template <class V>
void put(double* row, const RecordChannel* ch, const V& v) noexcept {
  if (!ch) return;
  const int m = std::min(ch->width(), static_cast<int>(v.size()));
  for (int i = 0; i < m; ++i) row[ch->offset + i] = v[i];
}
}  // namespace

void Session::recordRow() noexcept {
  const SimulatorState* truth = backend_.trueState();
  const SimulatorOutputs* out = backend_.trueOutputs();
  reference_ = controller_.reference();
  double* row = opt_.record ? record_.appendRow() : nullptr;
  if (hooks_) {
    static double none[1];
    std::span<double> extra =
        row && extra_->width() > 0
            ? std::span<double>(row + extra_->offset, static_cast<size_t>(extra_->width()))
            : std::span<double>(none, 0);
    hooks_->observe(*this, reference_, extra);
  }
  if (!row) return;
  row[t_->offset] = time_;
  put(row, ref_, reference_);
  if (truth) put(row, sim_, truth->pose);
  put(row, est_, controller_.pose());
  if (out) put(row, f_, out->tension);
  put(row, f_cmd_, controller_.tensions());
  put(row, q_, in_.motor_angle);
  if (truth)
    put(row, block_, truth->block);
  else
    put(row, block_, in_.block);
}

SessionStatus Session::cycle() noexcept {
  if (counters_.cycles >= planned_) return SessionStatus::Finished;
  if (backend_.read(in_) != BackendStatus::Ok) return SessionStatus::BackendFailed;
  if (hooks_) hooks_->beforeUpdate(in_, controller_);
  status_ = controller_.update(in_, cmd_);
  if (status_ != ControllerStatus::Ok) ++counters_.controller_not_ok;
  if (limit()) ++counters_.limited;
  if (backend_.write(cmd_) != BackendStatus::Ok) return SessionStatus::BackendFailed;
  const BackendStatus adv = backend_.advance();
  ++counters_.cycles;
  time_ = backend_.trueState() ? backend_.trueState()->time : in_.time + period_;
  if (adv != BackendStatus::Ok) return SessionStatus::BackendFailed;
  recordRow();
  return SessionStatus::Ok;
}

SessionStatus Session::run(const std::function<void(const Session&)>& progress,
                           std::stop_token stop) {
  const long every = std::max(1L, std::lround(opt_.progress_interval / period_));
  SessionStatus s = SessionStatus::Ok;
  while (true) {
    if (stop.stop_requested()) {
      s = SessionStatus::Stopped;
      break;
    }
    s = cycle();
    if (s != SessionStatus::Ok) break;
    if (progress && counters_.cycles % every == 0) progress(*this);
  }
  if (progress) progress(*this);
  return s == SessionStatus::Finished ? SessionStatus::Ok : s;
}

}  // namespace cablekit
