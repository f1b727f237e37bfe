#pragma once
// Typed publish/subscribe over a MessageBus. Every received message is decoded (LCM checks
// the type fingerprint and the length), checked (message_checks.hpp), and counted: a message
// that fails either is dropped, counted, and never reaches the handler. A message may carry
// an authentication trailer after its LCM bytes (authentication_trailer.hpp): decoding reads
// the LCM bytes only, so a reader without the key (a log, a plot, lcm-spy) still reads it.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vine/bus/authentication_trailer.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/bus/message_checks.hpp"

namespace vine::bus {

template <typename T>
void publish(MessageBus& bus, const std::string& channel, const T& message) {
  std::vector<std::uint8_t> buffer(static_cast<std::size_t>(message.getEncodedSize()));
  message.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
  bus.publishRaw(channel, buffer.data(), buffer.size());
}

/// Decodes and checks one raw message; nullopt (and the counter bumped) if it fails.
template <typename T>
std::optional<T> decodeChecked(const std::uint8_t* data, std::size_t size, ChannelCounters& counters) {
  T message;
  bool decoded = false;
  if (declaredLengthsPlausible<T>(data, size)) {
    try {
      const int used = message.decode(data, 0, static_cast<int>(size));
      decoded = used == static_cast<int>(size) ||
                (hasAuthenticationTrailer(data, size) && used == static_cast<int>(size - kAuthenticationTrailerBytes));
    } catch (const std::exception&) {  // bad_alloc / length_error from a hostile length
      decoded = false;
    }
  }
  if (!decoded) {
    ++counters.dropped_malformed;
    return std::nullopt;
  }
  if (!isWellFormed(message)) {
    ++counters.dropped_invalid;
    return std::nullopt;
  }
  ++counters.received;
  return message;
}

/// Subscribes to `channel`: the handler sees only decoded, well-formed messages of type T,
/// while this object lives. (A bus keeps its raw handlers for its own life, so a subscription
/// made in a function, e.g. a wait for one reply, leaves an inert handler behind, never one
/// that calls into a destroyed object.)
template <typename T>
class Subscription {
 public:
  using Handler = std::function<void(const T&)>;
  Subscription(MessageBus& bus, std::string channel, Handler handler)
      : bus_(bus), channel_(std::move(channel)), handler_(std::make_shared<Handler>(std::move(handler))),
        counters_(bus.addSubscriptionCounters(channel_)) {
    bus.subscribeRaw(channel_, [live = handler_, counters = &counters_](const std::string&, const std::uint8_t* data,
                                                                        std::size_t size) {
      if (!*live) return;  // this Subscription is gone
      if (std::optional<T> message = decodeChecked<T>(data, size, *counters)) (*live)(*message);
    });
  }
  ~Subscription() { *handler_ = nullptr; }
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;

  /// Decoding and validation counts, with the messages the bus rejected on this channel.
  ChannelCounters counters() const {
    ChannelCounters c = counters_;
    c.dropped_rejected = bus_.rejected(channel_);
    return c;
  }
  const std::string& channel() const { return channel_; }

 private:
  MessageBus& bus_;
  std::string channel_;
  std::shared_ptr<Handler> handler_;  // shared with the raw handler, which outlives this object
  ChannelCounters& counters_;         // owned by the bus (MessageBus::addSubscriptionCounters)
};

/// Channel names (docs/channels.md has the table of types, rates and publishers).
namespace channels {
inline constexpr const char* kPressureCommand = "VINE_PRESSURE_CMD";
inline constexpr const char* kPressureState = "VINE_PRESSURE_STATE";
inline constexpr const char* kValveOutput = "VINE_VALVE_OUTPUT";
inline constexpr const char* kSensorPressures = "VINE_SENSOR_PRESSURES";
inline constexpr const char* kGrowthCommand = "VINE_GROWTH_CMD";
inline constexpr const char* kGrowthState = "VINE_GROWTH_STATE";
inline constexpr const char* kImu = "VINE_IMU";
inline constexpr const char* kFeature = "VINE_FEATURE";
inline constexpr const char* kCamera = "VINE_CAMERA";
inline constexpr const char* kDesignation = "VINE_DESIGNATION";
inline constexpr const char* kWaypoints = "VINE_WAYPOINTS";
inline constexpr const char* kEmergencyVent = "VINE_EMERGENCY_VENT";
inline constexpr const char* kManual = "VINE_MANUAL";
inline constexpr const char* kOperator = "VINE_OPERATOR";
inline constexpr const char* kServoStatus = "VINE_SERVO_STATUS";
inline constexpr const char* kJacobianCalibration = "VINE_JACOBIAN_CALIBRATION";
inline constexpr const char* kHealth = "VINE_HEALTH";
inline constexpr const char* kSimTruth = "VINE_SIM_TRUTH";
inline constexpr const char* kSimImuRaw = "VINE_SIM_IMU_RAW";
inline constexpr const char* kSimBody = "VINE_SIM_BODY";
inline constexpr const char* kSpinEstimates = "VINE_SPIN_ESTIMATES";
/// Every name above (tests iterate over it so that no channel is forgotten).
inline constexpr std::array<const char*, 21> kAll = {
    kPressureCommand, kPressureState, kValveOutput, kSensorPressures, kGrowthCommand, kGrowthState,
    kImu,             kFeature,       kCamera,      kDesignation,     kWaypoints,     kEmergencyVent,
    kManual,          kServoStatus,   kJacobianCalibration, kHealth,  kSimTruth,      kSimImuRaw,
    kOperator,        kSimBody,       kSpinEstimates};
}  // namespace channels

}  // namespace vine::bus
