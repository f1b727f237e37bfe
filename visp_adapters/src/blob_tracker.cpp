#include "vine/visp/blob_tracker.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "image_view.hpp"
#include "vine/angles.hpp"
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

/// The share of its bounding box that a blob's region fills at least, to be one blob: a disc
/// fills pi / 4 (79 %) of its box, a disc cut by the frame's edge or a box's corner somewhat
/// less.
constexpr double kMinCompactFill = 0.55;
/// How far from the click a blob's centre may be, in diameters (of a disc of its area), to be
/// the blob clicked on: an operator clicks on a lamp, not on its rim.
constexpr double kMaxClickOffset = 0.25;

bool similarAreas(double a_px, double b_px, double max_ratio) { return a_px <= max_ratio * b_px && b_px <= max_ratio * a_px; }

}  // namespace

// The colour tracker's region across the frame is its marker filling the view at the end of
// an approach (wide run 0008: a 4.3 cm marker reached within 5 cm of its centre), not a glare.
bool BlobTracker::regionFloodsTheFrame(const cv::Rect& box, const vpImage<unsigned char>& image) const {
  return !options_.region_centre_only && floodsTheFrame(box.width, box.height, image);
}

void BlobTrackerOptions::validate() const {
  if (min_grey_level < 1 || min_grey_level > 255) throw InvalidInput("min_grey_level: must be in [1, 255]");
  if (min_area_px < 1) throw InvalidInput("min_area_px: must be >= 1");
  if (!(max_jump_px > 0)) throw InvalidInput("max_jump_px: must be > 0");
  if (!(max_area_ratio > 1.0)) throw InvalidInput("max_area_ratio: must be > 1");
}

BlobTracker::BlobTracker(const BlobTrackerOptions& options) : options_(options), grey_level_(options.min_grey_level) {
  options_.validate();
  dot_.setGraphics(false);
  dot_.setComputeMoments(true);
  dot_.setGrayLevelPrecision(0.7);
}

void BlobTracker::BrightRegions::label(const cv::Mat& grey, int min_grey_level) {
  cv::threshold(grey, bright, min_grey_level - 1, 255, cv::THRESH_BINARY);
  count = cv::connectedComponentsWithStats(bright, labels, stats, centroids, 8, CV_32S, cv::CCL_SAUF);
}

int BlobTracker::BrightRegions::area(int label) const { return stats.at<int>(label, cv::CC_STAT_AREA); }

cv::Rect BlobTracker::BrightRegions::box(int label) const {
  return {stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP), stats.at<int>(label, cv::CC_STAT_WIDTH),
          stats.at<int>(label, cv::CC_STAT_HEIGHT)};
}

int BlobTracker::BrightRegions::regionAt(const Eigen::Vector2d& uv_px, int min_area_px) const {
  const cv::Point at_px(static_cast<int>(uv_px.x()), static_cast<int>(uv_px.y()));
  if (at_px.x >= 0 && at_px.y >= 0 && at_px.x < labels.cols && at_px.y < labels.rows) {
    if (const int label = labels.at<int>(at_px)) return label;
  }
  int nearest = 0;
  double nearest_px = 0.0;
  for (int label = 1; label < count; ++label) {
    if (area(label) < min_area_px) continue;
    const double distance_px = (centre(label) - uv_px).norm();
    if (nearest == 0 || distance_px < nearest_px) {
      nearest = label;
      nearest_px = distance_px;
    }
  }
  return nearest;
}

bool BlobTracker::similarArea(double area_px) const { return similarAreas(area_px, region_area_px_, options_.max_area_ratio); }

std::optional<Eigen::Vector2d> BlobTracker::acquire(const vpImage<unsigned char>& image, double radius_px) {
  if (choose_grey_level_) chooseGreyLevel(image, radius_px);
  BrightRegions& regions = frame_regions_;
  regions.label(asMat(image), grey_level_);
  return seedOn(image, chooseRegion(image, radius_px));
}

int BlobTracker::chooseRegion(const vpImage<unsigned char>& image, double radius_px) const {
  const int under = designated_uv_px_ ? regionUnder(*designated_uv_px_, image) : 0;
  return under > 0 ? under : bestRegion(image, radius_px);
}

// region_centre_only: every frame the region under the last centre (or nearest it within
// max_jump_px) of the area last seen within max_area_ratio, at the region's centre.
std::optional<Eigen::Vector2d> BlobTracker::followRegion(const vpImage<unsigned char>& image) {
  frame_regions_.label(asMat(image), grey_level_);
  const int region = chooseRegion(image, knowsTheBlob() ? options_.max_jump_px : designation_radius_px_);
  if (region <= 0) {
    lost_track_ = knowsTheBlob();
    tracking_ = false;
    return std::nullopt;
  }
  if (!tracking_) ++acquisitions_;
  tracking_ = true;
  takeRegion(region);
  designated_uv_px_ = last_uv_px_;  // the search follows its blob (followDot)
  return last_uv_px_;
}

