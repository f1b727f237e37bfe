// bus::Subscription's lifetime: a bus keeps its raw handlers for its own life, so a
// subscription made for one wait (`vine op grow --when-aligned`, `vine op vent`) and then
// destroyed must leave a handler that does nothing, not one that calls into the dead object.
#include <gtest/gtest.h>

#include <memory>

#include "vine/bus/message_bus.hpp"
#include "vine/bus/typed_channel.hpp"

namespace vine::bus {
namespace {

vine_lcm::growth_command_t growthAt(double rate_per_s) {
  vine_lcm::growth_command_t g{};
  g.rate_per_s = rate_per_s;
  return g;
}

TEST(Subscription, ADestroyedSubscriptionSeesNoMoreMessagesAndALiveOneStillDoes) {
  InMemoryBus bus;
  int seen_by_live = 0;
  Subscription<vine_lcm::growth_command_t> live(bus, channels::kGrowthCommand, [&](const auto&) { ++seen_by_live; });
  auto seen_by_gone = std::make_unique<int>(0);
  {
    Subscription<vine_lcm::growth_command_t> gone(bus, channels::kGrowthCommand,
                                                  [counter = seen_by_gone.get()](const auto&) { ++*counter; });
    publish(bus, channels::kGrowthCommand, growthAt(0.01));
    bus.dispatch(0);
  }
  EXPECT_EQ(*seen_by_gone, 1);
  publish(bus, channels::kGrowthCommand, growthAt(0.02));
  bus.dispatch(0);
  EXPECT_EQ(*seen_by_gone, 1) << "the destroyed subscription's handler ran";
  EXPECT_EQ(seen_by_live, 2);
  EXPECT_EQ(live.counters().received, 2);
}

}  // namespace
}  // namespace vine::bus
