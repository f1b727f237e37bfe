// The receiving side of bus/authentication.hpp: trailer parsing, MAC check, freshness and
// replay state, fed a sequence of raw messages on one channel. Input: messages, each a
// 2-byte little-endian length then that many bytes (the rest of the input if shorter).
// Seeds: messages signed with the fixed key below at the fixed clock, so mutations start
// from messages the bus accepts (vine_fuzz_seeds --signed).
#include <array>

#include "fuzz_key.hpp"
#include "fuzz_target.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine_lcm/pressure_command_t.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vine;
  static const bus::BusKey key = bus::BusKey::fromBytes(fuzz::fuzzKeyBytes());
  bus::InMemoryBus wire;
  bus::AuthenticationOptions options;
  options.sender_id = 7;
  bus::AuthenticatedBus receiver(wire, key, [] { return fuzz::kSeedClockUtime; }, options);
  bus::ChannelCounters& counters = receiver.addSubscriptionCounters("VINE_PRESSURE_CMD");
  std::int64_t delivered = 0;
  receiver.subscribeRaw("VINE_PRESSURE_CMD", [&](const std::string&, const std::uint8_t* bytes, std::size_t n) {
    ++delivered;
    bus::decodeChecked<vine_lcm::pressure_command_t>(bytes, n, counters);
  });
  std::int64_t published = 0;
  for (std::size_t at = 0; at + 2 <= size;) {
    const std::size_t announced = data[at] | (static_cast<std::size_t>(data[at + 1]) << 8);
    at += 2;
    const std::size_t length = std::min(announced, size - at);
    wire.publishRaw("VINE_PRESSURE_CMD", data + at, length);
    ++published;
    at += length;
  }
  wire.dispatch(0);
  const bus::RejectionCounters refused = receiver.rejections("VINE_PRESSURE_CMD");
  // Every message is either delivered (and counted accepted) or refused for one reason.
  if (delivered != refused.accepted || refused.accepted + refused.total() != published) __builtin_trap();
  return 0;
}
