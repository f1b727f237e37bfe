#pragma once
// The trackers of a designated patch (KLT, template) share designation handling and
// re-acquisition: PatchTracker keeps the designated reference patch, initialises the
// concrete tracker on the frame after a designation, and while lost searches the whole
// frame for the patch (normalised cross-correlation) to restart there.
#include <visp3/klt/vpKltOpencv.h>
#include <visp3/tt/vpTemplateTrackerSSDInverseCompositional.h>
#include <visp3/tt/vpTemplateTrackerWarpTranslation.h>

#include <opencv2/core.hpp>
#include <vector>

#include "image_view.hpp"
#include "vine/visp/feature_tracker.hpp"

namespace vine::visp {

/// A re-acquisition's best match must lead every other place in the frame (a reference's
/// size away) by this much normalised cross-correlation, or the frame stays a loss.
constexpr double kMinMatchLead = 0.05;

class PatchTracker : public FeatureTracker {
 public:
  explicit PatchTracker(const FeatureTrackerOptions& options) : options_(options) {}
  void designate(const Designation& designation) override;
  std::optional<TrackedPoint> track(const vpImage<unsigned char>& image) override;
  bool tracking() const override { return tracking_; }
  int acquisitions() const override { return acquisitions_; }

 protected:
  /// Starts tracking the box of `at` in `image`; false if it cannot (too little texture).
  virtual bool start(const vpImage<unsigned char>& image, const Designation& at) = 0;
  /// The target in the next frame, or nullopt when lost.
  virtual std::optional<TrackedPoint> follow(const vpImage<unsigned char>& image) = 0;
  /// Whether the box of side box_px centred at uv lies inside the image.
  static bool boxInside(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv, int box_px);
  /// Normalised cross-correlation in [-1, 1] of the designated patch with the patch that
  /// would put the designated pixel at uv.
  double similarity(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv);
  /// The side of the smallest box centred at uv, from the designated side growing by 25 %
  /// steps up to options_.max_box_px (and the image), whose texture fixes a translation in
  /// every direction: the smaller eigenvalue of the structure tensor of the frame smoothed at
  /// 1 px, summed over the box, at least options_.min_texture per pixel. The largest box
  /// that fits if none does.
  int texturedBox(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv);
  /// Whether more than options_.max_glare_fraction of the box of side box_px centred at uv
  /// and half its side around it (within the image) is at or above options_.saturated_grey
  /// and part of a saturated region larger than the box: a light's glare, whose edge and halo
  /// would dominate the patch's texture and move with the light, not the target. Runs only on
  /// a designation's or a re-acquisition's frame (the connected components of the frame's
  /// saturated pixels only when the box holds enough of them).
  bool glareInBox(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv, int box_px);

  FeatureTrackerOptions options_;

 private:
  bool acquire(const vpImage<unsigned char>& image, const Designation& at);
  std::optional<Eigen::Vector2d> findReference(const vpImage<unsigned char>& image);

  std::optional<Designation> pending_;      // designated, not yet started
  std::optional<Designation> designation_;  // the last one started (its box grown, texturedBox)
  int requested_box_px_ = 0;                // the designation's own box side
  cv::Mat reference_;                       // the designated patch (8-bit)
  Eigen::Vector2d reference_offset_px_ = Eigen::Vector2d::Zero();  // designation - patch corner
  cv::Mat scores_, candidate_, score_;
  cv::Mat smoothed_, du_, dv_, tensor_, tensor_sums_;  // texturedBox's buffers
  cv::Mat saturated_, labels_, region_stats_, region_centroids_;  // glareInBox's buffers
  bool tracking_ = false;
  int acquisitions_ = 0;
};

class KltTracker final : public PatchTracker {
 public:
  explicit KltTracker(const FeatureTrackerOptions& options);
  TrackerKind kind() const override { return TrackerKind::kKlt; }

 private:
  bool start(const vpImage<unsigned char>& image, const Designation& at) override;
  std::optional<TrackedPoint> follow(const vpImage<unsigned char>& image) override;

  vpKltOpencv klt_;
  cv::Mat mask_;
  Eigen::Vector2d start_uv_px_ = Eigen::Vector2d::Zero();
  std::vector<cv::Point2f> start_points_;  // by KLT id (ids are 0..n-1 at initTracking)
  std::vector<float> du_, dv_;
  int start_count_ = 0;
};

class TemplateTracker final : public PatchTracker {
 public:
  explicit TemplateTracker(const FeatureTrackerOptions& options);
  TrackerKind kind() const override { return TrackerKind::kTemplate; }
  /// RMS grey residual of the last tracked frame.
  double lastResidual() const { return last_residual_; }
  /// Times the reference was taken again since construction (update_residual_grey).
  int referenceUpdates() const { return reference_updates_; }

 private:
  /// One reference patch and its SSD tracker (ViSP, inverse compositional, translation).
  class Reference {
   public:
    explicit Reference(const TemplateOptions& options);
    /// The box of `at` in `image` as the reference; false if ViSP cannot initialise on it.
    bool take(const vpImage<unsigned char>& image, const Designation& at);
    /// The reference's pixel in `image`, aligned from `guess`; nullopt if ViSP fails or no
    /// reference is taken.
    std::optional<Eigen::Vector2d> align(const vpImage<unsigned char>& image, const Eigen::Vector2d& guess);
    /// RMS grey difference of the reference and the box centred at uv.
    double residual(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv);
    int box() const { return box_px_; }

   private:
    vpTemplateTrackerWarpTranslation warp_;
    vpTemplateTrackerSSDInverseCompositional tracker_;
    Eigen::Vector2d start_uv_px_ = Eigen::Vector2d::Zero();
    bool taken_ = false;  // a reference to align (the last take() succeeded)
    int box_px_ = 0;
    cv::Mat patch_f_, tracked_f_;
  };

  bool start(const vpImage<unsigned char>& image, const Designation& at) override;
  std::optional<TrackedPoint> follow(const vpImage<unsigned char>& image) override;
  /// Drift correction (Matthews, Ishikawa and Baker, "The template update problem", 2004):
  /// the patch taken at acquisition, aligned from the latest reference's estimate, where it
  /// still describes the target (residual within update_residual_grey, within
  /// anchor_agreement_px); the latest reference is then taken again there if they differ by
  /// more than a pixel. Updates of the reference cannot then walk off the target stroke by
  /// stroke (sweep run 0003: 5 px apart on two visits of one pose without it). nullopt where
  /// the acquired patch no longer fits (a swollen target).
  std::optional<Eigen::Vector2d> anchor(const vpImage<unsigned char>& image, const Eigen::Vector2d& tracked_uv);

  Reference current_;   // the latest reference (taken again past update_residual_grey)
  Reference acquired_;  // the patch at (re-)acquisition: the anchor against drift
  Eigen::Vector2d uv_px_ = Eigen::Vector2d::Zero();  // the target's pixel in the last frame
  double last_residual_ = 0.0;
  int reference_updates_ = 0;
};

}  // namespace vine::visp
