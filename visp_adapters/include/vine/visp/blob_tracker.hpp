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
// A blob keeps its identity by its region's area: where vpDot2 lands, the region above
// min_grey_level (measured in a window about the last region) must have the last frame's
// area within max_area_ratio, or that frame is a loss (vpDot2 can wander onto another light);
// a region found again after a loss must have the area last seen within the same ratio.
// An acquisition reports vpDot2's centre only where vpDot2's dot is the region it was seeded
// on: vpDot2 seeded on one region can settle on another (blob_tracker.cpp, acquire), and the
// frame is then a loss.
// vpDot2's own area does not tell two lights apart (it takes a grey-level band of the glare:
// 6200 px on the near light of vine evaluate's 0121, 4300 px on the far one), the regions do:
// in 0057, 0075, 0121, 0137 and 0162 the designated near light covered 8900-13600 px, the
// other, farther light 100-120 px away 2200-3900 px, and the tracker took the far one.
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
  double max_area_ratio = 2.5;    // a region whose area changed by more (either way) is another blob
  // Follow the connected region's own centre every frame instead of vpDot2 (the colour
  // tracker's mask). vpDot2 traces a contour from its seed: on a mask speckled with holes
  // (chromaticity noise on a marker in a dim room) it traced a hole's and came back with a
  // dot of a few pixels off the marker's centre by up to 150 px; a connected region holds
  // its holes, and its centre is the disc's. A region reaching across the frame is then the
  // marker filling the view, not a light flooding the sensor, and is followed.
  bool region_centre_only = false;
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
  int regionUnder(const Eigen::Vector2d& uv_px, const vpImage<unsigned char>& image) const;
  void takeRegion(int label);
  bool regionFloodsTheFrame(const cv::Rect& region_box, const vpImage<unsigned char>& image) const;
  int bestRegion(const vpImage<unsigned char>& image, double radius_px) const;
  /// vpDot2 initialised on frame region `best` (-1: none): its centre, or nullopt.
  std::optional<Eigen::Vector2d> seedOn(const vpImage<unsigned char>& image, int best);
  Eigen::Vector2d pixelOn(int label) const;
  bool initDotWithoutShapeTests(const vpImage<unsigned char>& image, const vpImagePoint& seed);
  std::optional<Eigen::Vector2d> followDot(const vpImage<unsigned char>& image);
  std::optional<Eigen::Vector2d> followRegion(const vpImage<unsigned char>& image);
  /// The region under the designation, else the best one within radius_px; <= 0 if none.
  int chooseRegion(const vpImage<unsigned char>& image, double radius_px) const;
  bool knowsTheBlob() const { return tracking_ || lost_track_; }
  /// The region above min_grey_level under (or nearest) uv_px, labelled in a window about
  /// the last region's box; its area, and its box in region_box_px_. nullopt: none there.
  std::optional<double> regionAreaAt(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv_px);
  bool similarArea(double area_px) const;
  /// grey_level_: the blob's own level under the designation (blob_tracker.cpp).
  void chooseGreyLevel(const vpImage<unsigned char>& image, double radius_px);
  double acquisitionRadiusPx() const;
  BlobTrackerOptions options_;
  vpDot2 dot_;
  bool tracking_ = false;
  Eigen::Vector2d last_uv_px_ = Eigen::Vector2d::Zero();
  int acquisitions_ = 0;
  std::optional<Eigen::Vector2d> designated_uv_px_;
  double designation_radius_px_ = 0.0;
  int grey_level_ = 0;            // the level the blob is labelled at (from min_grey_level up)
  bool choose_grey_level_ = false;  // at the next acquisition (after a designation)
  bool lost_track_ = false;  // the blob was followed since the designation, then lost
  double region_area_px_ = 0.0;  // the blob's region above min_grey_level when last seen
  cv::Rect region_box_px_;       // and its bounding box
  /// Connected regions above a grey level (OpenCV), with buffers reused from frame to frame.
  struct BrightRegions {
    cv::Mat bright, labels, stats, centroids;
    int count = 0;  // label 0 is the background
    void label(const cv::Mat& grey, int min_grey_level);
    int area(int label) const;
    cv::Rect box(int label) const;
    Eigen::Vector2d centre(int label) const { return {centroids.at<double>(label, 0), centroids.at<double>(label, 1)}; }
    /// The region under uv_px, or where uv_px lies on none (vpDot2's centre of a glare's
    /// grey-level band can lie outside the region above min_grey_level) the one of at least
    /// min_area_px whose centre is nearest; 0 if there is none.
    int regionAt(const Eigen::Vector2d& uv_px, int min_area_px) const;
  };
  BrightRegions frame_regions_;   // the whole frame (acquisition)
  BrightRegions window_regions_;  // a window about the tracked blob (its identity)
};

}  // namespace vine::visp
