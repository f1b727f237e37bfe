#pragma once
// The real-image tracker suite's support: ViSP's image sequences (Debian's visp-images-data)
// read through Vine's own file frame source, and references for where a tracked feature is in
// each frame that share no code with the trackers and use no ViSP (OpenCV only):
//
//   BlobReference   a bright blob (a dot, an ellipse): the outer contour of its region above a
//                   local Otsu threshold (in a window about its last position), its centre from
//                   the contour's moments; it follows its own last position, never a tracker's.
//   PlaneReference  points on a textured plane: AKAZE features of frame 0 matched into each
//                   frame (ratio test), a RANSAC homography from frame 0, the designated points
//                   mapped by it; a point whose patch, mapped back to frame 0, no longer looks like
//                   frame 0's patch (hidden by something off the plane) has no reference there.
//
// A reference that cannot tell on a frame says so (nullopt), and that frame is skipped and
// counted, not blamed on the tracker.
#include <visp3/core/vpImage.h>

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vine/visp/frame_source.hpp"

namespace vine::testing {

/// The folder of ViSP's image data, VINE_VISP_IMAGES_DIR (CMake cache variable), and the
/// message to fail with when it is missing.
std::string vispImagesDir();
std::string missingDataMessage(const std::string& what);

/// One of ViSP's image sequences: folder/pattern (printf, as images:PATTERN takes it).
struct Sequence {
  std::string folder;
  std::string pattern = "image.%04d.pgm";
  int frames = 0;  // what the data holds: a different count fails the test
  unsigned width = 0, height = 0;
};

/// The frames of a sequence through Vine's file source (images:PATTERN), one by one.
class SequenceReader {
 public:
  /// vine::InvalidInput naming the source (and setup.sh) if it cannot be opened.
  explicit SequenceReader(const Sequence& sequence);
  /// The next frame into `grey`; false after the last.
  bool next(vpImage<unsigned char>& grey);
  /// The sequence's first frame (vine::InvalidInput if it has none).
  static vpImage<unsigned char> first(const Sequence& sequence);
  int index() const { return index_; }  // frames read so far

 private:
  std::unique_ptr<visp::FrameSource> source_;
  int index_ = 0;
};

/// A ViSP grey image as a cv::Mat header on its pixels (no copy).
inline cv::Mat asMat(const vpImage<unsigned char>& image) {
  return cv::Mat(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1,
                 const_cast<unsigned char*>(image.bitmap));
}

/// A bright region: its centre from its outer contour's moments [px], area [px^2], box.
struct BrightBlob {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  double area_px = 0.0;
  double circularity = 0.0;  // 4 pi area / perimeter^2: 1 for a disc
  cv::Rect box_px;
};

/// The outer contours of `grey` at or above grey_level (cv::findContours), as blobs.
std::vector<BrightBlob> brightBlobs(const cv::Mat& grey, int grey_level);

/// Follows one bright blob frame to frame by its own last position: in a window of three
/// times its last box about it, the regions above that window's Otsu threshold; the one whose
/// centre is nearest the last centre, within max_step_px, with an area within max_area_ratio
/// of the last. nullopt (reference failed) otherwise: the window then stays where it was.
class BlobReference {
 public:
  BlobReference(const BrightBlob& start, double max_step_px = 15.0, double max_area_ratio = 2.0);
  std::optional<Eigen::Vector2d> locate(const cv::Mat& grey);
  const BrightBlob& last() const { return last_; }

 private:
  BrightBlob last_;
  double max_step_px_, max_area_ratio_;
};

/// Points of a plane designated in frame 0, mapped into each frame by a homography from
/// AKAZE matches (RANSAC); see the file comment.
class PlaneReference {
 public:
  struct Options {
    double ratio = 0.8;               // Lowe's ratio test on the two nearest descriptors
    double ransac_px = 1.5;           // RANSAC inlier distance
    int min_inliers = 30;             // fewer: no homography on this frame
    int patch_half_px = 10;           // the check patch: (2 h + 1)^2 pixels about each point
    double min_patch_score = 0.7;     // NCC of the mapped-back patch with frame 0's: below, hidden
  };
  PlaneReference(const cv::Mat& frame0, std::vector<Eigen::Vector2d> points_px, const Options& options);
  explicit PlaneReference(const cv::Mat& frame0, std::vector<Eigen::Vector2d> points_px)
      : PlaneReference(frame0, std::move(points_px), Options{}) {}
  /// Each point in `frame`, or nullopt where the homography or the point's patch check fails.
  std::vector<std::optional<Eigen::Vector2d>> locate(const cv::Mat& frame);
  int lastInliers() const { return last_inliers_; }

 private:
  Options options_;
  cv::Mat frame0_;
  std::vector<Eigen::Vector2d> points_px_;
  cv::Ptr<cv::AKAZE> akaze_;
  cv::BFMatcher matcher_{cv::NORM_HAMMING};
  std::vector<cv::KeyPoint> keypoints0_;
  cv::Mat descriptors0_;
  int last_inliers_ = 0;
};

/// One feature's frame: where the reference puts it and where the tracker reported it
/// (nullopt: the reference failed / the tracker reported a loss).
struct FrameRecord {
  std::optional<Eigen::Vector2d> reference_px, tracked_px;
};

/// A track against its reference. An unreported jump is a frame whose reported position is
/// more than jump_px from the reference: the tracker was elsewhere and did not say so.
struct TrackSummary {
  int frames = 0;
  int reference_failed = 0;  // frames skipped: no reference
  int lost = 0;              // frames with a reference the tracker reported as lost
  std::vector<double> errors_px;  // frames with both, sorted
  std::vector<int> jump_frames;   // unreported jumps (frame indices from 0)
  double median() const;
  double p95() const;
  double max() const;
  int compared() const { return static_cast<int>(errors_px.size()); }
};
TrackSummary summarise(const std::vector<FrameRecord>& records, double jump_px);

}  // namespace vine::testing
