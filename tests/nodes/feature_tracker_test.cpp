// KLT and template trackers on simulator-rendered frames with a textured marker that moves
// by known sub-pixel steps: error below 1 px, loss when the marker leaves the image or is
// hidden, re-acquisition when it comes back elsewhere; the dot tracker's designation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <visp3/io/vpImageIo.h>

#include "marker_scenes.hpp"
#include "synthetic_frames.hpp"
#include "vine/demand.hpp"
#include "vine/visp/colour_key.hpp"
#include "vine/visp/feature_tracker.hpp"

namespace vine::visp {
namespace {

using testing::frames;

std::unique_ptr<FeatureTracker> trackerOf(TrackerKind kind) {
  FeatureTrackerOptions o;
  o.kind = kind;
  return makeFeatureTracker(o);
}

class PatchTrackers : public ::testing::TestWithParam<TrackerKind> {};

// The marker moves 1.5 px right and 0.75 px up per frame for 30 frames.
TEST_P(PatchTrackers, FollowTheMarkerWithinOnePixel) {
  std::unique_ptr<FeatureTracker> tracker = trackerOf(GetParam());
  vpImage<unsigned char> image;
  const Eigen::Vector2d start(250.3, 260.6), step(1.5, -0.75);
  tracker->designate(Designation{start, 40});
  double worst_px = 0.0;
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector2d truth = start + k * step;
    frames().render(truth, image);
    const std::optional<TrackedPoint> p = tracker->track(image);
    ASSERT_TRUE(p) << "frame " << k;
    worst_px = std::max(worst_px, (p->uv_px - truth).norm());
    EXPECT_GT(p->quality, 0.0);
  }
  EXPECT_LT(worst_px, 1.0);
  EXPECT_EQ(tracker->acquisitions(), 1);
  RecordProperty("worst_error_px", std::to_string(worst_px));
  std::cout << trackerKindName(GetParam()) << ": worst tracking error " << worst_px << " px\n";
}

TEST_P(PatchTrackers, LoseTheMarkerWhenItLeavesTheImage) {
  std::unique_ptr<FeatureTracker> tracker = trackerOf(GetParam());
  vpImage<unsigned char> image;
  const Eigen::Vector2d start(560.0, 200.0), step(6.0, 0.0);
  tracker->designate(Designation{start, 40});
  int lost_at = -1;
  for (int k = 0; k < 30 && lost_at < 0; ++k) {
    frames().render(start + k * step, image);
    if (!tracker->track(image)) lost_at = k;
  }
  ASSERT_GE(lost_at, 0) << "never lost";
  const double centre_u_at_loss = start.x() + lost_at * step.x();
  EXPECT_GT(centre_u_at_loss, frames().width() - 40.0) << "lost too early, at u = " << centre_u_at_loss;
  EXPECT_FALSE(tracker->tracking());
}

TEST_P(PatchTrackers, LoseTheHiddenMarkerAndReacquireItElsewhere) {
  std::unique_ptr<FeatureTracker> tracker = trackerOf(GetParam());
  vpImage<unsigned char> image;
  tracker->designate(Designation{{300.0, 240.0}, 40});
  frames().render({300.0, 240.0}, image);
  ASSERT_TRUE(tracker->track(image));
  frames().render({301.0, 240.0}, image);
  ASSERT_TRUE(tracker->track(image));
  int lost_frames = 0;
  for (int k = 0; k < 3; ++k) {  // hidden (an occluder passes)
    frames().render({0, 0}, image, /*with_marker=*/false);
    lost_frames += tracker->track(image) ? 0 : 1;
  }
  EXPECT_EQ(lost_frames, 3);
  EXPECT_FALSE(tracker->tracking());
  const Eigen::Vector2d back(420.4, 150.2);  // reappears far away
  frames().render(back, image);
  const std::optional<TrackedPoint> p = tracker->track(image);
  ASSERT_TRUE(p) << "not re-acquired";
  EXPECT_LT((p->uv_px - back).norm(), 1.0);
  frames().render(back + Eigen::Vector2d(1.0, 1.0), image);
  const std::optional<TrackedPoint> q = tracker->track(image);
  ASSERT_TRUE(q);
  EXPECT_LT((q->uv_px - back - Eigen::Vector2d(1.0, 1.0)).norm(), 1.0);
  EXPECT_EQ(tracker->acquisitions(), 2);
}

INSTANTIATE_TEST_SUITE_P(KltAndTemplate, PatchTrackers, ::testing::Values(TrackerKind::kKlt, TrackerKind::kTemplate),
                         [](const auto& info) { return std::string(trackerKindName(info.param)); });

TEST(TemplateTracker, ADifferentPatchIsALossNotATrack) {
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> image;
  tracker->designate(Designation{{300.0, 240.0}, 40});
  frames().render({300.0, 240.0}, image);
  ASSERT_TRUE(tracker->track(image));
  // Another texture in the same place: the SSD residual is far above the threshold.
  cv::Mat view(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1, image.bitmap);
  cv::Mat patch = view(cv::Rect(280, 220, 40, 40));
  cv::flip(patch.clone(), patch, -1);
  EXPECT_FALSE(tracker->track(image));
}

// A marker the robot grows toward swells in the image: here to twice its size in 50 frames
// while it drifts 0.4 px per frame. A translation warp on the first reference loses it (the
// residual passes max_residual_grey, at about 1.3 times the size); taking the reference again
// once the residual passes update_residual_grey keeps it, near its centre.
TEST(TemplateTracker, FollowsAMarkerThatSwellsAsTheRobotApproaches) {
  for (const bool update : {true, false}) {
    FeatureTrackerOptions o;
    o.kind = TrackerKind::kTemplate;
    if (!update) o.templ.update_residual_grey = o.templ.max_residual_grey;
    std::unique_ptr<FeatureTracker> tracker = makeFeatureTracker(o);
    vpImage<unsigned char> image;
    const Eigen::Vector2d start(300.2, 240.7), step(0.4, -0.2);
    tracker->designate(Designation{start, 40});
    int tracked_frames = 0;
    double worst_px = 0.0;
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector2d truth = start + k * step;
      frames().render(truth, image, true, std::pow(2.0, k / 49.0));
      const std::optional<TrackedPoint> p = tracker->track(image);
      if (!p) break;
      ++tracked_frames;
      worst_px = std::max(worst_px, (p->uv_px - truth).norm());
    }
    std::cout << (update ? "with" : "without") << " reference updates: tracked " << tracked_frames
              << " of 50 frames, worst error " << worst_px << " px\n";
    if (update) {
      EXPECT_EQ(tracked_frames, 50);
      EXPECT_LT(worst_px, 2.0);
    } else {
      EXPECT_LT(tracked_frames, 50);
    }
  }
}

