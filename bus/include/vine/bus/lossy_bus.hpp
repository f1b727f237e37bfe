#pragma once
// A lossy bus: a MessageBus decorator that drops a seeded fraction of the messages published
// on each channel and delays some of the rest, for closed-loop runs over a bus as bad as UDP
// multicast under load ("loss and load"). Each channel has its own random stream
// (std::mt19937_64, specified exactly by the standard, seeded with the seed mixed with the
// channel's name), so the same seed drops the same messages of a channel whatever the other
// channels carry. Delays are in the owner's time: advanceTo(now_us) releases what is due,
// so a delayed message can arrive after a newer one (out of order), as on a real network.
// With drop and delay fractions of 0 it is a pass-through (no random draws).
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "vine/bus/message_bus.hpp"

namespace vine::bus {

struct LossOptions {
  double drop_fraction = 0.0;    // of the messages on every channel, in [0, 1)
  std::map<std::string, double> drop_fraction_per_channel;  // overrides drop_fraction
  double delay_fraction = 0.0;   // of the messages not dropped, in [0, 1]
  double max_delay_ms = 20.0;    // a delayed message waits uniformly in (0, max_delay_ms]
  std::uint64_t seed = 1;
  /// Throws vine::InvalidInput naming the field.
  void validate() const;
  bool lossless() const;
};

struct ChannelLoss {
  std::int64_t published = 0;
  std::int64_t dropped = 0;
  std::int64_t delayed = 0;
};

class LossyBus final : public MessageBus {
 public:
  LossyBus(MessageBus& inner, const LossOptions& options);
  void publishRaw(const std::string& channel, const void* data, std::size_t size) override;
  void subscribeRaw(const std::string& channel, RawHandler handler) override;
  /// Releases the delayed messages due by the last advanceTo(), then dispatches the inner bus.
  int dispatch(int timeout_ms) override;
  /// The owner's clock [us]: delayed messages due by now are published on the inner bus.
  void advanceTo(std::int64_t now_us);
  const std::map<std::string, ChannelLoss>& perChannel() const { return per_channel_; }

 private:
  struct Delayed {
    std::int64_t due_us;
    std::string channel;
    std::vector<std::uint8_t> bytes;
  };
  struct ChannelStream {
    std::mt19937_64 random;
    double drop_fraction;
  };
  ChannelStream& streamOf(const std::string& channel);
  static double uniform(std::mt19937_64& random);

  MessageBus& inner_;
  LossOptions options_;
  std::int64_t now_us_ = 0;
  std::map<std::string, ChannelStream> streams_;
  std::map<std::string, ChannelLoss> per_channel_;
  std::vector<Delayed> delayed_;  // in publish order; released when due
};

}  // namespace vine::bus
