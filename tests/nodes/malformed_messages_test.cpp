// Malformed messages on every channel every node subscribes to. The (node, channel) pairs are
// not listed by hand: each node is built on a recording bus that notes what it subscribes
// to, and every such channel must be one of bus::channels::kAll with a message kind below.
// For each pair the node runs twice on the same good traffic, once clean and once with
// garbage on that channel interleaved with it: another type's bytes, truncations, a trailing
// byte, random bytes, hostile declared lengths (variable-length types) and decodable messages
// with a non-finite field or an unknown enum value. Every garbage message must be counted as
// dropped (the node's inputsDropped), and the node's output must be byte for byte the clean
// run's (it ignored them, kept running and kept obeying the good messages); the clean run
// must also have done its job (e.g. the valve controller follows its commands).
#include <gtest/gtest.h>

#include <visp3/core/vpCameraParameters.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "node_rigs.hpp"
#include "support/camera_frames.hpp"
#include "vine/bus/message_checks.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/nodes/imu_node.hpp"
#include "vine/nodes/sim_node.hpp"
#include "vine/nodes/tracker_node.hpp"

namespace vine::testing {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------
// Message kinds: a well-formed example of each type, and its decodable-but-invalid variants.

struct Garbage {
  std::string what;
  Bytes bytes;
};

struct MessageKind {
  std::string type;
  Bytes good;
  std::vector<Garbage> invalid;  // decode, then fail the checks (non-finite, enum, range)
  std::vector<Garbage> hostile;  // declared lengths beyond the maximum or the buffer
};

template <std::size_t N>
void addAll(std::vector<double*>& out, double (&values)[N]) {
  for (double& v : values) out.push_back(&v);
}

// One variant per double field and per non-finite value: NaN, +inf, -inf.
template <typename T, typename Fields>
std::vector<Garbage> nonFinite(const T& good, Fields fields) {
  std::vector<Garbage> out;
  T probe = good;
  const std::size_t count = fields(probe).size();
  for (std::size_t i = 0; i < count; ++i) {
    for (double bad : {kNaN, kInf, -kInf}) {
      T m = good;
      *fields(m)[i] = bad;
      out.push_back({"double field " + std::to_string(i) + " = " + std::to_string(bad), encoded(m)});
    }
  }
  return out;
}

template <typename T, typename Mutate>
Garbage variant(const std::string& what, const T& good, Mutate mutate) {
  T m = good;
  mutate(m);
  return {what, encoded(m)};
}

// Overwrites the big-endian int32 `offset` bytes after LCM's 8-byte fingerprint.
Bytes withInt32(Bytes bytes, std::size_t offset, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (int k = 0; k < 4; ++k) bytes.at(8 + offset + k) = static_cast<std::uint8_t>(u >> (24 - 8 * k));
  return bytes;
}

vine_lcm::designation_t goodDesignation(int target_id) {
  vine_lcm::designation_t d{};
  d.target_id = target_id;
  d.kind = vine_lcm::designation_t::KIND_PIXEL;
  d.pixel_uv[0] = 300.0;
  d.pixel_uv[1] = 200.0;
  return d;
}

MessageKind pressureCommandKind() {
  vine_lcm::pressure_command_t m{};
  m.sequence = 1;
  m.spam_pressure_kpa[0] = 2.0;
  m.main_tube_pressure_kpa = 10.0;
  auto fields = [](vine_lcm::pressure_command_t& c) {
    std::vector<double*> f;
    addAll(f, c.spam_pressure_kpa);
    f.push_back(&c.main_tube_pressure_kpa);
    return f;
  };
  return {"pressure_command_t", encoded(m), nonFinite(m, fields), {}};
}

MessageKind pressureStateKind() {
  vine_lcm::pressure_state_t m{};
  auto fields = [](vine_lcm::pressure_state_t& s) {
    std::vector<double*> f;
    addAll(f, s.measured_spam_pressure_kpa);
    addAll(f, s.setpoint_spam_pressure_kpa);
    f.push_back(&s.measured_main_tube_pressure_kpa);
    f.push_back(&s.setpoint_main_tube_pressure_kpa);
    return f;
  };
  MessageKind kind{"pressure_state_t", encoded(m), nonFinite(m, fields), {}};
  kind.invalid.push_back(variant("watchdog 4", m, [](auto& s) { s.watchdog = 4; }));
  kind.invalid.push_back(variant("watchdog -1", m, [](auto& s) { s.watchdog = -1; }));
  return kind;
}

MessageKind valveOutputKind() {
  vine_lcm::valve_output_t m{};
  m.spam_valve[0] = 0.5;
  auto fields = [](vine_lcm::valve_output_t& v) {
    std::vector<double*> f;
    addAll(f, v.spam_valve);
    f.push_back(&v.main_tube_valve);
    return f;
  };
  return {"valve_output_t", encoded(m), nonFinite(m, fields), {}};
}

MessageKind sensorPressuresKind() {
  vine_lcm::sensor_pressures_t m{};
  m.spam_pressure_kpa[1] = 1.0;
  auto fields = [](vine_lcm::sensor_pressures_t& s) {
    std::vector<double*> f;
    addAll(f, s.spam_pressure_kpa);
    f.push_back(&s.main_tube_pressure_kpa);
    return f;
  };
  return {"sensor_pressures_t", encoded(m), nonFinite(m, fields), {}};
}

MessageKind growthCommandKind() {
  vine_lcm::growth_command_t m{};
  m.rate_per_s = 0.01;
  MessageKind kind{"growth_command_t", encoded(m), nonFinite(m, [](auto& g) { return std::vector<double*>{&g.rate_per_s}; }), {}};
  kind.invalid.push_back(variant("kind 3", m, [](auto& g) { g.kind = 3; }));
  kind.invalid.push_back(variant("kind -1", m, [](auto& g) { g.kind = -1; }));
  return kind;
}

MessageKind growthStateKind() {
  vine_lcm::growth_state_t m{};
  m.alpha = 0.5;
  MessageKind kind{"growth_state_t", encoded(m),
                   nonFinite(m, [](auto& g) { return std::vector<double*>{&g.alpha, &g.rate_per_s}; }), {}};
  kind.invalid.push_back(variant("alpha 0", m, [](auto& g) { g.alpha = 0.0; }));
  kind.invalid.push_back(variant("alpha -1", m, [](auto& g) { g.alpha = -1.0; }));
  return kind;
}

MessageKind imuKind() {
  vine_lcm::imu_t m{};
  m.gravity_camera_mps2[1] = 9.81;
  m.orientation_wxyz[0] = 1.0;
  auto fields = [](vine_lcm::imu_t& i) {
    std::vector<double*> f;
    addAll(f, i.gravity_camera_mps2);
    addAll(f, i.orientation_wxyz);
    return f;
  };
  MessageKind kind{"imu_t", encoded(m), nonFinite(m, fields), {}};
  kind.invalid.push_back(variant("calibration_system 4", m, [](auto& i) { i.calibration_system = 4; }));
  kind.invalid.push_back(variant("calibration_gyro -1", m, [](auto& i) { i.calibration_gyro = -1; }));
  kind.invalid.push_back(variant("calibration_accel 9", m, [](auto& i) { i.calibration_accel = 9; }));
  kind.invalid.push_back(variant("calibration_mag -3", m, [](auto& i) { i.calibration_mag = -3; }));
  return kind;
}

MessageKind imageFeatureKind() {
  vine_lcm::image_feature_t m{};
  m.valid = true;
  m.quality = 1.0;
  m.pixel_uv[0] = 320.0;
  auto fields = [](vine_lcm::image_feature_t& x) {
    std::vector<double*> f{&x.quality};
    addAll(f, x.normalised_xy);
    addAll(f, x.pixel_uv);
    return f;
  };
  return {"image_feature_t", encoded(m), nonFinite(m, fields), {}};
}

MessageKind cameraImageKind() {
  vine_lcm::camera_image_t m{};
  m.width = 4;
  m.height = 2;
  m.channels = 1;
  m.data_size = 8;
  m.data.assign(8, 100);
  MessageKind kind{"camera_image_t", encoded(m), {}, {}};
  kind.invalid.push_back(variant("channels 2", m, [](auto& c) { c.channels = 2; }));
  kind.invalid.push_back(variant("width 0", m, [](auto& c) { c.width = 0; }));
  kind.invalid.push_back(variant("height -2", m, [](auto& c) { c.height = -2; }));
  kind.invalid.push_back(variant("width x height x channels != data_size", m, [](auto& c) { c.width = 8; }));
  constexpr std::size_t kDataSizeOffset = 25;  // utime, sequence, width, height, channels
  for (std::int32_t n : {std::numeric_limits<std::int32_t>::max(), -1, vine_lcm::camera_image_t::MAX_DATA_SIZE + 1, 8 + 1000}) {
    kind.hostile.push_back({"declared data_size " + std::to_string(n), withInt32(kind.good, kDataSizeOffset, n)});
  }
  vine_lcm::camera_image_t huge = m;  // the bytes are there, but beyond the documented maximum
  huge.width = vine_lcm::camera_image_t::MAX_DATA_SIZE + 1;
  huge.height = 1;
  huge.data_size = huge.width;
  huge.data.assign(static_cast<std::size_t>(huge.data_size), 0);
  kind.hostile.push_back({"data_size above MAX_DATA_SIZE, bytes present", encoded(huge)});
  return kind;
}

MessageKind designationKind() {
  const vine_lcm::designation_t m = goodDesignation(3);
  MessageKind kind{"designation_t", encoded(m), nonFinite(m, [](auto& d) {
                     std::vector<double*> f;
                     addAll(f, d.pixel_uv);
                     return f;
                   }),
                   {}};
  kind.invalid.push_back(variant("kind 2", m, [](auto& d) { d.kind = 2; }));
  return kind;
}

MessageKind waypointListKind() {
  vine_lcm::waypoint_list_t m{};
  m.count = 2;
  m.waypoints = {goodDesignation(5), goodDesignation(6)};
  MessageKind kind{"waypoint_list_t", encoded(m), nonFinite(m, [](auto& w) {
                     std::vector<double*> f;
                     for (auto& d : w.waypoints) addAll(f, d.pixel_uv);
                     return f;
                   }),
                   {}};
  kind.invalid.push_back(variant("a waypoint of kind 7", m, [](auto& w) { w.waypoints[1].kind = 7; }));
  constexpr std::size_t kCountOffset = 16;  // utime, sequence
  for (std::int32_t n : {std::numeric_limits<std::int32_t>::max(), -1, vine_lcm::waypoint_list_t::MAX_COUNT + 1, 3}) {
    kind.hostile.push_back({"declared count " + std::to_string(n), withInt32(kind.good, kCountOffset, n)});
  }
  vine_lcm::waypoint_list_t many = m;  // every waypoint present, one more than the maximum
  many.count = vine_lcm::waypoint_list_t::MAX_COUNT + 1;
  many.waypoints.assign(static_cast<std::size_t>(many.count), goodDesignation(1));
  kind.hostile.push_back({"count above MAX_COUNT, waypoints present", encoded(many)});
  return kind;
}

MessageKind emergencyVentKind() {
  vine_lcm::emergency_vent_t m{};  // no float, no enum: every decodable one is valid
  return {"emergency_vent_t", encoded(m), {}, {}};
}

MessageKind manualKind() {
  vine_lcm::manual_command_t m{};
  return {"manual_command_t", encoded(m), nonFinite(m, [](auto& c) {
            std::vector<double*> f;
            addAll(f, c.heading_rate_xy);
            return f;
          }),
          {}};
}

MessageKind operatorCommandKind() {
  vine_lcm::operator_command_t m{};
  m.command = vine_lcm::operator_command_t::COMMAND_HOLD;
  MessageKind kind{"operator_command_t", encoded(m), {}, {}};  // no float: only the enum can be wrong
  kind.invalid.push_back(variant("command 0", m, [](auto& c) { c.command = 0; }));
  kind.invalid.push_back(variant("command 5", m, [](auto& c) { c.command = 5; }));
  return kind;
}

// Declared lengths of a string field that LCM's decode does not check (found by the fuzzer:
// INT32_MIN crashed every subscriber, fuzz/corpus/bus_messages/): 0 and below, past the end.
std::vector<Garbage> hostileStringLengths(const Bytes& good, std::size_t offset, const std::string& field) {
  std::vector<Garbage> out;
  for (std::int32_t n : {std::numeric_limits<std::int32_t>::min(), -1, 0, std::numeric_limits<std::int32_t>::max(), 1000})
    out.push_back({"declared " + field + " length " + std::to_string(n), withInt32(good, offset, n)});
  return out;
}

MessageKind servoStatusKind() {
  vine_lcm::servo_status_t m{};
  return {"servo_status_t", encoded(m), nonFinite(m, [](auto& s) {
            std::vector<double*> f;
            addAll(f, s.feature_velocity_xy);
            for (auto& row : s.image_jacobian) addAll(f, row);
            addAll(f, s.commanded_spam_pressure_kpa);
            return f;
          }),
          hostileStringLengths(encoded(m), 205, "calibration_status")};  // after the fixed-size fields
}

// Every state the servo publishes is well-formed, STATE_SEARCHING (the last) included: a check
// that stopped at STATE_CALIBRATION_FAILED dropped every status of a search as malformed, in
// every subscriber (the simulator's operator, the monitors, the tests' own readers).
TEST(MalformedMessages, EveryServoStateIsWellFormedAndNoOther) {
  vine_lcm::servo_status_t m{};
  for (int state = vine_lcm::servo_status_t::STATE_IDLE; state <= vine_lcm::servo_status_t::STATE_SEARCHING; ++state) {
    m.state = static_cast<std::int8_t>(state);
    EXPECT_TRUE(bus::isWellFormed(m)) << "state " << state;
  }
  m.state = vine_lcm::servo_status_t::STATE_SEARCHING + 1;
  EXPECT_FALSE(bus::isWellFormed(m));
  m.state = -1;
  EXPECT_FALSE(bus::isWellFormed(m));
}

MessageKind jacobianCalibrationKind() {
  vine_lcm::jacobian_calibration_t m{};
  m.status = "ok";
  return {"jacobian_calibration_t", encoded(m), nonFinite(m, [](auto& c) {
            std::vector<double*> f{&c.alpha};
            for (auto& row : c.image_jacobian) addAll(f, row);
            addAll(f, c.spam_pressure_kpa);
            return f;
          }),
          hostileStringLengths(encoded(m), 9, "status")};  // after utime, ok
}

MessageKind healthKind() {
  vine_lcm::process_health_t m{};
  m.process = "vine-test";
  m.status = "ok";
  MessageKind kind{"process_health_t", encoded(m), {}, hostileStringLengths(encoded(m), 8, "process")};
  // status: after utime, process ("vine-test": 4 + 10 bytes), pid, two counts.
  for (Garbage& g : hostileStringLengths(kind.good, 8 + 14 + 4 + 8 + 8, "status")) kind.hostile.push_back(g);
  return kind;
}

MessageKind simTruthKind() {
  vine_lcm::sim_truth_t m{};
  m.alpha = 0.5;
  return {"sim_truth_t", encoded(m), nonFinite(m, [](auto& t) {
            std::vector<double*> f{&t.alpha, &t.beta_rad, &t.target_off_axis_deg, &t.target_distance_m};
            addAll(f, t.tip_position_m);
            addAll(f, t.spam_pressure_kpa);
            return f;
          }),
          {}};
}

MessageKind spinEstimatesKind() {
  vine_lcm::spin_estimates_t m{};
  m.in_use = 3;
  m.bend_scale = 1.0;
  std::vector<Garbage> invalid = nonFinite(m, [](auto& e) {
    std::vector<double*> f{&e.bend_scale, &e.droop_coefficient_rad, &e.elevation_residual_rad};
    addAll(f, e.beta_rad);
    return f;
  });
  vine_lcm::spin_estimates_t bad = m;
  bad.in_use = 4;
  invalid.push_back({"unknown in_use", encoded(bad)});
  return {"spin_estimates_t", encoded(m), invalid, {}};
}

MessageKind simBodyKind() {
  vine_lcm::sim_body_t m{};
  m.alpha = 0.5;
  m.node_count = 2;
  m.contact_count = 1;
  std::vector<Garbage> invalid = nonFinite(m, [](auto& b) {
    std::vector<double*> f{&b.alpha, &b.max_penetration_m, &b.contact_arc_length_m[0]};
    addAll(f, b.node_position_m[1]);
    addAll(f, b.contact_point_m[0]);
    addAll(f, b.contact_normal_force_n[0]);
    addAll(f, b.contact_friction_force_n[0]);
    return f;
  });
  for (const std::int32_t count : {-1, vine_lcm::sim_body_t::MAX_NODES + 1}) {
    vine_lcm::sim_body_t bad = m;
    bad.node_count = count;
    invalid.push_back({"node_count " + std::to_string(count), encoded(bad)});
  }
  vine_lcm::sim_body_t bad = m;
  bad.contact_count = vine_lcm::sim_body_t::MAX_CONTACTS + 1;
  invalid.push_back({"contact_count too large", encoded(bad)});
  return {"sim_body_t", encoded(m), invalid, {}};
}

/// The message kind of each channel (docs/channels.md); nullopt for an unknown name.
std::optional<MessageKind> kindOf(const std::string& channel) {
  namespace ch = bus::channels;
  const std::map<std::string, MessageKind (*)()> kinds = {
      {ch::kPressureCommand, pressureCommandKind}, {ch::kPressureState, pressureStateKind},
      {ch::kValveOutput, valveOutputKind},         {ch::kSensorPressures, sensorPressuresKind},
      {ch::kGrowthCommand, growthCommandKind},     {ch::kGrowthState, growthStateKind},
      {ch::kImu, imuKind},                         {ch::kFeature, imageFeatureKind},
      {ch::kCamera, cameraImageKind},              {ch::kDesignation, designationKind},
      {ch::kWaypoints, waypointListKind},          {ch::kEmergencyVent, emergencyVentKind},
      {ch::kManual, manualKind},                   {ch::kServoStatus, servoStatusKind},
      {ch::kJacobianCalibration, jacobianCalibrationKind}, {ch::kHealth, healthKind},
      {ch::kSimTruth, simTruthKind},               {ch::kSimImuRaw, imuKind},
      {ch::kOperator, operatorCommandKind},        {ch::kSimBody, simBodyKind},
      {ch::kSpinEstimates, spinEstimatesKind}};
  const auto it = kinds.find(channel);
  if (it == kinds.end()) return std::nullopt;
  return it->second();
}

/// Everything a receiver on `channel` must drop.
std::vector<Garbage> garbageFor(const std::string& channel) {
  const MessageKind kind = *kindOf(channel);
  std::vector<Garbage> out;
  std::set<std::string> other_types;
  for (const char* name : bus::channels::kAll) {
    const MessageKind other = *kindOf(name);
    if (other.type != kind.type && other_types.insert(other.type).second) {
      out.push_back({"a " + other.type, other.good});
    }
  }
  const std::size_t n = kind.good.size();
  for (std::size_t size : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{8}, std::size_t{9}, n / 2, n - 1}) {
    out.push_back({"truncated to " + std::to_string(size) + " bytes", Bytes(kind.good.begin(), kind.good.begin() + size)});
  }
  Bytes trailing = kind.good;
  trailing.push_back(0);
  out.push_back({"one trailing byte", trailing});
  std::mt19937 rng(7);
  for (std::size_t size : {std::size_t{3}, std::size_t{16}, n, std::size_t{300}}) {
    Bytes random(size);
    for (auto& b : random) b = static_cast<std::uint8_t>(rng());
    out.push_back({std::to_string(size) + " random bytes", random});
  }
  out.insert(out.end(), kind.invalid.begin(), kind.invalid.end());
  out.insert(out.end(), kind.hostile.begin(), kind.hostile.end());
  return out;
}

