#include "vine/visp/colour_key.hpp"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "vine/demand.hpp"

namespace vine::visp {
namespace {

int greyOf(const cv::Vec3b& bgr) { return greyOfBgr(bgr[0], bgr[1], bgr[2]); }

Eigen::Vector2d chromaOf(const cv::Vec3b& bgr, int sum) { return Eigen::Vector2d(bgr[2], bgr[1]) / sum; }

const Eigen::Vector2d kNeutral(1.0 / 3.0, 1.0 / 3.0);

}  // namespace

void ColourKeyOptions::validate() const {
  if (!(min_chroma > 0.0 && min_chroma < 1.0)) throw InvalidInput("colour_key.min_chroma: must be in (0, 1)");
  if (!(tolerance > 0.0 && tolerance < 1.0)) throw InvalidInput("colour_key.tolerance: must be in (0, 1)");
  if (min_sum < 1 || min_sum > 765) throw InvalidInput("colour_key.min_sum: must be in [1, 765]");
  if (saturated_grey < 1 || saturated_grey > 255) throw InvalidInput("colour_key.saturated_grey: must be in [1, 255]");
  if (sample_half_px < 0 || sample_half_px > 20) throw InvalidInput("colour_key.sample_half_px: must be in [0, 20]");
}

std::optional<ColourKey> sampleColourKey(const cv::Mat& bgr, const Eigen::Vector2d& uv_px, const ColourKeyOptions& options) {
  VINE_DEMAND(bgr.type() == CV_8UC3);
  const int u = static_cast<int>(uv_px.x() + 0.5), v = static_cast<int>(uv_px.y() + 0.5), h = options.sample_half_px;
  const cv::Rect square = cv::Rect(u - h, v - h, 2 * h + 1, 2 * h + 1) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  std::vector<double> r, g;
  for (int y = square.y; y < square.y + square.height; ++y) {
    for (int x = square.x; x < square.x + square.width; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const int sum = p[0] + p[1] + p[2];
      if (sum < options.min_sum || greyOf(p) >= options.saturated_grey) continue;
      r.push_back(p[2] / static_cast<double>(sum));
      g.push_back(p[1] / static_cast<double>(sum));
    }
  }
  if (r.size() * 2 <= static_cast<std::size_t>(square.area())) return std::nullopt;  // mostly dark, glare or outside
  const auto median = [](std::vector<double>& x) {
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    return x[x.size() / 2];
  };
  const ColourKey key{Eigen::Vector2d(median(r), median(g))};
  if ((key.chroma_rg - kNeutral).norm() < options.min_chroma) return std::nullopt;  // colourless
  return key;
}

bool separatesFromColourless(const ColourKey& key, const ColourKeyOptions& options) {
  return (key.chroma_rg - kNeutral).norm() > options.tolerance;
}

namespace {

/// Each pixel of bgr through value(grey, weight) into out (resized and reused); 0 where
/// the pixel is glare or too dark for a colour, or its weight (the key's falloff) is <= 0.
template <typename Value>
void keyEachPixel(const cv::Mat& bgr, const ColourKey& key, const ColourKeyOptions& options, vpImage<unsigned char>& out,
                  Value value) {
  VINE_DEMAND(bgr.type() == CV_8UC3);
  out.resize(static_cast<unsigned>(bgr.rows), static_cast<unsigned>(bgr.cols));
  const double inverse_tolerance_sq = 1.0 / (options.tolerance * options.tolerance);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    unsigned char* keyed = out.bitmap + static_cast<std::size_t>(y) * static_cast<std::size_t>(bgr.cols);
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = row[x];
      const int grey = greyOf(p), sum = p[0] + p[1] + p[2];
      if (grey >= options.saturated_grey || sum < options.min_sum) {
        keyed[x] = 0;  // a light's glare, or too dark: no colour
      } else {
        const double weight = 1.0 - (chromaOf(p, sum) - key.chroma_rg).squaredNorm() * inverse_tolerance_sq;
        keyed[x] = weight > 0.0 ? value(grey, weight) : 0;
      }
    }
  }
}

}  // namespace

void keyedGrey(const cv::Mat& bgr, const ColourKey& key, const ColourKeyOptions& options, vpImage<unsigned char>& out) {
  keyEachPixel(bgr, key, options, out,
               [](int grey, double weight) { return static_cast<unsigned char>(grey * weight + 0.5); });
}

// Averaged over 5 x 5 pixels first: a red marker in a dim room with a noisy camera (vine
// evaluate's wide run 0008: R, G, B about 46, 5, 5 with read noise of 2-3 grey levels) has a
// chromaticity 0.07 from its own median at the median pixel and 0.17 at the 95th percentile,
// so the unaveraged mask held 71 % of the disc in fragments, the region under the track
// changed from frame to frame and the track wandered 100 px over a still marker. Then opened
// with a 3 x 3 square: on a dim room's floor (R + G + B about 25) noise gives single pixels
// and pairs the key's chromaticity (0022 followed them for 600 frames after its marker left).
void keyedMask(const cv::Mat& bgr, const ColourKey& key, const ColourKeyOptions& options, cv::Mat& averaged_bgr,
               vpImage<unsigned char>& out) {
  cv::blur(bgr, averaged_bgr, cv::Size(5, 5));
  keyEachPixel(averaged_bgr, key, options, out, [](int, double) { return static_cast<unsigned char>(255); });
  cv::Mat mask(bgr.rows, bgr.cols, CV_8UC1, out.bitmap);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
}

}  // namespace vine::visp
