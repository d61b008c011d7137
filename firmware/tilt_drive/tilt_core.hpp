// The portable core of Sophia-3's table tilt drive (thesis 4.10 and 5.5; docs/drives.md "Table
// tilt drive (Sophia-3)"): the finite-state machine of the H-bridge's microcontroller. Every
// cycle (2 kHz, the thesis's f ~ 2000 Hz) it runs the thesis's three checks (emergency
// conditions, dead points, input changes) and then the status selection: stand-by, increasing,
// constant and decreasing tension of a trapezoidal voltage profile (1 s ramp from zero to full
// duty and back, a change of direction during a ramp ramping down through zero first), the 0 and
// 60 deg limit switches inhibiting motion further into them, emergency on inconsistent inputs and
// on a limit switch that does not release in time after the table leaves it, and the status
// LED's blink code. After power-up or the reset, a selector already held up or down moves
// nothing until it has been seen released (a jammed or forgotten selector must not start the
// table). Emergency is left only by the board's reset (the reset microswitch on the
// microcontroller's reset pin, thesis 4.10): boot() is the only way out.
//
// Header-only and freestanding (C++14, no standard library, no heap, no exceptions, no floating
// point, fixed-width integers): the AVR build (firmware/tilt_drive/avr/) and the host's
// simulated table (firmware/tilt_drive/sim/) compile the same code.
//
// The hardware layer is a class with these members, used by runTiltCycle() (a template, no
// virtual calls):
//   void sample(TiltInputs& in);           the four digital inputs, in logical sense
//   void setBridge(uint16_t a, uint16_t b); duties of CTRL_A (raise) and CTRL_B (lower)
//   void setLed(bool on);                  the status LED
//   void kickWatchdog();                   the cycle ran
#ifndef TILT_CORE_HPP
#define TILT_CORE_HPP

#include <stdint.h>