// ---------------------------------------------------------------------------------------
// The nodes, each with good traffic that makes it do its job.

class NodeUnderTest {
 public:
  virtual ~NodeUnderTest() = default;
  virtual RecordingBus& bus() = 0;
  virtual int ticks() const = 0;
  /// One tick of good traffic; `inject` runs after it is published, before dispatch.
  virtual void tick(int k, const std::function<void()>& inject) = 0;
  virtual std::int64_t inputsDropped() const = 0;
  /// The clean run did its job.
  virtual void expectBehaviour() = 0;
};

// Commands every 33 ms (a slow ramp), an emergency vent and its reset, sensor readings.
class ValveUnderTest final : public NodeUnderTest {
 public:
  RecordingBus& bus() override { return rig_.bus; }
  int ticks() const override { return 900; }  // 1.8 s at 500 Hz
  void tick(int k, const std::function<void()>& inject) override {
    if (k == 200) rig_.emergencyVent(false);
    if (k == 260) rig_.emergencyVent(true);
    rig_.run(kValvePeriodUs * 1e-6, [&] { rig_.command(3.0 + k * 0.001, 1.0, 0.0); }, [&] {
      inject();
      watchdog_seen_ |= 1 << static_cast<int>(rig_.controller.state().watchdog);
    });
  }
  std::int64_t inputsDropped() const override { return rig_.controller.inputsDropped(); }
  void expectBehaviour() override {
    EXPECT_TRUE(watchdog_seen_ & (1 << static_cast<int>(nodes::WatchdogState::kEmergency)));
    EXPECT_EQ(rig_.controller.state().watchdog, nodes::WatchdogState::kOk);
    EXPECT_NEAR(rig_.plant.pressure_kpa[0], rig_.last_state.setpoint_spam_pressure_kpa[0], 0.3);
    EXPECT_NEAR(rig_.plant.pressure_kpa[1], 1.0, 0.1);
  }

