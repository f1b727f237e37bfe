// Authenticated, fresh messages (bus/authentication.hpp): what a keyed receiver accepts, what
// it refuses and counts (foreign, wrongly keyed, altered, stale, replayed, conflicting), and
// that a reader without the key still decodes a signed message. Key files: only the owner
// may read them. Two AuthenticatedBus instances over one InMemoryBus stand for two processes.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>

#include "support/run_command.hpp"
#include "vine/bus/authentication.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"

namespace vine::bus {
namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr std::int64_t kStartUtime = 1'700'000'000'000'000;

BusKey keyOf(std::uint8_t fill) {
  std::array<std::uint8_t, BusKey::kBytes> bytes{};
  bytes.fill(fill);
  return BusKey::fromBytes(bytes);
}

vine_lcm::growth_command_t growth(std::int64_t sequence, double rate) {
  vine_lcm::growth_command_t g{};
  g.utime = kStartUtime;
  g.sequence = sequence;
  g.rate_per_s = rate;
  return g;
}

template <typename T>
Bytes encoded(const T& message) {
  Bytes bytes(static_cast<std::size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// A sender and a receiver process on one wire, with clocks the test sets, and everything
// that reaches the wire captured (what an attacker on the LAN sees).
struct TwoProcesses {
  InMemoryBus wire;
  std::int64_t sender_now = kStartUtime;
  std::int64_t receiver_now = kStartUtime;
  AuthenticatedBus sender{wire, keyOf(1), [this] { return sender_now; }};
  AuthenticatedBus receiver{wire, keyOf(1), [this] { return receiver_now; }};
  std::vector<double> rates;
  Subscription<vine_lcm::growth_command_t> subscription{
      receiver, channels::kGrowthCommand, [this](const vine_lcm::growth_command_t& g) { rates.push_back(g.rate_per_s); }};
  std::vector<Bytes> captured;
  TwoProcesses() {
    wire.subscribeAll([this](const std::string&, const std::uint8_t* d, std::size_t n) { captured.emplace_back(d, d + n); });
  }
  void send(double rate) {
    publish(sender, channels::kGrowthCommand, growth(static_cast<std::int64_t>(rates.size()) + 1, rate));
    wire.dispatch(0);
  }
  void inject(const Bytes& bytes) {
    wire.publishRaw(channels::kGrowthCommand, bytes.data(), bytes.size());
    wire.dispatch(0);
  }
  RejectionCounters rejections() const { return receiver.rejections(channels::kGrowthCommand); }
};

TEST(AuthenticatedBus, DeliversASignedMessageAsItsLcmBytes) {
  TwoProcesses p;
  p.send(0.02);
  ASSERT_EQ(p.rates, std::vector<double>{0.02});
  ASSERT_EQ(p.captured.size(), 1u);
  const Bytes plain = encoded(growth(1, 0.02));
  EXPECT_EQ(p.captured[0].size(), plain.size() + kAuthenticationTrailerBytes);
  EXPECT_TRUE(std::equal(plain.begin(), plain.end(), p.captured[0].begin())) << "the LCM bytes come first, unchanged";
  EXPECT_EQ(p.rejections().accepted, 1);
  EXPECT_EQ(p.rejections().total(), 0);
  EXPECT_EQ(p.subscription.counters().received, 1);
}

TEST(AuthenticatedBus, AReaderWithoutTheKeyStillDecodesASignedMessage) {
  TwoProcesses p;
  p.send(0.03);
  ChannelCounters counters;
  const auto decoded = decodeChecked<vine_lcm::growth_command_t>(p.captured[0].data(), p.captured[0].size(), counters);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(decoded->rate_per_s, 0.03);
  // ... and LCM's own generated decoder reads only its bytes.
  vine_lcm::growth_command_t raw;
  EXPECT_EQ(raw.decode(p.captured[0].data(), 0, static_cast<int>(p.captured[0].size())),
            static_cast<int>(p.captured[0].size() - kAuthenticationTrailerBytes));
}

TEST(AuthenticatedBus, RefusesAndCountsAForeignUnsignedMessage) {
  TwoProcesses p;
  p.inject(encoded(growth(7, 0.5)));
  EXPECT_TRUE(p.rates.empty());
  EXPECT_EQ(p.rejections().unauthenticated, 1);
  EXPECT_EQ(p.subscription.counters().dropped_rejected, 1);
  EXPECT_EQ(p.receiver.droppedMessages(), 1) << "what VINE_HEALTH reports";
}

TEST(AuthenticatedBus, RefusesAndCountsAMessageSignedWithAnotherKey) {
  TwoProcesses p;
  AuthenticatedBus intruder(p.wire, keyOf(2), [&] { return p.sender_now; });
  publish(intruder, channels::kGrowthCommand, growth(1, 0.5));
  p.wire.dispatch(0);
  EXPECT_TRUE(p.rates.empty());
  EXPECT_EQ(p.rejections().wrong_key, 1);
}

TEST(AuthenticatedBus, RefusesAlteredBytesAndAMessageMovedToAnotherChannel) {
  TwoProcesses p;
  p.send(0.01);
  Bytes altered = p.captured[0];
  altered[altered.size() - kAuthenticationTrailerBytes - 1] ^= 0x40;  // a bit of rate_per_s
  p.inject(altered);
  EXPECT_EQ(p.rejections().forged, 1);
  // The same bytes on another channel (the MAC covers the channel name).
  std::vector<double> other;
  Subscription<vine_lcm::growth_command_t> elsewhere(p.receiver, "VINE_OTHER",
                                                     [&](const vine_lcm::growth_command_t& g) { other.push_back(g.rate_per_s); });
  publish(p.sender, channels::kGrowthCommand, growth(2, 0.02));
  p.wire.dispatch(0);
  const Bytes& signed_bytes = p.captured.back();
  p.wire.publishRaw("VINE_OTHER", signed_bytes.data(), signed_bytes.size());
  p.wire.dispatch(0);
  EXPECT_TRUE(other.empty());
  EXPECT_EQ(p.receiver.rejections("VINE_OTHER").forged, 1);
  EXPECT_EQ(p.rates, (std::vector<double>{0.01, 0.02}));
}

TEST(AuthenticatedBus, RefusesAndCountsAStaleOrFutureMessage) {
  TwoProcesses p;
  p.sender_now = kStartUtime - 10'000'000;  // a command made 10 s ago, signed then
  p.send(0.5);
  p.sender_now = kStartUtime + 2'000'000;  // a sender clock 2 s ahead
  p.send(0.5);
  EXPECT_TRUE(p.rates.empty());
  EXPECT_EQ(p.rejections().stale, 2);
  p.sender_now = kStartUtime + 400'000;  // inside the default 500 ms window
  p.send(0.1);
  EXPECT_EQ(p.rates, std::vector<double>{0.1});
}

TEST(AuthenticatedBus, RefusesAndCountsAReplayedMessage) {
  TwoProcesses p;
  p.send(0.1);
  p.send(0.2);
  p.inject(p.captured[1]);  // the newest, resent
  p.inject(p.captured[0]);  // an older one
  EXPECT_EQ(p.rates, (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(p.rejections().replayed, 2);
  p.receiver_now += 1'000'000;  // a second later: stale as well as replayed; counted once
  p.inject(p.captured[1]);
  EXPECT_EQ(p.rejections().stale + p.rejections().replayed, 3);
}

TEST(AuthenticatedBus, CountsARepeatedCounterWithOtherBytesAsConflicting) {
  TwoProcesses p;
  p.send(0.1);
  // Only a key holder can sign this: a second sender with the first one's id, so its
  // counter 1 repeats the first's with other bytes (a bug, or someone with the key lying).
  AuthenticationOptions same_id;
  same_id.sender_id = p.sender.senderId();
  AuthenticatedBus twin(p.wire, keyOf(1), [&] { return p.sender_now; }, same_id);
  publish(twin, channels::kGrowthCommand, growth(1, 0.9));
  p.wire.dispatch(0);
  EXPECT_EQ(p.rates, std::vector<double>{0.1});
  EXPECT_EQ(p.rejections().conflicting, 1);
  EXPECT_EQ(p.rejections().replayed, 0);
}

TEST(AuthenticatedBus, AcceptsARestartedSenderAsANewSender) {
  TwoProcesses p;
  p.send(0.1);
  AuthenticatedBus restarted(p.wire, keyOf(1), [&] { return p.sender_now; });
  EXPECT_NE(restarted.senderId(), p.sender.senderId());
  EXPECT_EQ(restarted.nextCounter(), 1u);
  publish(restarted, channels::kGrowthCommand, growth(1, 0.2));
  p.wire.dispatch(0);
  EXPECT_EQ(p.rates, (std::vector<double>{0.1, 0.2}));
}

TEST(AuthenticatedBus, AMessageOnTwoSubscriptionsOfOneChannelIsDeliveredToBoth) {
  TwoProcesses p;
  int second = 0;
  Subscription<vine_lcm::growth_command_t> again(p.receiver, channels::kGrowthCommand,
                                                 [&](const vine_lcm::growth_command_t&) { ++second; });
  p.send(0.1);
  EXPECT_EQ(p.rates.size(), 1u);
  EXPECT_EQ(second, 1);
  EXPECT_EQ(p.rejections().total(), 0) << "one verification per message, not one per subscriber";
}

TEST(MessageBus, CountsEverySubscriptionsDrops) {
  InMemoryBus bus;
  Subscription<vine_lcm::emergency_vent_t> vents(bus, channels::kEmergencyVent, [](const vine_lcm::emergency_vent_t&) {});
  Subscription<vine_lcm::jacobian_calibration_t> calibrations(bus, channels::kJacobianCalibration,
                                                              [](const vine_lcm::jacobian_calibration_t&) {});
  const Bytes garbage = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  bus.publishRaw(channels::kEmergencyVent, garbage.data(), garbage.size());
  bus.publishRaw(channels::kJacobianCalibration, garbage.data(), garbage.size());
  bus.publishRaw(channels::kJacobianCalibration, garbage.data(), 3);
  bus.dispatch(0);
  EXPECT_EQ(vents.counters().dropped_malformed, 1);
  EXPECT_EQ(calibrations.counters().dropped_malformed, 2);
  EXPECT_EQ(bus.droppedMessages(), 3);
}

// ---- key files ----

TEST(BusKey, GeneratesAFreshOwnerOnlyKeyFileAndLoadsIt) {
  const std::string dir = testing::makeTemporaryDirectory("bus_key");
  const BusKey made = BusKey::generate(dir + "/bus.key");
  struct stat info {};
  ASSERT_EQ(::stat((dir + "/bus.key").c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0600u);
  const BusKey loaded = BusKey::load(dir + "/bus.key");
  EXPECT_EQ(std::memcmp(made.bytes(), loaded.bytes(), BusKey::kBytes), 0);
  EXPECT_EQ(made.id(), loaded.id());
  const BusKey other = BusKey::generate(dir + "/other.key");
  EXPECT_NE(std::memcmp(made.bytes(), other.bytes(), BusKey::kBytes), 0) << "a fresh key per call";
  EXPECT_THROW(BusKey::generate(dir + "/bus.key"), InvalidInput) << "never overwrites a key";
}

std::string loadError(const std::string& path) {
  try {
    BusKey::load(path);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(BusKey, RefusesAKeyFileOthersCanRead) {
  const std::string dir = testing::makeTemporaryDirectory("bus_key_mode");
  BusKey::generate(dir + "/bus.key");
  ASSERT_EQ(::chmod((dir + "/bus.key").c_str(), 0644), 0);
  const std::string error = loadError(dir + "/bus.key");
  EXPECT_NE(error.find(dir + "/bus.key"), std::string::npos) << error;
  EXPECT_NE(error.find("mode 0644"), std::string::npos) << error;
  EXPECT_NE(error.find("chmod 600"), std::string::npos) << error;
  ASSERT_EQ(::chmod((dir + "/bus.key").c_str(), 0640), 0);
  EXPECT_NE(loadError(dir + "/bus.key").find("mode 0640"), std::string::npos);
}

TEST(BusKey, RefusesAMissingOrMalformedKeyFileNamingIt) {
  const std::string dir = testing::makeTemporaryDirectory("bus_key_bad");
  EXPECT_NE(loadError(dir + "/missing.key").find("vine key new"), std::string::npos);
  const std::string short_key = dir + "/short.key";
  testing::writeFile(short_key, "abcd\n");
  ASSERT_EQ(::chmod(short_key.c_str(), 0600), 0);
  EXPECT_NE(loadError(short_key).find("64 hex digits"), std::string::npos) << loadError(short_key);
  const std::string not_hex = dir + "/nothex.key";
  testing::writeFile(not_hex, std::string(64, 'z'));
  ASSERT_EQ(::chmod(not_hex.c_str(), 0600), 0);
  EXPECT_NE(loadError(not_hex).find("64 hex digits"), std::string::npos);
  EXPECT_NE(loadError(dir).find("not a regular file"), std::string::npos) << loadError(dir);
}

}  // namespace
}  // namespace vine::bus
