#include "node_rigs.hpp"

#include <algorithm>
#include <cmath>

namespace vine::testing {

void RecordingBus::publishRaw(const std::string& channel, const void* data, std::size_t size) {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  published_.emplace_back(channel, Bytes(bytes, bytes + size));
  inner_.publishRaw(channel, data, size);
}

void RecordingBus::subscribeRaw(const std::string& channel, bus::RawHandler handler) {
  if (!frozen_) node_subscriptions_.insert(channel);
  inner_.subscribeRaw(channel, std::move(handler));
}

void RecordingBus::inject(const std::string& channel, const Bytes& bytes) {
  inner_.publishRaw(channel, bytes.data(), bytes.size());
}

// ---- valve controller ----

ValveRig::ValveRig(const nodes::ValveControllerOptions& options) : backend(bus), controller(options, bus, backend) {
  bus.freezeSubscriptions();
  bus.subscribeRaw(bus::channels::kValveOutput, [this](const std::string&, const std::uint8_t* d, std::size_t n) {
    bus::ChannelCounters c;
    if (auto m = bus::decodeChecked<vine_lcm::valve_output_t>(d, n, c)) {
      drive = nodes::ValveDrive{{m->spam_valve[0], m->spam_valve[1], m->spam_valve[2]}, m->main_tube_valve};
    }
  });
  states = std::make_unique<bus::Subscription<vine_lcm::pressure_state_t>>(
      bus, bus::channels::kPressureState, [this](const vine_lcm::pressure_state_t& s) {
        last_state = s;
        ++state_count;
        for (double p : s.setpoint_spam_pressure_kpa) max_setpoint_kpa = std::max(max_setpoint_kpa, p);
      });
  growth = std::make_unique<bus::Subscription<vine_lcm::growth_command_t>>(
      bus, bus::channels::kGrowthCommand, [this](const vine_lcm::growth_command_t& g) { growth_stops += g.rate_per_s == 0.0; });
}

nodes::ValveControllerOptions ValveRig::options() {
  nodes::ValveControllerOptions o;
  o.limits = RobotParameters::paperDefault().limits;
  return o;
}

void ValveRig::command(double p1, double p2, double p3, double main_tube) {
  vine_lcm::pressure_command_t c{};
  c.utime = now;
  c.sequence = ++sequence;
  c.spam_pressure_kpa[0] = p1;
  c.spam_pressure_kpa[1] = p2;
  c.spam_pressure_kpa[2] = p3;
  c.main_tube_pressure_kpa = main_tube;
  bus::publish(bus, bus::channels::kPressureCommand, c);
}

void ValveRig::emergencyVent(bool reset) {
  vine_lcm::emergency_vent_t vent{};
  vent.utime = now;
  vent.reset = reset;
  bus::publish(bus, bus::channels::kEmergencyVent, vent);
}

void ValveRig::run(double seconds, const std::function<void()>& every_33ms, const std::function<void()>& every_tick) {
  const std::int64_t end = now + static_cast<std::int64_t>(seconds * 1e6);
  while (now < end) {
    if (every_33ms && now % 33000 < kValvePeriodUs) every_33ms();
    vine_lcm::sensor_pressures_t s{};
    s.utime = now;
    for (int i = 0; i < 3; ++i) s.spam_pressure_kpa[i] = plant.pressure_kpa[i];
    s.main_tube_pressure_kpa = plant.pressure_kpa[3];
    if (sensors_alive) bus::publish(bus, bus::channels::kSensorPressures, s);
    if (every_tick) every_tick();
    bus.dispatch(0);
    controller.step(now);
    bus.dispatch(0);
    plant.step(drive, kValvePeriodUs * 1e-6);
    max_spam_kpa = std::max({max_spam_kpa, plant.pressure_kpa[0], plant.pressure_kpa[1], plant.pressure_kpa[2]});
    now += kValvePeriodUs;
  }
}

// ---- servo ----

ServoRig::ServoRig(const nodes::ServoNodeOptions& options, const servo::testing::PlantOptions& plant_options)
    : plant(plant_options), node(options, plant_options.robot, plant_options.camera, bus) {
  bus.freezeSubscriptions();
  command_sub = std::make_unique<bus::Subscription<vine_lcm::pressure_command_t>>(
      bus, bus::channels::kPressureCommand, [this](const vine_lcm::pressure_command_t& c) { commands.push_back(c); });
  growth_sub = std::make_unique<bus::Subscription<vine_lcm::growth_command_t>>(
      bus, bus::channels::kGrowthCommand, [this](const vine_lcm::growth_command_t& g) {
        ++growth_datagrams;
        if (!growth_words.isNew(g)) return;  // a repeat of the servo's last word
        growth_commands.push_back(g);  // obeyed as the simulator's node does (growth_command_t)
        if (g.kind == vine_lcm::growth_command_t::KIND_HOLD) {
          growth_held = true;
        } else if (g.kind == vine_lcm::growth_command_t::KIND_RELEASE) {
          growth_held = false;
        } else {
          operator_rate_per_s = std::max(0.0, g.rate_per_s);
          growth_held = false;
        }
        plant.setGrowthRate(growth_held ? 0.0 : operator_rate_per_s);
      });
  status_sub = std::make_unique<bus::Subscription<vine_lcm::servo_status_t>>(
      bus, bus::channels::kServoStatus, [this](const vine_lcm::servo_status_t& s) { statuses.push_back(s); });
}

nodes::ServoNodeOptions ServoRig::defaultOptions() {
  nodes::ServoNodeOptions o;
  o.servo.waypoints.advance_when_aligned = false;  // the operator switches targets
  return o;
}

void ServoRig::designate(int target_id, const Eigen::Vector3d& d_Base) {
  targets[target_id] = d_Base;
  vine_lcm::designation_t d{};
  d.utime = now_us;
  d.sequence = target_id + 1;
  d.target_id = target_id;
  d.kind = vine_lcm::designation_t::KIND_OBJECT;
  bus::publish(bus, bus::channels::kDesignation, d);
}

void ServoRig::frame(const std::function<void()>& between) {
  ++sequence;
  const int target_id = statuses.empty() ? 0 : statuses.back().target_id;
  const auto target = targets.find(target_id);
  if (target != targets.end()) {  // the tracker follows the servo's current target
    const servo::FeatureInput in = plant.feature(target->second, target_id, sequence, now_us);
    vine_lcm::image_feature_t f{};
    f.utime = now_us;
    f.frame_utime = now_us;
    f.sequence = sequence;
    f.target_id = target_id;
    f.valid = in.valid && !target_lost;
    if (f.valid) {
      f.quality = 1.0;
      for (int k = 0; k < 2; ++k) {
        f.normalised_xy[k] = in.s[k];
        f.pixel_uv[k] = in.uv_px[k];
      }
    }
    bus::publish(bus, bus::channels::kFeature, f);
  }
  const servo::ImuInput imu_in = plant.imu(sequence, now_us);
  vine_lcm::imu_t imu{};
  imu.utime = now_us;
  imu.sequence = sequence;
  for (int k = 0; k < 3; ++k) imu.gravity_camera_mps2[k] = imu_in.gravity_Cam[k];
  imu.orientation_wxyz[0] = 1.0;
  imu.calibration_system = imu.calibration_gyro = imu.calibration_accel = imu.calibration_mag = 3;
  bus::publish(bus, bus::channels::kImu, imu);
  vine_lcm::pressure_state_t p{};
  p.utime = now_us;
  for (int i = 0; i < 3; ++i) p.measured_spam_pressure_kpa[i] = plant.pressures()[i];
  p.last_command_sequence = commands.empty() ? -1 : commands.back().sequence;
  bus::publish(bus, bus::channels::kPressureState, p);
  vine_lcm::growth_state_t g{};
  g.utime = now_us;
  g.alpha = plant.alpha();
  g.rate_per_s = plant.growthRate();
  g.growing = plant.growthRate() > 0.0;
  bus::publish(bus, bus::channels::kGrowthState, g);
  if (between) between();
  bus.dispatch(0);
  node.step(now_us);
  bus.dispatch(0);
  plant.advance(kFrameUs * 1e-6, node.output().command.setpoint_kpa);
  now_us += kFrameUs;
}

bool ServoRig::calibrate(int max_frames) {
  for (int k = 0; k < max_frames; ++k) {
    frame();
    const servo::ServoState state = node.controller().state();
    if (state != servo::ServoState::kCalibrating && state != servo::ServoState::kIdle) break;
  }
  return node.controller().calibration().has_value();
}

void ServoRig::growthCommand(double rate_per_s) {
  vine_lcm::growth_command_t g{};
  g.utime = now_us;
  g.sequence = ++growth_sequence;
  g.rate_per_s = rate_per_s;
  bus::publish(bus, bus::channels::kGrowthCommand, g);
}

double ServoRig::currentErrorDeg() const {
  const int target_id = statuses.empty() ? 0 : statuses.back().target_id;
  const auto target = targets.find(target_id);
  return target == targets.end() ? std::nan("") : plant.offAxisAngleRad(target->second) * 180.0 / M_PI;
}

}  // namespace vine::testing