namespace tilt {

/// Settings of the drive (compiled in).
struct TiltConfig {
  uint16_t tick_us;        ///< Cycle period: 500 us (thesis 5.5: f ~ 2000 Hz).
  uint16_t duty_full;      ///< Full duty (100 %) in counts; the duty moves one count a cycle,
                           ///< so the ramp lasts duty_full cycles: 2000 (1 s, thesis 5.5).
  uint16_t release_ticks;  ///< Cycles of driving away from a pressed limit switch after which
                           ///< a switch still pressed is stuck: 4000 (2 s).
};
/// The thesis's settings: 2 kHz cycle, 1 s ramps (5.5), a 2 s limit-release check.
inline TiltConfig defaultTiltConfig() {
  TiltConfig c = {500, 2000, 4000};
  return c;
}

/// The drive's inputs in logical sense (the hardware layer undoes the pins' polarity).
struct TiltInputs {
  bool limit0;   ///< INHBT0: the 0 deg limit switch is pressed.
  bool limit60;  ///< INHBT1: the 60 deg limit switch is pressed.
  bool up;       ///< INHBT_DIR1: the selector (or the host) commands up (towards 60 deg).
  bool down;     ///< INHBT_DIR0: the selector (or the host) commands down (towards 0 deg).
};

/// States of the finite-state machine (thesis Fig. 5.7): stand-by, the three phases of the
/// trapezoid in each direction, emergency.
enum TiltState {
  kStandBy = 0,
  kUpIncreasing,
  kUpConstant,
  kUpDecreasing,
  kDownIncreasing,
  kDownConstant,
  kDownDecreasing,
  kEmergency,
  kTiltStates
};

/// What the cell does to the duty this cycle.
enum TiltAction {
  kZero = 0,  ///< duty 0 at once, the bridge off (stand-by, a dead point, emergency)
  kIncrease,  ///< duty + 1 (at full: the state becomes constant)
  kHold,      ///< duty unchanged
  kDecrease   ///< duty - 1 (at zero: the state becomes stand-by)
};

/// Why the drive is in emergency.
enum TiltFault {
  kFaultNone = 0,
  kFaultBothLimits,      ///< both limit switches pressed at once
  kFaultBothDirections,  ///< up and down commanded at once
  kFaultLimitStuck,      ///< a limit switch still pressed release_ticks after driving away
  kFaultRestart          ///< restarted by the watchdog or a brown-out, not by the reset switch
};

/// The inputs as the table sees them: the three emergency conditions (in this priority), then
/// which limit switch is pressed (none, 0 deg, 60 deg) times the command (none, up, down).
enum TiltSymbol {
  kSymBothLimits = 0,
  kSymBothDirections,
  kSymStuck,
  kSymFreeNone,  ///< no limit pressed, no command
  kSymFreeUp,
  kSymFreeDown,
  kSymAt0None,  ///< the 0 deg switch pressed
  kSymAt0Up,
  kSymAt0Down,
  kSymAt60None,  ///< the 60 deg switch pressed
  kSymAt60Up,
  kSymAt60Down,
  kTiltSymbols
};

/// One cell of the table: the next state and the duty action.
struct TiltCell {
  uint8_t next;
  uint8_t action;
};

/// The table's symbol of one cycle's inputs; stuck: the limit-release check has run out.
inline uint8_t tiltSymbol(const TiltInputs& in, bool stuck) {
  if (in.limit0 && in.limit60) return kSymBothLimits;
  if (in.up && in.down) return kSymBothDirections;
  if (stuck) return kSymStuck;
  const uint8_t command = in.up ? 1 : (in.down ? 2 : 0);
  const uint8_t limit = in.limit0 ? 1 : (in.limit60 ? 2 : 0);
  return static_cast<uint8_t>(kSymFreeNone + 3 * limit + command);
}

// The state table (docs/drives.md "Table tilt drive (Sophia-3)"). A command into a pressed
// limit is ignored; the switch in the direction of motion (dead point) zeroes the duty at once
// and returns to stand-by; the switch behind the table (departing from it) is normal while the
// limit-release check runs; a reversal or a release of the selector ramps down first.
// clang-format off
#define TILT_S(s, a) {k##s, k##a}
#define TILT_E TILT_S(Emergency, Zero)
#define TILT_SB TILT_S(StandBy, Zero)
static const TiltCell kTiltTable[kTiltStates][kTiltSymbols] = {
//   both lim both dir stuck   | free: none                    up                             down
//                             | at 0: none                    up                             down
//                             | at 60: none                   up                             down
  /* stand-by */
  {TILT_E, TILT_E, TILT_E,     TILT_SB,                        TILT_S(UpIncreasing, Increase),   TILT_S(DownIncreasing, Increase),
                               TILT_SB,                        TILT_S(UpIncreasing, Increase),   TILT_SB,
                               TILT_SB,                        TILT_SB,                          TILT_S(DownIncreasing, Increase)},
  /* up, increasing */
  {TILT_E, TILT_E, TILT_E,     TILT_S(UpDecreasing, Decrease), TILT_S(UpIncreasing, Increase),   TILT_S(UpDecreasing, Decrease),
                               TILT_S(UpDecreasing, Decrease), TILT_S(UpIncreasing, Increase),   TILT_S(UpDecreasing, Decrease),
                               TILT_SB,                        TILT_SB,                          TILT_SB},
  /* up, constant */
  {TILT_E, TILT_E, TILT_E,     TILT_S(UpDecreasing, Decrease), TILT_S(UpConstant, Hold),         TILT_S(UpDecreasing, Decrease),
                               TILT_S(UpDecreasing, Decrease), TILT_S(UpConstant, Hold),         TILT_S(UpDecreasing, Decrease),
                               TILT_SB,                        TILT_SB,                          TILT_SB},
  /* up, decreasing */
  {TILT_E, TILT_E, TILT_E,     TILT_S(UpDecreasing, Decrease), TILT_S(UpIncreasing, Increase),   TILT_S(UpDecreasing, Decrease),
                               TILT_S(UpDecreasing, Decrease), TILT_S(UpIncreasing, Increase),   TILT_S(UpDecreasing, Decrease),
                               TILT_SB,                        TILT_SB,                          TILT_SB},
  /* down, increasing */
  {TILT_E, TILT_E, TILT_E,     TILT_S(DownDecreasing, Decrease), TILT_S(DownDecreasing, Decrease), TILT_S(DownIncreasing, Increase),
                               TILT_SB,                          TILT_SB,                          TILT_SB,
                               TILT_S(DownDecreasing, Decrease), TILT_S(DownDecreasing, Decrease), TILT_S(DownIncreasing, Increase)},
  /* down, constant */
  {TILT_E, TILT_E, TILT_E,     TILT_S(DownDecreasing, Decrease), TILT_S(DownDecreasing, Decrease), TILT_S(DownConstant, Hold),
                               TILT_SB,                          TILT_SB,                          TILT_SB,
                               TILT_S(DownDecreasing, Decrease), TILT_S(DownDecreasing, Decrease), TILT_S(DownConstant, Hold)},
  /* down, decreasing */
  {TILT_E, TILT_E, TILT_E,     TILT_S(DownDecreasing, Decrease), TILT_S(DownDecreasing, Decrease), TILT_S(DownIncreasing, Increase),
                               TILT_SB,                          TILT_SB,                          TILT_SB,
                               TILT_S(DownDecreasing, Decrease), TILT_S(DownDecreasing, Decrease), TILT_S(DownIncreasing, Increase)},
  /* emergency */
  {TILT_E, TILT_E, TILT_E,     TILT_E, TILT_E, TILT_E,
                               TILT_E, TILT_E, TILT_E,
                               TILT_E, TILT_E, TILT_E},
};
// clang-format on
#undef TILT_SB
#undef TILT_E
#undef TILT_S

/// The status LED's blink code: half a blink period in cycles (the LED toggles every that many
/// cycles). Stand-by 0.5 Hz, moving 1 Hz, emergency 2 / 4 / 8 Hz by fault.
inline uint16_t tiltBlinkHalfPeriod(uint8_t state, uint8_t fault) {
  if (state == kEmergency) {
    switch (fault) {
      case kFaultBothLimits:
        return 500;  // 2 Hz
      case kFaultBothDirections:
        return 250;  // 4 Hz
      case kFaultRestart:
        return 63;  // 16 Hz
      default:
        return 125;  // 8 Hz: a stuck limit switch
    }
  }
  return state == kStandBy ? 2000 : 1000;  // 0.5 Hz, 1 Hz (at 2 kHz)
}

/// +1 for the states that raise the table, -1 for those that lower it, 0 otherwise.
inline int8_t tiltDirection(uint8_t state) {
  if (state >= kUpIncreasing && state <= kUpDecreasing) return 1;
  if (state >= kDownIncreasing && state <= kDownDecreasing) return -1;
  return 0;
}

// ---------------------------------------------------------------------------------------------
/// The drive's state machine.
class TiltCore {
 public:
  TiltCore() { boot(defaultTiltConfig()); }

