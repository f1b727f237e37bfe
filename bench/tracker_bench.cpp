// Per-frame tracking time at 640x480 (the tip camera's size) for the three trackers of
// vine-tracker: vpDot2 on a light, KLT and SSD template on a textured marker, both over the
// simulator's rendering of the fig. 19 scene (tests/nodes/synthetic_frames.hpp). The target
// moves 1 px per frame, back and forth, so it never leaves the image. Target: well under the
// 33 ms frame period of a 30 Hz camera, on one core.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <vector>

#include "nodes/synthetic_frames.hpp"
#include "vine/visp/colour_key.hpp"
#include "vine/visp/feature_tracker.hpp"

namespace vine::visp {
namespace {

constexpr int kFrames = 64;

Eigen::Vector2d pathAt(int k) {
  const int t = k < kFrames / 2 ? k : kFrames - 1 - k;  // out and back
  return Eigen::Vector2d(280.0 + t, 250.0 - 0.5 * t);
}

std::vector<vpImage<unsigned char>> frames(TrackerKind kind) {
  const vine::testing::SyntheticFrames& synthetic = vine::testing::frames();
  std::vector<vpImage<unsigned char>> out(kFrames);
  for (int k = 0; k < kFrames; ++k) {
    synthetic.render(pathAt(k), out[k], /*with_marker=*/kind != TrackerKind::kDot);
    if (kind == TrackerKind::kDot) {
      cv::Mat view(static_cast<int>(out[k].getHeight()), static_cast<int>(out[k].getWidth()), CV_8UC1, out[k].bitmap);
      cv::circle(view, cv::Point2d(pathAt(k).x(), pathAt(k).y()), 8, 255, cv::FILLED, cv::LINE_AA);
    }
  }
  return out;
}

void trackFrames(benchmark::State& state, TrackerKind kind) {
  const std::vector<vpImage<unsigned char>> images = frames(kind);
  FeatureTrackerOptions options;
  options.kind = kind;
  std::unique_ptr<FeatureTracker> tracker = makeFeatureTracker(options);
  tracker->designate(Designation{pathAt(0), 40});
  tracker->track(images[0]);
  int k = 1, lost = 0;
  for (auto _ : state) {
    const std::optional<TrackedPoint> p = tracker->track(images[k]);
    lost += p ? 0 : 1;
    benchmark::DoNotOptimize(p);
    k = (k + 1) % kFrames;
  }
  state.counters["lost_frames"] = lost;
  state.counters["acquisitions"] = tracker->acquisitions();
}

void BM_TrackDot640x480(benchmark::State& state) { trackFrames(state, TrackerKind::kDot); }
void BM_TrackKlt640x480(benchmark::State& state) { trackFrames(state, TrackerKind::kKlt); }
void BM_TrackTemplate640x480(benchmark::State& state) { trackFrames(state, TrackerKind::kTemplate); }

BENCHMARK(BM_TrackDot640x480)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrackKlt640x480)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrackTemplate640x480)->Unit(benchmark::kMicrosecond);



// The colour key's per-frame cost (keyedGrey on a 640x480 BGR frame: a green disc on the
// grey floor and a red one beside it) against the bus's plain BGR-to-grey conversion (the
// same loop, greyOfBgr only), which every frame pays anyway.
cv::Mat colourFrame() {
  cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(90, 95, 100));
  cv::randn(bgr, cv::Scalar(90, 95, 100), cv::Scalar(3, 3, 3));
  cv::circle(bgr, {300, 240}, 40, cv::Scalar(40, 150, 20), cv::FILLED, cv::LINE_AA);
  cv::circle(bgr, {380, 240}, 70, cv::Scalar(20, 20, 170), cv::FILLED, cv::LINE_AA);
  return bgr;
}

void BM_GreyOfBgr640x480(benchmark::State& state) {
  const cv::Mat bgr = colourFrame();
  vpImage<unsigned char> grey(480, 640);
  for (auto _ : state) {
    for (int k = 0; k < 480 * 640; ++k) {
      const unsigned char* p = bgr.data + 3 * k;
      grey.bitmap[k] = static_cast<unsigned char>(greyOfBgr(p[0], p[1], p[2]));
    }
    benchmark::DoNotOptimize(grey.bitmap);
  }
}

// The colour frame and the key sampled on its green disc, with the output buffers.
struct KeyedFrame {
  cv::Mat bgr = colourFrame();
  ColourKeyOptions options;
  ColourKey key = *sampleColourKey(bgr, {300.0, 240.0}, options);
  vpImage<unsigned char> keyed;
  cv::Mat averaged;
};

void BM_KeyedGrey640x480(benchmark::State& state) {
  KeyedFrame f;
  for (auto _ : state) {
    keyedGrey(f.bgr, f.key, f.options, f.keyed);
    benchmark::DoNotOptimize(f.keyed.bitmap);
  }
}

// The colour tracker's frame: the key's mask (5 x 5 average, key, 3 x 3 opening) and the
// connected region followed on it, against keyedGrey above (what the template tracker paid
// before its own work) in the same run.
void BM_ColourMask640x480(benchmark::State& state) {
  KeyedFrame f;
  for (auto _ : state) {
    keyedMask(f.bgr, f.key, f.options, f.averaged, f.keyed);
    benchmark::DoNotOptimize(f.keyed.bitmap);
  }
}

void BM_TrackColour640x480(benchmark::State& state) {
  KeyedFrame f;
  FeatureTrackerOptions o;
  o.kind = TrackerKind::kColour;
  std::unique_ptr<FeatureTracker> tracker = makeFeatureTracker(o);
  tracker->designate(Designation{{300.0, 240.0}, 48});
  for (auto _ : state) {
    keyedMask(f.bgr, f.key, f.options, f.averaged, f.keyed);
    benchmark::DoNotOptimize(tracker->track(f.keyed));
  }
}

BENCHMARK(BM_GreyOfBgr640x480)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KeyedGrey640x480)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ColourMask640x480)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrackColour640x480)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vine::visp
