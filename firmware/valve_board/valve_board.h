/* The valve board's firmware logic (docs/valve_board_protocol.md), written against a small
 * hardware interface (vb_hal) so that the same code runs on the microcontroller
 * (avr/main.c) and on the host, where the tests use it as the fake board
 * (tests/support/fake_pneumatics.cpp).
 *
 * What the board does:
 *   - valve frames set the drive of each channel's two proportional valves: drive > 0 opens
 *     the fill valve (from the supply) by that fraction, drive < 0 the vent valve, 0 closes
 *     both; every valid valve frame is answered by one pressure frame;
 *   - pressure frames carry the four gauge pressures [0.01 kPa] from MPX5100DP sensors read
 *     ratiometrically (Vout = Vs (0.009 P + 0.04), P in kPa; datasheet transfer function),
 *     minus the offsets taken at the last zero request;
 *   - zero frames take the present readings as ambient, if every one is within
 *     VB_ZERO_WINDOW_CKPA of the datasheet zero (a pressurised chamber is not ambient: no
 *     answer, the host reports the failure);
 *   - its own watchdog: no valid valve frame for VB_WATCHDOG_MS (100 ms), or none since
 *     power-up, closes every fill valve and opens every sPAM vent (the main tube's valves
 *     close: growth stops and the body keeps its shape). Independent of the host's.
 * No allocation, no floating point, 16-bit millisecond clock (differences wrap correctly). */
#ifndef VINE_VALVE_BOARD_H
#define VINE_VALVE_BOARD_H

#include <stdint.h>

#include "vb_protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
  VB_ADC_FULL_SCALE = 1023 * 16, /* a sensor reading: the sum of 16 10-bit conversions */
  VB_ZERO_WINDOW_CKPA = 500      /* 5 kPa */
};

typedef struct {
  void* context;
  /* Oversampled ratiometric sensor reading of `channel` in [0, VB_ADC_FULL_SCALE]. */
  uint16_t (*read_sensor)(void* context, uint8_t channel);
  /* Duty of the fill and the vent valve of `channel`, each in [0, VB_DRIVE_FULL_SCALE]. */
  void (*set_valves)(void* context, uint8_t channel, uint16_t fill, uint16_t vent);
  /* Queues bytes for the UART (never blocks; the frame rate fits the link by design). */
  void (*write)(void* context, const uint8_t* data, uint8_t size);
} vb_hal;

typedef struct {
  vb_hal hal;
  vb_rx rx;
  int16_t drive[VB_CHANNELS];       /* last accepted drive [1e-4] */
  int16_t zero_ckpa[VB_CHANNELS];   /* offsets from the last zero [0.01 kPa] */
  uint16_t last_valves_ms;          /* when the last valid valve frame arrived */
  uint8_t have_valves;              /* a valid valve frame since power-up */
  uint8_t vented;                   /* the watchdog holds the vents open */
  uint8_t zeroed;
  uint8_t rx_error;                 /* a bad frame since the last pressure frame */
  uint8_t last_seq;
  uint32_t valve_frames, zero_frames, bad_frames, zero_refused;
} vb_board;

void vb_init(vb_board* board, const vb_hal* hal);
/* One received byte; `now_ms` stamps a valve frame for the watchdog. */
void vb_receive(vb_board* board, uint8_t byte, uint16_t now_ms);
/* The watchdog; call at least every few milliseconds. */
void vb_tick(vb_board* board, uint16_t now_ms);
/* Datasheet transfer function, gauge pressure [0.01 kPa] of a reading (before zeroing). */
int16_t vb_counts_to_ckpa(uint16_t counts);

#ifdef __cplusplus
}
#endif

#endif