// The tracked pixel's displacement from the designation against the true displacement of the
// marker's centre, over frames with the camera shifted by k * step_Camera (k = 0..frames-1):
// the RMS (about its mean) and the largest error [px].
struct UniformMarkerRun {
  double jitter_rms_px = 0.0, worst_px = 0.0;
  int tracked = 0;
};

UniformMarkerRun trackUniformMarker(testing::MarkerScene& scene, const Eigen::Vector3d& step_Camera, int frames) {
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> image;
  const Eigen::Vector2d designated = scene.pixel(0);
  tracker->designate(Designation{designated, 48});  // the default box: inside the marker's disc
  std::vector<Eigen::Vector2d> errors;
  UniformMarkerRun run;
  for (int k = 0; k < frames; ++k) {
    scene.render(k * step_Camera, image);
    const std::optional<TrackedPoint> p = tracker->track(image);
    if (!p) continue;
    ++run.tracked;
    errors.push_back((p->uv_px - designated) - (scene.pixel(0, k * step_Camera) - designated));
    run.worst_px = std::max(run.worst_px, errors.back().norm());
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& e : errors) mean += e / static_cast<double>(errors.size());
  for (const Eigen::Vector2d& e : errors) run.jitter_rms_px += (e - mean).squaredNorm() / static_cast<double>(errors.size());
  run.jitter_rms_px = std::sqrt(run.jitter_rms_px);
  return run;
}

// A red marker 11 cm from the tip, 25 deg off the axis (sweep run 0011): a disc of about
// 100 px whose inside is smooth shading. A 48 px template inside it has no texture across
// the shading's level lines and slid along them by pixels from frame to frame at rest (RMS
// 2.9 px, 0.014 in normalised units: the "feature noise" that made the start-up
// calibration refuse); the box grown to hold the marker's outline holds it.
TEST(TemplateTracker, HoldsAUniformMarkerAtRest) {
  const double off_axis = 25.0 * M_PI / 180.0;
  testing::MarkerScene scene({{0.11 * Eigen::Vector3d(-0.1 * std::sin(off_axis), -std::sin(off_axis), std::cos(off_axis)),
                               0.025, sim::Rgb{0.85f, 0.1f, 0.1f}}});
  const UniformMarkerRun run = trackUniformMarker(scene, Eigen::Vector3d::Zero(), 40);
  std::cout << "uniform marker at rest: jitter RMS " << run.jitter_rms_px << " px, worst " << run.worst_px << " px\n";
  EXPECT_EQ(run.tracked, 40);
  EXPECT_LT(run.jitter_rms_px, 0.3);
  EXPECT_LT(run.worst_px, 1.0);
}

// The same marker while the camera moves 1 mm a frame across it (a calibration stroke moves
// its image by 1-2 px a frame): the tracked motion is the marker's.
TEST(TemplateTracker, FollowsAUniformMarkerAsTheCameraMoves) {
  const double off_axis = 25.0 * M_PI / 180.0;
  testing::MarkerScene scene({{0.11 * Eigen::Vector3d(-0.1 * std::sin(off_axis), -std::sin(off_axis), std::cos(off_axis)),
                               0.025, sim::Rgb{0.85f, 0.1f, 0.1f}}});
  const UniformMarkerRun run = trackUniformMarker(scene, Eigen::Vector3d(0.001, 0.0005, 0.0), 30);
  std::cout << "uniform marker, camera moving: jitter RMS " << run.jitter_rms_px << " px, worst " << run.worst_px << " px\n";
  EXPECT_EQ(run.tracked, 30);
  EXPECT_LT(run.worst_px, 1.5);
}

// A start-up calibration's strokes on a marker 13.6 cm from the tip, 45 deg off the axis (sweep
// run 0003): the camera turns between held poses (each step moves the marker's image by 20-50
// px in a frame, and each time the reference is taken again), through the same cycle twice.
// Re-taking the reference where the last one was tracked walked off the marker's centre step
// by step: the second visit of a pose read up to 5 px from the first (the calibration saw
// "repeated strokes differ by 22 %"); aligned against the patch taken at acquisition, each
// pose reads the same on every visit.
TEST(TemplateTracker, AUniformMarkerReadsTheSameOnEveryVisitOfAPose) {
  const double off_axis = 45.0 * M_PI / 180.0;
  testing::MarkerScene scene({{0.136 * Eigen::Vector3d(0.79 * std::sin(off_axis), 0.61 * std::sin(off_axis), std::cos(off_axis)),
                               0.025, sim::Rgb{0.85f, 0.1f, 0.1f}}});
  const std::vector<Eigen::Vector3d> poses{{0, 0, 0},        {0.08, 0, 0},      {0.2, 0.01, 0},  {-0.03, -0.07, 0},
                                           {-0.09, -0.17, 0}, {0.01, 0.07, 0.05}, {-0.07, 0.2, 0.03}, {0.08, 0.0, 0}};
  constexpr int kHoldFrames = 6;
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> image;
  tracker->designate(Designation{scene.pixel(0), 48});
  std::vector<Eigen::Vector2d> read(2 * poses.size());  // the tracked pixel at the end of each hold
  for (std::size_t visit = 0; visit < read.size(); ++visit) {
    const Eigen::Vector3d turn = poses[visit % poses.size()];
    for (int k = 0; k < kHoldFrames; ++k) {
      scene.render(Eigen::Vector3d::Zero(), image, turn);
      const std::optional<TrackedPoint> p = tracker->track(image);
      ASSERT_TRUE(p) << "pose " << visit % poses.size() << ", visit " << visit / poses.size() << ", frame " << k;
      read[visit] = p->uv_px;
    }
  }
  double worst_repeat_px = 0.0, worst_truth_px = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    worst_repeat_px = std::max(worst_repeat_px, (read[i + poses.size()] - read[i]).norm());
    worst_truth_px = std::max(worst_truth_px, (read[i] - scene.pixel(0, Eigen::Vector3d::Zero(), poses[i])).norm());
  }
  std::cout << "uniform marker, calibration-like strokes: worst repeat " << worst_repeat_px << " px, worst error "
            << worst_truth_px << " px\n";
  EXPECT_LT(worst_repeat_px, 0.5);
  EXPECT_LT(worst_truth_px, 3.0);
}

