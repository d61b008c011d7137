// The portable core of Sophia-3's table tilt drive (firmware/tilt_drive/tilt_core.hpp) against
// the thesis's rules (5.5) written out here independently of the core's table: every state x
// every input combination, first cell by cell, then through the running machine; the
// trapezoid's ramps and reversals, the limit-release check, the blink codes, the reset.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstdint>
#include <string>

#include "../firmware/tilt_drive/tilt_core.hpp"

namespace {

using namespace tilt;

/// What the thesis's rules (5.5) say one cycle does: the next state and the duty's change.
struct Expected {
  int next;
  int action;
  int fault;  ///< the fault of an entry into emergency
};

int phaseOf(int s) {  // 0 increasing, 1 constant, 2 decreasing
  return (s - kUpIncreasing) % 3;
}
int dirOf(int s) {
  if (s == kUpIncreasing || s == kUpConstant || s == kUpDecreasing) return 1;
  if (s == kDownIncreasing || s == kDownConstant || s == kDownDecreasing) return -1;
  return 0;
}
int stateOf(int dir, int phase) {
  return (dir > 0 ? kUpIncreasing : kDownIncreasing) + phase;
}

/// The rules, in the order of the thesis's checks: emergency conditions (an emergency is left
/// only by the reset), the dead points, then the status selection of the trapezoid.
Expected rule(int state, bool l0, bool l60, bool up, bool down, bool stuck) {
  if (state == kEmergency) return {kEmergency, kZero, kFaultNone};
  if (l0 && l60) return {kEmergency, kZero, kFaultBothLimits};
  if (up && down) return {kEmergency, kZero, kFaultBothDirections};
  if (stuck) return {kEmergency, kZero, kFaultLimitStuck};
  const int dir = dirOf(state);
  if ((dir > 0 && l60) || (dir < 0 && l0)) return {kStandBy, kZero, kFaultNone};  // dead point
  const int want = (up && !l60) ? 1 : ((down && !l0) ? -1 : 0);  // into a limit: ignored
  if (state == kStandBy) {
    if (want == 0) return {kStandBy, kZero, kFaultNone};
    return {stateOf(want, 0), kIncrease, kFaultNone};
  }
  if (want == dir) {
    if (phaseOf(state) == 1) return {state, kHold, kFaultNone};
    return {stateOf(dir, 0), kIncrease, kFaultNone};
  }
  return {stateOf(dir, 2), kDecrease, kFaultNone};  // released or reversed: down through zero
}

TiltInputs inputs(int bits) {
  return {(bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0, (bits & 8) != 0};
}
std::string name(int state, int bits, bool stuck) {
  return fmt::format("state {} limit0 {} limit60 {} up {} down {} stuck {}", state, bits & 1,
                     (bits >> 1) & 1, (bits >> 2) & 1, (bits >> 3) & 1, stuck ? 1 : 0);
}

TEST(TiltCore, TableCellsFollowTheThesisRules) {
  int cells = 0;
  for (int s = 0; s < kTiltStates; ++s)
    for (int bits = 0; bits < 16; ++bits)
      for (int stuck = 0; stuck < 2; ++stuck) {
        const Expected e = rule(s, bits & 1, bits & 2, bits & 4, bits & 8, stuck);
        const TiltCell c = kTiltTable[s][tiltSymbol(inputs(bits), stuck != 0)];
        EXPECT_EQ(c.next, e.next) << name(s, bits, stuck);
        EXPECT_EQ(c.action, e.action) << name(s, bits, stuck);
        ++cells;
      }
  EXPECT_EQ(cells, 8 * 16 * 2);
}

constexpr std::uint16_t kRelease = 50;  // a short limit-release check for the prepared states
constexpr int kMid = 700;               // the duty of a prepared ramp: far from 0 and full

TiltConfig testConfig() {
  TiltConfig c = defaultTiltConfig();
  c.release_ticks = kRelease;
  return c;
}

void run(TiltCore& core, TiltInputs in, int ticks) {
  for (int i = 0; i < ticks; ++i) core.tick(in);
}

/// A core after boot that has seen the selector released once (a held selector at power-up
/// moves nothing: PowerUpWithTheSelectorHeldMovesNothingUntilReleased).
TiltCore ready(const TiltConfig& c = defaultTiltConfig()) {
  TiltCore core;
  core.boot(c);
  core.tick({false, false, false, false});
  return core;
}

/// A core brought into `state` by a sequence of inputs; with `stuck`, the switch behind the
/// table is pressed for the last release time of it, so the check runs out at the next cycle.
TiltCore prepared(int state, bool stuck) {
  TiltCore core = ready(testConfig());
  const int dir = dirOf(state);
  const int full = core.config().duty_full;
  struct Step {
    bool command;  // the state's direction commanded (else the selector in the middle)
    int ticks;
  };
  Step steps[2] = {{true, 0}, {false, 0}};
  if (state == kEmergency) run(core, {false, false, true, true}, 1);
  if (dir != 0) steps[0].ticks = phaseOf(state) == 0 ? kMid : full;
  if (dir != 0 && phaseOf(state) == 2) steps[1].ticks = full - kMid;
  const int last = steps[1].ticks > 0 ? 1 : 0;
  for (int k = 0; k < 2; ++k) {
    const bool c = steps[k].command;
    const TiltInputs free{false, false, c && dir > 0, c && dir < 0};
    const TiltInputs behind{dir > 0, dir < 0, free.up, free.down};
    const int pressed = (stuck && k == last) ? kRelease : 0;
    run(core, free, steps[k].ticks - pressed);
    run(core, behind, pressed);
  }
  if (stuck && core.awayTicks() != kRelease) {
    ADD_FAILURE() << "could not prepare state " << state << " with a stuck switch";
  }
  return core;
}

TEST(TiltCore, EveryStateTimesEveryInputThroughTheMachine) {
  int cases = 0;
  for (int s = 0; s < kTiltStates; ++s)
    for (int stuck = 0; stuck < 2; ++stuck) {
      // A stand-by or emergency with the release check run out is unreachable (the count only
      // grows while driving); the table itself is checked for them above.
      if (stuck && dirOf(s) == 0) continue;
      for (int bits = 0; bits < 16; ++bits) {
        TiltCore core = prepared(s, stuck != 0);
        ASSERT_EQ(core.state(), s) << name(s, bits, stuck);
        const int before = core.duty();
        const Expected e = rule(s, bits & 1, bits & 2, bits & 4, bits & 8, stuck);
        core.tick(inputs(bits));
        int duty = before;
        if (e.action == kZero) duty = 0;
        if (e.action == kIncrease) duty = before + 1;
        if (e.action == kDecrease) duty = before - 1;
        EXPECT_EQ(core.state(), e.next) << name(s, bits, stuck);
        EXPECT_EQ(core.duty(), duty) << name(s, bits, stuck);
        const int dir = dirOf(e.next);
        EXPECT_EQ(core.ctrlA(), dir > 0 ? duty : 0) << name(s, bits, stuck);
        EXPECT_EQ(core.ctrlB(), dir < 0 ? duty : 0) << name(s, bits, stuck);
        if (s != kEmergency && e.next == kEmergency) {
          EXPECT_EQ(core.fault(), e.fault) << name(s, bits, stuck);
        }
        ++cases;
      }
    }
  EXPECT_EQ(cases, (8 + 6) * 16);
}

TEST(TiltCore, RampTakesOneSecondToFullDutyAndBack) {
  TiltCore core = ready();  // the thesis's settings: 2 kHz, 1 s ramps
  const TiltConfig& c = core.config();
  ASSERT_EQ(c.tick_us, 500);
  const int ticks_per_second = 1000000 / c.tick_us;
  for (int k = 1; k <= ticks_per_second; ++k) {
    core.tick({false, false, true, false});
    ASSERT_EQ(core.ctrlA(), k * c.duty_full / ticks_per_second) << "cycle " << k;
    ASSERT_EQ(core.ctrlB(), 0);
  }
  EXPECT_EQ(core.state(), kUpConstant);
  EXPECT_EQ(core.ctrlA(), c.duty_full);
  run(core, {false, false, true, false}, 100);
  EXPECT_EQ(core.ctrlA(), c.duty_full);
  for (int k = 1; k <= ticks_per_second; ++k) {
    core.tick({false, false, false, false});
    ASSERT_EQ(core.ctrlA(), c.duty_full - k * c.duty_full / ticks_per_second) << "cycle " << k;
  }
  EXPECT_EQ(core.state(), kStandBy);
}

TEST(TiltCore, ReversalDuringARampGoesThroughZeroFirst) {
  TiltCore core = ready();
  run(core, {false, false, true, false}, 600);  // up to 30 % duty
  ASSERT_EQ(core.ctrlA(), 600);
  for (int k = 1; k <= 600; ++k) {
    core.tick({false, false, false, true});  // down commanded: the up duty falls first
    ASSERT_EQ(core.ctrlA(), 600 - k);
    ASSERT_EQ(core.ctrlB(), 0);
  }
  EXPECT_EQ(core.state(), kStandBy);
  for (int k = 1; k <= 300; ++k) {
    core.tick({false, false, false, true});
    ASSERT_EQ(core.ctrlB(), k);
    ASSERT_EQ(core.ctrlA(), 0);
  }
  EXPECT_EQ(core.state(), kDownIncreasing);
  // Up again while ramping down: the down duty falls to zero, then the up ramp starts.
  run(core, {false, false, true, false}, 300);
  EXPECT_EQ(core.ctrlB(), 0);
  core.tick({false, false, true, false});
  EXPECT_EQ(core.ctrlA(), 1);
}

TEST(TiltCore, DeadPointZeroesAtOnceAndAllowsOnlyTheOtherWay) {
  TiltCore core = ready();
  run(core, {false, false, true, false}, 3000);  // at full duty upwards
  ASSERT_EQ(core.ctrlA(), 2000);
  core.tick({false, true, true, false});  // the 60 deg switch
  EXPECT_EQ(core.state(), kStandBy);
  EXPECT_EQ(core.ctrlA(), 0);
  run(core, {false, true, true, false}, 100);  // up held: ignored
  EXPECT_EQ(core.duty(), 0);
  core.tick({false, true, false, true});  // down: allowed
  EXPECT_EQ(core.ctrlB(), 1);
}

TEST(TiltCore, LimitThatDoesNotReleaseInTimeIsAnEmergency) {
  const TiltConfig c = defaultTiltConfig();
  ASSERT_EQ(c.release_ticks, 4000);  // 2 s at 2 kHz
  TiltCore stuck = ready();
  run(stuck, {true, false, true, false}, c.release_ticks);  // leaving 0 deg, switch pressed
  EXPECT_EQ(stuck.state(), kUpConstant);
  stuck.tick({true, false, true, false});
  EXPECT_EQ(stuck.state(), kEmergency);
  EXPECT_EQ(stuck.fault(), kFaultLimitStuck);
  EXPECT_EQ(stuck.duty(), 0);
  // Released one cycle before the time runs out: normal.
  TiltCore fine = ready();
  run(fine, {true, false, true, false}, c.release_ticks - 1);
  run(fine, {false, false, true, false}, 2 * c.release_ticks);
  EXPECT_EQ(fine.state(), kUpConstant);
  // Leaving 60 deg downwards likewise.
  TiltCore top = ready();
  run(top, {false, true, false, true}, c.release_ticks + 1);
  EXPECT_EQ(top.fault(), kFaultLimitStuck);
}

/// Short jogs away from a pressed limit (each back to stand-by) are separate departures: their
/// cycles do not add up to a stuck switch, though together they exceed the release time.
TEST(TiltCore, ShortJogsAtALimitAreSeparateDepartures) {
  const TiltConfig c = defaultTiltConfig();
  TiltCore core = ready();
  long away = 0;
  for (int jog = 0; jog < 6; ++jog) {
    run(core, {true, false, true, false}, 600);    // 0.3 s up, the 0 deg switch still pressed
    run(core, {true, false, false, false}, 1000);  // let go: ramps down to stand-by
    ASSERT_EQ(core.state(), kStandBy) << "jog " << jog;
    away += 1200;
  }
  EXPECT_GT(away, c.release_ticks);
  EXPECT_NE(core.state(), kEmergency);
  EXPECT_EQ(core.fault(), 0);
}

/// A watchdog or brown-out restart starts in emergency (blinking 16 Hz), ignores commands and
/// leaves only by the reset switch's boot().
TEST(TiltCore, RestartByTheWatchdogStartsInEmergency) {
  const TiltConfig c = defaultTiltConfig();
  TiltCore core = ready();
  core.bootAfterFault(c);
  EXPECT_EQ(core.state(), kEmergency);
  EXPECT_EQ(core.fault(), kFaultRestart);
  run(core, {false, false, true, false}, 4000);  // up, commanded: ignored
  EXPECT_EQ(core.state(), kEmergency);
  EXPECT_EQ(core.duty(), 0);
  EXPECT_EQ(tiltBlinkHalfPeriod(kEmergency, kFaultRestart), 63);  // 2 kHz / (2 x 63): 16 Hz
  core.boot(c);
  core.tick({false, false, false, false});
  run(core, {false, false, true, false}, 10);
  EXPECT_EQ(core.state(), kUpIncreasing);
}

TEST(TiltCore, EmergencyIsLeftOnlyByTheReset) {
  TiltCore core = ready();
  run(core, {true, true, false, false}, 1);
  ASSERT_EQ(core.state(), kEmergency);
  EXPECT_EQ(core.fault(), kFaultBothLimits);
  for (int bits = 0; bits < 16; ++bits) {
    run(core, inputs(bits), 50);
    EXPECT_EQ(core.state(), kEmergency);
    EXPECT_EQ(core.fault(), kFaultBothLimits);  // the first cause stays
    EXPECT_EQ(core.ctrlA() + core.ctrlB(), 0);
  }
  core.boot(defaultTiltConfig());  // the reset microswitch
  EXPECT_EQ(core.state(), kStandBy);
  EXPECT_EQ(core.fault(), kFaultNone);
  core.tick({false, false, false, false});
  core.tick({false, false, true, false});
  EXPECT_EQ(core.ctrlA(), 1);
}

/// After power-up or the reset a selector already held (up, down, through a reset during a
/// motion) moves nothing, for as long as it is held; released once, it commands as usual. Both
/// held at power-up are still the inconsistent-inputs emergency.
TEST(TiltCore, PowerUpWithTheSelectorHeldMovesNothingUntilReleased) {
  const TiltInputs none{false, false, false, false}, up{false, false, true, false},
      down{false, false, false, true};
  for (const TiltInputs held : {up, down}) {
    TiltCore core;
    EXPECT_FALSE(core.armed());
    for (int k = 0; k < 8000; ++k) {
      core.tick(held);
      ASSERT_EQ(core.state(), kStandBy) << k;
      ASSERT_EQ(core.ctrlA() + core.ctrlB(), 0) << k;
    }
    EXPECT_FALSE(core.armed());
    core.tick(none);  // released: from now on a command
    EXPECT_TRUE(core.armed());
    EXPECT_EQ(core.state(), kStandBy);
    core.tick(held);
    EXPECT_EQ(held.up ? core.ctrlA() : core.ctrlB(), 1);
    EXPECT_EQ(core.state(), held.up ? kUpIncreasing : kDownIncreasing);
  }
  // The reset switch pressed while the table moves up, the selector still held.
  TiltCore moving = ready();
  run(moving, up, 3000);
  ASSERT_EQ(moving.state(), kUpConstant);
  moving.boot(defaultTiltConfig());
  run(moving, up, 100);
  EXPECT_EQ(moving.state(), kStandBy);
  EXPECT_EQ(moving.duty(), 0);
  // Held at a limit (the switch behind the table): no departure counted, no stuck-switch fault.
  TiltCore at0;
  run(at0, {true, false, true, false}, 3 * defaultTiltConfig().release_ticks);
  EXPECT_EQ(at0.state(), kStandBy);
  EXPECT_EQ(at0.awayTicks(), 0);
  // Both held at power-up: emergency, as at any time.
  TiltCore both;
  both.tick({false, false, true, true});
  EXPECT_EQ(both.state(), kEmergency);
  EXPECT_EQ(both.fault(), kFaultBothDirections);
}

/// Frequency (Hz) of the LED's blinking, from its toggles over `ticks` cycles at 2 kHz.
double blinkHz(TiltCore& core, TiltInputs in, int ticks) {
  int toggles = 0;
  bool led = core.led();
  for (int i = 0; i < ticks; ++i) {
    core.tick(in);
    if (core.led() != led) ++toggles;
    led = core.led();
  }
  return toggles / 2.0 / (ticks / 2000.0);
}

TEST(TiltCore, BlinkCodesHaveTheirRates) {
  // docs/drives.md: stand-by 0.5 Hz, moving 1 Hz, both limits 2 Hz, both directions 4 Hz,
  // stuck switch 8 Hz. Counted over 8 s from the code's start (which begins with the LED on).
  struct Code {
    TiltInputs enter;
    TiltInputs hold;
    double hz;
  };
  const Code codes[] = {{{false, false, false, false}, {false, false, false, false}, 0.5},
                        {{false, false, true, false}, {false, false, true, false}, 1.0},
                        {{true, true, false, false}, {false, false, false, false}, 2.0},
                        {{false, false, true, true}, {false, false, false, false}, 4.0}};
  for (const Code& c : codes) {
    TiltCore core = ready();
    core.tick(c.enter);
    EXPECT_TRUE(core.led());
    EXPECT_DOUBLE_EQ(blinkHz(core, c.hold, 16000), c.hz);
  }
  TiltCore core = ready();
  run(core, {true, false, true, false}, 4001);
  ASSERT_EQ(core.fault(), kFaultLimitStuck);
  EXPECT_DOUBLE_EQ(blinkHz(core, {false, false, false, false}, 16000), 8.0);
}

}  // namespace
