// Encoders and table potentiometer (docs/dynamics.md, "Sensors").
#include "cablekit/dynamics/sensors.hpp"

#include <cmath>
#include <sstream>

#include "cablekit/error.hpp"

namespace cablekit {

std::string SensorOptions::validate() const {
  std::ostringstream e;
  if (counts_per_turn_if_unknown < 0) e << "counts_per_turn_if_unknown must be >= 0; ";
  if (!(std::isfinite(potentiometer_full_scale) && potentiometer_full_scale > 0))
    e << "potentiometer_full_scale must be finite and > 0 (rad); ";
  if (potentiometer_bits < 0 || potentiometer_bits > 30) e << "potentiometer_bits must be 0-30; ";
  if (!(std::isfinite(potentiometer_noise) && potentiometer_noise >= 0))
    e << "potentiometer_noise must be finite and >= 0 (rad); ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

namespace {

/// The options, checked first (throws cablekit::Error naming the robot).
const SensorOptions& checked(const SensorOptions& o, const RobotModel& model) {
  if (const std::string err = o.validate(); !err.empty())
    throw Error("sensor options for robot '" + model.name() + "': " + err);
  return o;
}

}  // namespace

Sensors::Sensors(const RobotModel& model, SensorOptions options)
    : opt_(checked(options, model)),
      winches_(model, WinchDefaults{0.0, 0.0, opt_.counts_per_turn_if_unknown}),
      tilt_(model.planeTilt()),
      rng_(options.seed) {
  if (opt_.potentiometer_bits > 0)
    step_ = opt_.potentiometer_full_scale / static_cast<double>(1L << opt_.potentiometer_bits);
  last_angle_.setZero(model.numCables());
}

void Sensors::reset() {
  has_last_ = false;
  rng_.seed(opt_.seed);
  noise_.reset();
}

void Sensors::sample(const Simulator& sim, SensorReadings& r) noexcept {
  const SimulatorState& s = sim.state();
  const int n = winches_.size();
  r.time = s.time;
  r.encoder_counts.setZero(n), r.motor_angle.setZero(n), r.motor_speed.setZero(n);
  if (s.motor_angle.size() != n) return;  // a simulator of another robot: zeros
  for (int i = 0; i < n; ++i) {
    if (winches_.winch(i).counts_per_turn > 0) {
      r.encoder_counts[i] = winches_.encoderCounts(i, s.motor_angle[i]);
      r.motor_angle[i] = winches_.motorAngleFromCounts(i, r.encoder_counts[i]);
    } else {
      r.encoder_counts[i] = 0;
      r.motor_angle[i] = s.motor_angle[i];
    }
  }
  const double dt = s.time - last_time_;
  if (has_last_ && dt > 0)
    r.motor_speed = (r.motor_angle - last_angle_) / dt;
  else
    r.motor_speed.setZero(n);
  last_angle_ = r.motor_angle;
  last_time_ = s.time;
  has_last_ = true;
  r.motor_current = s.motor_current;
  r.block = s.block;

  // Potentiometer: tilt plus noise, quantised to the ADC step.
  double reading = tilt_;
  if (opt_.potentiometer_noise > 0) reading += opt_.potentiometer_noise * noise_(rng_);
  if (step_ > 0) {
    r.potentiometer_code = std::lround(reading / step_);
    reading = static_cast<double>(r.potentiometer_code) * step_;
  } else {
    r.potentiometer_code = 0;
  }
  r.table_tilt = reading;
}

}  // namespace cablekit
