#include "vine/bus/lossy_bus.hpp"

#include <algorithm>
#include <cmath>

#include "vine/demand.hpp"
#include "vine/random.hpp"

namespace vine::bus {
namespace {

void requireFraction(double value, double upper, const std::string& name) {
  if (!std::isfinite(value) || value < 0.0 || value > upper) {
    throw InvalidInput(name + ": must be in [0, " + (upper < 1.0 ? "1)" : "1]"));
  }
}

// FNV-1a: a fixed hash of the channel's name (std::hash is not specified across libraries).
std::uint64_t channelHash(const std::string& channel) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : channel) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

void LossOptions::validate() const {
  requireFraction(drop_fraction, 0.999, "loss.drop_fraction");
  for (const auto& [channel, fraction] : drop_fraction_per_channel) {
    requireFraction(fraction, 0.999, "loss.drop_fraction_per_channel." + channel);
  }
  requireFraction(delay_fraction, 1.0, "loss.delay_fraction");
  if (!std::isfinite(max_delay_ms) || max_delay_ms <= 0.0) throw InvalidInput("loss.max_delay_ms: must be > 0");
}

bool LossOptions::lossless() const {
  return drop_fraction == 0.0 && delay_fraction == 0.0 &&
         std::all_of(drop_fraction_per_channel.begin(), drop_fraction_per_channel.end(),
                     [](const auto& entry) { return entry.second == 0.0; });
}

LossyBus::LossyBus(MessageBus& inner, const LossOptions& options) : inner_(inner), options_(options) {
  options_.validate();
}

double LossyBus::uniform(std::mt19937_64& random) { return unitInterval(random()); }

LossyBus::ChannelStream& LossyBus::streamOf(const std::string& channel) {
  auto it = streams_.find(channel);
  if (it == streams_.end()) {
    const auto own = options_.drop_fraction_per_channel.find(channel);
    const double fraction = own != options_.drop_fraction_per_channel.end() ? own->second : options_.drop_fraction;
    it = streams_.emplace(channel, ChannelStream{std::mt19937_64(options_.seed ^ channelHash(channel)), fraction}).first;
  }
  return it->second;
}

void LossyBus::publishRaw(const std::string& channel, const void* data, std::size_t size) {
  if (options_.lossless()) return inner_.publishRaw(channel, data, size);
  ChannelLoss& counts = per_channel_[channel];
  ++counts.published;
  ChannelStream& stream = streamOf(channel);
  if (uniform(stream.random) < stream.drop_fraction) {
    ++counts.dropped;
    return;
  }
  if (options_.delay_fraction > 0.0 && uniform(stream.random) < options_.delay_fraction) {
    ++counts.delayed;
    const auto delay_us = static_cast<std::int64_t>(std::ceil(uniform(stream.random) * options_.max_delay_ms * 1e3));
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    delayed_.push_back({now_us_ + std::max<std::int64_t>(1, delay_us), channel, {bytes, bytes + size}});
    return;
  }
  inner_.publishRaw(channel, data, size);
}

void LossyBus::subscribeRaw(const std::string& channel, RawHandler handler) { inner_.subscribeRaw(channel, std::move(handler)); }

void LossyBus::advanceTo(std::int64_t now_us) { now_us_ = now_us; }

int LossyBus::dispatch(int timeout_ms) {
  if (!delayed_.empty()) {
    std::vector<Delayed> waiting;
    for (Delayed& d : delayed_) {
      if (d.due_us <= now_us_) {
        inner_.publishRaw(d.channel, d.bytes.data(), d.bytes.size());
      } else {
        waiting.push_back(std::move(d));
      }
    }
    delayed_.swap(waiting);
  }
  return inner_.dispatch(timeout_ms);
}

}  // namespace vine::bus
