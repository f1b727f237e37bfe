#pragma once
// LCM behind a small interface (like Drake's DrakeLcmInterface): raw publish/subscribe of
// encoded messages by channel, dispatched when the owner asks (no threads behind its back).
// Two implementations: LcmBus (any LCM URL: udpm, memq, file) and InMemoryBus (a
// deterministic FIFO for lockstep tests and replay).
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lcm {
class LCM;
}

namespace vine::bus {

/// LCM's default URL (as LCM itself uses): multicast with TTL 0, never leaves the host.
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

/// The URL to use: the command-line value if given, else $LCM_DEFAULT_URL, else LCM's default.
std::string resolveLcmUrl(const std::string& command_line_url);

using RawHandler = std::function<void(const std::string& channel, const std::uint8_t* data,
                                      std::size_t size)>;

/// What one subscription saw (typed_channel.hpp's decodeChecked counts into it).
struct ChannelCounters {
  std::int64_t received = 0;           // decoded and well-formed
  std::int64_t dropped_malformed = 0;  // wrong type, truncated, random bytes
  std::int64_t dropped_invalid = 0;    // decoded but a non-finite or unknown value
  std::int64_t dropped_rejected = 0;   // refused by the bus before decoding (authentication.hpp)
  std::int64_t dropped() const { return dropped_malformed + dropped_invalid + dropped_rejected; }
};

class MessageBus {
 public:
  virtual ~MessageBus() = default;
  MessageBus() = default;
  MessageBus(const MessageBus&) = delete;
  MessageBus& operator=(const MessageBus&) = delete;
  virtual void publishRaw(const std::string& channel, const void* data, std::size_t size) = 0;
  virtual void subscribeRaw(const std::string& channel, RawHandler handler) = 0;
  /// Delivers pending messages to their handlers, waiting up to `timeout_ms` for the first
  /// (0: do not wait). Returns the number delivered.
  virtual int dispatch(int timeout_ms) = 0;
  /// As dispatch(), with a microsecond timeout (the process loops' event wait). The default
  /// rounds down to whole milliseconds.
  virtual int dispatchMicros(std::int64_t timeout_us) { return dispatch(static_cast<int>(timeout_us / 1000)); }

  /// Messages on `channel` (a subscription's pattern) that this bus refused before any
  /// handler saw them: failed authentication or freshness (AuthenticatedBus). 0 here.
  virtual std::int64_t rejected(const std::string& /*channel*/) const { return 0; }
  /// The same over every channel.
  virtual std::int64_t rejectedTotal() const { return 0; }

  /// Counters for one new subscription on `channel`, owned by the bus (the address stays
  /// valid while the bus lives), so that a process reports every subscription's drops.
  ChannelCounters& addSubscriptionCounters(const std::string& channel);
  /// Every subscription's drops (decoding, validation) plus the messages the bus rejected:
  /// what a process reports as messages_dropped on VINE_HEALTH.
  std::int64_t droppedMessages() const;

 private:
  std::deque<std::pair<std::string, ChannelCounters>> subscription_counters_;
};

/// A real LCM instance. Throws vine::InvalidInput naming the URL if LCM cannot start.
class LcmBus final : public MessageBus {
 public:
  explicit LcmBus(const std::string& url);
  ~LcmBus() override;
  void publishRaw(const std::string& channel, const void* data, std::size_t size) override;
  void subscribeRaw(const std::string& channel, RawHandler handler) override;
  int dispatch(int timeout_ms) override;
  /// Waits on LCM's file descriptor with select() (microsecond resolution), then drains.
  int dispatchMicros(std::int64_t timeout_us) override;
  int fileno() const;

 private:
  std::unique_ptr<lcm::LCM> lcm_;
  std::vector<std::unique_ptr<RawHandler>> handlers_;
};

/// Messages queue in publish order; dispatch() delivers them, including those published by
/// handlers during the dispatch, to every subscriber of their channel. Deterministic.
class InMemoryBus final : public MessageBus {
 public:
  void publishRaw(const std::string& channel, const void* data, std::size_t size) override;
  void subscribeRaw(const std::string& channel, RawHandler handler) override;
  int dispatch(int timeout_ms) override;
  std::size_t pending() const { return queue_.size(); }
  /// Sees every message on every channel, before the channel's own subscribers (recording).
  void subscribeAll(RawHandler handler) { all_handlers_.push_back(std::move(handler)); }

 private:
  struct Message {
    std::string channel;
    std::vector<std::uint8_t> bytes;
  };
  std::deque<Message> queue_;
  std::multimap<std::string, RawHandler> handlers_;
  std::vector<RawHandler> all_handlers_;
};

}  // namespace vine::bus
