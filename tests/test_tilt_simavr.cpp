// Sophia-3's tilt drive firmware as built for the ATmega328P (firmware/tilt_drive/avr/), run in
// simavr (firmware/tilt_drive/simavr/tilt_avr.hpp) one firmware cycle at a time, its inputs on
// the pins in their own polarity: the timers as set, the trapezoid's ramp (1 s to full duty), a
// reversal during a ramp, the stop at a limit switch, the emergencies of inconsistent inputs,
// the blink codes, a selector held at power-up, and the drive on the simulated table
// (firmware/tilt_drive/sim/). Every cycle of every test is compared with the host's build of
// the same core (tilt_core.hpp) fed the same inputs: state, fault, duty, CTRL_A, CTRL_B and LED
// must be the same. Skipped, saying why, only when simavr or avr-g++ was not found.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../firmware/tilt_drive/sim/sim_table.hpp"
#include "../firmware/tilt_drive/tilt_core.hpp"
#if CABLEKIT_HAVE_TILT_SIMAVR
#include "tilt_avr.hpp"
#endif

namespace {

using namespace tilt;

#if CABLEKIT_HAVE_TILT_SIMAVR

const TiltInputs kNone{false, false, false, false}, kUp{false, false, true, false},
    kDown{false, false, false, true};

/// What one cycle left on the outputs and in the core.
struct Out {
  int state, fault, duty, a, b;
  bool led;
  bool operator==(const Out& o) const {
    return state == o.state && fault == o.fault && duty == o.duty && a == o.a && b == o.b &&
           led == o.led;
  }
};
std::string str(const Out& o) {
  return std::string("state ") + std::to_string(o.state) + " fault " + std::to_string(o.fault) +
         " duty " + std::to_string(o.duty) + " A " + std::to_string(o.a) + " B " +
         std::to_string(o.b) + " LED " + std::to_string(o.led ? 1 : 0);
}

/// The AVR image in simavr and the host's core, powered up with the same inputs and given the
/// same ones every cycle; `trace` keeps the AVR's outputs of every cycle.
struct Twin {
  TiltAvr avr;
  TiltCore host;
  std::vector<Out> trace;
  std::string mismatch;  ///< the first cycle where the two differ