  /// Power-up and the reset microswitch: stand-by, direction WAIT, duty 0, no fault, the
  /// selector not yet seen released.
  void boot(const TiltConfig& cfg) {
    cfg_ = cfg;
    armed_ = false;
    state_ = kStandBy;
    fault_ = kFaultNone;
    duty_ = 0;
    away_ticks_ = 0;
    blink_count_ = 0;
    blink_half_ = tiltBlinkHalfPeriod(kStandBy, kFaultNone);
    led_ = true;
  }

  /// A restart that was not the reset switch (watchdog, brown-out): the drive may have been in
  /// emergency before it, so it starts there; only the reset switch (boot()) leaves it.
  void bootAfterFault(const TiltConfig& cfg) {
    boot(cfg);
    state_ = kEmergency;
    fault_ = kFaultRestart;
    blink_half_ = tiltBlinkHalfPeriod(kEmergency, kFaultRestart);
  }

  /// One cycle: the checks, the table's cell, the duty's ramp, the limit-release count, the LED.
  void tick(const TiltInputs& sampled) {
    // Until the selector has been seen released since boot, a single held direction is no
    // command (both at once stay the inconsistent-inputs emergency).
    TiltInputs in = sampled;
    if (!armed_) {
      if (!in.up && !in.down)
        armed_ = true;
      else if (!(in.up && in.down))
        in.up = in.down = false;
    }
    const bool stuck = away_ticks_ >= cfg_.release_ticks;
    const uint8_t sym = tiltSymbol(in, stuck);
    const TiltCell cell = kTiltTable[state_][sym];
    if (cell.next == kEmergency && state_ != kEmergency) {
      fault_ = sym == kSymBothLimits       ? kFaultBothLimits
               : sym == kSymBothDirections ? kFaultBothDirections
                                           : kFaultLimitStuck;
    }
    uint8_t next = cell.next;
    switch (cell.action) {
      case kZero:
        duty_ = 0;
        break;
      case kIncrease:
        if (duty_ < cfg_.duty_full) ++duty_;
        if (duty_ >= cfg_.duty_full) next = next == kUpIncreasing ? kUpConstant : kDownConstant;
        break;
      case kDecrease:
        if (duty_ > 0) --duty_;
        if (duty_ == 0) next = kStandBy;
        break;
      default:
        break;  // hold
    }
    state_ = next;
    // The limit-release check: cycles driven away from a pressed switch, until it releases.
    const int8_t dir = tiltDirection(state_);
    const bool behind = (dir > 0 && in.limit0) || (dir < 0 && in.limit60);
    // One departure at a time: back in stand-by (a short jog that ended) the count starts again.
    if ((!in.limit0 && !in.limit60) || state_ == kStandBy)
      away_ticks_ = 0;
    else if (behind && away_ticks_ < 0xFFFF)
      ++away_ticks_;
    // The blink code; a new code starts with the LED on.
    const uint16_t half = tiltBlinkHalfPeriod(state_, fault_);
    if (half != blink_half_) {
      blink_half_ = half;
      blink_count_ = 0;
      led_ = true;
    } else if (++blink_count_ >= half) {
      blink_count_ = 0;
      led_ = !led_;
    }
  }

