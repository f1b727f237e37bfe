#pragma once
// The authentication trailer that a keyed bus (authentication.hpp) appends after a message's
// LCM bytes, and how a reader without the key recognises it. LCM's decoders (C++, Python,
// Java's lcm-spy) read only the bytes their type declares, so the trailer is invisible to
// them; decodeChecked accepts a message whose LCM bytes end exactly where a trailer begins.
//
// Layout (big-endian, as LCM's own fields), 64 bytes after the LCM bytes:
//   [0, 4)    key id: the first 4 bytes of BLAKE2b(key) (says "signed with another key")
//   [4, 12)   sender id: random per sending bus instance (a restarted process is a new sender)
//   [12, 20)  counter: 1, 2, 3 ... per sender, over all its channels
//   [20, 28)  send utime: the sender's clock when it published [us since the Unix epoch]
//   [28, 60)  MAC: HMAC-SHA-512-256 (libsodium crypto_auth) of
//             channel name, a 0 byte, the LCM bytes and trailer bytes [0, 28)
//   [60, 64)  magic "VNA1"
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace vine::bus {

inline constexpr std::size_t kAuthenticationTrailerBytes = 64;
inline constexpr std::size_t kTrailerKeyIdOffset = 0;
inline constexpr std::size_t kTrailerSenderOffset = 4;
inline constexpr std::size_t kTrailerCounterOffset = 12;
inline constexpr std::size_t kTrailerSendUtimeOffset = 20;
inline constexpr std::size_t kTrailerMacOffset = 28;
inline constexpr std::size_t kTrailerMacBytes = 32;
inline constexpr std::size_t kTrailerMagicOffset = 60;
inline constexpr char kTrailerMagic[4] = {'V', 'N', 'A', '1'};

/// Do the last bytes of a message look like a trailer (its magic, and room for an LCM
/// fingerprint before it)? Says nothing about whether it verifies.
inline bool hasAuthenticationTrailer(const std::uint8_t* data, std::size_t size) {
  return size >= kAuthenticationTrailerBytes + 8 &&
         std::memcmp(data + size - kAuthenticationTrailerBytes + kTrailerMagicOffset, kTrailerMagic, 4) == 0;
}

}  // namespace vine::bus