 private:
  ValveRig rig_;
  int watchdog_seen_ = 0;
};

// Raw IMU samples at 100 Hz (gravity turning slowly) into the node stepped at 1 kHz.
class ImuUnderTest final : public NodeUnderTest {
 public:
  ImuUnderTest() : source_(bus_), node_(options(), bus_, source_) {
    bus_.freezeSubscriptions();
    out_ = std::make_unique<bus::Subscription<vine_lcm::imu_t>>(bus_, bus::channels::kImu,
                                                                 [this](const vine_lcm::imu_t& m) { last_ = m; });
  }
  static nodes::ImuNodeOptions options() {
    nodes::ImuNodeOptions o;
    o.R_CameraImu_rpy_deg = Eigen::Vector3d(0.0, 0.0, 90.0);
    return o;
  }
  RecordingBus& bus() override { return bus_; }
  int ticks() const override { return 400; }
  void tick(int k, const std::function<void()>& inject) override {
    if (k % 10 == 0) {
      raw_ = vine_lcm::imu_t{};
      raw_.utime = 1000 * k;
      raw_.sequence = k / 10;
      raw_.gravity_camera_mps2[0] = 9.81 * std::cos(k * 1e-3);
      raw_.gravity_camera_mps2[1] = 9.81 * std::sin(k * 1e-3);
      raw_.orientation_wxyz[0] = 1.0;
      bus::publish(bus_, nodes::kSimImuRawChannel, raw_);
    }
    inject();
    bus_.dispatch(0);
    node_.step(1000 * k);
    bus_.dispatch(0);
  }
  std::int64_t inputsDropped() const override { return source_.errors(); }
  void expectBehaviour() override {
    EXPECT_GE(node_.published(), 39);
    ASSERT_TRUE(last_);
    EXPECT_NEAR(last_->gravity_camera_mps2[0], -raw_.gravity_camera_mps2[1], 1e-9);  // yaw 90: x_cam = -y_imu
    EXPECT_NEAR(last_->gravity_camera_mps2[1], raw_.gravity_camera_mps2[0], 1e-9);
  }

