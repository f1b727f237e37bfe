#include "vb_protocol.h"

uint16_t vb_crc16(const uint8_t* data, uint8_t size) {
  uint16_t crc = 0xFFFF; /* CRC-16/CCITT-FALSE: check value 0x29B1 for "123456789" */
  for (uint8_t k = 0; k < size; ++k) {
    crc ^= (uint16_t)data[k] << 8;
    for (uint8_t bit = 0; bit < 8; ++bit) crc = (crc & 0x8000) ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
  }
  return crc;
}

uint8_t vb_encode_frame(const uint8_t* payload, uint8_t size, uint8_t* out) {
  uint8_t raw[VB_MAX_PAYLOAD + 2];
  if (size > VB_MAX_PAYLOAD) return 0;
  for (uint8_t k = 0; k < size; ++k) raw[k] = payload[k];
  const uint16_t crc = vb_crc16(payload, size);
  raw[size] = (uint8_t)(crc & 0xFF);
  raw[size + 1] = (uint8_t)(crc >> 8);
  /* COBS: each block is [distance to the next zero] followed by the non-zero bytes. */
  uint8_t code_at = 0, written = 1, code = 1;
  for (uint8_t k = 0; k < size + 2; ++k) {
    if (raw[k] == 0) {
      out[code_at] = code;
      code_at = written++;
      code = 1;
    } else {
      out[written++] = raw[k];
      ++code;
    }
  }
  out[code_at] = code;
  out[written++] = 0; /* delimiter */
  return written;
}

void vb_rx_init(vb_rx* rx) {
  rx->length = 0;
  rx->overflow = 0;
  rx->size = 0;
}

/* COBS-decodes rx->buffer[0..length) into rx->payload; returns the decoded length or -1. */
static int cobs_decode(vb_rx* rx, uint8_t length) {
  uint8_t in = 0, out = 0;
  while (in < length) {
    const uint8_t code = rx->buffer[in++];
    if (code == 0 || in + code - 1 > length) return -1;
    for (uint8_t k = 1; k < code; ++k) {
      if (out >= sizeof rx->payload) return -1;
      rx->payload[out++] = rx->buffer[in++];
    }
    if (code != 0xFF && in < length) {
      if (out >= sizeof rx->payload) return -1;
      rx->payload[out++] = 0;
    }
  }
  return out;
}

int vb_rx_push(vb_rx* rx, uint8_t byte) {
  if (byte != 0) {
    if (rx->length < sizeof rx->buffer) {
      rx->buffer[rx->length++] = byte;
    } else {
      rx->overflow = 1;
    }
    return 0;
  }
  const uint8_t length = rx->length, overflow = rx->overflow;
  rx->length = 0;
  rx->overflow = 0;
  if (length == 0) return 0; /* an empty frame: a resynchronising delimiter, not an error */
  const int decoded = overflow ? -1 : cobs_decode(rx, length);
  if (decoded < 3) return -1; /* at least a type byte and the CRC */
  const uint8_t size = (uint8_t)(decoded - 2);
  const uint16_t crc = (uint16_t)(rx->payload[size] | ((uint16_t)rx->payload[size + 1] << 8));
  if (vb_crc16(rx->payload, size) != crc) return -1;
  rx->size = size;
  return 1;
}
