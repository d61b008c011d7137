// Sensors of a simulated device, sampled as its drives sample them: incremental encoders on the
// motors (counts of counts_per_turn per motor turn, kinematics/winch_map.hpp) and the table
// potentiometer of Sophia-3 (thesis 4.11.4: Vishay 157, 340 deg travel, read by a 12-bit 0-10 V
// input, EL3064) with seeded Gaussian noise and quantisation, and the block axes' positions.
// sample() is real-time.
#pragma once

#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/kinematics/winch_map.hpp"
#include "cablekit/model/drive_io.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// How the sensors read; defaults listed here.
struct SensorOptions {
  /// Counts per motor turn where the model's winch gives none; 0: such encoders read the exact
  /// angle (and report 0 counts).
  int counts_per_turn_if_unknown = 0;
  /// Tilt angle spanned by the potentiometer's full-scale reading (rad): its 340 deg travel
  /// (thesis Fig. 4.53).
  double potentiometer_full_scale = 340.0 * std::numbers::pi / 180.0;
  int potentiometer_bits = 12;  ///< ADC resolution over the full scale; 0: no quantisation.
  /// Standard deviation of the potentiometer's Gaussian noise before quantisation (rad): 0.05 deg,
  /// an assumed value (the thesis gives +-2 % linearity and a 200 Hz filter, no noise figure).
  double potentiometer_noise = 0.05 * std::numbers::pi / 180.0;
  std::uint64_t seed = 1;  ///< Seed of the noise generator.
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Encoders and potentiometer of one simulated robot; one per simulator.
class Sensors {
 public:
  /// Checks the options (throws cablekit::Error) and takes counts_per_turn from the robot's winch
  /// map (counts_per_turn_if_unknown where the robot file gives none).
  Sensors(const RobotModel& model, SensorOptions options = {});
  /// Samples the simulator's state into r (sized once; no allocation afterwards); zeros when the
  /// simulator's robot has another number of cables.
  void sample(const Simulator& sim, SensorReadings& r) noexcept;
  /// Forgets the previous sample (the next speed is 0) and restarts the noise sequence.
  void reset();
  /// The table's true tilt that the potentiometer reads (rad; the robot file's until set): a
  /// table moved by the simulated tilt drive (firmware/tilt_drive/sim/). Real-time.
  void setTableTilt(double tilt) noexcept { tilt_ = tilt; }
  /// Counts per motor turn used for motor i (0: exact angle).
  int countsPerTurn(int i) const { return winches_.winch(i).counts_per_turn; }
  /// Tilt of one potentiometer code (rad): full scale / 2^bits, 0 without quantisation.
  double potentiometerStep() const noexcept { return step_; }
  /// The options.
  const SensorOptions& options() const { return opt_; }

 private:
  SensorOptions opt_;
  WinchMap winches_;
  double tilt_ = 0.0, step_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  CableVector last_angle_;
  double last_time_ = 0.0;
  bool has_last_ = false;
};

}  // namespace cablekit
