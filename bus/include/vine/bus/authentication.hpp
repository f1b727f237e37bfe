#pragma once
// Authenticated, fresh messages on a bus anyone can join (DESIGN.md section 4 "Trust";
// docs/security.md has the threat model). AuthenticatedBus wraps any MessageBus:
//   - publishing appends a trailer (authentication_trailer.hpp): key id, sender id, a
//     per-sender counter, the send utime and a MAC by libsodium's crypto_auth
//     (HMAC-SHA-512-256) over the channel name, the LCM bytes and those fields;
//   - receiving hands a handler the LCM bytes only if the message verifies and is fresh:
//       unauthenticated  no trailer (a foreign process, a host on the LAN without the key)
//       wrong key        a trailer made with another key (its key id differs)
//       forged           the key id matches but the MAC does not (altered bytes)
//       stale            send utime outside [now - window, now + window] of this bus's clock
//       replayed         counter not newer than the last accepted from that sender
//       conflicting      the last accepted counter again with other bytes (a fault: two
//                        senders share an id, or someone holds the key and lies)
//     Every refusal is counted per channel and never reaches a handler, so it never feeds a
//     watchdog. Replay state is kept per subscription pattern and per sender (the newest
//     kMaxSenders senders; a restarted process is a new sender, its old messages stale).
// Clock assumption: the sender's and the receiver's clocks (CLOCK_REALTIME) agree within the
// freshness window minus the bus latency: always on one host; across hosts they must be
// synchronised (chrony/PTP), docs/security.md.
// A bus without a key is a plain MessageBus: no trailer, nothing checked (lockstep, memq).
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vine/bus/authentication_trailer.hpp"
#include "vine/bus/message_bus.hpp"

namespace vine::bus {

/// A 32-byte crypto_auth key, kept in a file of 64 hex digits that only its owner may read.
class BusKey {
 public:
  static constexpr std::size_t kBytes = 32;  // crypto_auth_hmacsha512256_KEYBYTES
  /// Throws vine::InvalidInput naming the file: missing, not a regular file, readable or
  /// writable by group or others ("chmod 600 FILE"), owned by another user, or not 64 hex digits.
  static BusKey load(const std::string& path);
  /// A fresh random key written to `path` with mode 0600 (refuses to overwrite a file).
  static BusKey generate(const std::string& path);
  static BusKey fromBytes(const std::array<std::uint8_t, kBytes>& bytes);
  ~BusKey();
  BusKey(const BusKey&) = default;
  BusKey& operator=(const BusKey&) = default;

  const std::uint8_t* bytes() const { return bytes_.data(); }
  /// The first 4 bytes of BLAKE2b(key): identifies a key without revealing it.
  const std::array<std::uint8_t, 4>& id() const { return id_; }

 private:
  explicit BusKey(const std::array<std::uint8_t, kBytes>& bytes);
  std::array<std::uint8_t, kBytes> bytes_{};
  std::array<std::uint8_t, 4> id_{};
};

struct AuthenticationOptions {
  /// A message whose send utime is further than this from the receiver's clock is stale.
  double freshness_window_ms = 500.0;
  /// This bus's sender id; 0: a random one (always, but in tests that need two buses
  /// sharing an id).
  std::uint64_t sender_id = 0;
  /// Throws vine::InvalidInput naming the field.
  void validate() const;
};

/// Why a message was refused (per channel; see the header comment).
struct RejectionCounters {
  std::int64_t unauthenticated = 0;
  std::int64_t wrong_key = 0;
  std::int64_t forged = 0;
  std::int64_t stale = 0;
  std::int64_t replayed = 0;
  std::int64_t conflicting = 0;
  std::int64_t accepted = 0;
  std::int64_t total() const { return unauthenticated + wrong_key + forged + stale + replayed + conflicting; }
};

/// Microseconds since the Unix epoch (CLOCK_REALTIME), the clock a process bus checks against.
std::int64_t systemClockUtime();

class AuthenticatedBus final : public MessageBus {
 public:
  using Clock = std::function<std::int64_t()>;
  /// `inner` must outlive this bus. `clock` gives the utime stamped on sends and checked on
  /// receipt (systemClockUtime in a process; a simulated clock in tests).
  AuthenticatedBus(MessageBus& inner, const BusKey& key, Clock clock = systemClockUtime,
                   const AuthenticationOptions& options = {});

  void publishRaw(const std::string& channel, const void* data, std::size_t size) override;
  void subscribeRaw(const std::string& channel, RawHandler handler) override;
  int dispatch(int timeout_ms) override { return inner_.dispatch(timeout_ms); }
  int dispatchMicros(std::int64_t timeout_us) override { return inner_.dispatchMicros(timeout_us); }
  std::int64_t rejected(const std::string& channel) const override;
  std::int64_t rejectedTotal() const override;

  /// Refusals and acceptances on the subscription pattern `channel` (zeros if none).
  RejectionCounters rejections(const std::string& channel) const;
  std::uint64_t senderId() const { return sender_id_; }
  /// The next counter this bus will send (tests).
  std::uint64_t nextCounter() const { return counter_ + 1; }

  static constexpr std::size_t kMaxSenders = 64;

 private:
  struct SenderState {
    std::uint64_t sender_id = 0;
    std::uint64_t last_counter = 0;
    std::array<std::uint8_t, kTrailerMacBytes> last_mac{};
    std::int64_t last_accepted_utime = 0;
  };
  // One inner subscription per pattern: its handlers, replay state and counters.
  struct Pattern {
    std::vector<RawHandler> handlers;
    std::vector<SenderState> senders;  // at most kMaxSenders, the least recent evicted
    RejectionCounters counters;
  };
  void onMessage(Pattern& pattern, const std::string& channel, const std::uint8_t* data, std::size_t size);
  // Nullptr if `counter` from `sender` is acceptable; else the counter to bump.
  std::int64_t* checkFresh(Pattern& pattern, const std::uint8_t* trailer, std::int64_t now_us);
  void computeMac(const std::string& channel, const std::uint8_t* lcm_bytes, std::size_t lcm_size,
                  const std::uint8_t* trailer, std::uint8_t* mac_out) const;

  MessageBus& inner_;
  BusKey key_;
  Clock clock_;
  AuthenticationOptions options_;
  std::uint64_t sender_id_ = 0;
  std::uint64_t counter_ = 0;
  std::vector<std::uint8_t> send_buffer_;  // reused: no allocation per message once grown
  std::map<std::string, std::unique_ptr<Pattern>> patterns_;
};

}  // namespace vine::bus
