#include "real_image_references.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "vine/demand.hpp"

namespace vine::testing {
namespace {

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t k = std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())));
  return sorted[k];
}

}  // namespace

std::string vispImagesDir() { return VINE_VISP_IMAGES_DIR; }

std::string missingDataMessage(const std::string& what) {
  return what + ": ViSP's image data is not at " + vispImagesDir() +
         ". Install Debian's visp-images-data (scripts/setup.sh does), or configure with "
         "-DVINE_VISP_IMAGES_DIR=<its ViSP-images folder>.";
}

SequenceReader::SequenceReader(const Sequence& sequence) {
  const std::string folder = vispImagesDir() + "/" + sequence.folder;
  if (!std::filesystem::is_directory(folder)) throw InvalidInput(missingDataMessage(folder));
  visp::FrameSourceOptions options;
  options.start_utime_us = 1;  // deliver every frame at once: next() is called with a late now
  options.expected_width = sequence.width;
  options.expected_height = sequence.height;
  source_ = visp::openCaptureSource(visp::parseSourceSpec("images:" + folder + "/" + sequence.pattern), options);
}

bool SequenceReader::next(vpImage<unsigned char>& grey) {
  std::int64_t utime_us = 0;
  if (!source_->next(std::numeric_limits<std::int64_t>::max() / 2, grey, utime_us)) return false;
  ++index_;
  return true;
}

vpImage<unsigned char> SequenceReader::first(const Sequence& sequence) {
  SequenceReader reader(sequence);
  vpImage<unsigned char> frame;
  if (!reader.next(frame)) throw InvalidInput(missingDataMessage(vispImagesDir() + "/" + sequence.folder + ": no frames"));
  return frame;
}

std::vector<BrightBlob> brightBlobs(const cv::Mat& grey, int grey_level) {
  cv::Mat bright;
  cv::threshold(grey, bright, grey_level - 1, 255, cv::THRESH_BINARY);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(bright, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<BrightBlob> blobs;
  for (const std::vector<cv::Point>& contour : contours) {
    const cv::Moments m = cv::moments(contour);
    if (m.m00 < 1.0) continue;  // a line or a point: no area
    const double perimeter_px = cv::arcLength(contour, true);
    blobs.push_back(BrightBlob{Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00), m.m00,
                               4.0 * M_PI * m.m00 / (perimeter_px * perimeter_px), cv::boundingRect(contour)});
  }
  return blobs;
}

BlobReference::BlobReference(const BrightBlob& start, double max_step_px, double max_area_ratio)
    : last_(start), max_step_px_(max_step_px), max_area_ratio_(max_area_ratio) {}

