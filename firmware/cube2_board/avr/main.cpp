// CUBE^2 board firmware, the ATmega2560 hardware layer (Arduino Mega 2560, 16 MHz) around the
// portable core (../board_core.hpp). Pins and build: docs/drives.md "Serial board (CUBE²)".
//
//   PWM, 20 kHz fast PWM (timers 1, 3, 4, 5; TOP = ICRn = 799), two per L298N channel
//   (IN1 winds in, IN2 pays out; the other input held low: slow decay, duty 0 shorts the motor):
//     ch0 IN1 OC1A PB5 D11   IN2 OC1B PB6 D12      ch3 IN1 OC4A PH3 D6    IN2 OC4B PH4 D7
//     ch1 IN1 OC1C PB7 D13   IN2 OC3A PE3 D5       ch4 IN1 OC4C PH5 D8    IN2 OC5A PL3 D46
//     ch2 IN1 OC3B PE4 D2    IN2 OC3C PE5 D3       ch5 IN1 OC5B PL4 D45   IN2 OC5C PL5 D44
//   Bridge enables ENA/ENB of the three L298N: PA0..PA5 (D22..D27), high once initialised
//   (10 kOhm pull-downs keep the bridges off until then).
//   Encoders A/B: ch0..3 on PK0..PK7 (A8..A15, PCINT16..23), ch4..5 on PB0..PB3 (D53..D50,
//   PCINT0..3); channel i: A on the even pin, B on the odd one.
//   Current sense (L298N SENSE, 0.5 Ohm): ADC0..ADC5 (A0..A5), 2.56 V reference: 5 mA a code.
//   Emergency stop: PC0 (D37), pull-up, normally-closed contact to GND (open or cut: stop).
//   Limit inputs 1..6: PC1..PC6 (D36..D31), pull-up, contact to GND when tripped.
//   Status LED: PA7 (D29). UART0 (D0/D1, the USB bridge): 1,000,000 baud, 8N1.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>

#include "avr_startup.hpp"
#include "board_core.hpp"

namespace {

cube2::BoardCore core;
cube2::Encoders encoders;

// Millisecond clock (timer 0, CTC at 1 kHz: 16 MHz / 64 / 250).
volatile uint32_t ms_ticks = 0;
ISR(TIMER0_COMPA_vect) {
  ++ms_ticks;
}

uint32_t last_micros = 0;  // main loop only
uint32_t micros() {
  const uint8_t sreg = SREG;
  cli();
  uint32_t m = ms_ticks;
  uint8_t t = TCNT0;
  if ((TIFR0 & _BV(OCF0A)) && t < 249) ++m;  // the compare happened, its interrupt pending
  SREG = sreg;
  uint32_t us = m * 1000u + static_cast<uint32_t>(t) * 4u;
  // Never backwards (a counter read just past its wrap before the flag shows, as simavr can
  // present it): the tick schedule and the host-silence clock depend on it.
  if (static_cast<int32_t>(us - last_micros) < 0) us = last_micros;
  last_micros = us;
  return us;
}

// UART0 receive ring.
const uint8_t kRxSize = 128;  // a power of two
volatile uint8_t rx_buf[kRxSize];
volatile uint8_t rx_head = 0, rx_tail = 0;
volatile bool rx_overflow = false;
ISR(USART0_RX_vect) {
  const uint8_t b = UDR0;
  const uint8_t next = static_cast<uint8_t>((rx_head + 1) & (kRxSize - 1));
  if (next == rx_tail) {
    rx_overflow = true;
    return;
  }
  rx_buf[rx_head] = b;
  rx_head = next;
}
// UART0 transmitter: straight from the core's ring, a byte whenever the data register is empty
// (double-buffered: the next byte waits while one shifts out, no gap between them); the
// interrupt switches itself off when the ring is empty.
ISR(USART0_UDRE_vect) {
  uint8_t b;
  if (core.txPop(b))
    UDR0 = b;
  else
    UCSR0B &= static_cast<uint8_t>(~_BV(UDRIE0));
}

// Encoders.
ISR(PCINT2_vect) {  // port K: channels 0..3
  const uint8_t k = PINK;
  for (uint8_t i = 0; i < 4; ++i) {
    const uint8_t a = (k >> (2 * i)) & 1u, b = (k >> (2 * i + 1)) & 1u;
    encoders.update(i, static_cast<uint8_t>((a << 1) | b));
  }
}
ISR(PCINT0_vect) {  // port B: channels 4..5
  const uint8_t p = PINB;
  for (uint8_t i = 0; i < 2; ++i) {
    const uint8_t a = (p >> (2 * i)) & 1u, b = (p >> (2 * i + 1)) & 1u;
    encoders.update(static_cast<uint8_t>(4 + i), static_cast<uint8_t>((a << 1) | b));
  }
}

// Current sense: the ADC converts channels 0..5 round-robin, one interrupt per conversion.
volatile uint16_t adc_code[cube2::kChannels];
volatile uint8_t adc_channel = 0;
ISR(ADC_vect) {
  adc_code[adc_channel] = ADC;
  const uint8_t next = static_cast<uint8_t>(adc_channel + 1);  // no division in an ISR
  adc_channel = next < cube2::kChannels ? next : 0;
  ADMUX = static_cast<uint8_t>(_BV(REFS1) | _BV(REFS0) | adc_channel);  // 2.56 V
  ADCSRA |= _BV(ADSC);
}

volatile uint16_t* const kOcr[12] = {&OCR1A, &OCR1B, &OCR1C, &OCR3A, &OCR3B, &OCR3C,
                                     &OCR4A, &OCR4B, &OCR4C, &OCR5A, &OCR5B, &OCR5C};
volatile uint8_t* const kTccrA[4] = {&TCCR1A, &TCCR3A, &TCCR4A, &TCCR5A};

/// Output j (kOcr's order) at compare value a. At 0 the pin leaves the timer for its PORT bit
/// (low): in fast PWM a compare of 0 still gives a one-clock spike every period.
void setOutput(uint8_t j, uint16_t a) {
  volatile uint8_t& tccr = *kTccrA[j / 3];
  const uint8_t com = static_cast<uint8_t>(_BV(7 - 2 * (j % 3)));  // COMnA1, COMnB1, COMnC1
  *kOcr[j] = a;
  if (a == 0)
    tccr &= static_cast<uint8_t>(~com);
  else
    tccr |= com;
}

struct AvrHardware {
  int16_t level[cube2::kChannels] = {0, 0, 0, 0, 0, 0};