void BlobTracker::takeRegion(int label) {
  last_uv_px_ = frame_regions_.centre(label);
  region_area_px_ = frame_regions_.area(label);
  region_box_px_ = frame_regions_.box(label);
}

// The region under the designated pixel (a click on a marker's disc, however large and
// however far its centre from the click where the frame's edge cuts it), if it is a blob
// that could be the one designated or lost; 0 if none.
int BlobTracker::regionUnder(const Eigen::Vector2d& uv_px, const vpImage<unsigned char>& image) const {
  const BrightRegions& regions = frame_regions_;
  const cv::Point at_px(static_cast<int>(uv_px.x()), static_cast<int>(uv_px.y()));
  if (at_px.x < 0 || at_px.y < 0 || at_px.x >= regions.labels.cols || at_px.y >= regions.labels.rows) return 0;
  const int label = regions.labels.at<int>(at_px);
  if (label == 0 || regions.area(label) < options_.min_area_px) return 0;
  if (regionFloodsTheFrame(regions.box(label), image)) return 0;
  if (knowsTheBlob() && !similarArea(regions.area(label))) return 0;
  return label;
}

// The largest region, or with a designation the one nearest it within radius_px; -1 if none.
int BlobTracker::bestRegion(const vpImage<unsigned char>& image, double radius_px) const {
  const BrightRegions& regions = frame_regions_;
  int best = -1;
  double best_score = 0.0;  // area, or minus the distance to the designation
  for (int label = 1; label < regions.count; ++label) {
    const int area = regions.area(label);
    if (area < options_.min_area_px) continue;
    if (regionFloodsTheFrame(regions.box(label), image)) continue;
    if (knowsTheBlob() && !similarArea(area)) continue;  // another light, not the lost one
    double score = area;
    if (designated_uv_px_) {
      const double distance = (regions.centre(label) - *designated_uv_px_).norm();
      if (distance > radius_px) continue;
      score = -distance;
    }
    if (best < 0 || score > best_score) {
      best = label;
      best_score = score;
    }
  }
  return best;
}

std::optional<Eigen::Vector2d> BlobTracker::seedOn(const vpImage<unsigned char>& image, int best) {
  const BrightRegions& regions = frame_regions_;
  if (best < 0) return std::nullopt;
  const Eigen::Vector2d seed_uv = pixelOn(best);
  const vpImagePoint seed(seed_uv.y(), seed_uv.x());  // (i = v, j = u)
  if (!initDotWithoutShapeTests(image, seed)) return std::nullopt;
  if (floodsTheFrame(dot_.getWidth(), dot_.getHeight(), image)) return std::nullopt;  // vpDot2 grew over the glare
  Eigen::Vector2d uv(dot_.getCog().get_u(), dot_.getCog().get_v());
  // vpDot2 seeded on a region need not stay on it: initTracking runs vpDot2's track(), which,
  // where the dot at the seed fails its ellipse test (grey levels sampled on an ellipse inside
  // the dot and on one around it), takes another dot in a window about the seed. On ViSP's
  // mire-2 (image.0171.pgm) a small dot near the target's edge came back as a piece of the
  // large dot 47 px away, with the small dot's area recorded as its own. The position is
  // vpDot2's only where its dot is the seeded region.
  if (regions.regionAt(uv, options_.min_area_px) != best) return std::nullopt;
  // Its contour can also close on a notch of the region's border: seeded at the centre of a
  // 4800 px lamp, vpDot2 came back with a dot of 2 px on its rim, 41 px off (wide run 0014,
  // one frame in a few, each read by the calibration as noise at rest). Its grey-level band
  // is the region's threshold, so its dot is the region, of the region's area, or the
  // region's own centre is the blob's.
  if (!similarAreas(dot_.getArea(), regions.area(best), options_.max_area_ratio)) uv = regions.centre(best);
  tracking_ = true;
  ++acquisitions_;
  last_uv_px_ = uv;
  designated_uv_px_ = uv;
  region_area_px_ = regions.area(best);
  region_box_px_ = regions.box(best);
  return last_uv_px_;
}

// A pixel of region `label`: its centre where that lies on it, else (a crescent, a disc cut
// by what hides it) the region's first pixel in its box's middle row, else its top row.
Eigen::Vector2d BlobTracker::pixelOn(int label) const {
  const BrightRegions& regions = frame_regions_;
  const Eigen::Vector2d centre = regions.centre(label);
  const cv::Point centre_px(static_cast<int>(centre.x()), static_cast<int>(centre.y()));
  if (regions.labels.at<int>(centre_px) == label) return centre;
  const cv::Rect box = regions.box(label);
  for (const int row : {box.y + box.height / 2, box.y}) {
    const int* labels = regions.labels.ptr<int>(row);
    for (int col = box.x; col < box.x + box.width; ++col) {
      if (labels[col] == label) return Eigen::Vector2d(col, row);
    }
  }
  return centre;
}

