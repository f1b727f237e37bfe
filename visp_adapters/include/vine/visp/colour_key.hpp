#pragma once
// A colour key for the patch trackers (KLT, template): the designated marker's chromaticity,
// sampled at the click, turns each colour frame into a grey image that keeps only what has
// that colour. A grey tracker sees shading and outlines, not colour: a red marker reached
// just before and still in view beside a green one designated next has an outline whose
// contrast dominates the green one's patch, and the track slid onto it (vine evaluate 0001,
// 0140, 0178, 0197). Keyed, the red marker and the floor are black and only the green disc
// is left. A light's glare is colourless, so black too: where it washes out part of the
// marker, the keyed image holds the rest, and no edge there moves with the light. The patch
// trackers' glare checks (which look for saturated pixels) then find none, and a marker
// designated beside a light's glare is taken at once (0047, 0104: refused on grey, they
// left the view before a click found them clear of the glare).
//
//   chromaticity  (r, g) = (R, G) / (R + G + B): independent of the shading's brightness
//   keyed grey    grey * max(0, 1 - (d / tolerance)^2), d the chromaticity distance to the
//                 key; 0 where grey >= saturated_grey (glare) or R + G + B < min_sum (too
//                 dark for a colour)
// A designation without colour (white, grey, black: chromaticity within min_chroma of
// neutral) or on a glare gives no key, and the tracker keeps the plain grey (and its glare
// check: the operator clicks again once the glare has cleared, or on the marker's coloured part).
#include <visp3/core/vpImage.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

namespace vine::visp {

/// Grey from 8-bit B, G, R: BT.601 weights in 1/256 (every BGR-to-grey conversion in Vine).
inline int greyOfBgr(int b, int g, int r) { return (29 * b + 150 * g + 77 * r) >> 8; }

struct ColourKeyOptions {
  double min_chroma = 0.08;   // chromaticity distance from neutral (1/3, 1/3) for a key
  double tolerance = 0.12;    // chromaticity distance at which the keyed weight reaches 0
  // R + G + B below this: too dark for a colour (camera noise). A red marker in a dim room
  // (ambient 0.15 of the wide family) sums 33-50 inside its disc.
  int min_sum = 24;
  int saturated_grey = 250;   // grey at or above: black (a light's glare; no key sampled there)
  int sample_half_px = 2;     // the key is the median over a (2 h + 1)^2 square at the click
  void validate() const;      // vine::InvalidInput naming the field
};

struct ColourKey {
  Eigen::Vector2d chroma_rg = Eigen::Vector2d::Zero();
};

/// The key at uv_px of a BGR frame (8-bit, 3 channels): the median chromaticity of the
/// (2 sample_half_px + 1)^2 square there, over its pixels neither too dark nor saturated
/// (more than half of them must be); nullopt where that is colourless (a white or grey
/// object, or the part of a marker a light's glare washes out), or the square is mostly dark,
/// saturated or outside the frame. Only the click: a box around it can hold another marker,
/// whose colour would be the key of a false lock.
std::optional<ColourKey> sampleColourKey(const cv::Mat& bgr, const Eigen::Vector2d& uv_px, const ColourKeyOptions& options);

/// True when no colourless pixel (a wall, the floor, a light's halo) can be in the key's
/// mask: the key's chromaticity is farther than tolerance from neutral. A marker sampled
/// where a light's glare washes it is not: in vine evaluate's wide run 0022 a green marker
/// (g 0.71) sampled at the glare's edge keyed (0.28, 0.41), 0.10 from neutral, and its mask
/// held 25 000 pixels of walls and floor.
bool separatesFromColourless(const ColourKey& key, const ColourKeyOptions& options);

/// The keyed grey image of a BGR frame (out resized and reused).
void keyedGrey(const cv::Mat& bgr, const ColourKey& key, const ColourKeyOptions& options, vpImage<unsigned char>& out);

/// The key's mask of a BGR frame for the colour tracker: the frame averaged over 5 x 5
/// pixels (into averaged_bgr, reused), 255 wherever that has a keyed weight (chromaticity
/// within tolerance of the key, neither glare nor too dark), else 0, then opened with a
/// 3 x 3 square (specks of noise in the key's colour removed).
void keyedMask(const cv::Mat& bgr, const ColourKey& key, const ColourKeyOptions& options, cv::Mat& averaged_bgr,
               vpImage<unsigned char>& out);

}  // namespace vine::visp
