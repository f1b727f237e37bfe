/* The valve board's binary serial protocol (docs/valve_board_protocol.md), shared by the
 * host (vine-valves, vine hardware check) and the board's firmware, so both ends encode and
 * decode with the same code. Plain C99, no allocation, no libc beyond memcpy: it builds for
 * an 8-bit AVR as for the host.
 *
 * A frame on the wire is  COBS(payload | crc16) 0x00 :
 *   - payload: type byte, sequence byte, fields little-endian (below);
 *   - crc16: CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of the payload, little-endian;
 *   - COBS (Consistent Overhead Byte Stuffing) removes every 0x00 from the frame at a cost of
 *     exactly one byte for frames under 254 bytes, so 0x00 delimits frames: a receiver that
 *     joins mid-stream or loses bytes resynchronises at the next 0x00, and a frame cut short
 *     (a write that missed its deadline) fails its CRC instead of corrupting the next one.
 * Why by hand: both algorithms are ten lines, must build for a microcontroller without a
 * C++ library, and no kept package offers them for both ends. */
#ifndef VINE_VB_PROTOCOL_H
#define VINE_VB_PROTOCOL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
  VB_CHANNELS = 4, /* sPAMs 1-3, main tube */
  /* host -> board */
  VB_TYPE_VALVES = 'V', /* seq, int16 drive[4] in 1e-4 of full drive ([-10000, 10000]) */
  VB_TYPE_ZERO = 'Z',   /* seq: zero the sensors at ambient */
  /* board -> host */
  VB_TYPE_PRESSURES = 'P', /* seq (of the last valve frame), uint16 board_ms, uint8 status,
                              int16 pressure[4] in 0.01 kPa (gauge) */
  VB_TYPE_ZEROED = 'z',    /* seq (of the zero request) */

  VB_DRIVE_FULL_SCALE = 10000,      /* drive units per unit drive */
  VB_PRESSURE_UNITS_PER_KPA = 100,  /* 0.01 kPa */

  /* status bits of a pressure frame */
  VB_STATUS_WATCHDOG_VENTED = 1, /* no valid valve frame for VB_WATCHDOG_MS: fills closed, vents open */
  VB_STATUS_ZEROED = 2,          /* the sensors were zeroed since power-up */
  VB_STATUS_RX_ERROR = 4,        /* a frame failed its CRC or length since the last pressure frame */

  VB_WATCHDOG_MS = 100,

  /* payload lengths (type and seq included) and the largest encoded frame */
  VB_VALVES_PAYLOAD = 2 + 2 * VB_CHANNELS,
  VB_ZERO_PAYLOAD = 2,
  VB_PRESSURES_PAYLOAD = 2 + 2 + 1 + 2 * VB_CHANNELS,
  VB_ZEROED_PAYLOAD = 2,
  VB_MAX_PAYLOAD = 16,
  VB_MAX_FRAME = VB_MAX_PAYLOAD + 2 + 2 /* crc, COBS overhead, delimiter */
};

/* Bytes on the wire of a frame with `payload_bytes` of payload: payload + CRC + one COBS
 * overhead byte + the 0x00 delimiter. */
static inline int vb_wire_bytes(int payload_bytes) { return payload_bytes + 2 + 1 + 1; }

uint16_t vb_crc16(const uint8_t* data, uint8_t size);

/* Encodes `payload` into `out` (room for VB_MAX_FRAME), delimiter included; returns the
 * number of bytes to send. */
uint8_t vb_encode_frame(const uint8_t* payload, uint8_t size, uint8_t* out);

/* Byte-at-a-time frame receiver: feed every received byte; when a delimiter ends a frame
 * whose COBS and CRC check, the payload is in `payload`/`size` and vb_rx_push returns 1;
 * a bad frame returns -1 (counted by the caller); else 0. */
typedef struct {
  uint8_t buffer[VB_MAX_FRAME];
  uint8_t length;
  uint8_t overflow;
  uint8_t payload[VB_MAX_PAYLOAD + 2];
  uint8_t size;
} vb_rx;

void vb_rx_init(vb_rx* rx);
int vb_rx_push(vb_rx* rx, uint8_t byte);

/* Little-endian field helpers. */
static inline void vb_put_i16(uint8_t* p, int16_t v) {
  p[0] = (uint8_t)((uint16_t)v & 0xFF);
  p[1] = (uint8_t)((uint16_t)v >> 8);
}
static inline int16_t vb_get_i16(const uint8_t* p) { return (int16_t)(uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }

#ifdef __cplusplus
}
#endif

#endif