// vpDot2 initialised without its ellipse and size tests, which it keeps for tracking. A seed
// whose dot fails them sends initTracking to searchDotsInArea, which beside a light's glare
// ran for seconds a frame (wide runs 0004, 0005: 0.05 times real time) and on mire-2 took
// another dot 47 px away; without them vpDot2 takes the dot at the seed, and the region
// checks below judge it.
bool BlobTracker::initDotWithoutShapeTests(const vpImage<unsigned char>& image, const vpImagePoint& seed) {
  const double ellipse_precision = dot_.getEllipsoidShapePrecision(), size_precision = dot_.getSizePrecision();
  dot_.setEllipsoidShapePrecision(0.0);
  dot_.setSizePrecision(0.0);
  bool ok = true;
  try {
    dot_.initTracking(image, seed, static_cast<unsigned>(grey_level_), 255u);
  } catch (const vpException&) {
    ok = false;
  }
  dot_.setEllipsoidShapePrecision(ellipse_precision);
  dot_.setSizePrecision(size_precision);
  return ok;
}

// A light on a bright floor (a sunlit room's white tiles at 230 grey under auto-exposure,
// wide run 0070) joins the tiles above min_grey_level: the region under the click is the
// lamp and the tiles round it, its centre 50 px off the lamp, and it changes shape from frame
// to frame. The lamp's own level is the lowest, from min_grey_level up, at which the region
// under the click is one blob about the click: compact (a disc fills 79 % of its box) and
// centred on it (within a quarter of its diameter: the lamp with a tile beside it is as
// compact, but its centre is off the lamp). A level at which the lamp joins a sunlit floor
// reaching across the frame has no region at all (a flood): the next is tried (wide run 0062,
// a lamp above white tiles, never acquired). Where no level gives one, min_grey_level stays.
void BlobTracker::chooseGreyLevel(const vpImage<unsigned char>& image, double radius_px) {
  choose_grey_level_ = false;
  if (!designated_uv_px_) return;
  for (int level = options_.min_grey_level; level <= 255; level = level < 250 ? std::min(level + 10, 250) : level + 5) {
    grey_level_ = std::min(level, 255);
    frame_regions_.label(asMat(image), grey_level_);
    const int region = chooseRegion(image, radius_px);
    if (region <= 0) continue;  // none, or the lamp joined to a floor that floods the frame
    const double area_px = frame_regions_.area(region);
    const double diameter_px = 2.0 * std::sqrt(area_px / kPi);
    const bool centred = (frame_regions_.centre(region) - *designated_uv_px_).norm() <= kMaxClickOffset * diameter_px;
    if (centred && area_px >= kMinCompactFill * frame_regions_.box(region).area()) return;
  }
  grey_level_ = options_.min_grey_level;
}

void BlobTracker::designate(const Eigen::Vector2d& uv_px, double radius_px) {
  grey_level_ = options_.min_grey_level;
  choose_grey_level_ = !options_.region_centre_only;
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
  if (options_.region_centre_only) return followRegion(image);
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
  // The blob in this frame is the region where it was; vpDot2's centre must lie in its box.
  // vpDot2 tracks with a grey-level band of its own and can take another blob of about the
  // same area (a white tile 70 px away beside a lamp's halo) or, on a lamp labelled at its
  // own level, the tiles round it; the frame is then acquired again.
  const std::optional<double> area_px = regionAreaAt(image, last_uv_px_);
  if (!area_px || !similarArea(*area_px)) return std::nullopt;
  if (!region_box_px_.contains(cv::Point(static_cast<int>(uv.x()), static_cast<int>(uv.y())))) return std::nullopt;
  region_area_px_ = *area_px;
  last_uv_px_ = uv;
  // The designation follows its blob, re-acquired where it was lost; so does a blob taken
  // without one (the largest region, after an object designation): in wide run 0002 such a
  // light, lost at the frame's edge, was swapped for a distractor light 580 px away.
  designated_uv_px_ = uv;
  return uv;
}

// The window: the last region's box, twice its size plus a margin (a region may grow by
// max_area_ratio, 1.6 times in width), centred at uv. The region is the one under uv, or
// the nearest to it (vpDot2's centre of a glare's grey-level band can lie outside the
// region above min_grey_level). Only the window is labelled: microseconds for a small light.
std::optional<double> BlobTracker::regionAreaAt(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv_px) {
  constexpr int kMarginPx = 8;
  const cv::Point at_px(static_cast<int>(uv_px.x()), static_cast<int>(uv_px.y()));
  const cv::Size half(region_box_px_.width + kMarginPx, region_box_px_.height + kMarginPx);
  const cv::Rect frame(0, 0, static_cast<int>(image.getWidth()), static_cast<int>(image.getHeight()));
  const cv::Rect window = cv::Rect(at_px - cv::Point(half.width, half.height), cv::Size(2 * half.width + 1, 2 * half.height + 1)) & frame;
  if (window.empty()) return std::nullopt;
  BrightRegions& regions = window_regions_;
  regions.label(asMat(image)(window), grey_level_);
  const int region = regions.regionAt(uv_px - Eigen::Vector2d(window.x, window.y), options_.min_area_px);
  if (region == 0) return std::nullopt;
  region_box_px_ = regions.box(region) + window.tl();
  return static_cast<double>(regions.area(region));
}

}  // namespace vine::visp