  uint8_t state() const { return state_; }
  uint8_t fault() const { return fault_; }
  /// Duty in counts of duty_full, without sign.
  uint16_t duty() const { return duty_; }
  /// CTRL_A (raises the table) and CTRL_B (lowers it): the duty on one of them, 0 on the other.
  uint16_t ctrlA() const { return tiltDirection(state_) > 0 ? duty_ : 0; }
  uint16_t ctrlB() const { return tiltDirection(state_) < 0 ? duty_ : 0; }
  bool led() const { return led_; }
  /// The selector has been seen released since boot: commands move the table.
  bool armed() const { return armed_; }
  /// Cycles driven away from a limit switch that is still pressed.
  uint16_t awayTicks() const { return away_ticks_; }
  const TiltConfig& config() const { return cfg_; }

 private:
  TiltConfig cfg_;
  uint8_t state_, fault_;
  uint16_t duty_, away_ticks_, blink_count_, blink_half_;
  bool led_, armed_;
};

/// One cycle of the firmware on any hardware layer: sample, step, outputs, watchdog.
template <class Hardware>
inline void runTiltCycle(TiltCore& core, Hardware& hw) {
  TiltInputs in;
  hw.sample(in);
  core.tick(in);
  hw.setBridge(core.ctrlA(), core.ctrlB());
  hw.setLed(core.led());
  hw.kickWatchdog();
}

}  // namespace tilt

#endif  // TILT_CORE_HPP
