// The cost of authentication on the bus (bus/authentication.hpp): one pressure command (the
// valves read ~30/s, the sensor readings 500/s) and one grey VGA camera frame (30/s), each
// through a subscription on a plain in-memory bus (the baseline: decode and check) and on an
// authenticated one (sign, verify the MAC and freshness, then the same decode and check).
// Report the ratio of the two in the same run (docs/security.md).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "vine/bus/authentication.hpp"
#include "vine/bus/typed_channel.hpp"

namespace {

vine::bus::BusKey benchKey() {
  std::array<std::uint8_t, vine::bus::BusKey::kBytes> bytes{};
  bytes.fill(3);
  return vine::bus::BusKey::fromBytes(bytes);
}

vine_lcm::pressure_command_t command() {
  vine_lcm::pressure_command_t c{};
  c.utime = 1;
  c.spam_pressure_kpa[0] = 4.0;
  c.main_tube_pressure_kpa = 10.0;
  return c;
}

vine_lcm::camera_image_t greyFrame() {
  vine_lcm::camera_image_t image{};
  image.width = 640;
  image.height = 480;
  image.channels = 1;
  image.data_size = 640 * 480;
  image.data.assign(static_cast<std::size_t>(image.data_size), 128);
  return image;
}

// Publishes `message` and delivers it to one subscription, `authenticated` or not.
template <typename T>
void roundTrip(benchmark::State& state, const T& message, bool authenticated) {
  vine::bus::InMemoryBus wire;
  std::int64_t now = 1'700'000'000'000'000;
  vine::bus::AuthenticatedBus sender(wire, benchKey(), [&] { return now; });
  vine::bus::AuthenticatedBus receiver(wire, benchKey(), [&] { return now; });
  vine::bus::MessageBus& out = authenticated ? static_cast<vine::bus::MessageBus&>(sender) : wire;
  vine::bus::MessageBus& in = authenticated ? static_cast<vine::bus::MessageBus&>(receiver) : wire;
  std::int64_t delivered = 0;
  vine::bus::Subscription<T> subscription(in, "BENCH", [&](const T&) { ++delivered; });
  for (auto _ : state) {
    vine::bus::publish(out, "BENCH", message);
    wire.dispatch(0);
    ++now;
  }
  if (delivered != static_cast<std::int64_t>(state.iterations())) state.SkipWithError("a message was refused");
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * message.getEncodedSize());
}

void BM_PressureCommandPlain(benchmark::State& state) { roundTrip(state, command(), false); }
void BM_PressureCommandAuthenticated(benchmark::State& state) { roundTrip(state, command(), true); }
void BM_CameraFramePlain(benchmark::State& state) { roundTrip(state, greyFrame(), false); }
void BM_CameraFrameAuthenticated(benchmark::State& state) { roundTrip(state, greyFrame(), true); }
BENCHMARK(BM_PressureCommandPlain);
BENCHMARK(BM_PressureCommandAuthenticated);
BENCHMARK(BM_CameraFramePlain)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CameraFrameAuthenticated)->Unit(benchmark::kMicrosecond);

}  // namespace
