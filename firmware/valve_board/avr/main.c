/* The valve board on an ATmega2560 (Arduino Mega 2560) at 16 MHz: the hardware side of
 * vb_hal (valve_board.h). Pins (Arduino Mega numbering; wiring in docs/bringup.md):
 *   UART0 (USB, pins 0/1)       the host link, VB_BAUD 8N1 (U2X)
 *   A0..A3                      MPX5100DP outputs, sPAM 1-3 and main tube (AVcc reference =
 *                               the sensors' supply, so the reading is ratiometric)
 *   fill valves  D11 D12 D13 D5 (OC1A OC1B OC1C OC3A)   20 kHz PWM into the valve drivers
 *   vent valves  D2  D3  D6  D7 (OC3B OC3C OC4A OC4B)
 * The valve drivers must hold their inputs low while the MCU is in reset (pull-downs), so a
 * reset board closes every valve; once running the firmware's watchdog vents the sPAMs.
 * The MCU's own watchdog (60 ms) resets it if the main loop ever stops. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>

#include "../valve_board.h"

#ifndef VB_BAUD
#define VB_BAUD 115200UL
#endif

enum { PWM_TOP = F_CPU / 20000UL - 1, RX_SIZE = 64, TX_SIZE = 128, ADC_SAMPLES = 16 };

static volatile uint16_t g_ms;
static volatile uint8_t rx_buf[RX_SIZE], rx_head, rx_tail;
static volatile uint8_t tx_buf[TX_SIZE], tx_head, tx_tail;
static volatile uint16_t adc_sum[VB_CHANNELS], adc_acc;
static volatile uint8_t adc_channel, adc_count;

ISR(TIMER0_COMPA_vect) { ++g_ms; }

ISR(USART0_RX_vect) {
  const uint8_t byte = UDR0, next = (uint8_t)((rx_head + 1) % RX_SIZE);
  if (next != rx_tail) { /* full: the byte is lost and the frame fails its CRC */
    rx_buf[rx_head] = byte;
    rx_head = next;
  }
}

ISR(USART0_UDRE_vect) {
  if (tx_head == tx_tail) {
    UCSR0B &= (uint8_t)~_BV(UDRIE0);
    return;
  }
  UDR0 = tx_buf[tx_tail];
  tx_tail = (uint8_t)((tx_tail + 1) % TX_SIZE);
}

/* Free-running conversions, ADC_SAMPLES per channel summed, then the next channel. */
ISR(ADC_vect) {
  adc_acc += ADC;
  if (++adc_count == ADC_SAMPLES) {
    adc_sum[adc_channel] = adc_acc;
    adc_acc = 0;
    adc_count = 0;
    adc_channel = (uint8_t)((adc_channel + 1) % VB_CHANNELS);
    ADMUX = (uint8_t)(_BV(REFS0) | adc_channel);
  }
}

static uint16_t read_sensor(void* context, uint8_t channel) {
  (void)context;
  uint16_t v;
  cli();
  v = adc_sum[channel];
  sei();
  return v;
}

static volatile uint16_t* const fill_ocr[VB_CHANNELS] = {&OCR1A, &OCR1B, &OCR1C, &OCR3A};
static volatile uint16_t* const vent_ocr[VB_CHANNELS] = {&OCR3B, &OCR3C, &OCR4A, &OCR4B};

static void set_valves(void* context, uint8_t channel, uint16_t fill, uint16_t vent) {
  (void)context;
  *fill_ocr[channel] = (uint16_t)((uint32_t)fill * PWM_TOP / VB_DRIVE_FULL_SCALE);
  *vent_ocr[channel] = (uint16_t)((uint32_t)vent * PWM_TOP / VB_DRIVE_FULL_SCALE);
}

static void write_bytes(void* context, const uint8_t* data, uint8_t size) {
  (void)context;
  for (uint8_t k = 0; k < size; ++k) {
    const uint8_t next = (uint8_t)((tx_head + 1) % TX_SIZE);
    if (next == tx_tail) break; /* the link is behind: drop (never block the loop) */
    tx_buf[tx_head] = data[k];
    tx_head = next;
  }
  UCSR0B |= _BV(UDRIE0);
}

static void setup_hardware(void) {
  /* 1 kHz tick */
  TCCR0A = _BV(WGM01);
  TCCR0B = _BV(CS01) | _BV(CS00); /* /64 */
  OCR0A = (uint8_t)(F_CPU / 64 / 1000 - 1);
  TIMSK0 = _BV(OCIE0A);
  /* UART0, double speed */
  UCSR0A = _BV(U2X0);
  UBRR0 = (uint16_t)((F_CPU + 4 * VB_BAUD) / (8 * VB_BAUD) - 1);
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
  /* ADC: AVcc reference, /32 clock (500 kHz; 16-sample sums recover the resolution) */
  ADMUX = _BV(REFS0);
  ADCSRB = 0;
  ADCSRA = _BV(ADEN) | _BV(ADSC) | _BV(ADATE) | _BV(ADIE) | _BV(ADPS2) | _BV(ADPS0);
  /* Timers 1, 3, 4: fast PWM, TOP = ICR (mode 14), non-inverting on A, B, C */
  TCCR1A = _BV(COM1A1) | _BV(COM1B1) | _BV(COM1C1) | _BV(WGM11);
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS10);
  ICR1 = PWM_TOP;
  TCCR3A = _BV(COM3A1) | _BV(COM3B1) | _BV(COM3C1) | _BV(WGM31);
  TCCR3B = _BV(WGM33) | _BV(WGM32) | _BV(CS30);
  ICR3 = PWM_TOP;
  TCCR4A = _BV(COM4A1) | _BV(COM4B1) | _BV(WGM41);
  TCCR4B = _BV(WGM43) | _BV(WGM42) | _BV(CS40);
  ICR4 = PWM_TOP;
  DDRB |= _BV(PB5) | _BV(PB6) | _BV(PB7);
  DDRE |= _BV(PE3) | _BV(PE4) | _BV(PE5);
  DDRH |= _BV(PH3) | _BV(PH4);
}

static uint16_t now_ms(void) {
  uint16_t t;
  cli();
  t = g_ms;
  sei();
  return t;
}

int main(void) {
  static vb_board board;
  const vb_hal hal = {0, read_sensor, set_valves, write_bytes};
  setup_hardware();
  vb_init(&board, &hal); /* vented until the host speaks */
  wdt_enable(WDTO_60MS);
  sei();
  for (;;) {
    wdt_reset();
    while (rx_tail != rx_head) {
      const uint8_t byte = rx_buf[rx_tail];
      rx_tail = (uint8_t)((rx_tail + 1) % RX_SIZE);
      vb_receive(&board, byte, now_ms());
    }
    vb_tick(&board, now_ms());
  }
}
