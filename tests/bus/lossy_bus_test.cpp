// The lossy bus decorator (bus/lossy_bus.hpp): a seeded fraction dropped per channel, the
// same drops for the same seed whatever other channels carry, delayed messages released when
// due (out of order), and a pass-through without loss.
#include <gtest/gtest.h>

#include <cmath>

#include "vine/bus/lossy_bus.hpp"
#include "vine/demand.hpp"

namespace vine::bus {
namespace {

struct Received {
  std::vector<std::pair<std::string, std::uint8_t>> messages;  // channel, payload byte
};

Received publishAndDeliver(const LossOptions& options, int count, bool with_other_channel) {
  InMemoryBus inner;
  LossyBus lossy(inner, options);
  Received r;
  for (const char* channel : {"A", "B"}) {
    lossy.subscribeRaw(channel, [&r](const std::string& c, const std::uint8_t* data, std::size_t) {
      r.messages.emplace_back(c, data[0]);
    });
  }
  for (int k = 0; k < count; ++k) {
    lossy.advanceTo(1000 * k);
    const std::uint8_t payload = static_cast<std::uint8_t>(k);
    lossy.publishRaw("A", &payload, 1);
    if (with_other_channel) lossy.publishRaw("B", &payload, 1);
    lossy.dispatch(0);
  }
  lossy.advanceTo(1'000'000'000);
  lossy.dispatch(0);
  return r;
}

std::vector<std::uint8_t> onChannel(const Received& r, const std::string& channel) {
  std::vector<std::uint8_t> out;
  for (const auto& [c, payload] : r.messages) {
    if (c == channel) out.push_back(payload);
  }
  return out;
}

TEST(LossyBus, DropsTheSeededFractionOfEachChannelIndependently) {
  LossOptions options;
  options.drop_fraction = 0.2;
  options.seed = 7;
  const Received both = publishAndDeliver(options, 5000, true);
  const std::vector<std::uint8_t> a = onChannel(both, "A"), b = onChannel(both, "B");
  EXPECT_NEAR(a.size() / 5000.0, 0.8, 0.02);
  EXPECT_NEAR(b.size() / 5000.0, 0.8, 0.02);
  EXPECT_NE(a, b);  // each channel its own stream
  // The same seed drops the same messages of A with or without traffic on B.
  EXPECT_EQ(onChannel(publishAndDeliver(options, 5000, false), "A"), a);
  options.seed = 8;
  EXPECT_NE(onChannel(publishAndDeliver(options, 5000, false), "A"), a);
}

TEST(LossyBus, APerChannelFractionOverridesTheDefault) {
  LossOptions options;
  options.drop_fraction = 0.5;
  options.drop_fraction_per_channel["B"] = 0.0;
  const Received r = publishAndDeliver(options, 2000, true);
  EXPECT_EQ(onChannel(r, "B").size(), 2000u);
  EXPECT_NEAR(onChannel(r, "A").size() / 2000.0, 0.5, 0.04);
}

TEST(LossyBus, DelayedMessagesArriveWhenDueAndOutOfOrder) {
  LossOptions options;
  options.delay_fraction = 0.3;
  options.max_delay_ms = 5.0;
  InMemoryBus inner;
  LossyBus lossy(inner, options);
  std::vector<std::pair<std::int64_t, int>> arrivals;  // (time, payload)
  std::int64_t now = 0;
  lossy.subscribeRaw("A", [&](const std::string&, const std::uint8_t* data, std::size_t) { arrivals.emplace_back(now, data[0]); });
  for (int k = 0; k < 200; ++k) {
    now = 1000 * k;
    lossy.advanceTo(now);
    const std::uint8_t payload = static_cast<std::uint8_t>(k);
    lossy.publishRaw("A", &payload, 1);
    lossy.dispatch(0);
  }
  now = 1'000'000;
  lossy.advanceTo(now);
  lossy.dispatch(0);
  ASSERT_EQ(arrivals.size(), 200u);  // delayed, none lost
  const ChannelLoss& counts = lossy.perChannel().at("A");
  EXPECT_EQ(counts.dropped, 0);
  EXPECT_NEAR(counts.delayed / 200.0, 0.3, 0.08);
  int out_of_order = 0;
  for (std::size_t k = 0; k < arrivals.size(); ++k) {
    const int published_at = 1000 * arrivals[k].second;
    if (published_at < 190'000) {  // (the last ones are released by the final advance)
      EXPECT_LE(arrivals[k].first - published_at, 5000 + 1000) << k;  // within max_delay (one tick of rounding)
    }
    if (k > 0 && arrivals[k].second < arrivals[k - 1].second) ++out_of_order;
  }
  EXPECT_GT(out_of_order, 0);
}

TEST(LossyBus, WithoutLossItIsAPassThroughAndBadOptionsAreRefused) {
  const Received r = publishAndDeliver(LossOptions{}, 100, true);
  EXPECT_EQ(r.messages.size(), 200u);
  LossOptions bad;
  bad.drop_fraction = 1.0;
  EXPECT_THROW(bad.validate(), InvalidInput);
  bad = LossOptions{};
  bad.delay_fraction = std::nan("");
  EXPECT_THROW(bad.validate(), InvalidInput);
  bad = LossOptions{};
  bad.max_delay_ms = 0.0;
  EXPECT_THROW(bad.validate(), InvalidInput);
}

}  // namespace
}  // namespace vine::bus
