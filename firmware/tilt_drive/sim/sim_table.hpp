// The host's simulated table for Sophia-3's tilt drive firmware (../tilt_core.hpp): the brushed
// DC motor, its gearboxes and the four-bar linkages lumped into one rotation of the table about
// its hinge, the 0 and 60 deg limit switches with a small hysteresis, and the selector's two
// lines, as plain variables a test sets and reads (docs/drives.md "Table tilt drive
// (Sophia-3)"). The potentiometer is not here: its reading goes through the simulated device's
// sensor model (SimulatedBackend::setTableTilt). Host only; no heap.
//
// The model, at the table (angle q from horizontal, rad):
//   J q'' = tau_m - b q' - load,   tau_m = T_s (u - q' / w_0)   (the motor's torque-speed line,
//   u = bridge voltage / supply in [-1, 1]; the electrical time constant neglected), and the
//   load of the self-locking worm gear (thesis 4.5.1.1: non-back-drivable): raising, the
//   table's gravity torque G cos q; lowering, lowering_load G cos q against the motion; at rest
//   the table stays unless the motor's torque beats the load of the direction it pushes.
#ifndef TILT_SIM_TABLE_HPP
#define TILT_SIM_TABLE_HPP

#include <math.h>
#include <stdint.h>

#include "../tilt_core.hpp"

namespace tilt {

const double kDeg = 3.14159265358979323846 / 180.0;  ///< One degree in rad.

/// Parameters of the simulated table; defaults from the thesis where it gives them.
struct TableParams {
  /// No-load table speed at full duty (rad/s): 10 deg/s, so that raising against the largest
  /// gravity torque runs at 7.35 deg/s, near the thesis's crank speed 5.7 rpm (4.5.1.1) times the
  /// linkage's 60 deg of table per 275 deg of crank (4.5; the linkage taken as linear): 7.46.
  double no_load_speed = 10.0 * kDeg;
  /// Largest gravity torque of the table about its hinge (N m): the thesis's peak resistive
  /// torque 47.8 N m per linkage at the crank (Fig. 4.22), two linkages, times 275 / 60.
  double gravity_torque = 2.0 * 47.8 * 275.0 / 60.0;
  /// Stall torque at full duty (N m at the table): four times gravity_torque, an assumed value
  /// (the EC100.120's torque constant and resistance are in Fig. 4.28, lost in conversion).
  double stall_torque = 4.0 * 2.0 * 47.8 * 275.0 / 60.0;
  /// Inertia at the table (kg m^2): the motor's rotor, an assumed 3e-4 kg m^2, through a total
  /// ratio of 1800 (3000 rpm at the motor, 10 deg/s at the table); the table's own is negligible
  /// (thesis 4.5: inertial loads negligible against gravity).
  double inertia = 3e-4 * 1800.0 * 1800.0;
  /// Viscous friction at the table (N m s/rad): 2 % of the motor's own damping T_s / w_0.
  double viscous = 0.02 * 4.0 * 2.0 * 47.8 * 275.0 / 60.0 / (10.0 * kDeg);
  /// Share of the gravity torque the self-locking worm puts against lowering (assumed).
  double lowering_load = 0.5;
  double limit_low = 0.0, limit_high = 60.0 * kDeg;  ///< Where the switches press (thesis 4.5).
  double hysteresis = 0.5 * kDeg;  ///< A pressed switch releases this far back inside.
  double stop_low = -1.0 * kDeg, stop_high = 61.0 * kDeg;  ///< Mechanical dead points.
};

/// The table: its motion and its two limit switches.
class SimTable {
 public:
  explicit SimTable(const TableParams& p = TableParams(), double angle = 0.0) : p_(p) {
    place(angle);
  }
  /// The table at rest at `angle` (rad), the switches as that angle presses them.
  void place(double angle) {
    q_ = angle;
    w_ = 0.0;
    low_ = q_ <= p_.limit_low;
    high_ = q_ >= p_.limit_high;
  }
  /// dt seconds with bridge voltage u (fraction of the supply, + raises).
  void step(double u, double dt) {
    const double tau = p_.stall_torque * (u - w_ / p_.no_load_speed);
    const double g = p_.gravity_torque * cos(q_);
    const double up = g, down = p_.lowering_load * g;
    double load;
    if (w_ > 0 || (w_ == 0 && tau > up)) {
      load = up;
    } else if (w_ < 0 || (w_ == 0 && tau < -down)) {
      load = -down;
    } else {
      return;  // self-locked at rest
    }
    const double w = w_ + dt * (tau - p_.viscous * w_ - load) / p_.inertia;
    w_ = (w_ > 0 && w < 0) || (w_ < 0 && w > 0) ? 0.0 : w;  // stops: the worm locks
    q_ += dt * w_;
    if (q_ < p_.stop_low || q_ > p_.stop_high) {
      q_ = q_ < p_.stop_low ? p_.stop_low : p_.stop_high;
      w_ = 0.0;
    }
    if (q_ <= p_.limit_low) low_ = true;
    if (q_ > p_.limit_low + p_.hysteresis) low_ = false;
    if (q_ >= p_.limit_high) high_ = true;
    if (q_ < p_.limit_high - p_.hysteresis) high_ = false;
  }
  double angle() const { return q_; }  ///< rad
  double speed() const { return w_; }  ///< rad/s
  /// The switches as the drive reads them: pressed, or stuck pressed (a failed switch).
  bool limitLow() const { return low_ || stuck_low_; }
  bool limitHigh() const { return high_ || stuck_high_; }
  void stickLow(bool stuck) { stuck_low_ = stuck; }
  void stickHigh(bool stuck) { stuck_high_ = stuck; }
  const TableParams& params() const { return p_; }

 private:
  TableParams p_;
  double q_ = 0.0, w_ = 0.0;
  bool low_ = false, high_ = false, stuck_low_ = false, stuck_high_ = false;
};

/// The drive's hardware layer on the simulated table: the selector's lines, the bridge's
/// duties, the LED.
class SimTiltHardware {
 public:
  explicit SimTiltHardware(const TableParams& p = TableParams(), double angle = 0.0)
      : table(p, angle) {}

  // --- The hardware layer (runTiltCycle's side).
  void sample(TiltInputs& in) const {
    in.limit0 = table.limitLow();
    in.limit60 = table.limitHigh();
    in.up = up;
    in.down = down;
  }
  void setBridge(uint16_t ctrl_a, uint16_t ctrl_b) {
    a = ctrl_a;
    b = ctrl_b;
  }
  void setLed(bool on) { led = on; }
  void kickWatchdog() {}

  // --- The simulated world's side.
  /// The bridge's average voltage over the supply: CTRL_A raises, CTRL_B lowers.
  double voltage(uint16_t duty_full) const {
    return (static_cast<double>(a) - static_cast<double>(b)) / duty_full;
  }
  /// One firmware cycle, then the table for the cycle's period.
  void cycle(TiltCore& core) {
    runTiltCycle(core, *this);
    table.step(voltage(core.config().duty_full), core.config().tick_us * 1e-6);
  }

  SimTable table;
  bool up = false, down = false;  ///< the selector (or the host)
  uint16_t a = 0, b = 0;          ///< CTRL_A, CTRL_B as last set
  bool led = false;
};

}  // namespace tilt

#endif  // TILT_SIM_TABLE_HPP