  uint32_t micros() { return ::micros(); }
  bool uartRead(uint8_t& b) {
    if (rx_head == rx_tail) return false;
    b = rx_buf[rx_tail];
    rx_tail = static_cast<uint8_t>((rx_tail + 1) & (kRxSize - 1));
    return true;
  }
  void uartKick() { UCSR0B |= _BV(UDRIE0); }  // main loop only: no race on UCSR0B
  void sample(cube2::TickInputs& in) {
    in.now_us = ::micros();
    cli();
    for (uint8_t i = 0; i < cube2::kChannels; ++i) in.counts[i] = encoders.count(i);
    in.encoder_errors = encoders.takeErrors();
    uint16_t code[cube2::kChannels];
    for (uint8_t i = 0; i < cube2::kChannels; ++i) code[i] = adc_code[i];
    sei();
    for (uint8_t i = 0; i < cube2::kChannels; ++i) {
      // The sense resistor sees the magnitude; the sign is the drive's direction.
      const int32_t ma = static_cast<int32_t>(code[i]) * 5;
      in.current_ma[i] = static_cast<int16_t>(level[i] < 0 ? -ma : ma);
    }
    const uint8_t c = PINC;
    in.estop_open = (c & _BV(PC0)) != 0;
    in.limits = static_cast<uint8_t>((~c >> 1) & 0x3Fu);
    in.rx_overflow = rx_overflow;
    rx_overflow = false;
  }
  void setPwm(const int16_t* v) {
    for (uint8_t i = 0; i < cube2::kChannels; ++i) {
      level[i] = v[i];
      const uint16_t a = static_cast<uint16_t>(v[i] < 0 ? -v[i] : v[i]);
      setOutput(static_cast<uint8_t>(2 * i), v[i] > 0 ? a : 0);      // IN1: wind in
      setOutput(static_cast<uint8_t>(2 * i + 1), v[i] < 0 ? a : 0);  // IN2: pay out
    }
    // The LED while running; the bridge enables off in the safe state, a second path to the
    // motors' stop besides the zero PWM (ready keeps them on: IN1 = IN2 low brakes the motors).
    const uint8_t st = core.state();
    if (st == cube2::proto::kStateRunning)
      PORTA |= _BV(PA7);
    else
      PORTA &= static_cast<uint8_t>(~_BV(PA7));
    if (st == cube2::proto::kStateSafe)
      PORTA &= static_cast<uint8_t>(~0x3Fu);
    else
      PORTA |= 0x3F;
  }
  void kickWatchdog() { wdt_reset(); }
};

void setupPwmTimer(volatile uint8_t& tccra, volatile uint8_t& tccrb, volatile uint16_t& icr,
                   uint16_t top) {
  // Mode 14: fast PWM, TOP = ICRn (f = 16 MHz / (TOP + 1) = 20 kHz), no prescaler; the
  // outputs are connected (non-inverting) by setOutput when their duty is not 0.
  tccra = _BV(WGM11);
  tccrb = _BV(WGM13) | _BV(WGM12) | _BV(CS10);
  icr = top;
}

void setup(const cube2::BoardConfig& cfg) {
  // The timers, every compare at 0 (outputs low), then the pins as outputs.
  setupPwmTimer(TCCR1A, TCCR1B, ICR1, cfg.pwm_top);
  setupPwmTimer(TCCR3A, TCCR3B, ICR3, cfg.pwm_top);
  setupPwmTimer(TCCR4A, TCCR4B, ICR4, cfg.pwm_top);
  setupPwmTimer(TCCR5A, TCCR5B, ICR5, cfg.pwm_top);
  for (uint8_t i = 0; i < 12; ++i) setOutput(i, 0);
  DDRB |= _BV(PB5) | _BV(PB6) | _BV(PB7);
  DDRE |= _BV(PE3) | _BV(PE4) | _BV(PE5);
  DDRH |= _BV(PH3) | _BV(PH4) | _BV(PH5);
  DDRL |= _BV(PL3) | _BV(PL4) | _BV(PL5);
  // Bridge enables and the LED.
  DDRA |= 0x3F | _BV(PA7);
  PORTA |= 0x3F;
  // Inputs with pull-ups: encoders (the encoders' open-collector outputs), e-stop, limits.
  DDRK = 0;
  PORTK = 0xFF;
  DDRB &= static_cast<uint8_t>(~0x0F);
  PORTB |= 0x0F;
  DDRC &= static_cast<uint8_t>(~0x7F);
  PORTC |= 0x7F;
  // Encoder interrupts on every edge.
  PCMSK2 = 0xFF;
  PCMSK0 = 0x0F;
  PCICR = _BV(PCIE2) | _BV(PCIE0);
  const uint8_t k = PINK, b = PINB;
  for (uint8_t i = 0; i < 4; ++i)
    encoders.init(i,
                  static_cast<uint8_t>((((k >> (2 * i)) & 1u) << 1) | ((k >> (2 * i + 1)) & 1u)));
  for (uint8_t i = 0; i < 2; ++i)
    encoders.init(static_cast<uint8_t>(4 + i),
                  static_cast<uint8_t>((((b >> (2 * i)) & 1u) << 1) | ((b >> (2 * i + 1)) & 1u)));
  // Millisecond clock.
  TCCR0A = _BV(WGM01);
  TCCR0B = _BV(CS01) | _BV(CS00);
  OCR0A = 249;
  TIMSK0 = _BV(OCIE0A);
  // ADC: 125 kHz (prescaler 128), interrupt per conversion, channel 0 first.
  ADMUX = _BV(REFS1) | _BV(REFS0);
  ADCSRA = _BV(ADEN) | _BV(ADIE) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0);
  ADCSRA |= _BV(ADSC);
  // UART0 at 1 Mbaud: U2X, UBRR = 16 MHz / (8 * 1e6) - 1 = 1.
  UCSR0A = _BV(U2X0);
  UBRR0 = 1;
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

}  // namespace

int main() {
  const cube2::BoardConfig cfg = cube2::defaultBoardConfig();
  setup(cfg);
  AvrHardware hw;
  sei();
  core.boot(cfg, micros(), (avr_reset_cause & _BV(WDRF)) != 0);
  wdt_enable(WDTO_60MS);
  // A busy loop: the tick is taken within a pass of it (a few microseconds) of being due. (Idle
  // sleep between interrupts would wake on the millisecond clock just before the tick is due and
  // take it only at the next interrupt.)
  for (;;) cube2::pollBoard(core, hw);
}
