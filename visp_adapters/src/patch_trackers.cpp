#include "patch_trackers.hpp"

#include <visp3/core/vpException.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace vine::visp {

namespace {

/// The integer corner of the box of side box_px centred at uv.
cv::Point boxCorner(const Eigen::Vector2d& uv, int box_px) {
  return {static_cast<int>(std::lround(uv.x() - 0.5 * box_px)), static_cast<int>(std::lround(uv.y() - 0.5 * box_px))};
}

float median(std::vector<float>& values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

// ---- PatchTracker: designation and re-acquisition ----

bool PatchTracker::boxInside(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv, int box_px) {
  const cv::Point c = boxCorner(uv, box_px);
  return c.x >= 0 && c.y >= 0 && c.x + box_px <= static_cast<int>(image.getWidth()) &&
         c.y + box_px <= static_cast<int>(image.getHeight());
}

void PatchTracker::designate(const Designation& designation) {
  pending_ = designation;
  requested_box_px_ = designation.box_px;
  tracking_ = false;
}

int PatchTracker::texturedBox(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv) {
  constexpr int kMarginPx = 4;  // beyond the largest box: the smoothing's and derivative's support
  int largest = requested_box_px_;
  for (int b = requested_box_px_; b <= options_.max_box_px && boxInside(image, uv, b); b = (b * 5 + 3) / 4) largest = b;
  if (largest == requested_box_px_) return largest;
  // The structure tensor's entries (du^2, dv^2, du dv) once over the largest box, then their
  // sums over each candidate box from integral images.
  const cv::Mat frame = asMat(image);
  const cv::Point outer = boxCorner(uv, largest) - cv::Point(kMarginPx, kMarginPx);
  const cv::Rect region = cv::Rect(outer, cv::Size(largest + 2 * kMarginPx, largest + 2 * kMarginPx)) &
                          cv::Rect(0, 0, frame.cols, frame.rows);
  cv::GaussianBlur(frame(region), smoothed_, cv::Size(0, 0), 1.0);
  cv::Sobel(smoothed_, du_, CV_32F, 1, 0, 1, 0.5);  // central differences [grey / px]
  cv::Sobel(smoothed_, dv_, CV_32F, 0, 1, 1, 0.5);
  const cv::Mat products[3] = {du_.mul(du_), dv_.mul(dv_), du_.mul(dv_)};
  cv::merge(products, 3, tensor_);
  cv::integral(tensor_, tensor_sums_, CV_64F);
  for (int b = requested_box_px_; b <= largest; b = (b * 5 + 3) / 4) {
    const cv::Point c = boxCorner(uv, b) - region.tl();
    const cv::Vec3d s = tensor_sums_.at<cv::Vec3d>(c.y + b, c.x + b) - tensor_sums_.at<cv::Vec3d>(c.y, c.x + b) -
                        tensor_sums_.at<cv::Vec3d>(c.y + b, c.x) + tensor_sums_.at<cv::Vec3d>(c.y, c.x);
    const double half_trace = 0.5 * (s[0] + s[1]);
    const double smaller_eigenvalue = half_trace - std::hypot(0.5 * (s[0] - s[1]), s[2]);
    if (smaller_eigenvalue >= options_.min_texture * b * b) return b;
  }
  return largest;
}

bool PatchTracker::glareInBox(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv, int box_px) {
  // The box and half its side around it: a glare's halo (its smooth fall-off to the
  // background, 30-50 px wide) reaches that far into the box from a saturated edge outside it.
  const int side = 2 * box_px;
  const cv::Point c = boxCorner(uv, side);
  const cv::Rect window = cv::Rect(c.x, c.y, side, side) &
                          cv::Rect(0, 0, static_cast<int>(image.getWidth()), static_cast<int>(image.getHeight()));
  const double limit = options_.max_glare_fraction * window.area();
  const cv::Mat frame = asMat(image);
  cv::compare(frame, options_.saturated_grey, saturated_, cv::CMP_GE);  // 255 where saturated
  if (cv::countNonZero(saturated_(window)) <= limit) return false;
  // Only a saturated region larger than the box is a glare: a distant lamp's spot beside the
  // marker (fig. 20's light behind its waypoint, ~900 px) is a feature of the scene like any
  // other, with no halo to speak of; a light near the tip saturates 15-60 % of the frame.
  const int regions = cv::connectedComponentsWithStats(saturated_, labels_, region_stats_, region_centroids_, 8, CV_32S);
  int glare = 0;
  for (int v = window.y; v < window.y + window.height; ++v) {
    const int* row = labels_.ptr<int>(v);
    for (int u = window.x; u < window.x + window.width; ++u) {
      const int label = row[u];
      if (label > 0 && label < regions && region_stats_.at<int>(label, cv::CC_STAT_AREA) >= box_px * box_px) ++glare;
    }
  }
  return glare > limit;
}

bool PatchTracker::acquire(const vpImage<unsigned char>& image, const Designation& at) {
  tracking_ = boxInside(image, at.uv_px, at.box_px) && start(image, at);
  if (tracking_) ++acquisitions_;
  return tracking_;
}

std::optional<TrackedPoint> PatchTracker::track(const vpImage<unsigned char>& image) {
  if (pending_) {
    Designation d = *pending_;
    pending_.reset();
    designation_.reset();
    if (!boxInside(image, d.uv_px, d.box_px)) return std::nullopt;  // nothing to keep
    d.box_px = texturedBox(image, d.uv_px);
    // Refused, nothing kept: a designation once the glare has cleared is taken.
    if (glareInBox(image, d.uv_px, d.box_px)) return std::nullopt;
    const cv::Point corner = boxCorner(d.uv_px, d.box_px);
    asMat(image)(cv::Rect(corner.x, corner.y, d.box_px, d.box_px)).copyTo(reference_);
    reference_offset_px_ = d.uv_px - Eigen::Vector2d(corner.x, corner.y);
    designation_ = d;
    if (!acquire(image, d)) return std::nullopt;
    return TrackedPoint{d.uv_px, 1.0};
  }
  if (tracking_) {
    if (std::optional<TrackedPoint> p = follow(image)) return p;
    tracking_ = false;
    return std::nullopt;  // the frame that lost it reports the loss
  }
  if (!designation_) return std::nullopt;
  const std::optional<Eigen::Vector2d> found = findReference(image);
  if (!found) return std::nullopt;
  Designation again = *designation_;
  again.uv_px = *found;
  // Normalised cross-correlation ignores gain and offset: a glare's smooth fall-off can match
  // a shaded marker's patch (0.8 and more, 200 px from the marker, run 0005's scene).
  if (!boxInside(image, again.uv_px, again.box_px) || glareInBox(image, again.uv_px, again.box_px)) return std::nullopt;
  if (!acquire(image, again)) return std::nullopt;
  return TrackedPoint{*found, 1.0};
}

std::optional<Eigen::Vector2d> PatchTracker::findReference(const vpImage<unsigned char>& image) {
  const cv::Mat frame = asMat(image);
  if (frame.cols < reference_.cols || frame.rows < reference_.rows) return std::nullopt;
  cv::matchTemplate(frame, reference_, scores_, cv::TM_CCOEFF_NORMED);
  double best = 0.0;
  cv::Point at;
  cv::minMaxLoc(scores_, nullptr, &best, nullptr, &at);
  if (!(best >= options_.min_match_score)) return std::nullopt;
  // A match is the lost feature only where nothing else in the frame matches about as well:
  // on ViSP's mire-2 the four small dots are alike, and a lost dot's patch re-acquired on
  // another 50-190 px away (scores within 0.02 of each other) as a position, not a loss.
  const cv::Rect around(at.x - reference_.cols / 2, at.y - reference_.rows / 2, reference_.cols, reference_.rows);
  scores_(around & cv::Rect(0, 0, scores_.cols, scores_.rows)).setTo(-1.0f);
  double second = 0.0;
  cv::minMaxLoc(scores_, nullptr, &second);
  if (second > best - kMinMatchLead) return std::nullopt;
  return Eigen::Vector2d(at.x, at.y) + reference_offset_px_;
}

double PatchTracker::similarity(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d corner = uv - reference_offset_px_;
  const cv::Point2f centre(float(corner.x() + 0.5 * (reference_.cols - 1)), float(corner.y() + 0.5 * (reference_.rows - 1)));
  cv::getRectSubPix(asMat(image), reference_.size(), centre, candidate_);
  cv::matchTemplate(candidate_, reference_, score_, cv::TM_CCOEFF_NORMED);
  return static_cast<double>(score_.at<float>(0, 0));
}

// ---- KLT ----

KltTracker::KltTracker(const FeatureTrackerOptions& options) : PatchTracker(options) {
  const KltOptions& o = options_.klt;
  klt_.setMaxFeatures(o.max_points);
  klt_.setWindowSize(o.window_px);
  klt_.setPyramidLevels(o.pyramid_levels);
  klt_.setQuality(o.quality);
  klt_.setMinDistance(o.min_distance_px);
  klt_.setHarrisFreeParameter(0.04);
  klt_.setBlockSize(7);
  klt_.setUseHarris(1);
  start_points_.reserve(static_cast<std::size_t>(o.max_points));
  du_.reserve(static_cast<std::size_t>(o.max_points));
  dv_.reserve(static_cast<std::size_t>(o.max_points));
}

bool KltTracker::start(const vpImage<unsigned char>& image, const Designation& at) {
  const cv::Mat frame = asMat(image);
  mask_.create(frame.size(), CV_8UC1);
  mask_.setTo(0);
  const cv::Point corner = boxCorner(at.uv_px, at.box_px);
  mask_(cv::Rect(corner.x, corner.y, at.box_px, at.box_px)).setTo(255);
  klt_.initTracking(frame, mask_);
  start_count_ = klt_.getNbFeatures();
  if (start_count_ < options_.klt.min_points) return false;
  start_points_.assign(static_cast<std::size_t>(start_count_), cv::Point2f());
  for (int k = 0; k < start_count_; ++k) {
    long id = 0;
    float x = 0, y = 0;
    klt_.getFeature(k, id, x, y);
    if (id < 0 || id >= start_count_) return false;  // ids are 0..n-1 after initTracking
    start_points_[static_cast<std::size_t>(id)] = cv::Point2f(x, y);
  }
  start_uv_px_ = at.uv_px;
  return true;
}

std::optional<TrackedPoint> KltTracker::follow(const vpImage<unsigned char>& image) {
  klt_.track(asMat(image));  // drops the points it loses
  const int n = klt_.getNbFeatures();
  const double fraction = start_count_ > 0 ? static_cast<double>(n) / start_count_ : 0.0;
  if (n < options_.klt.min_points || fraction < options_.klt.min_points_fraction) return std::nullopt;
  du_.clear();
  dv_.clear();
  for (int k = 0; k < n; ++k) {
    long id = 0;
    float x = 0, y = 0;
    klt_.getFeature(k, id, x, y);
    if (id < 0 || id >= static_cast<long>(start_points_.size())) continue;
    du_.push_back(x - start_points_[static_cast<std::size_t>(id)].x);
    dv_.push_back(y - start_points_[static_cast<std::size_t>(id)].y);
  }
  if (du_.empty()) return std::nullopt;
  const Eigen::Vector2d uv = start_uv_px_ + Eigen::Vector2d(median(du_), median(dv_));
  if (!boxInside(image, uv, options_.klt.window_px)) return std::nullopt;  // left the image
  // Points can stay put on what now covers the target: check its appearance too.
  if (!(similarity(image, uv) >= options_.klt.min_patch_score)) return std::nullopt;
  return TrackedPoint{uv, std::min(1.0, fraction)};
}

// ---- template (SSD, inverse compositional, translation) ----

TemplateTracker::Reference::Reference(const TemplateOptions& options) : tracker_(&warp_) {
  tracker_.setSampling(1, 1);
  tracker_.setLambda(0.001);
  tracker_.setIterationMax(static_cast<unsigned>(options.max_iterations));
  tracker_.setPyramidal(static_cast<unsigned>(options.pyramid_levels), 0);
}

bool TemplateTracker::Reference::take(const vpImage<unsigned char>& image, const Designation& at) {
  const cv::Point c = boxCorner(at.uv_px, at.box_px);
  const double u0 = c.x, v0 = c.y, u1 = c.x + at.box_px - 1, v1 = c.y + at.box_px - 1;
  // Two triangles covering the box; vpImagePoint is (i = v, j = u).
  const std::vector<vpImagePoint> corners{{v0, u0}, {v0, u1}, {v1, u1}, {v0, u0}, {v1, u1}, {v1, u0}};
  taken_ = false;  // ViSP's tracker holds no zone from here until initFromPoints succeeds
  try {
    tracker_.resetTracker();
    tracker_.initFromPoints(image, corners, false);
  } catch (const vpException&) {
    return false;  // the box and patch stay those of the last reference: residual() compares one size
  }
  taken_ = true;
  start_uv_px_ = at.uv_px;
  box_px_ = at.box_px;
  cv::getRectSubPix(asMat(image), cv::Size(box_px_, box_px_), cv::Point2f(float(at.uv_px.x()), float(at.uv_px.y())),
                    patch_f_, CV_32F);
  return true;
}

std::optional<Eigen::Vector2d> TemplateTracker::Reference::align(const vpImage<unsigned char>& image,
                                                                 const Eigen::Vector2d& guess) {
  if (!taken_) return std::nullopt;
  vpColVector p(2);
  p[0] = guess.x() - start_uv_px_.x();
  p[1] = guess.y() - start_uv_px_.y();
  tracker_.setp(p);
  try {
    tracker_.track(image);
  } catch (const vpException&) {
    return std::nullopt;
  }
  const vpColVector q = tracker_.getp();  // translation (u, v) of the box since take()
  const Eigen::Vector2d uv = start_uv_px_ + Eigen::Vector2d(q[0], q[1]);
  if (!uv.allFinite()) return std::nullopt;
  return uv;
}

double TemplateTracker::Reference::residual(const vpImage<unsigned char>& image, const Eigen::Vector2d& uv) {
  cv::getRectSubPix(asMat(image), cv::Size(box_px_, box_px_), cv::Point2f(float(uv.x()), float(uv.y())), tracked_f_,
                    CV_32F);
  return cv::norm(patch_f_, tracked_f_, cv::NORM_L2) / box_px_;  // RMS over box_px^2 pixels
}

namespace {
constexpr double kRetakeAfterCorrectionPx = 1.0;  // a larger drift correction re-takes the latest reference
}  // namespace

TemplateTracker::TemplateTracker(const FeatureTrackerOptions& options)
    : PatchTracker(options), current_(options_.templ), acquired_(options_.templ) {}

bool TemplateTracker::start(const vpImage<unsigned char>& image, const Designation& at) {
  if (!current_.take(image, at) || !acquired_.take(image, at)) return false;
  uv_px_ = at.uv_px;
  return true;
}

std::optional<TrackedPoint> TemplateTracker::follow(const vpImage<unsigned char>& image) {
  const std::optional<Eigen::Vector2d> tracked_uv = current_.align(image, uv_px_);
  if (!tracked_uv || !boxInside(image, *tracked_uv, current_.box())) return std::nullopt;
  // Moved by more than its box in a frame: the alignment left the patch's basin (a glare that
  // swept over the target in one frame threw the Gauss-Newton steps 260 px off, run 0005).
  if ((*tracked_uv - uv_px_).norm() > current_.box()) return std::nullopt;
  const std::optional<Eigen::Vector2d> anchored_uv = anchor(image, *tracked_uv);
  uv_px_ = anchored_uv ? *anchored_uv : *tracked_uv;
  last_residual_ = current_.residual(image, uv_px_);
  if (!(last_residual_ <= options_.templ.max_residual_grey)) return std::nullopt;
  const TrackedPoint tracked{uv_px_, std::clamp(1.0 - last_residual_ / options_.templ.max_residual_grey, 0.0, 1.0)};
  if (last_residual_ > options_.templ.update_residual_grey) {
    ++reference_updates_;
    if (!current_.take(image, Designation{uv_px_, texturedBox(image, uv_px_)})) return std::nullopt;
  }
  return tracked;
}

std::optional<Eigen::Vector2d> TemplateTracker::anchor(const vpImage<unsigned char>& image,
                                                       const Eigen::Vector2d& tracked_uv) {
  const std::optional<Eigen::Vector2d> uv = acquired_.align(image, tracked_uv);
  if (!uv || (*uv - tracked_uv).norm() > options_.templ.anchor_agreement_px || !boxInside(image, *uv, acquired_.box()) ||
      !(acquired_.residual(image, *uv) <= options_.templ.update_residual_grey)) {
    return std::nullopt;
  }
  if ((*uv - tracked_uv).norm() > kRetakeAfterCorrectionPx) {
    ++reference_updates_;
    if (!current_.take(image, Designation{*uv, texturedBox(image, *uv)})) return std::nullopt;
  }
  return uv;
}

}  // namespace vine::visp