 private:
  RecordingBus bus_;
  nodes::SimImuSource source_;
  nodes::ImuNode node_;
  vine_lcm::imu_t raw_{};
  std::optional<vine_lcm::imu_t> last_;
  std::unique_ptr<bus::Subscription<vine_lcm::imu_t>> out_;
};

// A moving light in small frames.
class TrackerUnderTest final : public NodeUnderTest {
 public:
  TrackerUnderTest() : node_(nodes::TrackerNodeOptions{}, camera(), bus_) {
    bus_.freezeSubscriptions();
    out_ = std::make_unique<bus::Subscription<vine_lcm::image_feature_t>>(
        bus_, bus::channels::kFeature, [this](const vine_lcm::image_feature_t& f) { features_.push_back(f); });
  }
  static vpCameraParameters camera() {
    vpCameraParameters c;
    c.initProjWithKannalaBrandtDistortion(108.0, 108.0, 160.0, 120.0, {0.0, 0.0, 0.0, 0.0});
    return c;
  }
  static cv::Point2d light(int k) { return {100.0 + 2.0 * k, 150.0 - 1.5 * k}; }
  RecordingBus& bus() override { return bus_; }
  int ticks() const override { return 40; }
  void tick(int k, const std::function<void()>& inject) override {
    cv::Mat image(240, 320, CV_8UC3, cv::Scalar(40, 50, 60));
    cv::circle(image, light(k), 4, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
    bus::publish(bus_, bus::channels::kCamera, testing::bgrCameraImage(image, 33333 * k, k));
    inject();
    bus_.dispatch(0);
    node_.step(33333 * k + 5000);
    bus_.dispatch(0);
  }
  std::int64_t inputsDropped() const override { return node_.cameraCounters().dropped() + node_.designationCounters().dropped(); }
  void expectBehaviour() override {
    ASSERT_EQ(features_.size(), 40u);
    for (const auto& f : features_) EXPECT_TRUE(f.valid);
    EXPECT_NEAR(features_.back().pixel_uv[0], light(39).x, 0.5);
    EXPECT_NEAR(features_.back().pixel_uv[1], light(39).y, 0.5);
  }

 private:
  RecordingBus bus_;
  nodes::TrackerNode node_;
  std::vector<vine_lcm::image_feature_t> features_;
  std::unique_ptr<bus::Subscription<vine_lcm::image_feature_t>> out_;
};

// Calibrates at start-up on a target on the axis, then the operator adds a waypoint list and
// a second target 10 degrees off; the servo must reach it.
class ServoUnderTest final : public NodeUnderTest {
 public:
  ServoUnderTest() {
    rig_.designate(0, Eigen::Vector3d::UnitZ());
    rig_.targets[1] = servo::testing::directionOffAxis(10.0 * M_PI / 180.0, 0.5);
    rig_.targets[2] = servo::testing::directionOffAxis(5.0 * M_PI / 180.0, 2.0);
  }
  RecordingBus& bus() override { return rig_.bus; }
  int ticks() const override { return 960; }  // 32 s at 30 Hz
  void tick(int k, const std::function<void()>& inject) override {
    if (k == 760) {  // after the start-up calibration (~26 s)
      vine_lcm::waypoint_list_t list{};
      list.count = 2;
      list.waypoints = {goodDesignation(1), goodDesignation(2)};
      for (auto& d : list.waypoints) d.kind = vine_lcm::designation_t::KIND_OBJECT;
      bus::publish(rig_.bus, bus::channels::kWaypoints, list);
    }
    if (k == 780) rig_.node.command(servo::OperatorCommand::kNextWaypoint);
    rig_.frame(inject);
  }
  std::int64_t inputsDropped() const override { return rig_.node.inputsDropped(); }
  void expectBehaviour() override {
    EXPECT_TRUE(rig_.node.controller().calibration().has_value());
    EXPECT_EQ(rig_.statuses.back().target_id, 1);
    EXPECT_LT(rig_.currentErrorDeg(), 0.5);
    EXPECT_EQ(rig_.node.controller().waypoints().size(), 3);
  }