/// The point distance_m from the camera seen (du_px, dv_px) from the principal point by the
/// scenarios' fisheye (213.07 px per radian off the axis).
Eigen::Vector3d at(double du_px, double dv_px, double distance_m) {
  const double r = std::hypot(du_px, dv_px), theta = r / 213.07;
  return Eigen::Vector3d(distance_m * std::sin(theta) * du_px / r, distance_m * std::sin(theta) * dv_px / r,
                         distance_m * std::cos(theta));
}

// Sweep run 0001 (and 0140, 0178, 0197): the tip has just reached a red marker (5 cm away, a
// disc of ~110 px radius) and a green one 17 cm away is designated just below it; as the tip
// moves, the near red marker's image moves 2-4 times as fast as the green one's. In grey, the
// template box on the green marker holds the red marker's edge, whose contrast dominates the
// SSD: the track jumped 67 px onto the red edge in the first frame, and after re-acquisition
// drifted 10-33 px off the green centre within 20 frames (this test failed so, on grey).
// Keyed on the green designated pixel's colour (colour_key.hpp), the red marker is black and
// only the green disc is left: tracked within 15 px of the green centre in every frame.
TEST(TemplateTracker, StaysOnTheDesignatedMarkerBesideANearerOneInItsColour) {
  testing::MarkerScene scene({{at(-37.5, -12.5, 0.05), 0.025, sim::Rgb{0.85f, 0.1f, 0.1f}},
                              {at(-91.5, 112.5, 0.17), 0.025, sim::Rgb{0.1f, 0.75f, 0.2f}}});
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> grey, keyed;
  const ColourKeyOptions options;
  const Eigen::Vector3d step_Camera(-0.004, 0.003, 0.0);
  tracker->designate(Designation{scene.pixel(1), 48});
  scene.render(Eigen::Vector3d::Zero(), grey);
  const std::optional<ColourKey> green = sampleColourKey(scene.bgr(), scene.pixel(1), options);
  ASSERT_TRUE(green);
  int tracked = 0;
  for (int k = 0; k < 20; ++k) {
    scene.render(k * step_Camera, grey);
    keyedGrey(scene.bgr(), *green, options, keyed);
    if (const std::optional<TrackedPoint> p = tracker->track(keyed)) {
      ++tracked;
      EXPECT_LT((p->uv_px - scene.pixel(1, k * step_Camera)).norm(), 15.0) << "frame " << k;
    }
  }
  EXPECT_EQ(tracked, 20);
}