  explicit Twin(const TiltInputs& power_up = kNone) : avr(TILT_DRIVE_ELF, power_up) {}
  /// One cycle of both; false (and `mismatch` said) when the AVR stopped or they differ.
  bool cycle(const TiltInputs& in) {
    if (!avr.cycle(in)) {
      mismatch =
          std::string("the AVR stopped or missed its cycle at ") + std::to_string(avr.sim().time());
      return false;
    }
    host.tick(in);
    const Out a{avr.state(), avr.fault(), avr.duty(), avr.ctrlA(), avr.ctrlB(), avr.led()};
    const Out h{host.state(), host.fault(), host.duty(), host.ctrlA(), host.ctrlB(), host.led()};
    trace.push_back(a);
    if (!(a == h)) {
      mismatch = std::string("cycle ") + std::to_string(trace.size() - 1) + ": AVR " + str(a) +
                 ", host " + str(h);
      return false;
    }
    return true;
  }
  bool run(const TiltInputs& in, int n) {
    for (int i = 0; i < n; ++i)
      if (!cycle(in)) return false;
    return true;
  }
  const Out& last() const { return trace.back(); }
  /// Cycles between the LED's toggles in trace[from, to).
  std::vector<int> toggleGaps(size_t from, size_t to) const {
    std::vector<int> gaps;
    size_t prev = 0;
    bool have = false;
    for (size_t i = from + 1; i < to && i < trace.size(); ++i)
      if (trace[i].led != trace[i - 1].led) {
        if (have) gaps.push_back(static_cast<int>(i - prev));
        prev = i;
        have = true;
      }
    return gaps;
  }
};

TEST(TiltSimavr, StartsInStandByWithItsTimersAndA2kHzCycle) {
  Twin t;
  // Timer 1: fast PWM mode 14 (WGM13:12 in TCCR1B, WGM11 in TCCR1A), no prescaler, TOP = ICR1 =
  // duty_full = 2000; the compare outputs off at zero duty; PB1, PB2, PB5 outputs.
  EXPECT_EQ(t.avr.sim().reg8(TiltAvr::kTccr1b), 0x19);
  EXPECT_EQ(t.avr.sim().reg8(TiltAvr::kTccr1a), 0x02);
  EXPECT_EQ(t.avr.sim().reg16(TiltAvr::kIcr1), 2000);
  EXPECT_EQ(t.avr.sim().reg8(TiltAvr::kDdrb) & 0x26, 0x26);
  // Power-up (not the watchdog): stand-by, no fault.
  EXPECT_EQ(t.avr.state(), kStandBy);
  EXPECT_EQ(t.avr.fault(), kFaultNone);
  // The pull-ups on, the pins' polarity: nothing pressed, nothing commanded reads PD2, PD3 low
  // and PD4, PD5 high.
  ASSERT_TRUE(t.cycle(kNone)) << t.mismatch;
  EXPECT_EQ(t.avr.sim().reg8(TiltAvr::kPind) & 0x3C, 0x30);
  // A cycle every 500 us of the AVR's time: 8000 CPU cycles at 16 MHz.
  const double t0 = t.avr.cycleTime();
  ASSERT_TRUE(t.run(kNone, 100)) << t.mismatch;
  EXPECT_NEAR(t.avr.cycleTime() - t0, 100 * 500e-6, 1e-7);
}

TEST(TiltSimavr, RampTakesOneSecondToFullDutyAndBack) {
  Twin t;
  ASSERT_TRUE(t.cycle(kNone)) << t.mismatch;
  const double t0 = t.avr.cycleTime();
  for (int k = 1; k <= 2000; ++k) {
    ASSERT_TRUE(t.cycle(kUp)) << t.mismatch;
    ASSERT_EQ(t.last().a, k) << "cycle " << k;  // one count a cycle
    ASSERT_EQ(t.last().b, 0);
    if (k == 1) {
      EXPECT_EQ(t.last().state, kUpIncreasing);
    }
  }
  EXPECT_EQ(t.last().state, kUpConstant);
  EXPECT_NEAR(t.avr.cycleTime() - t0, 1.0, 1e-6);  // full duty after 1 s of the AVR's time
  const size_t moving = t.trace.size();
  ASSERT_TRUE(t.run(kUp, 200)) << t.mismatch;
  EXPECT_EQ(t.last().a, 2000);
  for (int k = 1; k <= 2000; ++k) {
    ASSERT_TRUE(t.cycle(kNone)) << t.mismatch;
    ASSERT_EQ(t.last().a, 2000 - k) << "cycle " << k;
  }
  EXPECT_EQ(t.last().state, kStandBy);
  // Moving blinks at 1 Hz: a toggle every 1000 cycles (the code began with the first up cycle).
  const std::vector<int> gaps = t.toggleGaps(1, moving + 200);
  ASSERT_GE(gaps.size(), 1u);
  for (const int g : gaps) EXPECT_EQ(g, 1000);
}

TEST(TiltSimavr, ReversalDuringARampGoesThroughZeroFirst) {
  Twin t;
  ASSERT_TRUE(t.cycle(kNone)) << t.mismatch;
  ASSERT_TRUE(t.run(kUp, 600)) << t.mismatch;
  ASSERT_EQ(t.last().a, 600);
  for (int k = 1; k <= 600; ++k) {  // down commanded: the up duty falls first
    ASSERT_TRUE(t.cycle(kDown)) << t.mismatch;
    ASSERT_EQ(t.last().a, 600 - k);
    ASSERT_EQ(t.last().b, 0);
  }
  EXPECT_EQ(t.last().state, kStandBy);
  for (int k = 1; k <= 300; ++k) {
    ASSERT_TRUE(t.cycle(kDown)) << t.mismatch;
    ASSERT_EQ(t.last().b, k);
    ASSERT_EQ(t.last().a, 0);
  }
  EXPECT_EQ(t.last().state, kDownIncreasing);
  ASSERT_TRUE(t.run(kUp, 300)) << t.mismatch;  // up while ramping down: to zero, then up
  EXPECT_EQ(t.last().b, 0);
  ASSERT_TRUE(t.cycle(kUp)) << t.mismatch;
  EXPECT_EQ(t.last().a, 1);
  EXPECT_EQ(t.last().state, kUpIncreasing);
}

TEST(TiltSimavr, LimitSwitchStopsAtOnceAndAllowsOnlyTheOtherWay) {
  Twin t;
  ASSERT_TRUE(t.cycle(kNone)) << t.mismatch;
  ASSERT_TRUE(t.run(kUp, 400)) << t.mismatch;
  ASSERT_EQ(t.last().a, 400);
  const TiltInputs at60_up{false, true, true, false}, at60_down{false, true, false, true};
  ASSERT_TRUE(t.cycle(at60_up)) << t.mismatch;  // the 60 deg switch: zero at once, no ramp
  EXPECT_EQ(t.last().state, kStandBy);
  EXPECT_EQ(t.last().a, 0);
  // The compare output is disconnected (the pin held low), not just OCR1A zero.
  EXPECT_EQ(t.avr.sim().reg8(TiltAvr::kTccr1a) & (TiltAvr::kCom1a1 | TiltAvr::kCom1b1), 0);
  ASSERT_TRUE(t.run(at60_up, 200)) << t.mismatch;  // further up: ignored
  EXPECT_EQ(t.last().duty, 0);
  ASSERT_TRUE(t.cycle(at60_down)) << t.mismatch;  // away from it: allowed
  EXPECT_EQ(t.last().b, 1);
  EXPECT_EQ(t.last().state, kDownIncreasing);
}

TEST(TiltSimavr, InconsistentInputsAreEmergenciesWithTheirBlinkCodes) {
  struct Case {
    TiltInputs enter;
    int fault;
    int half;  ///< cycles between toggles: 2 Hz = 500, 4 Hz = 250
  };
  const Case cases[] = {{{true, true, false, false}, kFaultBothLimits, 500},
                        {{false, false, true, true}, kFaultBothDirections, 250}};
  for (const Case& c : cases) {
    Twin t;
    ASSERT_TRUE(t.cycle(kNone)) << t.mismatch;
    ASSERT_TRUE(t.run(kUp, 300)) << t.mismatch;
    ASSERT_TRUE(t.cycle(c.enter)) << t.mismatch;
    EXPECT_EQ(t.last().state, kEmergency);
    EXPECT_EQ(t.last().fault, c.fault);
    EXPECT_EQ(t.last().a + t.last().b, 0);
    EXPECT_TRUE(t.last().led);  // a new code starts with the LED on
    const size_t from = t.trace.size() - 1;
    // Every input afterwards: still emergency, the first fault kept, outputs off.
    for (int bits = 0; bits < 16; ++bits) {
      const TiltInputs in{(bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0, (bits & 8) != 0};
      ASSERT_TRUE(t.run(in, 100)) << t.mismatch;
      EXPECT_EQ(t.last().state, kEmergency) << bits;
      EXPECT_EQ(t.last().a + t.last().b, 0) << bits;
    }
    EXPECT_EQ(t.last().fault, c.fault);
    const std::vector<int> gaps = t.toggleGaps(from, t.trace.size());
    ASSERT_GE(gaps.size(), 2u);
    for (const int g : gaps) EXPECT_EQ(g, c.half);
  }
}

TEST(TiltSimavr, SelectorHeldAtPowerUpMovesNothingUntilReleased) {
  for (const TiltInputs held : {kUp, kDown}) {
    Twin t(held);  // the selector already held when the drive powers up
    ASSERT_TRUE(t.run(held, 2500)) << t.mismatch;
    for (const Out& o : t.trace) ASSERT_EQ(o.a + o.b + o.duty, 0);
    EXPECT_EQ(t.last().state, kStandBy);
    // Stand-by blinks at 0.5 Hz: the LED on from boot, its first toggle at cycle 2000.
    const std::vector<int> gaps = t.toggleGaps(0, t.trace.size());
    EXPECT_TRUE(gaps.empty());
    EXPECT_TRUE(t.trace[1998].led);
    EXPECT_FALSE(t.trace[1999].led);
    ASSERT_TRUE(t.cycle(kNone)) << t.mismatch;  // released once
    ASSERT_TRUE(t.cycle(held)) << t.mismatch;
    EXPECT_EQ(held.up ? t.last().a : t.last().b, 1);
    EXPECT_EQ(t.last().state, held.up ? kUpIncreasing : kDownIncreasing);
  }
}

TEST(TiltSimavr, OnTheSimulatedTableLikeTheHostCore) {
  // The AVR and the host's core each move a simulated table from 55 deg: up into the 60 deg
  // switch, held there, then down and a reversal up during the ramp. Their tables' switches are
  // their inputs. The same outputs every cycle give the same table motion, to the bit.
  Twin t;
  const TableParams p;
  SimTable avr_table(p, 55 * kDeg), host_table(p, 55 * kDeg);
  const double dt = 500e-6;
  int stopped_at = -1;
  bool released60 = false;
  double held_at = 0;
  for (int k = 0; k < 7000; ++k) {
    const bool up = (k >= 1 && k < 3500) || k >= 5200, down = k >= 3500 && k < 5200;
    const TiltInputs in{avr_table.limitLow(), avr_table.limitHigh(), up, down};
    ASSERT_EQ(host_table.limitHigh(), avr_table.limitHigh()) << k;
    ASSERT_TRUE(t.cycle(in)) << t.mismatch;
    avr_table.step((t.avr.ctrlA() - static_cast<double>(t.avr.ctrlB())) / 2000.0, dt);
    host_table.step((t.host.ctrlA() - static_cast<double>(t.host.ctrlB())) / 2000.0, dt);
    ASSERT_EQ(avr_table.angle(), host_table.angle()) << k;
    if (stopped_at < 0 && in.limit60) stopped_at = k;
    if (k == 3499) held_at = avr_table.angle();
    if (stopped_at >= 0 && down && !in.limit60) released60 = true;
  }
  // It reached the switch and stopped there, up held: no duty until down.
  ASSERT_GT(stopped_at, 0);
  EXPECT_EQ(t.trace[stopped_at].duty, 0);
  EXPECT_EQ(t.trace[3499].duty, 0);
  EXPECT_GE(held_at, p.limit_high);  // stopped on the switch, short of the mechanical stop
  EXPECT_LT(held_at, p.stop_high);
  EXPECT_TRUE(released60);
  // The reversal at 5200 ramped the down duty through zero before going up.
  EXPECT_GT(t.trace[5199].b, 0);
  EXPECT_EQ(t.last().state, kUpIncreasing);
  EXPECT_EQ(t.last().fault, kFaultNone);
}

#else

TEST(TiltSimavr, SkippedWithoutSimavr) {
  GTEST_SKIP() << "tilt drive simavr test skipped: simavr or avr-g++ was not found at configure "
                  "time (scripts/install-deps.sh installs gcc-avr avr-libc simavr libsimavr-dev)";
}

#endif

}  // namespace
