// The tracker node: vpDot2 on camera frames from the bus, features stamped with the frame's
// utime, loss reported and the target re-acquired; malformed frames counted and ignored.
#include <gtest/gtest.h>

#include <visp3/core/vpPixelMeterConversion.h>

#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "support/camera_frames.hpp"
#include "vine/demand.hpp"
#include "vine/nodes/tracker_node.hpp"

namespace vine::nodes {
namespace {

using visp::TrackerKind;

vpCameraParameters fisheye() {
  vpCameraParameters camera;
  camera.initProjWithKannalaBrandtDistortion(215.7, 215.7, 320.0, 240.0, {0.0, 0.0, 0.0, 0.0});
  return camera;
}

vine_lcm::camera_image_t frameWithLight(std::int64_t utime, double u, double v, bool light_on) {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(40, 50, 60));
  cv::rectangle(image, {50, 300}, {200, 420}, cv::Scalar(120, 120, 120), cv::FILLED);  // a dim wall
  if (light_on) cv::circle(image, cv::Point2d(u, v), 6, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
  return testing::bgrCameraImage(image, utime);
}

struct TrackerRig {
  bus::InMemoryBus bus;
  TrackerNode node{TrackerNodeOptions{}, fisheye(), bus};
  std::vector<vine_lcm::image_feature_t> features;
  bus::Subscription<vine_lcm::image_feature_t> out{bus, bus::channels::kFeature,
                                                   [this](const vine_lcm::image_feature_t& f) { features.push_back(f); }};
  void send(const vine_lcm::camera_image_t& frame, std::int64_t now) {
    bus::publish(bus, bus::channels::kCamera, frame);
    bus.dispatch(0);
    node.step(now);
    bus.dispatch(0);
  }
};

TEST(TrackerNode, TracksTheLightAndStampsTheFrameTime) {
  TrackerRig rig;
  for (int k = 0; k < 10; ++k) rig.send(frameWithLight(1000 + k, 400.0 + 3 * k, 200.0 - 2 * k, true), 5000 + k);
  ASSERT_EQ(rig.features.size(), 10u);
  const vine_lcm::image_feature_t& f = rig.features.back();
  EXPECT_TRUE(f.valid);
  EXPECT_EQ(f.frame_utime, 1009);
  EXPECT_NEAR(f.pixel_uv[0], 427.0, 0.3);
  EXPECT_NEAR(f.pixel_uv[1], 182.0, 0.3);
  double x = 0, y = 0;
  vpPixelMeterConversion::convertPoint(fisheye(), f.pixel_uv[0], f.pixel_uv[1], x, y);
  EXPECT_NEAR(f.normalised_xy[0], x, 1e-12);
  EXPECT_NEAR(f.normalised_xy[1], y, 1e-12);
  EXPECT_GT(f.normalised_xy[0], 0.0);  // right of centre = +x
  EXPECT_LT(f.normalised_xy[1], 0.0);  // above centre = -y
}

// A light taken without a designation (the largest bright region), lost, is re-acquired
// near where it was lost (within max_jump_px, 120 px), not wherever a light appears.
TEST(TrackerNode, ReportsLossAndReacquires) {
  TrackerRig rig;
  rig.send(frameWithLight(1, 300, 250, true), 1);
  rig.send(frameWithLight(2, 300, 250, false), 2);
  rig.send(frameWithLight(3, 300, 250, false), 3);
  rig.send(frameWithLight(4, 380, 180, true), 4);
  rig.send(frameWithLight(5, 380, 180, false), 5);
  rig.send(frameWithLight(6, 560, 60, true), 6);  // 230 px from where it was lost
  ASSERT_EQ(rig.features.size(), 6u);
  EXPECT_TRUE(rig.features[0].valid);
  EXPECT_FALSE(rig.features[1].valid);
  EXPECT_FALSE(rig.features[2].valid);
  EXPECT_TRUE(rig.features[3].valid);
  EXPECT_NEAR(rig.features[3].pixel_uv[0], 380.0, 0.5);
  EXPECT_FALSE(rig.features[4].valid);
  EXPECT_FALSE(rig.features[5].valid) << "another light, far from where the tracked one was lost";
  EXPECT_EQ(rig.node.tracker().acquisitions(), 2);
}

vine_lcm::designation_t pixelDesignation(std::int64_t sequence, int target_id, double u, double v) {
  vine_lcm::designation_t d{};
  d.sequence = sequence;
  d.target_id = target_id;
  d.kind = vine_lcm::designation_t::KIND_PIXEL;
  d.pixel_uv[0] = u;
  d.pixel_uv[1] = v;
  return d;
}

// Per-target tracker kinds (a light: dot; a coloured marker: template): the designation of a
// target of another kind replaces the tracker, which follows that target at its pixel.
TEST(TrackerNode, ADesignationOfAnotherKindOfTargetSwitchesTheTracker) {
  bus::InMemoryBus bus;
  TrackerNodeOptions options;
  options.kind_per_target = {{0, TrackerKind::kDot}, {1, TrackerKind::kTemplate}};
  TrackerNode node(options, fisheye(), bus);
  EXPECT_EQ(node.tracker().kind(), TrackerKind::kDot);  // target 0's
  const auto frame = [](std::int64_t utime) {
    vine_lcm::camera_image_t m = frameWithLight(utime, 450.0, 150.0, true);
    cv::Mat image(480, 640, CV_8UC3, m.data.data());
    cv::rectangle(image, {110, 330}, {140, 360}, cv::Scalar(20, 20, 200), cv::FILLED);  // a red marker
    return m;
  };
  const auto send = [&](std::int64_t k) {
    bus::publish(bus, bus::channels::kCamera, frame(k));
    bus.dispatch(0);
    ASSERT_TRUE(node.step(k));
  };
  send(1);
  EXPECT_NEAR(node.lastFeature().pixel_uv[0], 450.0, 0.5);  // the dot: the light
  bus::publish(bus, bus::channels::kDesignation, pixelDesignation(1, 1, 125.0, 345.0));
  bus.dispatch(0);
  EXPECT_EQ(node.tracker().kind(), TrackerKind::kTemplate);
  for (int k = 2; k < 5; ++k) send(k);
  EXPECT_TRUE(node.lastFeature().valid);
  EXPECT_EQ(node.lastFeature().target_id, 1);
  EXPECT_NEAR(node.lastFeature().pixel_uv[0], 125.0, 2.0);  // the marker, not the light
  EXPECT_NEAR(node.lastFeature().pixel_uv[1], 345.0, 2.0);
  bus::publish(bus, bus::channels::kDesignation, pixelDesignation(2, 0, 450.0, 150.0));
  bus.dispatch(0);
  EXPECT_EQ(node.tracker().kind(), TrackerKind::kDot);
}

// The colour key (colour_key.hpp) on the bus's BGR frames: a template designation on a green
// marker keys on green, and the node then tracks it beside a red marker that moves over it;
// a white designation, the dot tracker, grey frames and colour_key off give no key.
TEST(TrackerNode, KeysAMarkerDesignationOnItsColour) {
  const auto frame = [](std::int64_t utime, int red_u) {
    cv::Mat image(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
    cv::circle(image, {red_u, 240}, 60, cv::Scalar(20, 20, 170), cv::FILLED, cv::LINE_AA);  // red, moving
    cv::circle(image, {300, 240}, 30, cv::Scalar(40, 150, 20), cv::FILLED, cv::LINE_AA);     // green, still
    cv::rectangle(image, {500, 50}, {540, 90}, cv::Scalar(255, 255, 255), cv::FILLED);
    return testing::bgrCameraImage(image, utime);
  };
  TrackerNodeOptions options;
  options.tracker.kind = TrackerKind::kTemplate;
  bus::InMemoryBus bus;
  TrackerNode node(options, fisheye(), bus);
  const auto send = [&](const vine_lcm::camera_image_t& m) {
    bus::publish(bus, bus::channels::kCamera, m);
    bus.dispatch(0);
    return node.step(m.utime);
  };
  node.designate(visp::Designation{{300.0, 240.0}, 48}, 1);
  ASSERT_TRUE(send(frame(1, 400)));
  ASSERT_TRUE(node.colourKey());
  EXPECT_NEAR(node.colourKey()->chroma_rg.y(), 150.0 / 210.0, 0.02);
  int on_green = 0;
  for (int k = 0; k < 12; ++k) {  // the red disc slides in behind the green one, its edge into the box
    ASSERT_TRUE(send(frame(2 + k, 400 - 4 * k)));
    const vine_lcm::image_feature_t& f = node.lastFeature();
    if (f.valid && std::hypot(f.pixel_uv[0] - 300.0, f.pixel_uv[1] - 240.0) < 6.0) ++on_green;
  }
  EXPECT_EQ(on_green, 12);
  vine_lcm::designation_t next{};  // the next target, by object (switch_when_reached): no colour known
  next.sequence = 7;
  next.target_id = 3;
  next.kind = vine_lcm::designation_t::KIND_OBJECT;
  bus::publish(bus, bus::channels::kDesignation, next);
  bus.dispatch(0);
  EXPECT_FALSE(node.colourKey()) << "another target's object designation";

  node.designate(visp::Designation{{520.0, 70.0}, 48}, 2);  // the white square
  ASSERT_TRUE(send(frame(20, 400)));
  EXPECT_FALSE(node.colourKey()) << "a colourless designation";
  node.designate(visp::Designation{{300.0, 240.0}, 48}, 1);
  cv::Mat grey_frame(480, 640, CV_8UC1, cv::Scalar(90));
  vine_lcm::camera_image_t grey = testing::bgrCameraImage(grey_frame, 21);
  grey.channels = 1;
  ASSERT_TRUE(send(grey));
  EXPECT_FALSE(node.colourKey()) << "a grey source";

  // A new node designated on the green marker: whether its first frame gives it a key.
  const auto keyedOnGreen = [&](const TrackerNodeOptions& o, std::int64_t utime) {
    TrackerNode fresh(o, fisheye(), bus);
    fresh.designate(visp::Designation{{300.0, 240.0}, 48}, 1);
    bus::publish(bus, bus::channels::kCamera, frame(utime, 400));
    bus.dispatch(0);
    EXPECT_TRUE(fresh.step(utime));
    return fresh.colourKey().has_value();
  };
  EXPECT_TRUE(keyedOnGreen(options, 30));
  EXPECT_FALSE(keyedOnGreen(TrackerNodeOptions{}, 31)) << "the dot tracker: lights are white";
  options.colour_key = false;
  EXPECT_FALSE(keyedOnGreen(options, 32)) << "colour_key off";
}

// A red marker close to the tip of a long robot in a dim room (vine evaluate's wide family,
// run 0002: a 9.6 cm marker 21 cm away, a 330 px disc of R + G + B about 43, sliding off the
// frame as a calibration stroke bends the robot), over a floor as dark as 0022's (R + G + B
// about 25, where noise gives pixels of any chromaticity). The colour tracker holds the
// centre of the visible part on every frame until a tenth of it is left, and once the disc
// is gone reports a loss on every frame (0022 followed noise on the floor for 600 frames);
// the template tracker, whose box cannot grow past max_box_px inside a disc with no texture,
// lost it (printed beside).
TEST(TrackerNode, TheColourTrackerFollowsALargeDimMarkerOffTheFrame) {
  cv::RNG noise(7);
  const auto disc = [](int u) {
    cv::Mat mask(480, 640, CV_8UC1, cv::Scalar(0));
    cv::circle(mask, {u, 260}, 165, cv::Scalar(255), cv::FILLED);
    return mask;
  };
  const auto frame = [&](std::int64_t utime, int u) {
    cv::Mat image(480, 640, CV_8UC3, cv::Scalar(25, 27, 29));               // a dim wall
    image(cv::Rect(0, 300, 640, 180)).setTo(cv::Scalar(8, 8, 9));            // a dark floor
    image.setTo(cv::Scalar(4, 4, 35), disc(u));
    cv::Mat read_noise(image.size(), CV_16SC3);
    noise.fill(read_noise, cv::RNG::NORMAL, 0.0, 2.0);
    cv::Mat noisy;
    cv::add(image, read_noise, noisy, cv::noArray(), CV_8UC3);
    return testing::bgrCameraImage(noisy, utime);
  };
  const double disc_area = M_PI * 165.0 * 165.0;
  struct Run {
    int tracked_with_a_tenth = 0, frames_with_a_tenth = 0, valid_when_gone = 0;
    double worst_px = 0.0;
  };
  const auto runWith = [&](TrackerKind kind) {
    TrackerNodeOptions options;
    options.tracker.kind = kind;
    bus::InMemoryBus bus;
    TrackerNode node(options, fisheye(), bus);
    node.designate(visp::Designation{{320.0, 260.0}, 48}, 0);
    Run run;
    for (int k = 0; k < 55; ++k) {
      const int u = 320 + 12 * k;  // the disc's left edge leaves the frame at k = 40
      const cv::Moments visible = cv::moments(disc(u), true);
      bus::publish(bus, bus::channels::kCamera, frame(k + 1, u));
      bus.dispatch(0);
      EXPECT_TRUE(node.step(k + 1));
      const vine_lcm::image_feature_t& f = node.lastFeature();
      if (visible.m00 == 0.0) run.valid_when_gone += f.valid;
      if (visible.m00 < 0.1 * disc_area) continue;
      ++run.frames_with_a_tenth;
      if (!f.valid) continue;
      ++run.tracked_with_a_tenth;
      const double centre_u = visible.m10 / visible.m00, centre_v = visible.m01 / visible.m00;
      run.worst_px = std::max(run.worst_px, std::hypot(f.pixel_uv[0] - centre_u, f.pixel_uv[1] - centre_v));
    }
    std::cout << trackerKindName(kind) << ": " << run.tracked_with_a_tenth << " of " << run.frames_with_a_tenth
              << " frames with a tenth in view, worst " << run.worst_px << " px off the visible centre; "
              << run.valid_when_gone << " positions once it was gone\n";
    return run;
  };
  const Run colour = runWith(TrackerKind::kColour);
  runWith(TrackerKind::kTemplate);
  EXPECT_GE(colour.frames_with_a_tenth, 30);
  EXPECT_EQ(colour.tracked_with_a_tenth, colour.frames_with_a_tenth);
  EXPECT_LT(colour.worst_px, 1.5);
  EXPECT_EQ(colour.valid_when_gone, 0);
}

// Without a key the colour tracker sees nothing: a designation on a colourless pixel, or on
// a colour too washed out to keep the walls out of its mask, is a lost target, not a bright
// region; colour_key off is refused.
TEST(TrackerNode, TheColourTrackerWithoutAKeyReportsTheTargetLost) {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::circle(image, {300, 240}, 40, cv::Scalar(255, 255, 255), cv::FILLED);  // white: no colour
  TrackerNodeOptions options;
  options.tracker.kind = TrackerKind::kColour;
  bus::InMemoryBus bus;
  TrackerNode node(options, fisheye(), bus);
  node.designate(visp::Designation{{300.0, 240.0}, 48}, 0);
  for (int k = 1; k <= 3; ++k) {
    bus::publish(bus, bus::channels::kCamera, testing::bgrCameraImage(image, k));
    bus.dispatch(0);
    ASSERT_TRUE(node.step(k));
    EXPECT_FALSE(node.lastFeature().valid);
  }
  // A green marker sampled where a light's glare washes it: chromaticity (0.28, 0.41), 0.10
  // from neutral, a key whose mask would hold the grey walls (vine evaluate's wide 0022).
  cv::Mat washed(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::circle(washed, {300, 240}, 40, cv::Scalar(77, 115, 78), cv::FILLED);
  node.designate(visp::Designation{{300.0, 240.0}, 48}, 0);
  bus::publish(bus, bus::channels::kCamera, testing::bgrCameraImage(washed, 10));
  bus.dispatch(0);
  ASSERT_TRUE(node.step(10));
  EXPECT_FALSE(node.lastFeature().valid) << "a washed-out key";
  EXPECT_FALSE(node.colourKey());
  options.colour_key = false;
  try {
    TrackerNode refused(options, fisheye(), bus);
    FAIL() << "colour tracker with colour_key off";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("colour_key is off"), std::string::npos) << e.what();
  }
}

TEST(TrackerNode, MalformedFramesAreCountedAndIgnored) {
  TrackerRig rig;
  vine_lcm::camera_image_t bad = frameWithLight(1, 300, 250, true);
  bad.width = 320;  // width * height * channels != data_size
  rig.send(bad, 1);
  std::vector<std::uint8_t> hostile(64, 0xFF);  // random bytes claiming a huge data_size
  rig.bus.publishRaw(bus::channels::kCamera, hostile.data(), hostile.size());
  rig.bus.dispatch(0);
  rig.node.step(2);
  EXPECT_TRUE(rig.features.empty());
  EXPECT_EQ(rig.node.cameraCounters().dropped(), 2);
  rig.send(frameWithLight(3, 300, 250, true), 3);
  ASSERT_EQ(rig.features.size(), 1u);
  EXPECT_TRUE(rig.features[0].valid);
}

}  // namespace
}  // namespace vine::nodes