// The key: a coloured pixel's chromaticity, none on a colourless, dark or saturated one; the
// keyed image keeps the key's colour at its grey level and blacks out other colours and glare.
TEST(ColourKey, KeepsOnlyTheDesignatedColour) {
  cv::Mat bgr(60, 120, CV_8UC3, cv::Scalar(90, 90, 90));                       // a grey floor
  cv::rectangle(bgr, {0, 0}, {29, 59}, cv::Scalar(40, 150, 20), cv::FILLED);   // green (B, G, R)
  cv::rectangle(bgr, {30, 0}, {59, 59}, cv::Scalar(20, 20, 170), cv::FILLED);  // red
  cv::rectangle(bgr, {60, 0}, {89, 59}, cv::Scalar(255, 255, 255), cv::FILLED);  // a light's glare
  cv::rectangle(bgr, {90, 0}, {119, 29}, cv::Scalar(20, 75, 10), cv::FILLED);  // green in shadow
  cv::rectangle(bgr, {90, 30}, {119, 59}, cv::Scalar(5, 8, 4), cv::FILLED);     // too dark for a colour
  const ColourKeyOptions options;
  const std::optional<ColourKey> green = sampleColourKey(bgr, {15.0, 30.0}, options);
  ASSERT_TRUE(green);
  EXPECT_NEAR(green->chroma_rg.x(), 20.0 / 210.0, 1e-9);
  EXPECT_NEAR(green->chroma_rg.y(), 150.0 / 210.0, 1e-9);
  EXPECT_TRUE(sampleColourKey(bgr, {110.0, 10.0}, options));  // the shade keeps its colour
  EXPECT_FALSE(sampleColourKey(bgr, {75.0, 30.0}, options)) << "saturated";
  EXPECT_FALSE(sampleColourKey(bgr, {105.0, 45.0}, options)) << "dark";
  cv::Mat floor(10, 10, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_FALSE(sampleColourKey(floor, {5.0, 5.0}, options)) << "colourless";
  EXPECT_FALSE(sampleColourKey(bgr, {-30.0, 30.0}, options)) << "outside the frame";

  vpImage<unsigned char> keyed;
  keyedGrey(bgr, *green, options, keyed);
  ASSERT_EQ(keyed.getWidth(), 120u);
  EXPECT_EQ(keyed[30][15], greyOfBgr(40, 150, 20));  // the key's colour: its own grey
  EXPECT_EQ(keyed[10][110], greyOfBgr(20, 75, 10));  // and in shadow
  EXPECT_EQ(keyed[30][45], 0);                       // red
  EXPECT_EQ(keyed[30][75], 0);                       // glare: no colour
  EXPECT_EQ(keyed[45][105], 0);                      // dark
  keyedGrey(floor, *green, options, keyed);
  EXPECT_EQ(keyed[5][5], 0);  // the grey floor

  cv::Mat averaged;
  keyedMask(bgr, *green, options, averaged, keyed);  // the colour tracker's image: one level on the colour
  EXPECT_EQ(keyed[30][15], 255);
  EXPECT_EQ(keyed[10][110], 255);  // in shadow too
  EXPECT_EQ(keyed[30][45], 0);
  EXPECT_EQ(keyed[30][75], 0);
  EXPECT_EQ(keyed[45][105], 0);
  keyedMask(floor, *green, options, averaged, keyed);
  EXPECT_EQ(keyed[5][5], 0);
  cv::Mat dim_red(10, 10, CV_8UC3, cv::Scalar(4, 4, 35));  // a red marker in a dim room: R + G + B 43
  const std::optional<ColourKey> red = sampleColourKey(dim_red, {5.0, 5.0}, options);
  ASSERT_TRUE(red) << "a dim marker keeps its colour";
  keyedMask(dim_red, *red, options, averaged, keyed);
  EXPECT_EQ(keyed[5][5], 255);
  cv::Mat specks(20, 20, CV_8UC3, cv::Scalar(8, 8, 9));  // a dark floor with specks of the key's colour
  specks.at<cv::Vec3b>(3, 3) = cv::Vec3b(4, 4, 35);
  specks(cv::Rect(10, 3, 2, 1)).setTo(cv::Scalar(4, 4, 35));
  specks(cv::Rect(10, 10, 5, 5)).setTo(cv::Scalar(4, 4, 35));  // a small marker
  keyedMask(specks, *red, options, averaged, keyed);
  EXPECT_EQ(keyed[3][3], 0) << "a speck";
  EXPECT_EQ(keyed[3][10], 0) << "a pair";
  EXPECT_EQ(keyed[12][12], 255) << "a 5 px marker";
}

TEST(ColourKey, BadOptionsNameTheField) {
  const auto messageOf = [](const ColourKeyOptions& o) {
    try {
      o.validate();
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  ColourKeyOptions o;
  o.tolerance = 0.0;
  EXPECT_NE(messageOf(o).find("colour_key.tolerance"), std::string::npos) << messageOf(o);
  o = ColourKeyOptions{};
  o.min_chroma = 1.5;
  EXPECT_NE(messageOf(o).find("colour_key.min_chroma"), std::string::npos) << messageOf(o);
  o = ColourKeyOptions{};
  o.min_sum = 0;
  EXPECT_NE(messageOf(o).find("colour_key.min_sum"), std::string::npos) << messageOf(o);
}

// Sweep runs 0005, 0012, 0030, 0032, 0034, 0044, 0047: the tip has just reached a light (5 cm
// ahead, on the axis) and a green marker 16 cm away, 32 deg off the axis, is designated. The
// light's glare (additive, saturated over a disc of ~120 px radius) covers the marker's upper
// half in grey: 31 % of the designated 48 px box is saturated in run 0030. The template of
// that box holds the glare's edge, which dominates the SSD and moves with the light, 5 cm
// away, 3 times as fast as the marker as the tip moves: the track left the marker in a few
// frames and the servo ended "aligned" on the glare (675 of 703 features more than 10 deg off
// the marker). Refused instead (not acquired; the operator designates it again later), and the
// same designation once the glare has cleared is tracked.
TEST(TemplateTracker, RefusesAMarkerDesignatedInALightsGlare) {
  const Eigen::Vector3d light_Camera = at(3.0, -3.0, 0.05), marker_Camera = at(84.0, 81.0, 0.162);
  const sim::Rgb green{0.1f, 0.75f, 0.2f};
  testing::MarkerScene glare({{marker_Camera, 0.025, green}, {light_Camera, 0.01, sim::Rgb{1.0f, 1.0f, 1.0f}, 30.0}});
  const Eigen::Vector3d step_Camera(0.002, -0.001, 0.0);  // the tip moving: 2.2 mm a frame
  for (const bool check_glare : {true, false}) {
    FeatureTrackerOptions o;
    o.kind = TrackerKind::kTemplate;
    if (!check_glare) o.max_glare_fraction = 1.0;  // never refuses: the tracker before the check
    std::unique_ptr<FeatureTracker> tracker = makeFeatureTracker(o);
    vpImage<unsigned char> image;
    tracker->designate(Designation{glare.pixel(0), 48});
    int tracked = 0;
    double worst_px = 0.0;
    for (int k = 0; k < 20; ++k) {
      glare.render(k * step_Camera, image);
      if (const std::optional<TrackedPoint> p = tracker->track(image)) {
        ++tracked;
        worst_px = std::max(worst_px, (p->uv_px - glare.pixel(0, k * step_Camera)).norm());
      }
    }
    std::cout << (check_glare ? "with" : "without") << " the glare check: tracked " << tracked
              << " of 20 frames, worst error " << worst_px << " px\n";
    if (check_glare) {
      EXPECT_EQ(tracked, 0);
      EXPECT_FALSE(tracker->tracking());
      EXPECT_EQ(tracker->acquisitions(), 0);
    } else {
      EXPECT_GT(worst_px, 31.0);  // beyond half the marker's image radius: on the glare
    }
  }

  // The light out of the way (grown past): designated again, the marker is acquired and
  // followed (the camera moving as in FollowsAUniformMarkerAsTheCameraMoves).
  testing::MarkerScene cleared({{marker_Camera, 0.025, green}});
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> image;
  tracker->designate(Designation{cleared.pixel(0), 48});
  // On the marker: within a quarter of its image radius (33 px) of its centre's projection.
  // (The error grows to 4 px over these 20 frames, 22 mm of camera motion: the template
  // follows the sphere's shaded outline, which moves against that projection as the view
  // turns; an accuracy limit of the tracker, not of the glare check.)
  const Eigen::Vector3d slow_step_Camera(0.001, -0.0005, 0.0);
  double worst_px = 0.0;
  for (int k = 0; k < 20; ++k) {
    cleared.render(k * slow_step_Camera, image);
    const std::optional<TrackedPoint> p = tracker->track(image);
    ASSERT_TRUE(p) << "frame " << k;
    worst_px = std::max(worst_px, (p->uv_px - cleared.pixel(0, k * slow_step_Camera)).norm());
  }
  std::cout << "the glare cleared: worst error " << worst_px << " px\n";
  EXPECT_LT(worst_px, 8.0);
  EXPECT_EQ(tracker->acquisitions(), 1);
}

// The same designation in the light's glare, on the image keyed on the marker's green
// (colour_key.hpp): the glare is colourless, so black like the floor, and the keyed image
// holds only the part of the marker it leaves. Nothing for the glare check to refuse: taken
// at once, as sweep runs 0047 and 0104 needed (refused on grey, they never had a click clear
// of the glare before the marker left the view). The glare's edge across the marker still
// moves with the light, and the track with it, but only within the marker's visible part:
// every pixel reported is on the marker's image disc (here 20 of 20 frames, at most 28 px
// from its centre, radius 33 px). On grey without the check the same designation is
// followed onto the glare, 67 px off.
TEST(TemplateTracker, FollowsAMarkerInALightsGlareInItsColour) {
  const Eigen::Vector3d light_Camera = at(3.0, -3.0, 0.05), marker_Camera = at(84.0, 81.0, 0.162);
  const double marker_radius_m = 0.025;
  const double marker_image_radius_px = 213.07 * std::asin(marker_radius_m / marker_Camera.norm());  // 33 px
  testing::MarkerScene glare({{marker_Camera, marker_radius_m, sim::Rgb{0.1f, 0.75f, 0.2f}},
                              {light_Camera, 0.01, sim::Rgb{1.0f, 1.0f, 1.0f}, 30.0}});
  const Eigen::Vector3d step_Camera(0.002, -0.001, 0.0);
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> grey, keyed;
  const ColourKeyOptions options;
  glare.render(Eigen::Vector3d::Zero(), grey);
  // The centre is washed out (BGR 222, 255, 204: colourless, no key there); the click is on
  // the marker's coloured lower part, 20 px below (87, 160, 79).
  const Eigen::Vector2d click_offset_px(0.0, 20.0);
  EXPECT_FALSE(sampleColourKey(glare.bgr(), glare.pixel(0), options));
  const std::optional<ColourKey> green = sampleColourKey(glare.bgr(), glare.pixel(0) + click_offset_px, options);
  ASSERT_TRUE(green);
  tracker->designate(Designation{glare.pixel(0) + click_offset_px, 48});
  double farthest_from_centre_px = 0.0;
  int tracked = 0;
  for (int k = 0; k < 20; ++k) {
    glare.render(k * step_Camera, grey);
    keyedGrey(glare.bgr(), *green, options, keyed);
    if (const std::optional<TrackedPoint> p = tracker->track(keyed)) {
      ++tracked;
      farthest_from_centre_px = std::max(farthest_from_centre_px, (p->uv_px - glare.pixel(0, k * step_Camera)).norm());
    }
  }
  std::cout << "keyed in the glare: tracked " << tracked << " of 20 frames, at most " << farthest_from_centre_px
            << " px from the marker's centre (its image radius " << marker_image_radius_px << " px)\n";
  EXPECT_GE(tracked, 15);
  EXPECT_LT(farthest_from_centre_px, marker_image_radius_px);  // always on the marker
}

// Sweep run 0005: a blue marker 14 cm from the tip, 33 deg off the axis, is tracked when the
// light reached before comes back into view beside it, its glare (30 % of the frame
// saturated) covering the marker's half toward it from one frame to the next. The template's
// alignment ran off 260 px in that frame onto the floor, the reference was taken again
// there and followed (the servo then steered 60-80 deg away from the marker). Here it ran off
// 250 px likewise; made a loss instead (a move beyond the box in one frame), the next frame's
// re-acquisition matched the designated patch to the glare's fall-off 250 px away (normalised
// cross-correlation ignores gain and offset), unless a glare-dominated match is refused as a
// designation is. What the test asks: never report a pixel more than half the marker's image
// radius (16 px) from it; lost is allowed.
TEST(TemplateTracker, AGlareSweepingOverTheMarkerIsALossNotAJump) {
  const Eigen::Vector3d marker_Camera = at(-107.0, -28.0, 0.139);
  const sim::Rgb blue{0.15f, 0.3f, 0.9f};
  testing::MarkerScene clear({{marker_Camera, 0.025, blue}});
  testing::MarkerScene glare({{marker_Camera, 0.025, blue}, {at(80.0, 10.0, 0.04), 0.01, sim::Rgb{1.0f, 1.0f, 1.0f}, 30.0}});
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> image;
  tracker->designate(Designation{clear.pixel(0), 48});
  const Eigen::Vector3d step_Camera(0.001, 0.0005, 0.0);
  int tracked_in_glare = 0;
  for (int k = 0; k < 20; ++k) {
    testing::MarkerScene& scene = k < 5 ? clear : glare;
    scene.render(k * step_Camera, image);
    const std::optional<TrackedPoint> p = tracker->track(image);
    if (k < 5) {
      ASSERT_TRUE(p) << "frame " << k;
    }
    if (!p) continue;
    if (k >= 5) ++tracked_in_glare;
    EXPECT_LT((p->uv_px - scene.pixel(0, k * step_Camera)).norm(), 16.0) << "frame " << k;
  }
  std::cout << "glare over the marker: tracked in " << tracked_in_glare << " of 15 frames\n";
}

// Sweep run 0005 again, one click later: the blue marker 11.8 cm from the tip, 22 deg off the
// axis, designated with the glare's saturated edge 48 px to its right. The grown box (94 px)
// was only 1.8 % saturated, but that edge and the halo before it (grey 130-180 over 30 px)
// hold most of its texture: the track slid 70 px toward the glare within 6 frames and then
// stayed at the image centre while the marker left the view. Here (the saturated edge 47 px
// from the marker, 33 % of the frame saturated) a check of the box alone let the track slide
// 74 px within 5 frames; the box and half its side around it are checked. What the test asks:
// never report a pixel more than half the marker's image radius (23 px) from it; refused is
// allowed.
TEST(TemplateTracker, RefusesAMarkerDesignatedBesideALightsGlare) {
  testing::MarkerScene scene({{at(-76.0, -35.0, 0.118), 0.025, sim::Rgb{0.15f, 0.3f, 0.9f}},
                              {at(125.0, 30.0, 0.035), 0.01, sim::Rgb{1.0f, 1.0f, 1.0f}, 30.0}});
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> image;
  tracker->designate(Designation{scene.pixel(0), 48});
  const Eigen::Vector3d step_Camera(0.002, 0.001, 0.0);
  int tracked = 0;
  for (int k = 0; k < 20; ++k) {
    scene.render(k * step_Camera, image);
    if (const std::optional<TrackedPoint> p = tracker->track(image)) {
      ++tracked;
      EXPECT_LT((p->uv_px - scene.pixel(0, k * step_Camera)).norm(), 23.0) << "frame " << k;
    }
  }
  std::cout << "beside the glare: tracked " << tracked << " of 20 frames\n";
}

// Fig. 20's scene (config/scenarios/fig20_obstacle_waypoint.yaml): the yellow waypoint marker
// 13 cm from the tip, 50 deg off the axis, with the light 28 cm away just behind it, its
// saturated spot (~900 px) beside the marker. A distant lamp's spot is no glare: the marker is
// acquired and followed. (With every saturated pixel near the box counted as glare, the
// designation was refused for good, the spot never leaving, and fig. 20 reached neither target.)
TEST(TemplateTracker, ADistantLightBesideTheMarkerIsNoGlare) {
  testing::MarkerScene scene({{at(-186.0, -4.0, 0.131), 0.02, sim::Rgb{0.9f, 0.8f, 0.1f}},
                              {at(-150.0, -2.0, 0.28), 0.01, sim::Rgb{1.0f, 1.0f, 1.0f}, 30.0}});
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kTemplate);
  vpImage<unsigned char> image;
  tracker->designate(Designation{scene.pixel(0), 48});
  const Eigen::Vector3d step_Camera(0.0005, 0.0005, 0.0);
  double worst_px = 0.0;
  for (int k = 0; k < 20; ++k) {
    scene.render(k * step_Camera, image);
    if (k == 0) {
      const cv::Mat view(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1, image.bitmap);
      ASSERT_GT(cv::countNonZero(view >= 250), 300) << "the light's spot is not in view";
    }
    const std::optional<TrackedPoint> p = tracker->track(image);
    ASSERT_TRUE(p) << "frame " << k;
    worst_px = std::max(worst_px, (p->uv_px - scene.pixel(0, k * step_Camera)).norm());
  }
  std::cout << "a distant light beside the marker: worst error " << worst_px << " px\n";
  EXPECT_LT(worst_px, 5.0);
}

TEST(DotTracker, ADesignationPicksTheLightNearIt) {
  vpImage<unsigned char> image(480, 640, 30);
  cv::Mat view(480, 640, CV_8UC1, image.bitmap);
  cv::circle(view, {500, 100}, 9, 255, cv::FILLED);  // the larger light
  cv::circle(view, {150, 380}, 5, 255, cv::FILLED);
  std::unique_ptr<FeatureTracker> undesignated = trackerOf(TrackerKind::kDot);
  ASSERT_TRUE(undesignated->track(image));
  EXPECT_NEAR(undesignated->track(image)->uv_px.x(), 500.0, 0.5);
  std::unique_ptr<FeatureTracker> designated = trackerOf(TrackerKind::kDot);
  designated->designate(Designation{{160.0, 370.0}, 48});
  const std::optional<TrackedPoint> p = designated->track(image);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->uv_px.x(), 150.0, 0.5);
  EXPECT_NEAR(p->uv_px.y(), 380.0, 0.5);
  designated->designate(Designation{{300.0, 240.0}, 48});  // nothing bright there
  EXPECT_FALSE(designated->track(image));
}

// vpDot2 seeded on a light need not stay on it: a small light with a dimmer halo ring around it
// (below min_grey_level, within vpDot2's grey-level band) fails vpDot2's ellipse test, and vpDot2
// takes another dot in a window about the seed, here part of a larger light 40 px away (35 px
// from the designation, as reported without the check; mire-2's image.0171.pgm: a small dot came
// back as a piece of the large one, 47 px away). That frame is a loss.
TEST(DotTracker, ALightVpDot2CannotTakeIsALossNotItsNeighbour) {
  vpImage<unsigned char> image(480, 640, 30);
  cv::Mat view(480, 640, CV_8UC1, image.bitmap);
  cv::circle(view, {300, 240}, 9, 180, 3);             // the halo ring, 8-10 px out
  cv::circle(view, {300, 240}, 4, 255, cv::FILLED);    // the designated light
  cv::circle(view, {340, 240}, 12, 255, cv::FILLED);   // its larger neighbour
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kDot);
  tracker->designate(Designation{{300.0, 240.0}, 48});
  const std::optional<TrackedPoint> p = tracker->track(image);
  if (p) {
    EXPECT_LT((p->uv_px - Eigen::Vector2d(300.0, 240.0)).norm(), 1.0) << "reported at " << p->uv_px.transpose();
  }
  cv::circle(view, {300, 240}, 9, 30, 3);              // the halo gone: vpDot2 takes the light
  const std::optional<TrackedPoint> again = tracker->track(image);
  ASSERT_TRUE(again);
  EXPECT_LT((again->uv_px - Eigen::Vector2d(300.0, 240.0)).norm(), 0.5);
}

