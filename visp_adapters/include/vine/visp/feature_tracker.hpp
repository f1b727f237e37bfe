#pragma once
// One interface for the trackers that turn a grey camera frame into the target's pixel:
//
//   dot       vpDot2 on a light or bright blob (blob_tracker.hpp); acquires the bright region
//             nearest the designation (or the largest one without a designation).
//   klt       vpKltOpencv (pyramidal Lucas-Kanade) on corners inside the designated box; the
//             target moves with the median displacement of the surviving points. Lost when
//             fewer than min_points_fraction of the points survive.
//   template  vpTemplateTrackerSSDInverseCompositional with a translation warp on the
//             designated box. Lost when the RMS grey residual between the reference patch
//             and the tracked one exceeds max_residual_grey, the box leaves the image, or
//             it moves by more than its side in one frame (the alignment diverged).
//             The reference is taken again where the target is tracked once the residual
//             passes update_residual_grey: a target the robot grows toward swells in the
//             image, which a translation warp cannot follow. Against the drift such updates
//             add up to, the patch taken at acquisition is aligned too and fixes the
//             position wherever it still describes the target (anchor_agreement_px).
//   colour    the blob tracker on the colour key's mask (colour_key.hpp, keyedMask): the region
//             of the designated pixel's colour, a marker's whole visible disc, followed as a
//             connected region (blob_tracker.hpp, region_centre_only: vpDot2 traces the
//             contour of the mask's noise holes). Its position is the region's centre whatever the disc's size in the image
//             (a marker filling a third of the frame leaves no texture to a patch), its shading
//             or the room's light. The tracker node keys the frames; without a key (a grey
//             source, a colourless designation) the mask is empty and the target lost.
//
// A designation (pixel and box) comes from a click, an LCM designation_t or the config.
// KLT and template grow the designated box until its texture fixes a translation in every
// direction (min_texture): a box inside a uniform marker's disc holds only its smooth
// shading and camera noise, and a tracker on it slides along the shading's level lines
// (pixels of jitter at rest); the grown box holds the marker's outline.
// KLT and template keep the designated patch and, once lost, re-acquire by normalised
// cross-correlation template matching (cv::matchTemplate) over the whole frame: a match
// scoring at least min_match_score restarts tracking there, unless its box, like a
// designated one, holds a light's glare (max_glare_fraction). Frames are borrowed, never
// copied; per-frame work reuses the trackers' buffers.
#include <visp3/core/vpImage.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "vine/visp/blob_tracker.hpp"

namespace vine::visp {

enum class TrackerKind { kDot, kKlt, kTemplate, kColour };

/// "dot" | "klt" | "template" | "colour"; vine::InvalidInput naming the value otherwise.
TrackerKind parseTrackerKind(const std::string& text);
const char* trackerKindName(TrackerKind kind);

/// What to track: a pixel and the side of the square box around it (klt, template).
struct Designation {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  int box_px = 48;
};

struct KltOptions {
  int max_points = 60;
  int window_px = 11;
  int pyramid_levels = 3;
  double quality = 0.01;            // corner quality relative to the best corner
  double min_distance_px = 4.0;
  double min_points_fraction = 0.3;  // fewer survivors than this share of the start: lost
  int min_points = 4;
  double min_patch_score = 0.5;      // NCC of the designated patch at the track: below, lost
  void validate() const;
};

struct TemplateOptions {
  double max_residual_grey = 30.0;  // RMS of reference - tracked patch [grey levels]: above, lost
  double update_residual_grey = 15.0;  // above (and tracked): the reference is taken again there
  int max_iterations = 30;
  int pyramid_levels = 2;
  // The patch taken at acquisition, aligned from the tracked pixel, replaces it when the two
  // agree within this and its residual is within update_residual_grey (drift correction).
  double anchor_agreement_px = 8.0;
  void validate() const;
};

struct FeatureTrackerOptions {
  TrackerKind kind = TrackerKind::kDot;
  BlobTrackerOptions blob;
  KltOptions klt;
  TemplateOptions templ;
  double min_match_score = 0.8;     // re-acquisition: normalised cross-correlation in [-1, 1]
  int default_box_px = 48;
  // klt, template: a designated box whose texture does not fix a translation in every
  // direction (a box inside a uniform marker's disc) grows by 25 % steps up to max_box_px
  // until the smaller eigenvalue of its structure tensor, per pixel, reaches min_texture.
  int max_box_px = 192;
  double min_texture = 1.0;         // [grey^2 / px^2], gradients of the frame smoothed at 1 px
  // klt, template: a light's glare (pixels at or above saturated_grey) covering more than
  // max_glare_fraction of the grown box and half its side around it (where a glare's halo
  // reaches in from a saturated edge outside the box), counting only saturated regions
  // larger than the box (a distant lamp's spot is no glare), refuses the designation (not acquired: the target is
  // reported lost and can be designated again once the glare has cleared). Coloured markers
  // never reach the sensor's ceiling; a lamp near the tip saturates a disc around it.
  int saturated_grey = 250;
  double max_glare_fraction = 0.02;
  void validate() const;            // vine::InvalidInput naming the field
};

struct TrackedPoint {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  double quality = 1.0;             // in [0, 1]
};

class FeatureTracker {
 public:
  virtual ~FeatureTracker() = default;
  /// Track this designation from the next frame on (replaces any earlier one).
  virtual void designate(const Designation& designation) = 0;
  /// The target in this frame, or nullopt while it is lost (re-acquisition is attempted on
  /// every frame while lost).
  virtual std::optional<TrackedPoint> track(const vpImage<unsigned char>& image) = 0;
  virtual bool tracking() const = 0;
  /// Successful (re-)initialisations so far.
  virtual int acquisitions() const = 0;
  virtual TrackerKind kind() const = 0;
};

/// The tracker of options.kind (validated).
std::unique_ptr<FeatureTracker> makeFeatureTracker(const FeatureTrackerOptions& options);

}  // namespace vine::visp
