#include "vine/bus/message_bus.hpp"

#include <lcm/lcm-cpp.hpp>

#include <sys/select.h>

#include <algorithm>
#include <cstdlib>

#include "vine/demand.hpp"

namespace vine::bus {

std::string resolveLcmUrl(const std::string& command_line_url) {
  if (!command_line_url.empty()) return command_line_url;
  const char* environment = std::getenv("LCM_DEFAULT_URL");
  if (environment && *environment) return environment;
  return kDefaultLcmUrl;
}

ChannelCounters& MessageBus::addSubscriptionCounters(const std::string& channel) {
  subscription_counters_.emplace_back(channel, ChannelCounters{});
  return subscription_counters_.back().second;
}

std::int64_t MessageBus::droppedMessages() const {
  std::int64_t dropped = rejectedTotal();
  for (const auto& entry : subscription_counters_) {
    dropped += entry.second.dropped_malformed + entry.second.dropped_invalid;
  }
  return dropped;
}

LcmBus::LcmBus(const std::string& url) : lcm_(std::make_unique<lcm::LCM>(url)) {
  if (!lcm_->good()) throw InvalidInput("--lcm-url: LCM could not start on '" + url + "'");
}

LcmBus::~LcmBus() = default;

void LcmBus::publishRaw(const std::string& channel, const void* data, std::size_t size) {
  lcm_->publish(channel, data, static_cast<unsigned int>(size));
}

void LcmBus::subscribeRaw(const std::string& channel, RawHandler handler) {
  handlers_.push_back(std::make_unique<RawHandler>(std::move(handler)));
  RawHandler* stored = handlers_.back().get();
  lcm_->subscribeFunction(
      channel,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string& name, RawHandler* h) {
        (*h)(name, static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size);
      },
      stored);
}

int LcmBus::dispatch(int timeout_ms) {
  int delivered = 0;
  while (lcm_->handleTimeout(delivered == 0 ? timeout_ms : 0) > 0) ++delivered;
  return delivered;
}

int LcmBus::dispatchMicros(std::int64_t timeout_us) {
  const int fd = lcm_->getFileno();
  fd_set readable;
  FD_ZERO(&readable);
  FD_SET(fd, &readable);
  timeval timeout{};
  timeout.tv_sec = static_cast<time_t>(std::max<std::int64_t>(0, timeout_us) / 1'000'000);
  timeout.tv_usec = static_cast<suseconds_t>(std::max<std::int64_t>(0, timeout_us) % 1'000'000);
  if (select(fd + 1, &readable, nullptr, nullptr, &timeout) <= 0) return 0;  // timeout or EINTR
  return dispatch(0);
}

int LcmBus::fileno() const { return lcm_->getFileno(); }

void InMemoryBus::publishRaw(const std::string& channel, const void* data, std::size_t size) {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  queue_.push_back({channel, std::vector<std::uint8_t>(bytes, bytes + size)});
}

void InMemoryBus::subscribeRaw(const std::string& channel, RawHandler handler) {
  handlers_.emplace(channel, std::move(handler));
}

int InMemoryBus::dispatch(int /*timeout_ms*/) {
  int delivered = 0;
  while (!queue_.empty()) {
    const Message message = std::move(queue_.front());
    queue_.pop_front();
    for (const RawHandler& h : all_handlers_) h(message.channel, message.bytes.data(), message.bytes.size());
    const auto range = handlers_.equal_range(message.channel);
    for (auto it = range.first; it != range.second; ++it) {
      it->second(message.channel, message.bytes.data(), message.bytes.size());
    }
    ++delivered;
  }
  return delivered;
}

}  // namespace vine::bus
