// The servo node obeys operator commands on VINE_OPERATOR (what `vine op pause|resume`
// publishes): pause holds, resume servos again; a command with an unknown code is dropped and
// counted. In-memory bus, one process.
#include <gtest/gtest.h>

#include "vine/bus/typed_channel.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/nodes/servo_node.hpp"

namespace vine::nodes {
namespace {

class ServoOperatorTest : public ::testing::Test {
 protected:
  ServoOperatorTest()
      : robot_(io::loadRobotYaml(VINE_SOURCE_DIR "/config/robot.yaml")),
        node_(options(), robot_, visp::loadCameraYaml(VINE_SOURCE_DIR "/config/cameras/tip_fisheye_170.yaml"),
              bus_) {
    vine_lcm::designation_t d{};
    d.kind = vine_lcm::designation_t::KIND_OBJECT;
    bus::publish(bus_, bus::channels::kDesignation, d);
  }

  static ServoNodeOptions options() {
    ServoNodeOptions o;
    o.servo.law.jacobian = servo::JacobianSource::kModel;  // no start-up strokes: Idle -> Servoing
    return o;
  }

  // One camera frame's worth: growth, pressures and a valid feature off-centre, then a step.
  void frame() {
    now_us_ += 33'333;
    vine_lcm::growth_state_t g{};
    g.utime = now_us_;
    g.alpha = 1.0;
    bus::publish(bus_, bus::channels::kGrowthState, g);
    vine_lcm::pressure_state_t p{};
    p.utime = now_us_;
    bus::publish(bus_, bus::channels::kPressureState, p);
    vine_lcm::image_feature_t f{};
    f.utime = f.frame_utime = now_us_;
    f.sequence = ++sequence_;
    f.valid = true;
    f.quality = 1.0;
    f.normalised_xy[0] = 0.2;
    f.pixel_uv[0] = 400.0;
    f.pixel_uv[1] = 240.0;
    bus::publish(bus_, bus::channels::kFeature, f);
    bus_.dispatch(0);
    node_.step(now_us_);
  }

  void command(std::int8_t code) {
    vine_lcm::operator_command_t c{};
    c.utime = c.sequence = now_us_;
    c.command = code;
    bus::publish(bus_, bus::channels::kOperator, c);
  }

  servo::ServoState state() { return node_.controller().state(); }

  RobotParameters robot_;
  bus::InMemoryBus bus_;
  ServoNode node_;
  std::int64_t now_us_ = 1'000'000, sequence_ = 0;
};

TEST_F(ServoOperatorTest, PauseHoldsAndResumeServosAgain) {
  for (int k = 0; k < 5; ++k) frame();
  ASSERT_EQ(state(), servo::ServoState::kServoing);
  command(vine_lcm::operator_command_t::COMMAND_HOLD);
  frame();
  EXPECT_EQ(state(), servo::ServoState::kHolding);
  const Pressures held = node_.output().command.setpoint_kpa;
  for (int k = 0; k < 3; ++k) frame();
  EXPECT_EQ(state(), servo::ServoState::kHolding);
  EXPECT_EQ(node_.output().command.setpoint_kpa, held) << "holding keeps the set-point";
  command(vine_lcm::operator_command_t::COMMAND_RESUME);
  frame();
  EXPECT_EQ(state(), servo::ServoState::kServoing);
}

TEST_F(ServoOperatorTest, UnknownCommandIsDroppedAndCounted) {
  for (int k = 0; k < 3; ++k) frame();
  ASSERT_EQ(state(), servo::ServoState::kServoing);
  command(42);
  frame();
  EXPECT_EQ(state(), servo::ServoState::kServoing);
  EXPECT_EQ(node_.inputsDropped(), 1);
}

// The operator clicks the current target again (the simulator's operator does while the servo
// has lost it): the tracker looks there; the servo keeps its waypoints. Another target is a
// new waypoint, switched to at once.
TEST_F(ServoOperatorTest, TheCurrentTargetClickedAgainIsNotANewWaypoint) {
  for (int k = 0; k < 3; ++k) frame();
  const servo::Waypoint* current = node_.controller().waypoints().current();
  ASSERT_NE(current, nullptr);
  const int target = current->target_id, waypoints = node_.controller().waypoints().size();
  auto click = [&](std::int64_t sequence, int target_id) {
    vine_lcm::designation_t d{};
    d.utime = now_us_;
    d.sequence = sequence;
    d.target_id = target_id;
    d.kind = vine_lcm::designation_t::KIND_PIXEL;
    d.pixel_uv[0] = 400.0;
    d.pixel_uv[1] = 240.0;
    bus::publish(bus_, bus::channels::kDesignation, d);
    frame();
  };
  click(100, target);
  click(101, target);
  EXPECT_EQ(node_.controller().waypoints().size(), waypoints);
  EXPECT_EQ(node_.controller().waypoints().current()->target_id, target);
  click(102, target + 1);
  EXPECT_EQ(node_.controller().waypoints().size(), waypoints + 1);
  EXPECT_EQ(node_.controller().waypoints().current()->target_id, target + 1);
}

}  // namespace
}  // namespace vine::nodes
