#include "vine/visp/feature_tracker.hpp"

#include <cmath>
#include <string>

#include "patch_trackers.hpp"
#include "vine/demand.hpp"

namespace vine::visp {
namespace {

/// vpDot2 behind the interface; a designation picks the bright region near it. The colour
/// tracker is the same on the colour key's mask (the tracker node keys the frames).
class DotTracker final : public FeatureTracker {
 public:
  DotTracker(const BlobTrackerOptions& options, TrackerKind kind) : blob_(options), kind_(kind) {}
  void designate(const Designation& d) override { blob_.designate(d.uv_px, 0.5 * d.box_px); }
  std::optional<TrackedPoint> track(const vpImage<unsigned char>& image) override {
    if (const std::optional<Eigen::Vector2d> uv = blob_.track(image)) return TrackedPoint{*uv, 1.0};
    return std::nullopt;
  }
  bool tracking() const override { return blob_.tracking(); }
  int acquisitions() const override { return blob_.acquisitions(); }
  TrackerKind kind() const override { return kind_; }

 private:
  BlobTracker blob_;
  TrackerKind kind_;
};

BlobTrackerOptions blobOptionsFor(const FeatureTrackerOptions& options) {
  BlobTrackerOptions blob = options.blob;
  if (options.kind == TrackerKind::kColour) blob.region_centre_only = true;
  return blob;
}

}  // namespace

TrackerKind parseTrackerKind(const std::string& text) {
  if (text == "dot") return TrackerKind::kDot;
  if (text == "klt") return TrackerKind::kKlt;
  if (text == "template") return TrackerKind::kTemplate;
  if (text == "colour") return TrackerKind::kColour;
  throw InvalidInput("tracker: '" + text + "' is not one of dot, klt, template, colour");
}

const char* trackerKindName(TrackerKind kind) {
  switch (kind) {
    case TrackerKind::kDot: return "dot";
    case TrackerKind::kKlt: return "klt";
    case TrackerKind::kTemplate: return "template";
    case TrackerKind::kColour: return "colour";
  }
  return "unknown";
}

void KltOptions::validate() const {
  if (max_points < 1) throw InvalidInput("klt.max_points: must be >= 1");
  if (window_px < 3) throw InvalidInput("klt.window_px: must be >= 3");
  if (pyramid_levels < 0 || pyramid_levels > 6) throw InvalidInput("klt.pyramid_levels: must be in [0, 6]");
  if (!(quality > 0.0 && quality < 1.0)) throw InvalidInput("klt.quality: must be in (0, 1)");
  if (!(min_distance_px >= 0.0)) throw InvalidInput("klt.min_distance_px: must be >= 0");
  if (!(min_points_fraction > 0.0 && min_points_fraction <= 1.0)) {
    throw InvalidInput("klt.min_points_fraction: must be in (0, 1]");
  }
  if (!(min_patch_score > -1.0 && min_patch_score <= 1.0)) throw InvalidInput("klt.min_patch_score: must be in (-1, 1]");
  if (min_points < 1 || min_points > max_points) throw InvalidInput("klt.min_points: must be in [1, klt.max_points]");
}

void TemplateOptions::validate() const {
  if (!(max_residual_grey > 0.0)) throw InvalidInput("template.max_residual_grey: must be > 0");
  if (!(update_residual_grey > 0.0 && update_residual_grey <= max_residual_grey)) {
    throw InvalidInput("template.update_residual_grey: must be in (0, template.max_residual_grey]");
  }
  if (max_iterations < 1) throw InvalidInput("template.max_iterations: must be >= 1");
  if (pyramid_levels < 1 || pyramid_levels > 5) throw InvalidInput("template.pyramid_levels: must be in [1, 5]");
  if (!(anchor_agreement_px >= 0.0)) throw InvalidInput("template.anchor_agreement_px: must be >= 0");
}

void FeatureTrackerOptions::validate() const {
  blob.validate();
  klt.validate();
  templ.validate();
  if (!(min_match_score > 0.0 && min_match_score <= 1.0)) throw InvalidInput("min_match_score: must be in (0, 1]");
  if (default_box_px < 8) throw InvalidInput("box: must be >= 8 px");
  if (max_box_px < default_box_px) throw InvalidInput("max_box_px: must be >= box (" + std::to_string(default_box_px) + " px)");
  if (!(min_texture >= 0.0)) throw InvalidInput("min_texture: must be >= 0");
  if (saturated_grey < 1 || saturated_grey > 255) throw InvalidInput("saturated_grey: must be in [1, 255]");
  if (!(max_glare_fraction >= 0.0 && max_glare_fraction <= 1.0)) throw InvalidInput("max_glare_fraction: must be in [0, 1]");
}

std::unique_ptr<FeatureTracker> makeFeatureTracker(const FeatureTrackerOptions& options) {
  options.validate();
  switch (options.kind) {
    case TrackerKind::kDot:
    case TrackerKind::kColour: return std::make_unique<DotTracker>(blobOptionsFor(options), options.kind);
    case TrackerKind::kKlt: return std::make_unique<KltTracker>(options);
    case TrackerKind::kTemplate: return std::make_unique<TemplateTracker>(options);
  }
  VINE_DEMAND(false);
  return nullptr;
}

}  // namespace vine::visp