// The colour tracker's region is its marker; across the whole frame it is that marker filling
// the view at the end of an approach (wide run 0008), and followed; the dot tracker's is a
// light flooding the sensor, and lost.
TEST(ColourTracker, FollowsAMarkerThatFillsTheView) {
  vpImage<unsigned char> mask(480, 640, 0);
  cv::Mat view(480, 640, CV_8UC1, mask.bitmap);
  cv::circle(view, {330, 250}, 200, 255, cv::FILLED);
  std::unique_ptr<FeatureTracker> colour = trackerOf(TrackerKind::kColour);
  colour->designate(Designation{{330.0, 250.0}, 48});
  ASSERT_TRUE(colour->track(mask));
  for (int radius_px = 260; radius_px <= 500; radius_px += 60) {  // the robot grows into it
    cv::circle(view, {330, 250}, radius_px, 255, cv::FILLED);
    const std::optional<TrackedPoint> p = colour->track(mask);
    ASSERT_TRUE(p) << "radius " << radius_px;
    const cv::Moments m = cv::moments(view, true);
    EXPECT_LT((p->uv_px - Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00)).norm(), 0.01);
  }
  std::unique_ptr<FeatureTracker> dot = trackerOf(TrackerKind::kDot);
  dot->designate(Designation{{330.0, 250.0}, 48});
  EXPECT_FALSE(dot->track(mask));
}

