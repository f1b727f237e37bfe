#include "valve_board.h"

static void apply_drive(vb_board* b) {
  for (uint8_t ch = 0; ch < VB_CHANNELS; ++ch) {
    const int16_t d = b->drive[ch];
    b->hal.set_valves(b->hal.context, ch, d > 0 ? (uint16_t)d : 0u, d < 0 ? (uint16_t)(-d) : 0u);
  }
}

static void vent(vb_board* b) {
  for (uint8_t ch = 0; ch < VB_CHANNELS; ++ch) {
    /* sPAMs vent fully; the main tube (the last channel) closes both valves. */
    b->hal.set_valves(b->hal.context, ch, 0u, ch + 1 < VB_CHANNELS ? (uint16_t)VB_DRIVE_FULL_SCALE : 0u);
    b->drive[ch] = 0;
  }
  b->vented = 1;
}

int16_t vb_counts_to_ckpa(uint16_t counts) {
  /* P = (Vout/Vs - 0.04) / 0.009 kPa; in 0.01 kPa: (1e5 Vout/Vs - 4000) / 9. */
  const int32_t ratio_1e5 = (int32_t)counts * 100000L / VB_ADC_FULL_SCALE;
  return (int16_t)((ratio_1e5 - 4000L) / 9L);
}

static void send(vb_board* b, const uint8_t* payload, uint8_t size) {
  uint8_t frame[VB_MAX_FRAME];
  const uint8_t n = vb_encode_frame(payload, size, frame);
  b->hal.write(b->hal.context, frame, n);
}

static void send_pressures(vb_board* b, uint16_t now_ms) {
  uint8_t p[VB_PRESSURES_PAYLOAD];
  p[0] = VB_TYPE_PRESSURES;
  p[1] = b->last_seq;
  p[2] = (uint8_t)(now_ms & 0xFF);
  p[3] = (uint8_t)(now_ms >> 8);
  p[4] = (uint8_t)((b->vented ? VB_STATUS_WATCHDOG_VENTED : 0) | (b->zeroed ? VB_STATUS_ZEROED : 0) |
                   (b->rx_error ? VB_STATUS_RX_ERROR : 0));
  for (uint8_t ch = 0; ch < VB_CHANNELS; ++ch) {
    const int16_t ckpa = vb_counts_to_ckpa(b->hal.read_sensor(b->hal.context, ch));
    vb_put_i16(p + 5 + 2 * ch, (int16_t)(ckpa - b->zero_ckpa[ch]));
  }
  b->rx_error = 0;
  send(b, p, sizeof p);
}

static void on_valves(vb_board* b, const uint8_t* p, uint16_t now_ms) {
  int16_t drive[VB_CHANNELS];
  for (uint8_t ch = 0; ch < VB_CHANNELS; ++ch) {
    drive[ch] = vb_get_i16(p + 2 + 2 * ch);
    if (drive[ch] > VB_DRIVE_FULL_SCALE || drive[ch] < -VB_DRIVE_FULL_SCALE) {
      ++b->bad_frames; /* the host never sends this: treat the frame as corrupt */
      b->rx_error = 1;
      return;
    }
  }
  for (uint8_t ch = 0; ch < VB_CHANNELS; ++ch) b->drive[ch] = drive[ch];
  ++b->valve_frames;
  b->last_seq = p[1];
  b->last_valves_ms = now_ms;
  b->have_valves = 1;
  b->vented = 0;
  apply_drive(b);
  send_pressures(b, now_ms);
}

static void on_zero(vb_board* b, const uint8_t* p) {
  int16_t raw[VB_CHANNELS];
  for (uint8_t ch = 0; ch < VB_CHANNELS; ++ch) {
    raw[ch] = vb_counts_to_ckpa(b->hal.read_sensor(b->hal.context, ch));
    if (raw[ch] > VB_ZERO_WINDOW_CKPA || raw[ch] < -VB_ZERO_WINDOW_CKPA) {
      ++b->zero_refused;
      return;
    }
  }
  for (uint8_t ch = 0; ch < VB_CHANNELS; ++ch) b->zero_ckpa[ch] = raw[ch];
  b->zeroed = 1;
  ++b->zero_frames;
  const uint8_t ack[VB_ZEROED_PAYLOAD] = {VB_TYPE_ZEROED, p[1]};
  send(b, ack, sizeof ack);
}

void vb_init(vb_board* b, const vb_hal* hal) {
  uint8_t* bytes = (uint8_t*)b;
  for (unsigned k = 0; k < sizeof *b; ++k) bytes[k] = 0;
  b->hal = *hal;
  vb_rx_init(&b->rx);
  vent(b);
}

void vb_receive(vb_board* b, uint8_t byte, uint16_t now_ms) {
  const int r = vb_rx_push(&b->rx, byte);
  if (r < 0) {
    ++b->bad_frames;
    b->rx_error = 1;
    return;
  }
  if (r == 0) return;
  const uint8_t* p = b->rx.payload;
  if (p[0] == VB_TYPE_VALVES && b->rx.size == VB_VALVES_PAYLOAD) {
    on_valves(b, p, now_ms);
  } else if (p[0] == VB_TYPE_ZERO && b->rx.size == VB_ZERO_PAYLOAD) {
    on_zero(b, p);
  } else {
    ++b->bad_frames;
    b->rx_error = 1;
  }
}

void vb_tick(vb_board* b, uint16_t now_ms) {
  if (b->vented) return;
  if (!b->have_valves || (uint16_t)(now_ms - b->last_valves_ms) > VB_WATCHDOG_MS) vent(b);
}
