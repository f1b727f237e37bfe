#include "vine/visp/blob_tracker.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "vine/demand.hpp"

namespace vine::visp {
namespace {

/// A bright region whose extent reaches from one edge of the frame to the opposite edge is a
/// light at the lens flooding the sensor (the tip passing a light), not a dot: its centre of
/// gravity is about the principal point whatever the direction of any light, so following it
/// would read as "aligned" on nothing.
/// Extents as pixel counts or as max - min (vpDot2): one pixel of slack.
bool floodsTheFrame(double width_px, double height_px, const vpImage<unsigned char>& image) {
  return width_px + 1.0 >= image.getWidth() || height_px + 1.0 >= image.getHeight();
}

}  // namespace

void BlobTrackerOptions::validate() const {
  if (min_grey_level < 1 || min_grey_level > 255) throw InvalidInput("min_grey_level: must be in [1, 255]");
  if (min_area_px < 1) throw InvalidInput("min_area_px: must be >= 1");
  if (!(max_jump_px > 0)) throw InvalidInput("max_jump_px: must be > 0");
}

BlobTracker::BlobTracker(const BlobTrackerOptions& options) : options_(options) {
  options_.validate();
  dot_.setGraphics(false);
  dot_.setComputeMoments(true);
  dot_.setGrayLevelPrecision(0.7);
}

std::optional<Eigen::Vector2d> BlobTracker::acquire(const vpImage<unsigned char>& image, double radius_px) {
  const cv::Mat grey(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1,
                     const_cast<unsigned char*>(image.bitmap));
  cv::threshold(grey, bright_, options_.min_grey_level - 1, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(bright_, labels_, stats_, centroids_, 8, CV_32S);
  int best = -1;
  double best_score = 0.0;  // area, or minus the distance to the designation
  for (int label = 1; label < n; ++label) {
    const int area = stats_.at<int>(label, cv::CC_STAT_AREA);
    if (area < options_.min_area_px) continue;
    if (floodsTheFrame(stats_.at<int>(label, cv::CC_STAT_WIDTH), stats_.at<int>(label, cv::CC_STAT_HEIGHT), image)) continue;
    double score = area;
    if (designated_uv_px_) {
      const Eigen::Vector2d c(centroids_.at<double>(label, 0), centroids_.at<double>(label, 1));
      const double distance = (c - *designated_uv_px_).norm();
      if (distance > radius_px) continue;
      score = -distance;
    }
    if (best < 0 || score > best_score) {
      best = label;
      best_score = score;
    }
  }
  if (best < 0) return std::nullopt;
  const vpImagePoint seed(centroids_.at<double>(best, 1), centroids_.at<double>(best, 0));  // (i = v, j = u)
  try {
    dot_.initTracking(image, seed);
  } catch (const vpException&) {
    return std::nullopt;
  }
  if (floodsTheFrame(dot_.getWidth(), dot_.getHeight(), image)) return std::nullopt;  // vpDot2 grew over the glare
  tracking_ = true;
  ++acquisitions_;
  last_uv_px_ = Eigen::Vector2d(dot_.getCog().get_u(), dot_.getCog().get_v());
  return last_uv_px_;
}

void BlobTracker::designate(const Eigen::Vector2d& uv_px, double radius_px) {
  designated_uv_px_ = uv_px;
  designation_radius_px_ = radius_px;
  tracking_ = false;
  lost_track_ = false;
}

// A first acquisition takes a region within the designation's radius of the click. Once the
// blob has been followed, the centre that vpDot2 reports (of the pixels in its grey-level band)
// and the centre of the region above min_grey_level differ by tens of pixels for a light with
// glare (25-30 px in vine evaluate's 0004, a 120 px halo), so a re-acquisition looks as far as
// a tracked blob may move between frames.
double BlobTracker::acquisitionRadiusPx() const {
  return lost_track_ ? std::max(designation_radius_px_, options_.max_jump_px) : designation_radius_px_;
}

std::optional<Eigen::Vector2d> BlobTracker::track(const vpImage<unsigned char>& image) {
  if (tracking_) {
    if (const std::optional<Eigen::Vector2d> uv = followDot(image)) return uv;
    tracking_ = false;
    lost_track_ = true;
  }
  // Not tracking, or vpDot2 lost the blob in this frame: look for its region in this frame.
  return acquire(image, acquisitionRadiusPx());
}

std::optional<Eigen::Vector2d> BlobTracker::followDot(const vpImage<unsigned char>& image) {
  try {
    dot_.track(image);
  } catch (const vpException&) {
    return std::nullopt;
  }
  const Eigen::Vector2d uv(dot_.getCog().get_u(), dot_.getCog().get_v());
  if ((uv - last_uv_px_).norm() > options_.max_jump_px || floodsTheFrame(dot_.getWidth(), dot_.getHeight(), image)) {
    return std::nullopt;
  }
  last_uv_px_ = uv;
  if (designated_uv_px_) designated_uv_px_ = uv;  // the designation follows its blob: re-acquire where it was lost
  return uv;
}

}  // namespace vine::visp