// A lamp beside a sunlit floor (wide runs 0004, 0012: the floor at 180-195 grey, touching the
// glare's halo). vpDot2 seeded with a band about the seed's level (0.7 of 255 and up) took the
// floor with the lamp, and its centre wandered over the floor from frame to frame; seeded on
// the levels the regions are judged by (min_grey_level and up), its dot is the lamp's.
TEST(DotTracker, ALampBesideABrightFloorIsTheLampsRegion) {
  vpImage<unsigned char> image(480, 640, 60);
  cv::Mat view(480, 640, CV_8UC1, image.bitmap);
  cv::rectangle(view, {0, 260}, {639, 479}, 190, cv::FILLED);   // the sunlit floor
  cv::circle(view, {300, 240}, 30, 185, cv::FILLED);            // the halo, down to the floor
  cv::circle(view, {300, 240}, 14, 255, cv::FILLED);            // the lamp
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kDot);
  tracker->designate(Designation{{300.0, 240.0}, 48});
  for (int frame = 0; frame < 5; ++frame) {
    const std::optional<TrackedPoint> p = tracker->track(image);
    ASSERT_TRUE(p) << "frame " << frame;
    EXPECT_LT((p->uv_px - Eigen::Vector2d(300.0, 240.0)).norm(), 0.5) << "frame " << frame << ": " << p->uv_px.transpose();
  }
}