std::optional<Eigen::Vector2d> BlobReference::locate(const cv::Mat& grey) {
  const cv::Rect frame(0, 0, grey.cols, grey.rows);
  const cv::Rect& box = last_.box_px;
  const cv::Rect window = cv::Rect(box.x - box.width, box.y - box.height, 3 * box.width, 3 * box.height) & frame;
  if (window.empty()) return std::nullopt;
  cv::Mat bright;
  const double level = cv::threshold(grey(window), bright, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const Eigen::Vector2d offset(window.x, window.y);
  std::optional<BrightBlob> found;
  for (BrightBlob blob : brightBlobs(grey(window), static_cast<int>(level) + 1)) {
    blob.uv_px += offset;
    blob.box_px += window.tl();
    const double step_px = (blob.uv_px - last_.uv_px).norm();
    const double ratio = blob.area_px / last_.area_px;
    if (step_px > max_step_px_ || ratio > max_area_ratio_ || ratio * max_area_ratio_ < 1.0) continue;
    if (!found || step_px < (found->uv_px - last_.uv_px).norm()) found = blob;
  }
  if (!found) return std::nullopt;
  last_ = *found;
  return last_.uv_px;
}

PlaneReference::PlaneReference(const cv::Mat& frame0, std::vector<Eigen::Vector2d> points_px, const Options& options)
    : options_(options), frame0_(frame0.clone()), points_px_(std::move(points_px)), akaze_(cv::AKAZE::create()) {
  akaze_->detectAndCompute(frame0_, cv::noArray(), keypoints0_, descriptors0_);
  VINE_DEMAND(static_cast<int>(keypoints0_.size()) >= options_.min_inliers);
}

std::vector<std::optional<Eigen::Vector2d>> PlaneReference::locate(const cv::Mat& frame) {
  std::vector<std::optional<Eigen::Vector2d>> located(points_px_.size());
  last_inliers_ = 0;
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  akaze_->detectAndCompute(frame, cv::noArray(), keypoints, descriptors);
  if (descriptors.empty()) return located;
  std::vector<std::vector<cv::DMatch>> matches;
  matcher_.knnMatch(descriptors0_, descriptors, matches, 2);
  std::vector<cv::Point2f> from, to;
  for (const std::vector<cv::DMatch>& m : matches) {
    if (m.size() == 2 && m[0].distance < options_.ratio * m[1].distance) {
      from.push_back(keypoints0_[static_cast<std::size_t>(m[0].queryIdx)].pt);
      to.push_back(keypoints[static_cast<std::size_t>(m[0].trainIdx)].pt);
    }
  }
  if (static_cast<int>(from.size()) < options_.min_inliers) return located;
  cv::Mat inliers;
  const cv::Mat H_frame0_to_frame = cv::findHomography(from, to, cv::RANSAC, options_.ransac_px, inliers);
  if (H_frame0_to_frame.empty()) return located;
  last_inliers_ = cv::countNonZero(inliers);
  if (last_inliers_ < options_.min_inliers) return located;
  // Each point's patch of frame 0, and the same patch of the plane sampled in this frame.
  const int h = options_.patch_half_px, side = 2 * h + 1;
  cv::Mat map(side, side, CV_32FC2), mapped, patch0, score;
  for (std::size_t i = 0; i < points_px_.size(); ++i) {
    const Eigen::Vector2d& p0 = points_px_[i];
    std::vector<cv::Point2f> grid;
    for (int dv = -h; dv <= h; ++dv) {
      for (int du = -h; du <= h; ++du) grid.emplace_back(static_cast<float>(p0.x() + du), static_cast<float>(p0.y() + dv));
    }
    std::vector<cv::Point2f> in_frame;
    cv::perspectiveTransform(grid, in_frame, H_frame0_to_frame);
    std::copy(in_frame.begin(), in_frame.end(), map.begin<cv::Point2f>());
    cv::remap(frame, mapped, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::getRectSubPix(frame0_, cv::Size(side, side), cv::Point2f(static_cast<float>(p0.x()), static_cast<float>(p0.y())), patch0);
    cv::matchTemplate(mapped, patch0, score, cv::TM_CCOEFF_NORMED);
    if (!(score.at<float>(0, 0) >= options_.min_patch_score)) continue;  // hidden, or left the frame
    const cv::Point2f centre = in_frame[static_cast<std::size_t>(h * side + h)];
    located[i] = Eigen::Vector2d(centre.x, centre.y);
  }
  return located;
}

double TrackSummary::median() const { return quantile(errors_px, 0.5); }
double TrackSummary::p95() const { return quantile(errors_px, 0.95); }
double TrackSummary::max() const { return errors_px.empty() ? std::numeric_limits<double>::quiet_NaN() : errors_px.back(); }

TrackSummary summarise(const std::vector<FrameRecord>& records, double jump_px) {
  TrackSummary s;
  s.frames = static_cast<int>(records.size());
  for (std::size_t k = 0; k < records.size(); ++k) {
    const FrameRecord& r = records[k];
    if (!r.reference_px) {
      ++s.reference_failed;
    } else if (!r.tracked_px) {
      ++s.lost;
    } else {
      const double error_px = (*r.tracked_px - *r.reference_px).norm();
      s.errors_px.push_back(error_px);
      if (error_px > jump_px) s.jump_frames.push_back(static_cast<int>(k));
    }
  }
  std::sort(s.errors_px.begin(), s.errors_px.end());
  return s;
}

}  // namespace vine::testing
