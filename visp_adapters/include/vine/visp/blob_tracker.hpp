#pragma once
// The target light (or any bright blob) in the tip camera, tracked with ViSP's vpDot2
// (moments of a connected region of similar grey level). Acquisition, and re-acquisition
// after a loss, take the largest connected region above `min_grey_level` (OpenCV connected
// components), which is where vpDot2 is initialised; with a designation, the region whose
// centre is nearest the designated pixel (within `designation_radius_px`), which then follows
// the track, so that a lost blob is re-acquired near where it was last seen: in the very frame
// vpDot2 loses it, and within max_jump_px of there (a first acquisition: within the
// designation's radius). A region reaching
// across the frame (edge to edge in width or height: a light at the lens flooding the sensor)
// is never a dot: it is not acquired, and a tracked blob that grows into one is a loss.
#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpImage.h>

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <optional>

namespace vine::visp {

struct BlobTrackerOptions {
  int min_grey_level = 200;       // acquisition threshold (0..255)
  int min_area_px = 3;            // smaller bright regions are noise
  double max_jump_px = 120.0;     // a track that jumps further between frames is a loss
  void validate() const;          // vine::InvalidInput naming the field
};

class BlobTracker {
 public:
  explicit BlobTracker(const BlobTrackerOptions& options);
  /// The blob's centre of gravity in pixels, or nullopt when lost this frame.
  std::optional<Eigen::Vector2d> track(const vpImage<unsigned char>& image);
  bool tracking() const { return tracking_; }
  int acquisitions() const { return acquisitions_; }
  void reset() { tracking_ = false; }
  /// Acquire (now and after every loss) the bright region nearest `uv_px` within radius_px.
  void designate(const Eigen::Vector2d& uv_px, double radius_px);

 private:
  std::optional<Eigen::Vector2d> acquire(const vpImage<unsigned char>& image, double radius_px);
  std::optional<Eigen::Vector2d> followDot(const vpImage<unsigned char>& image);
  double acquisitionRadiusPx() const;
  BlobTrackerOptions options_;
  vpDot2 dot_;
  bool tracking_ = false;
  Eigen::Vector2d last_uv_px_ = Eigen::Vector2d::Zero();
  int acquisitions_ = 0;
  std::optional<Eigen::Vector2d> designated_uv_px_;
  double designation_radius_px_ = 0.0;
  bool lost_track_ = false;  // the blob was followed since the designation, then lost
  cv::Mat bright_, labels_, stats_, centroids_;  // acquisition buffers, reused
};

}  // namespace vine::visp