// A lamp (a 12 px core at 255 in a 24 px halo at 215) clicked at (290, v_px) and moving
// 3 px a frame over `view`: the dot tracker follows its centre within 0.5 px on every frame.
void expectTheLampFollowedOver(const cv::Mat& view, int v_px) {
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kDot);
  tracker->designate(Designation{{290.0, static_cast<double>(v_px)}, 48});
  for (int step = 0; step < 4; ++step) {
    const cv::Point lamp(290 + 3 * step, v_px);
    cv::Mat frame = view.clone();
    cv::circle(frame, lamp, 24, 215, cv::FILLED);  // the halo, onto the tiles
    cv::circle(frame, lamp, 12, 255, cv::FILLED);
    vpImage<unsigned char> shown(480, 640);
    std::copy(frame.data, frame.data + frame.total(), shown.bitmap);
    const std::optional<TrackedPoint> p = tracker->track(shown);
    ASSERT_TRUE(p) << "frame " << step;
    EXPECT_LT((p->uv_px - Eigen::Vector2d(lamp.x, lamp.y)).norm(), 0.5) << "frame " << step << ": " << p->uv_px.transpose();
  }
}

// A lamp on a sunlit floor of white tiles (wide run 0070: tiles at 230 grey under
// auto-exposure, touching the glare): above min_grey_level the lamp and the tiles are one
// region, whose centre was 50 px off the lamp and changed shape from frame to frame. At the
// lamp's own level (the lowest at which the region under the click is compact) it is the lamp.
TEST(DotTracker, ALampOnWhiteTilesIsFollowedAtItsOwnLevel) {
  vpImage<unsigned char> image(480, 640, 60);
  cv::Mat view(480, 640, CV_8UC1, image.bitmap);
  for (int tile = 0; tile < 4; ++tile) {  // the first touches the halo, the second is as large
    const cv::Point corner(210 + 70 * tile, 240 + 40 * (tile % 2));
    cv::rectangle(view, corner, corner + cv::Point(60, 60), 232, cv::FILLED);
  }
  expectTheLampFollowedOver(view, 250);
}

// A lamp whose halo touches a row of sunlit white tiles across the whole frame: at
// min_grey_level the lamp and the tiles are one region from edge to edge, a flood, which no
// acquisition takes; the lamp's own level lies above the tiles'.
TEST(DotTracker, ALampJoinedToAFloorAcrossTheFrameIsFoundAboveTheFloorsLevel) {
  cv::Mat view(480, 640, CV_8UC1, cv::Scalar(60));
  cv::rectangle(view, cv::Point(0, 240), cv::Point(639, 300), 232, cv::FILLED);
  expectTheLampFollowedOver(view, 228);
}

// vpDot2 seeded at the centre of a 4800 px lamp's region traced a contour closing on a notch
// of its rim and came back with a dot of 2 px there, 41 px off (wide run 0014's frame 21,
// kept in data/frames; one frame in a few, each read by the start-up calibration as noise at
// rest, which then refused sPAM 1 as moving the feature by only 7 x its noise). A dot that is
// not its region's area is the region's own centre.
TEST(DotTracker, ALampWhoseRimVpDot2ClosesOnIsAtItsRegionsCentre) {
  vpImage<unsigned char> image;
  vpImageIo::read(image, VINE_SOURCE_DIR "/data/frames/lamp_notched_rim.png");
  cv::Mat bright, labels, stats, centroids;
  cv::threshold(cv::Mat(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1, image.bitmap), bright,
                199, 255, cv::THRESH_BINARY);
  cv::connectedComponentsWithStats(bright, labels, stats, centroids);
  const int lamp = labels.at<int>(80, 80);
  ASSERT_GT(stats.at<int>(lamp, cv::CC_STAT_AREA), 4000);
  const Eigen::Vector2d centre(centroids.at<double>(lamp, 0), centroids.at<double>(lamp, 1));
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kDot);
  tracker->designate(Designation{centre, 48});
  const std::optional<TrackedPoint> p = tracker->track(image);
  ASSERT_TRUE(p);
  EXPECT_LT((p->uv_px - centre).norm(), 1.0) << p->uv_px.transpose() << " against " << centre.transpose();
}

// The tip passing a light floods the sensor (vine evaluate runs 0005, 0014: 51-89 % of the
// frame at grey >= 200, reaching every edge, the next light designated within it): the glare's
// centre is the principal point whatever the direction of any light, so a dot tracker that took
// it read "aligned" on nothing (feature (319.5, 239.5), 0 deg, while the target was 38-44 deg off).
TEST(DotTracker, ALightFloodingTheFrameIsNotADot) {
  vpImage<unsigned char> image(480, 640, 30);
  cv::Mat view(480, 640, CV_8UC1, image.bitmap);
  cv::circle(view, {320, 240}, 330, 255, cv::FILLED);  // the fisheye's image circle, saturated
  std::unique_ptr<FeatureTracker> designated = trackerOf(TrackerKind::kDot);
  designated->designate(Designation{{335.0, 225.0}, 48});  // the next light, somewhere in the glare
  EXPECT_FALSE(designated->track(image));
  std::unique_ptr<FeatureTracker> undesignated = trackerOf(TrackerKind::kDot);
  EXPECT_FALSE(undesignated->track(image));

  // A tracked light that swells into a flood is lost, not followed to the centre.
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kDot);
  tracker->designate(Designation{{360.0, 200.0}, 48});
  int tracked_while_flooding = 0;
  for (int radius = 40; radius <= 400; radius += 20) {
    view.setTo(30);
    cv::circle(view, {360, 200}, radius, 255, cv::FILLED);
    const std::optional<TrackedPoint> p = tracker->track(image);
    const bool floods = (radius >= 200 && 200 + radius >= 479) || (radius >= 360 && 360 + radius >= 639);  // edge to edge
    if (!floods) {
      ASSERT_TRUE(p) << "radius " << radius;
    } else if (p) {
      ++tracked_while_flooding;
    }
  }
  EXPECT_EQ(tracked_while_flooding, 0);
}

