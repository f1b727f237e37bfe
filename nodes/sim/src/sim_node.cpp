#include "vine/nodes/sim_node.hpp"

#include <algorithm>
#include <cmath>

namespace vine::nodes {

SimNode::SimNode(const SimNodeOptions& options, const sim::Scenario& scenario, bus::MessageBus& bus)
    : options_(options),
      scenario_(scenario),
      simulator_(scenario_),
      operator_(scenario_),
      bus_(bus),
      frames_(options.frame_rate_hz),
      growth_state_(options.growth_state_rate_hz),
      truth_(options.truth_rate_hz),
      designation_(options.designation_rate_hz),
      body_(options.body_rate_hz),
      valves_(bus, bus::channels::kValveOutput,
              [this](const vine_lcm::valve_output_t& m) {
                sim::ValveOutputs out;
                for (int i = 0; i < 3; ++i) out.spam[i] = m.spam_valve[i];
                out.main_tube = m.main_tube_valve;
                simulator_.setValveOutputs(out);
                valve_output_received_ = true;
              }),
      growth_(bus, bus::channels::kGrowthCommand, [this](const vine_lcm::growth_command_t& m) { onGrowthCommand(m); }),
      servo_status_(bus, bus::channels::kServoStatus, [this](const vine_lcm::servo_status_t& m) { onServoStatus(m); }) {}

void SimNode::onGrowthCommand(const vine_lcm::growth_command_t& m) {
  if (!growth_words_.isNew(m)) return;
  if (m.kind == vine_lcm::growth_command_t::KIND_HOLD) {
    growth_held_ = true;
    return;
  }
  if (m.kind == vine_lcm::growth_command_t::KIND_RELEASE) {
    growth_held_ = false;
    return;
  }
  growth_held_ = false;  // a rate: the operator's newest word, which also lifts a hold
  if (m.rate_per_s > 0.0) {
    growth_override_per_s_ = m.rate_per_s;
    growth_stopped_ = false;
    return;
  }
  if (!growth_stopped_) ++growth_stops_;
  growth_stopped_ = true;  // lifted when the servo next enters Aligned (not by being aligned already)
}

void SimNode::onServoStatus(const vine_lcm::servo_status_t& m) {
  const bool aligned = m.state == vine_lcm::servo_status_t::STATE_ALIGNED;
  if (growth_stopped_ && aligned && !servo_was_aligned_) {
    growth_stopped_ = false;  // the operator resumes: the servo is aligned again
    ++growth_resumes_;
  }
  servo_was_aligned_ = aligned;
  servo_state_ = m.state;
}

void SimNode::designateAgainIfLost(std::int64_t now_us) {
  const bool servo_lost_target = servo_state_ == vine_lcm::servo_status_t::STATE_TARGET_LOST ||
                                 servo_state_ == vine_lcm::servo_status_t::STATE_SEARCHING;
  if (!servo_lost_target || options_.redesignate_after_s <= 0.0 || last_designated_ < 0) {
    lost_since_us_ = -1;
    return;
  }
  if (lost_since_us_ < 0) lost_since_us_ = now_us;
  if ((now_us - lost_since_us_) * 1e-6 < options_.redesignate_after_s) return;
  lost_since_us_ = now_us;  // wait as long again before the next click
  const sim::TargetTruth target = simulator_.targetTruth(static_cast<std::size_t>(last_designated_));
  if (!target.in_field || target.occluded) return;  // nothing to click on
  ++designation_sequence_;
  ++redesignations_;
  publishDesignation(now_us);
}

void SimNode::boardWatchdog(std::int64_t now_us) {
  if (valve_output_received_) {
    valve_output_received_ = false;
    last_valve_output_us_ = now_us;
    board_watchdog_tripped_ = false;
  }
  if (options_.board_watchdog_ms <= 0.0 || last_valve_output_us_ < 0 || board_watchdog_tripped_) return;
  if ((now_us - last_valve_output_us_) * 1e-3 > options_.board_watchdog_ms) {
    board_watchdog_tripped_ = true;  // fills closed, sPAM vents open, main tube closed
    simulator_.setValveOutputs(sim::ValveOutputs{{-1.0, -1.0, -1.0}, 0.0});
  }
}

void SimNode::step(std::int64_t now_us) {
  if (start_us_ < 0) start_us_ = now_us;
  now_us_ = now_us;
  boardWatchdog(now_us);
  if (!hold_scenario_) operator_.act(simulator_);  // the scenario acting as the operator (growth, switches)
  if (growth_override_per_s_) simulator_.setGrowthRate(*growth_override_per_s_);
  if (hold_scenario_ || growth_stopped_ || growth_held_) simulator_.setGrowthRate(0.0);  // a stop or the servo's hold wins
  simulator_.advanceTo(now_us - start_us_);
  publishSensors(now_us);
  publishImu();
  if (growth_state_.due(now_us)) {
    const sim::GrowthState& g = simulator_.growthState();
    vine_lcm::growth_state_t m{};
    m.utime = now_us;
    m.alpha = g.alpha;
    m.rate_per_s = g.rate_per_s;
    m.growing = g.growing;
    bus::publish(bus_, bus::channels::kGrowthState, m);
  }
  if (operator_.designatedTarget() != last_designated_) {
    last_designated_ = operator_.designatedTarget();
    ++designation_sequence_;
    publishDesignation(now_us);
  } else if (designation_.due(now_us)) {
    publishDesignation(now_us);  // latched: the same designation (sequence) for late starters
  }
  designateAgainIfLost(now_us);
  releaseAfterFinalRefusal(now_us);
  if (options_.publish_frames && frames_.due(now_us)) publishFrame(now_us);
  if (truth_.due(now_us)) publishTruth(now_us);
  if (body_.due(now_us)) publishBody(now_us);
}

void SimNode::publishDesignation(std::int64_t now_us) {
  if (last_designated_ < 0) return;
  vine_lcm::designation_t d{};
  d.utime = now_us;
  d.sequence = designation_sequence_;
  d.target_id = static_cast<std::int32_t>(last_designated_);
  // The operator points at the target where the camera shows it (a click), if it does.
  const sim::TargetTruth target = simulator_.targetTruth(static_cast<std::size_t>(last_designated_));
  const bool shown = target.in_field && !target.occluded;
  d.kind = shown ? vine_lcm::designation_t::KIND_PIXEL : vine_lcm::designation_t::KIND_OBJECT;
  if (shown) {
    d.pixel_uv[0] = target.pixel_uv[0];
    d.pixel_uv[1] = target.pixel_uv[1];
  }
  bus::publish(bus_, bus::channels::kDesignation, d);
}

void SimNode::onCalibrationResult(bool ok) {
  if (ok) {
    refused_at_us_ = -1;
    holdScenario(false);
  } else if (hold_scenario_) {
    refused_at_us_ = now_us_;
  }
}

// A refusal releases the held scenario once kRetryWait_s passed without a new attempt.
void SimNode::releaseAfterFinalRefusal(std::int64_t now_us) {
  if (refused_at_us_ < 0 || (now_us - refused_at_us_) * 1e-6 < kRetryWait_s) return;
  refused_at_us_ = -1;
  if (servo_state_ != vine_lcm::servo_status_t::STATE_CALIBRATING) holdScenario(false);
}

void SimNode::holdScenario(bool hold) {
  if (hold && !hold_scenario_) simulator_.setScenarioStartUs(std::nullopt);  // its clock waits
  if (hold_scenario_ && !hold) operator_.start(simulator_);
  hold_scenario_ = hold;
}

void SimNode::publishSensors(std::int64_t now_us) {
  const sim::SensorPressures& p = simulator_.sensorPressures();
  vine_lcm::sensor_pressures_t m{};
  m.utime = now_us;
  m.sequence = ++sensor_sequence_;
  for (int i = 0; i < 3; ++i) m.spam_pressure_kpa[i] = p.spam_kpa[i];
  m.main_tube_pressure_kpa = p.main_tube_kpa;
  bus::publish(bus_, bus::channels::kSensorPressures, m);
}

void SimNode::publishImu() {
  imu_buffer_.clear();
  simulator_.imuSamplesSince(last_imu_sequence_, imu_buffer_);
  for (const sim::ImuSample& s : imu_buffer_) {
    last_imu_sequence_ = s.sequence;
    vine_lcm::imu_t m{};
    m.utime = s.utime + start_us_;
    m.sequence = static_cast<std::int64_t>(s.sequence);
    for (int k = 0; k < 3; ++k) m.gravity_camera_mps2[k] = s.gravity_Imu_mps2[k];  // IMU frame (raw)
    m.orientation_wxyz[0] = s.q_WorldImu.w();
    m.orientation_wxyz[1] = s.q_WorldImu.x();
    m.orientation_wxyz[2] = s.q_WorldImu.y();
    m.orientation_wxyz[3] = s.q_WorldImu.z();
    m.calibration_system = m.calibration_gyro = m.calibration_accel = m.calibration_mag = 3;
    bus::publish(bus_, bus::channels::kSimImuRaw, m);
  }
}

void SimNode::publishFrame(std::int64_t now_us) {
  simulator_.renderFrame(frame_);
  image_message_.utime = now_us;
  image_message_.sequence = ++frame_sequence_;
  image_message_.width = static_cast<std::int32_t>(frame_.width);
  image_message_.height = static_cast<std::int32_t>(frame_.height);
  if (options_.grey_frames) {
    const std::size_t n = static_cast<std::size_t>(frame_.width) * frame_.height;
    image_message_.channels = 1;
    image_message_.data.resize(n);
    for (std::size_t k = 0; k < n; ++k) {  // BGR -> grey (ITU-R BT.601 weights)
      const std::uint8_t* p = &frame_.bgr[3 * k];
      image_message_.data[k] = static_cast<std::uint8_t>((29 * p[0] + 150 * p[1] + 77 * p[2]) >> 8);
    }
  } else {
    image_message_.channels = 3;
    image_message_.data.assign(frame_.bgr.begin(), frame_.bgr.end());
  }
  image_message_.data_size = static_cast<std::int32_t>(image_message_.data.size());
  bus::publish(bus_, bus::channels::kCamera, image_message_);
}

void SimNode::publishTruth(std::int64_t now_us) {
  const sim::GroundTruth& t = simulator_.groundTruth();
  vine_lcm::sim_truth_t m{};
  m.utime = now_us;
  m.alpha = t.alpha;
  m.beta_rad = t.beta_rad;
  for (int k = 0; k < 3; ++k) {
    m.tip_position_m[k] = t.tip.p_BaseTip_Base[k];
    m.spam_pressure_kpa[k] = t.spam_pressure_kpa[k];
  }
  m.target_index = operator_.designatedTarget();
  if (m.target_index >= 0) {
    const sim::TargetTruth target = simulator_.targetTruth(static_cast<std::size_t>(m.target_index));
    m.target_off_axis_deg = target.off_axis_deg;
    m.target_distance_m = target.distance_from_tip_m;
    m.target_in_field = target.in_field;
  }
  bus::publish(bus_, bus::channels::kSimTruth, m);
}

void SimNode::publishBody(std::int64_t now_us) {
  const sim::GroundTruth& t = simulator_.groundTruth();
  vine_lcm::sim_body_t m{};
  m.utime = now_us;
  m.alpha = t.alpha;
  // Subsampled evenly (base and tip kept) when the backbone has more nodes than fit.
  const int nodes = static_cast<int>(t.p_BaseNode_Base.size());
  m.node_count = std::min(nodes, static_cast<int>(vine_lcm::sim_body_t::MAX_NODES));
  for (int k = 0; k < m.node_count; ++k) {
    const int from = m.node_count == nodes ? k : static_cast<int>(std::lround(k * (nodes - 1.0) / (m.node_count - 1.0)));
    for (int i = 0; i < 3; ++i) m.node_position_m[k][i] = t.p_BaseNode_Base[from][i];
  }
  const int contacts = static_cast<int>(t.contacts.size());
  m.contact_count = std::min(contacts, static_cast<int>(vine_lcm::sim_body_t::MAX_CONTACTS));
  m.contacts_omitted = contacts - m.contact_count;
  for (int k = 0; k < contacts; ++k) {
    const sim::ContactPoint& c = t.contacts[k];
    m.max_penetration_m = std::max(m.max_penetration_m, c.penetration_m);
    if (k >= m.contact_count) continue;
    m.contact_arc_length_m[k] = c.arc_length_m;
    for (int i = 0; i < 3; ++i) {
      m.contact_point_m[k][i] = c.p_BaseContact_Base[i];
      m.contact_normal_force_n[k][i] = c.normal_force_Base_n[i];
      m.contact_friction_force_n[k][i] = c.friction_force_Base_n[i];
    }
  }
  bus::publish(bus_, bus::channels::kSimBody, m);
}

}  // namespace vine::nodes
