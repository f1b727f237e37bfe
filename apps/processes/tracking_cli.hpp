#pragma once
// The camera and tracker options that vine-tracker and vine-servo share (--source,
// --tracker, --designate, --box, --fps, --display, --min-grey, --no-colour-key), and building a TrackerNode
// from them. docs/tracker_and_servo.md describes them.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "vine/demand.hpp"
#include "vine/io/numbers.hpp"
#include "vine/nodes/tracker_node.hpp"

namespace vine::app {

struct TrackingCli {
  std::string source = "lcm";
  std::string tracker = "dot";
  std::string designate;  // "U,V" in pixels
  int box_px = 48;
  int target_id = 0;
  double fps = 0.0;
  int min_grey = 200;
  bool display = false;
  bool colour_key = true;  // klt, template on colour frames: track the designated pixel's colour
  visp::V4l2Options v4l2;  // v4l2: sources (size from the camera file)
};

inline void addTrackingOptions(CLI::App& cli, TrackingCli& t, const std::string& source_help) {
  cli.add_option("--source", t.source, source_help)->capture_default_str();
  cli.add_option("--tracker", t.tracker, "dot (vpDot2: a light), klt (vpKltOpencv), template (SSD) or colour (the centre "
                 "of the connected region of the designated pixel's colour: a coloured marker; needs colour frames)")
      ->capture_default_str();
  cli.add_option("--designate", t.designate, "Track the object at pixel U,V (klt, template; dot: the light near it)");
  cli.add_option("--box", t.box_px, "Side of the designated box [px]")->capture_default_str();
  cli.add_option("--target-id", t.target_id, "Target id of the features")->capture_default_str();
  cli.add_option("--fps", t.fps, "Frame rate of a file source (0: the video's own; images: 30)")->capture_default_str();
  cli.add_option("--min-grey", t.min_grey, "dot: acquisition threshold (1-255)")->capture_default_str();
  cli.add_flag("--display", t.display, "Show the camera in an X window (click: designate)");
  cli.add_flag("!--no-colour-key", t.colour_key,
               "klt, template: track the plain grey image, not the keyed image of the designated pixel's colour "
               "(docs/tracker_and_servo.md)");
  cli.add_option("--v4l2-input", t.v4l2.input, "v4l2: capture input index (set and read back)")->capture_default_str();
  cli.add_option("--v4l2-format", t.v4l2.pixel_format, "v4l2: pixel format YUYV or MJPG")->capture_default_str()
      ->check(CLI::IsMember({"YUYV", "MJPG"}));
  cli.add_option("--v4l2-fps", t.v4l2.fps, "v4l2: frame rate to set (refused if the driver gives another)")
      ->capture_default_str()->check(CLI::PositiveNumber);
}

/// "U,V" -> pixel; vine::InvalidInput naming --designate.
inline Eigen::Vector2d parsePixel(const std::string& text) {
  std::vector<std::string_view> fields;
  io::splitCsvLine(text, fields);
  const std::optional<double> u = fields.size() == 2 ? io::parseNumber(fields[0]) : std::nullopt;
  const std::optional<double> v = fields.size() == 2 ? io::parseNumber(fields[1]) : std::nullopt;
  if (!u || !v) throw InvalidInput("--designate: expected a pixel U,V, got '" + text + "'");
  return {*u, *v};
}

inline nodes::TrackerNodeOptions trackerOptions(const TrackingCli& t) {
  nodes::TrackerNodeOptions o;
  o.tracker.kind = visp::parseTrackerKind(t.tracker);
  o.tracker.blob.min_grey_level = t.min_grey;
  o.tracker.default_box_px = t.box_px;
  o.target_id = t.target_id;
  o.colour_key = t.colour_key;
  if (!t.designate.empty()) o.designation = visp::Designation{parsePixel(t.designate), t.box_px};
  o.tracker.validate();
  return o;
}

/// The tracker node on the chosen source (files and devices checked now; frames must be
/// image_width x image_height of the camera file).
inline std::unique_ptr<nodes::TrackerNode> makeTrackerNode(const TrackingCli& t, const vpCameraParameters& camera,
                                                          unsigned image_width, unsigned image_height,
                                                          bus::MessageBus& bus) {
  visp::FrameSourceOptions file;
  file.fps = t.fps;
  file.expected_width = image_width;
  file.expected_height = image_height;
  file.v4l2 = t.v4l2;
  const nodes::TrackerNodeOptions options = trackerOptions(t);
  const visp::SourceSpec source = visp::parseSourceSpec(t.source);
  if (options.tracker.kind == visp::TrackerKind::kColour && source.kind != visp::SourceSpec::Kind::kLcm) {
    throw InvalidInput("--tracker colour: needs colour frames, which only --source lcm gives (files and "
                       "devices are read as grey)");
  }
  return std::make_unique<nodes::TrackerNode>(options, camera, bus, nodes::openFrameSource(source, bus, file));
}

}  // namespace vine::app