// A light that moves further between two frames than vpDot2 searches (a stroke of the
// start-up calibration; vine evaluate's 0004 lost it every third frame) is found again in the
// same frame, and then followed on, though it is now beyond the designation's radius (24 px)
// of the click. Before: that frame was a loss, and re-acquisition only looked within 24 px of
// where it was lost, so it was lost for good ("the target was not seen for 0.50 s").
TEST(DotTracker, ALightThatJumpsIsFoundAgainInTheSameFrame) {
  vpImage<unsigned char> image(480, 640, 30);
  cv::Mat view(480, 640, CV_8UC1, image.bitmap);
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kDot);
  tracker->designate(Designation{{200.0, 200.0}, 48});
  cv::circle(view, {200, 200}, 6, 255, cv::FILLED);
  ASSERT_TRUE(tracker->track(image));
  ASSERT_TRUE(tracker->track(image));
  for (const int u : {260, 320, 380}) {  // 60 px a frame: far beyond vpDot2's search area
    view.setTo(30);
    cv::circle(view, {u, 200}, 6, 255, cv::FILLED);
    const std::optional<TrackedPoint> p = tracker->track(image);
    ASSERT_TRUE(p) << "u " << u;
    EXPECT_NEAR(p->uv_px.x(), u, 0.5);
    const std::optional<TrackedPoint> again = tracker->track(image);
    ASSERT_TRUE(again) << "u " << u;
    EXPECT_NEAR(again->uv_px.x(), u, 0.5);
  }
  // Beyond max_jump_px (120) of the last sighting it is not the same light: lost.
  view.setTo(30);
  cv::circle(view, {600, 400}, 6, 255, cv::FILLED);
  EXPECT_FALSE(tracker->track(image));
}

// Two identical white lights, the designated one near (a 65 px disc), the other farther
// behind it (a 33 px disc, 115 px away: within max_jump_px). vine evaluate's 0057, 0075,
// 0121, 0137 and 0162: the dot tracker took the far light when it lost the near one (hidden
// by the scenario, or vpDot2 wandering off it), and the robot reached the wrong light. The far
// light's area is a quarter of the near one's, so it is not the lost blob: the track is lost
// until the near light is back, and then found again where it was.
TEST(DotTracker, ALostLightIsNotSwappedForAnotherOfADifferentSize) {
  vpImage<unsigned char> image(480, 640, 30);
  cv::Mat view(480, 640, CV_8UC1, image.bitmap);
  const cv::Point near_light(335, 380), far_light(318, 265);
  const auto draw = [&](bool near_visible) {
    view.setTo(30);
    cv::circle(view, far_light, 33, 255, cv::FILLED);
    if (near_visible) cv::circle(view, near_light, 65, 255, cv::FILLED);
  };
  std::unique_ptr<FeatureTracker> tracker = trackerOf(TrackerKind::kDot);
  tracker->designate(Designation{{near_light.x + 4.0, near_light.y - 3.0}, 48});
  draw(true);
  for (int k = 0; k < 3; ++k) {
    const std::optional<TrackedPoint> p = tracker->track(image);
    ASSERT_TRUE(p) << "frame " << k;
    EXPECT_NEAR(p->uv_px.x(), near_light.x, 1.0);
  }
  draw(false);  // hidden for 27 frames (0.9 s at 30 Hz, as in 0057)
  for (int k = 0; k < 27; ++k) {
    const std::optional<TrackedPoint> p = tracker->track(image);
    EXPECT_FALSE(p) << "hidden frame " << k << ": took the other light at (" << p->uv_px.x() << ", " << p->uv_px.y() << ")";
  }
  draw(true);
  const std::optional<TrackedPoint> back = tracker->track(image);
  ASSERT_TRUE(back) << "the near light is back where it was lost";
  EXPECT_NEAR(back->uv_px.x(), near_light.x, 1.0);
  EXPECT_NEAR(back->uv_px.y(), near_light.y, 1.0);

  // A light seen again after a loss with about its own area is found again (the same-frame
  // re-acquisition of ALightThatJumpsIsFoundAgainInTheSameFrame is not narrowed): the near
  // light moved 60 px and grew 20 % in area.
  view.setTo(30);
  cv::circle(view, far_light, 33, 255, cv::FILLED);
  cv::circle(view, {near_light.x + 60, near_light.y}, 71, 255, cv::FILLED);
  const std::optional<TrackedPoint> moved = tracker->track(image);
  ASSERT_TRUE(moved);
  EXPECT_NEAR(moved->uv_px.x(), near_light.x + 60, 1.0);
}

TEST(FeatureTrackerOptions, BadValuesNameTheField) {
  EXPECT_THROW(parseTrackerKind("sift"), InvalidInput);
  try {
    parseTrackerKind("sift");
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("'sift' is not one of dot, klt, template, colour"), std::string::npos);
  }
  FeatureTrackerOptions o;
  o.klt.min_points = 0;
  try {
    makeFeatureTracker(o);
    ADD_FAILURE() << "accepted klt.min_points = 0";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("klt.min_points"), std::string::npos);
  }
  const auto messageOf = [](const FeatureTrackerOptions& options) {
    try {
      makeFeatureTracker(options);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  FeatureTrackerOptions glare;
  glare.kind = TrackerKind::kTemplate;
  glare.max_glare_fraction = 1.5;
  EXPECT_NE(messageOf(glare).find("max_glare_fraction"), std::string::npos) << messageOf(glare);
  glare.max_glare_fraction = 0.02;
  glare.saturated_grey = 256;
  EXPECT_NE(messageOf(glare).find("saturated_grey"), std::string::npos) << messageOf(glare);
  FeatureTrackerOptions dot;
  dot.kind = TrackerKind::kDot;
  dot.blob.max_area_ratio = 1.0;  // every change of area would be another blob
  EXPECT_NE(messageOf(dot).find("max_area_ratio"), std::string::npos) << messageOf(dot);
}

}  // namespace
}  // namespace vine::visp