 private:
  ServoRig rig_;
};

// The simulator of Fig. 19 without frames: valve outputs fill sPAM 1, a growth command.
class SimUnderTest final : public NodeUnderTest {
 public:
  SimUnderTest() : node_(options(), sim::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/fig19_grow_to_light.yaml"), bus_) {
    bus_.freezeSubscriptions();
  }
  static nodes::SimNodeOptions options() {
    nodes::SimNodeOptions o;
    o.publish_frames = false;
    return o;
  }
  RecordingBus& bus() override { return bus_; }
  int ticks() const override { return 400; }
  void tick(int k, const std::function<void()>& inject) override {
    vine_lcm::valve_output_t v{};
    v.utime = 1000 * k;
    v.sequence = k;
    v.spam_valve[0] = 0.6;
    v.spam_valve[1] = v.spam_valve[2] = -1.0;
    v.main_tube_valve = 0.0;
    bus::publish(bus_, bus::channels::kValveOutput, v);
    if (k == 100) {
      vine_lcm::growth_command_t g{};
      g.utime = 1000 * k;
      g.sequence = 1;
      g.rate_per_s = 0.05;
      bus::publish(bus_, bus::channels::kGrowthCommand, g);
    }
    inject();
    bus_.dispatch(0);
    node_.step(1'000'000 + 1000 * k);
    bus_.dispatch(0);
  }
  std::int64_t inputsDropped() const override { return node_.inputsDropped(); }
  void expectBehaviour() override {
    const sim::GroundTruth& truth = node_.simulator().groundTruth();
    EXPECT_GT(truth.spam_pressure_kpa[0], 0.5);
    EXPECT_LT(truth.spam_pressure_kpa[1], 0.05);
    EXPECT_NEAR(node_.simulator().growthState().rate_per_s, 0.05, 1e-12);
  }

