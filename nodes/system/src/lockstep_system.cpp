#include "vine/nodes/lockstep_system.hpp"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "vine/demand.hpp"
#include "vine/nodes/imu_node.hpp"
#include "vine/nodes/servo_node.hpp"
#include "vine/nodes/sim_node.hpp"
#include "vine/nodes/sim_valve_backend.hpp"
#include "vine/nodes/tracker_node.hpp"
#include "vine/nodes/valve_controller.hpp"
#include "vine/visp/camera.hpp"

namespace vine::nodes {
namespace {

ValveControllerOptions valveOptions(const sim::Scenario& scenario) {
  ValveControllerOptions o;
  o.limits = scenario.robot.limits;
  return o;
}

ImuNodeOptions imuOptions(const sim::Scenario& scenario) {
  ImuNodeOptions o;
  o.R_CameraImu_rpy_deg = ImuNodeOptions::rpyDegFrom(scenario.R_CameraImu);
  return o;
}

// Sec. IV-B: a dot tracker on a light, the marker tracker on a coloured marker, the template
// tracker on a point of the scene (a tunnel's mouth: texture, no colour of its own).
visp::TrackerKind trackerFor(sim::TargetKind kind, const LockstepOptions& o) {
  switch (kind) {
    case sim::TargetKind::kLight: return visp::TrackerKind::kDot;
    case sim::TargetKind::kMarker: return o.marker_tracker;
    case sim::TargetKind::kPoint: return visp::TrackerKind::kTemplate;
  }
  return visp::TrackerKind::kTemplate;
}

TrackerNodeOptions trackerOptions(const sim::Scenario& scenario, const LockstepOptions& o) {
  TrackerNodeOptions t;
  for (std::size_t i = 0; i < scenario.targets.size(); ++i) {
    t.kind_per_target[static_cast<int>(i)] = trackerFor(scenario.targets[i].kind, o);
  }
  return t;
}

}  // namespace

bool RunSummary::allReached() const {
  return std::all_of(targets.begin(), targets.end(), [](const TargetOutcome& t) { return t.reached; });
}

struct LockstepSystem::Nodes {
  Nodes(const sim::Scenario& scenario, const LockstepOptions& o)
      : bus(delivered, o.loss),
        camera(scenario.camera),
        sim(SimNodeOptions{}, scenario, bus),
        valve_backend(bus),
        valves(valveOptions(scenario), bus, valve_backend),
        imu_source(bus),
        imu(imuOptions(scenario), bus, imu_source),
        tracker(trackerOptions(scenario, o), visp::toVispCamera(camera), bus),
        servo(ServoNodeOptions{o.servo, o.main_tube_kpa, /*subscribe_features=*/false}, scenario.robot, camera, bus),
        accepted_commands(bus, bus::channels::kPressureState, [this](const vine_lcm::pressure_state_t& s) {
          for (double p : s.setpoint_spam_pressure_kpa) max_setpoint_kpa = std::max(max_setpoint_kpa, p);
        }) {}
  bus::InMemoryBus delivered;
  bus::LossyBus bus;  // every node publishes through it (a pass-through without loss)
  KannalaBrandtCamera camera;
  SimNode sim;
  SimValveBackend valve_backend;
  ValveController valves;
  SimImuSource imu_source;
  ImuNode imu;
  TrackerNode tracker;
  ServoNode servo;
  double max_setpoint_kpa = 0.0;
  bus::Subscription<vine_lcm::pressure_state_t> accepted_commands;
  std::optional<bus::Subscription<vine_lcm::image_feature_t>> features;  // to the servo, delayed
};

LockstepSystem::LockstepSystem(const sim::Scenario& scenario, const LockstepOptions& options)
    : scenario_(scenario), options_(options), nodes_(std::make_unique<Nodes>(scenario_, options_)) {
  if (options_.tick_us <= 0 || options_.servo_period_us <= 0 || options_.servo_period_us % options_.tick_us != 0) {
    throw InvalidInput("servo period: must be a positive multiple of the " + std::to_string(options_.tick_us) + " us tick");
  }
  feature_delay_us_ = options_.feature_delay_us >= 0
                          ? options_.feature_delay_us
                          : static_cast<std::int64_t>(std::llround(options_.servo.gains.loop_delay_s * 1e6));
  nodes_->features.emplace(nodes_->bus, bus::channels::kFeature, [this](const vine_lcm::image_feature_t& f) {
    features_in_flight_.push_back({now_us_ + feature_delay_us_, f});
  });
  nodes_->delivered.subscribeAll([this](const std::string& channel, const std::uint8_t* data, std::size_t size) {
    if (options_.record && (options_.record_images || channel != bus::channels::kCamera)) recorded_.push_back({now_us_, channel, std::vector<std::uint8_t>(data, data + size)});
    ++message_counts_[channel];
  });
}

LockstepSystem::~LockstepSystem() = default;

bus::MessageBus& LockstepSystem::bus() { return nodes_->bus; }

const sim::Simulator& LockstepSystem::simulator() const { return nodes_->sim.simulator(); }

sim::Simulator& LockstepSystem::simulator() { return nodes_->sim.simulator(); }

const sim::ScenarioOperator& LockstepSystem::scenarioOperator() const { return nodes_->sim.scenarioOperator(); }

RunSummary LockstepSystem::run(const std::function<void(std::int64_t)>& on_tick) {
  const auto wall_start = std::chrono::steady_clock::now();
  Nodes& n = *nodes_;
  RunSummary summary;
  for (const sim::TargetSpec& t : scenario_.targets) summary.targets.push_back({t.name});
  const std::int64_t duration_us = static_cast<std::int64_t>(scenario_.duration_s * 1e6);
  bool calibrating = options_.max_calibration_s > 0.0;
  n.sim.holdScenario(calibrating);
  std::int64_t end_us = options_.start_utime + (calibrating ? static_cast<std::int64_t>(options_.max_calibration_s * 1e6) : 0) + duration_us;
  for (now_us_ = options_.start_utime; now_us_ <= end_us; now_us_ += options_.tick_us) {
    const servo::ServoState state = n.servo.controller().state();
    const bool refused_for_now = state == servo::ServoState::kCalibrationFailed && !n.servo.controller().calibrationRetryPending();
    if (calibrating && (n.servo.controller().calibration() || refused_for_now)) {
      calibrating = false;  // the scenario's operator takes over now
      n.sim.holdScenario(false);
      summary.calibration_s = (now_us_ - options_.start_utime) * 1e-6;
      end_us = now_us_ + duration_us;
    }
    // The order of a tick: the world, the valves' loop, the IMU, the camera pipeline, the servo.
    n.bus.advanceTo(now_us_);
    n.sim.step(now_us_);
    n.bus.dispatch(0);
    n.valves.step(now_us_);
    n.imu.step(now_us_);
    n.tracker.step(now_us_);
    n.bus.dispatch(0);
    deliverDelayedFeatures();
    if ((now_us_ - options_.start_utime) % options_.servo_period_us == 0) {
      n.servo.step(now_us_);
      n.bus.dispatch(0);
    }
    if ((now_us_ - options_.start_utime) % 33000 == 0) trackTargets(summary);
    if (on_tick) on_tick(now_us_);
  }
  finishSummary(summary);
  summary.simulated_s = (end_us - options_.start_utime) * 1e-6;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

// The features whose delay has passed, in order, to the servo (as its subscription would).
void LockstepSystem::deliverDelayedFeatures() {
  while (!features_in_flight_.empty() && features_in_flight_.front().due_us <= now_us_) {
    nodes_->servo.feedFeature(features_in_flight_.front().feature);
    features_in_flight_.pop_front();
  }
}

void LockstepSystem::trackTargets(RunSummary& summary) {
  sim::Simulator& sim = nodes_->sim.simulator();
  const sim::ScenarioOperator& scenario_operator = nodes_->sim.scenarioOperator();
  const std::vector<std::int64_t>& reached = scenario_operator.reachedUs();
  for (std::size_t i = 0; i < summary.targets.size(); ++i) {
    TargetOutcome& t = summary.targets[i];
    t.closest_approach_m = std::min(t.closest_approach_m, sim.targetTruth(i).distance_from_tip_m);
    if (!t.reached && i < reached.size() && reached[i] >= 0) {
      t.reached = true;
      t.time_s = (reached[i] - scenario_operator.startUs()) * 1e-6;  // scenario time
    }
  }
}

void LockstepSystem::finishSummary(RunSummary& summary) {
  const servo::ServoStatus& status = nodes_->servo.output().status;
  summary.final_angular_error_deg = status.angular_error_deg;
  summary.final_pixel_error_px = status.pixel_error_px;
  summary.max_pressure_kpa = nodes_->max_setpoint_kpa;
  summary.calibration_attempts = status.calibration_attempts;
  if (const auto& cal = nodes_->servo.controller().calibration()) {
    summary.calibration_ok = true;
    summary.calibrated_jacobian = cal->D_p_s;
  } else if (status.calibration_failure != servo::CalibrationFailure::kNone) {
    summary.calibration_failure = status.calibration_sentence;
  } else if (status.state == servo::ServoState::kCalibrating) {
    summary.calibration_failure = "the calibration had not finished when the run ended";
  }
  summary.messages_per_channel = message_counts_;
  summary.bus_loss_per_channel = nodes_->bus.perChannel();
  summary.drops_per_channel[bus::channels::kPressureCommand] = nodes_->valves.state().commands_dropped;
  summary.drops_per_channel[bus::channels::kCamera] = nodes_->tracker.cameraCounters().dropped();
  summary.drops_per_channel[bus::channels::kFeature] = nodes_->features->counters().dropped();
  summary.drops_per_channel[bus::channels::kSensorPressures] = nodes_->valve_backend.droppedReadings();
  summary.drops_per_channel["servo inputs"] = nodes_->servo.inputsDropped();
}

void writeLcmLog(const std::vector<RecordedMessage>& messages, const std::string& path) {
  lcm::LogFile log(path, "w");
  if (!log.good()) throw InvalidInput(path + ": cannot open the LCM log for writing");
  std::int64_t event_number = 0;
  for (const RecordedMessage& m : messages) {
    lcm::LogEvent event;
    event.eventnum = event_number++;
    event.timestamp = m.utime;
    event.channel = m.channel;
    event.datalen = static_cast<int32_t>(m.bytes.size());
    event.data = const_cast<std::uint8_t*>(m.bytes.data());
    log.writeEvent(&event);
  }
}

}  // namespace vine::nodes
