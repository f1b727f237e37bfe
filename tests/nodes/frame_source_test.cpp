// Frame sources: image sequences and video files written at test time (frame count, utimes
// from the frame rate, pacing), bad source strings; the tracker node on a file source with a
// configured designation, and a pixel designation over the bus.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "support/run_command.hpp"
#include "synthetic_frames.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/demand.hpp"
#include "vine/nodes/tracker_node.hpp"

namespace vine::nodes {
namespace {

using visp::Designation;
using visp::FrameSource;
using visp::FileSourceOptions;
using visp::FrameSourceOptions;
using visp::parseSourceSpec;
using visp::TrackerKind;

using testing::frames;

Eigen::Vector2d markerAt(int k) { return Eigen::Vector2d(200.0 + 2.0 * k, 300.0 - 1.0 * k); }

/// N frames of the moving marker as PNG files DIR/f_0000.png ...; returns the pattern.
std::string writeSequence(const std::string& name, int n) {
  const std::string dir = vine::testing::makeTemporaryDirectory(name);
  vpImage<unsigned char> image;
  for (int k = 0; k < n; ++k) {
    frames().render(markerAt(k), image);
    char file[32];
    std::snprintf(file, sizeof file, "/f_%04d.png", k);
    cv::imwrite(dir + file, cv::Mat(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1,
                                    image.bitmap));
  }
  return dir + "/f_%04d.png";
}

std::string writeVideo(const std::string& name, int n, double fps) {
  const std::string path = vine::testing::makeTemporaryDirectory(name) + "/marker.avi";
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(frames().width(), frames().height()),
                         /*isColor=*/false);
  EXPECT_TRUE(writer.isOpened());
  vpImage<unsigned char> image;
  for (int k = 0; k < n; ++k) {
    frames().render(markerAt(k), image);
    writer.write(cv::Mat(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1, image.bitmap));
  }
  return path;
}

std::vector<std::int64_t> drain(FrameSource& source, std::int64_t from_us, std::int64_t step_us, int max_steps) {
  std::vector<std::int64_t> utimes;
  vpImage<unsigned char> grey;
  for (int k = 0; k < max_steps && !source.finished(); ++k) {
    std::int64_t utime = 0;
    if (source.next(from_us + k * step_us, grey, utime)) {
      utimes.push_back(utime);
      EXPECT_EQ(grey.getWidth(), 640u);
      EXPECT_EQ(grey.getHeight(), 480u);
    }
  }
  return utimes;
}

/// An image sequence of n frames at fps, its first frame at 1 s.
std::unique_ptr<FrameSource> imageSource(const std::string& name, int n, double fps, bus::MessageBus& bus) {
  FileSourceOptions o;
  o.fps = fps;
  o.start_utime_us = 1'000'000;
  return openFrameSource(parseSourceSpec("images:" + writeSequence(name, n)), bus, o);
}

TEST(FrameSource, ImageSequenceGivesEveryFrameWithUtimesFromItsRate) {
  bus::InMemoryBus bus;
  std::unique_ptr<FrameSource> source = imageSource("vine_images_source", 12, 30.0, bus);
  // Stepped every 10 ms from the start: each frame once, when its utime is due.
  const std::vector<std::int64_t> utimes = drain(*source, 1'000'000, 10'000, 100);
  ASSERT_EQ(utimes.size(), 12u);
  for (std::size_t k = 0; k < utimes.size(); ++k) EXPECT_EQ(utimes[k], 1'000'000 + std::llround(k * 1e6 / 30.0));
  EXPECT_TRUE(source->finished());
}

TEST(FrameSource, VideoFileUsesItsOwnFrameRate) {
  const std::string path = writeVideo("vine_video_source", 10, 25.0);
  bus::InMemoryBus bus;
  std::unique_ptr<FrameSource> source = openFrameSource(parseSourceSpec("video:" + path), bus);
  const std::vector<std::int64_t> utimes = drain(*source, 5'000'000, 40'000, 100);  // starts at the first now
  ASSERT_EQ(utimes.size(), 10u);
  for (std::size_t k = 0; k < utimes.size(); ++k) EXPECT_EQ(utimes[k], 5'000'000 + static_cast<std::int64_t>(k) * 40'000);
}

TEST(FrameSource, FramesAreNotDeliveredBeforeTheirTime) {
  bus::InMemoryBus bus;
  std::unique_ptr<FrameSource> source = imageSource("vine_images_pacing", 3, 10.0, bus);
  vpImage<unsigned char> grey;
  std::int64_t utime = 0;
  EXPECT_TRUE(source->next(1'000'000, grey, utime));
  EXPECT_FALSE(source->next(1'050'000, grey, utime));  // frame 1 is due at 1.1 s
  EXPECT_TRUE(source->next(1'100'000, grey, utime));
  EXPECT_EQ(utime, 1'100'000);
}

std::string errorOf(const std::string& text) {
  try {
    bus::InMemoryBus bus;
    openFrameSource(parseSourceSpec(text), bus);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(FrameSource, BadSourceStringsNameWhatIsWrong) {
  EXPECT_NE(errorOf("webcam").find("'webcam' is not one of lcm, v4l2:DEVICE, video:FILE or images:PATTERN"),
            std::string::npos);
  EXPECT_NE(errorOf("video:").find("needs a path"), std::string::npos);
  EXPECT_NE(errorOf("video:/nonexistent/clip.avi").find("video:/nonexistent/clip.avi: no such file"), std::string::npos);
  EXPECT_NE(errorOf("images:frames.png").find("printf field"), std::string::npos);
  EXPECT_NE(errorOf("images:/nonexistent/f_%04d.png").find("cannot open"), std::string::npos);
  EXPECT_NE(errorOf("v4l2:/dev/video_nonexistent").find("v4l2:/dev/video_nonexistent: no such device"),
            std::string::npos);
  const std::string not_a_video = vine::testing::makeTemporaryDirectory("vine_not_video") + "/x.avi";
  vine::testing::writeFile(not_a_video, "not a video");
  EXPECT_NE(errorOf("video:" + not_a_video).find("cannot open"), std::string::npos);
}

vpCameraParameters camera() {
  vpCameraParameters c;
  c.initProjWithKannalaBrandtDistortion(213.07, 213.07, 319.5, 239.5, {0.01, -0.002, 0.0, 0.0, 0.0});
  return c;
}

TEST(TrackerNode, TracksAConfiguredDesignationOnAFileSource) {
  const std::string pattern = writeSequence("vine_node_file_source", 15);
  bus::InMemoryBus bus;
  std::vector<vine_lcm::image_feature_t> features;
  bus::Subscription<vine_lcm::image_feature_t> out(bus, bus::channels::kFeature,
                                                   [&](const vine_lcm::image_feature_t& f) { features.push_back(f); });
  TrackerNodeOptions options;
  options.tracker.kind = TrackerKind::kKlt;
  options.designation = Designation{markerAt(0), 40};
  options.target_id = 3;
  FileSourceOptions file;
  file.fps = 30.0;
  TrackerNode node(options, camera(), bus, openFrameSource(parseSourceSpec("images:" + pattern), bus, file));
  for (std::int64_t now = 2'000'000; !node.source().finished(); now += 5'000) {
    node.step(now);
    bus.dispatch(0);
  }
  ASSERT_EQ(features.size(), 15u);
  for (std::size_t k = 0; k < features.size(); ++k) {
    const vine_lcm::image_feature_t& f = features[k];
    EXPECT_TRUE(f.valid) << k;
    EXPECT_EQ(f.target_id, 3);
    EXPECT_EQ(f.frame_utime, 2'000'000 + std::llround(k * 1e6 / 30.0));
    EXPECT_GE(f.utime, f.frame_utime);
    EXPECT_LT((Eigen::Vector2d(f.pixel_uv[0], f.pixel_uv[1]) - markerAt(static_cast<int>(k))).norm(), 1.0) << k;
  }
}

TEST(TrackerNode, APixelDesignationOnTheBusMovesTheTracker) {
  bus::InMemoryBus bus;
  std::vector<vine_lcm::image_feature_t> features;
  bus::Subscription<vine_lcm::image_feature_t> out(bus, bus::channels::kFeature,
                                                   [&](const vine_lcm::image_feature_t& f) { features.push_back(f); });
  TrackerNodeOptions options;
  options.tracker.kind = TrackerKind::kTemplate;
  TrackerNode node(options, camera(), bus);
  vpImage<unsigned char> image;
  frames().render({380.0, 200.0}, image);
  node.processFrame(image, 1, 1);  // nothing designated yet
  vine_lcm::designation_t d{};
  d.target_id = 7;
  d.kind = vine_lcm::designation_t::KIND_PIXEL;
  d.pixel_uv[0] = 380.0;
  d.pixel_uv[1] = 200.0;
  bus::publish(bus, bus::channels::kDesignation, d);
  bus.dispatch(0);
  frames().render({382.0, 201.0}, image);
  node.processFrame(image, 2, 2);
  frames().render({384.0, 202.0}, image);
  node.processFrame(image, 3, 3);
  bus.dispatch(0);
  ASSERT_EQ(features.size(), 3u);
  EXPECT_FALSE(features[0].valid);
  EXPECT_TRUE(features[2].valid);
  EXPECT_EQ(features[2].target_id, 7);
  EXPECT_NEAR(features[2].pixel_uv[0], 382.0, 1.0);  // the designated pixel moved with the patch
  EXPECT_NEAR(features[2].pixel_uv[1], 201.0, 1.0);
}

}  // namespace
}  // namespace vine::nodes