 private:
  RecordingBus bus_;
  nodes::SimNode node_;
};

using Factory = std::function<std::unique_ptr<NodeUnderTest>()>;

const std::vector<std::pair<std::string, Factory>>& allNodes() {
  static const std::vector<std::pair<std::string, Factory>> nodes = {
      {"ValveController", [] { return std::make_unique<ValveUnderTest>(); }},
      {"ImuNode", [] { return std::make_unique<ImuUnderTest>(); }},
      {"TrackerNode", [] { return std::make_unique<TrackerUnderTest>(); }},
      {"ServoNode", [] { return std::make_unique<ServoUnderTest>(); }},
      {"SimNode", [] { return std::make_unique<SimUnderTest>(); }},
  };
  return nodes;
}

// The valve controller's published state counts drops: equal up to that count.
Bytes comparable(const std::string& channel, const Bytes& bytes) {
  if (channel != bus::channels::kPressureState) return bytes;
  vine_lcm::pressure_state_t s;
  if (s.decode(bytes.data(), 0, static_cast<int>(bytes.size())) < 0) return bytes;
  s.commands_dropped = 0;
  return encoded(s);
}

struct NodeChannel {
  std::string node;
  std::string channel;
};

void PrintTo(const NodeChannel& pair, std::ostream* os) { *os << pair.node << " on " << pair.channel; }

/// Every (node, channel it subscribes to), as the nodes themselves say on a recording bus.
std::vector<NodeChannel> nodeChannels() {
  std::vector<NodeChannel> pairs;
  for (const auto& [name, make] : allNodes()) {
    const std::unique_ptr<NodeUnderTest> node = make();
    for (const std::string& channel : node->bus().nodeSubscriptions()) pairs.push_back({name, channel});
  }
  return pairs;
}

class MalformedMessages : public ::testing::TestWithParam<NodeChannel> {};

TEST_P(MalformedMessages, AreCountedDroppedAndIgnored) {
  const NodeChannel& pair = GetParam();
  ASSERT_TRUE(kindOf(pair.channel)) << pair.channel << " is not in bus::channels::kAll's message kinds";
  const std::vector<Garbage> garbage = garbageFor(pair.channel);
  const Factory& make = std::find_if(allNodes().begin(), allNodes().end(),
                                     [&](const auto& n) { return n.first == pair.node; })->second;
  std::unique_ptr<NodeUnderTest> clean = make(), dirty = make();
  const int ticks = clean->ticks();
  std::size_t next = 0;
  for (int k = 0; k < ticks; ++k) {
    clean->tick(k, [] {});
    dirty->tick(k, [&] {  // spread over the run, after the tick's good messages
      for (; next < garbage.size() && next * ticks < (k + 1) * garbage.size(); ++next) {
        dirty->bus().inject(pair.channel, garbage[next].bytes);
      }
    });
  }
  ASSERT_EQ(next, garbage.size());
  clean->expectBehaviour();
  EXPECT_EQ(clean->inputsDropped(), 0);
  EXPECT_EQ(dirty->inputsDropped(), static_cast<std::int64_t>(garbage.size()));
  const auto& a = clean->bus().published();
  const auto& b = dirty->bus().published();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].first, b[i].first) << "message " << i;
    ASSERT_EQ(comparable(a[i].first, a[i].second), comparable(b[i].first, b[i].second))
        << "message " << i << " on " << a[i].first << " differs from the clean run";
  }
  // Each kind of garbage alone is dropped (so that one accepted variant cannot hide behind
  // another that is dropped twice).
  for (const Garbage& g : garbage) {
    std::unique_ptr<NodeUnderTest> single = make();
    single->bus().inject(pair.channel, g.bytes);
    single->tick(0, [] {});
    EXPECT_EQ(single->inputsDropped(), 1) << g.what;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryNodeAndChannel, MalformedMessages, ::testing::ValuesIn(nodeChannels()),
                         [](const ::testing::TestParamInfo<NodeChannel>& info) {
                           return info.param.node + "_" + info.param.channel;
                         });

TEST(MalformedMessageTable, EveryChannelNameHasAMessageKindAndEveryNodeSubscribes) {
  std::set<std::string> names;
  for (const char* name : bus::channels::kAll) {
    EXPECT_TRUE(names.insert(name).second) << name << " twice in kAll";
    const std::optional<MessageKind> kind = kindOf(name);
    ASSERT_TRUE(kind) << name;
    EXPECT_FALSE(garbageFor(name).empty());
  }
  std::map<std::string, std::set<std::string>> subscriptions;
  for (const NodeChannel& pair : nodeChannels()) subscriptions[pair.node].insert(pair.channel);
  EXPECT_EQ(subscriptions.size(), allNodes().size());  // every node subscribes to something
  for (const auto& [node, channels] : subscriptions) {
    for (const std::string& channel : channels) EXPECT_TRUE(names.count(channel)) << node << " subscribes to " << channel;
  }
}

}  // namespace
}  // namespace vine::testing
