// `vine replay`'s core on a recorded run: steps per second of the servo fed from the log
// (data/logs/fig19_grow_to_light.lcmlog), and reading the log strictly.
#include <benchmark/benchmark.h>

#include "vine/visp/camera_file.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/nodes/servo_replay.hpp"

namespace {

const std::string kSource = VINE_SOURCE_DIR;
const std::string kLog = kSource + "/data/logs/fig19_grow_to_light.lcmlog";

void BM_ReadServoLog(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(vine::nodes::readServoLog(kLog).statuses.size());
}
BENCHMARK(BM_ReadServoLog)->Unit(benchmark::kMillisecond);

void BM_ReplayServo(benchmark::State& state) {
  const vine::RobotParameters robot = vine::io::loadRobotYaml(kSource + "/config/robot.yaml");
  vine::nodes::ServoNodeOptions options;
  options.servo = vine::io::loadServoYaml(kSource + "/config/servo.yaml", robot);
  const auto camera = vine::visp::loadCameraYaml(kSource + "/config/cameras/tip_fisheye_170.yaml");
  const vine::nodes::ServoLog log = vine::nodes::readServoLog(kLog);
  std::int64_t steps = 0;
  for (auto _ : state) steps += vine::nodes::replayServo(log, options, robot, camera).steps;
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplayServo)->Unit(benchmark::kMillisecond);

}  // namespace
