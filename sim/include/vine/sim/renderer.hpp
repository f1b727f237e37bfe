#pragma once
// Tip-camera renderer: per-pixel ray casting through the fisheye model.
//
// Every pixel's ray is unprojected once, at construction, with ViSP's Kannala-Brandt model
// (FisheyeCamera::unproject), so a 3-D point appears exactly where vpMeterPixelConversion
// puts it, over the whole fisheye field. Each frame, the scene is moved into the camera
// frame (a few dozen numbers per primitive) and every ray is intersected with it: the
// nearest surface wins (depth-correct occlusion), then it is shaded; point lights add a
// Gaussian blob (in angle) wherever nothing nearer hides them. Then exposure, shot and read
// noise, and 8-bit BGR output (camera_image_t's channel order).
//
// Speed: the image is cut into 16x16 tiles whose rays are stored together (structure of
// arrays) with a bounding cone; a primitive is tested only on the tiles whose cone meets its
// bounding sphere; the per-tile loops are branch-free so that the compiler vectorises them
// (with AVX-512 and AVX2 clones, chosen at load time). Nothing is allocated per frame;
// the per-pixel rays are computed once per camera model and shared.
//
// Camera effects (camera_effects.hpp: motion blur, rolling shutter, vignetting,
// auto-exposure, JPEG), fixed at construction, apply to render(poses, frame_us, ...), which
// takes the camera's pose over the frame from a CameraPoseHistory (the simulator records one
// pose per physics tick). Motion blur renders N sub-exposure poses and averages their
// radiance before noise (N times the work); a rolling shutter renders with tiles of one row
// (256 x 1) so that every tile has one exposure time, and moves the scene into the camera
// frame once per row and sample. Vignetting is a per-pixel gain on the radiance, computed
// once; auto-exposure scales the exposure by its gain and measures each frame's mean; JPEG
// encodes and decodes the finished frame (jpeg_round_trip.hpp). Every buffer is sized at
// construction. render(R, p, ...) is the ideal camera at one instant, without effects.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "vine/visp/fisheye_camera.hpp"
#include "vine/sim/camera_effects.hpp"
#include "vine/sim/camera_pose_history.hpp"
#include "vine/sim/random.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::sim {

/// The scene in the base frame, ready to render (see makeRenderScene).
struct RenderScene {
  struct Plane {
    Eigen::Vector3d point, normal, axis1, axis2;
    double half1, half2;
    Rgb rgb, checker_rgb;
    double checker_m;
  };
  struct Box {
    Eigen::Vector3d center;
    Eigen::Matrix3d R_BaseBox;
    Eigen::Vector3d half_size;
    Rgb rgb;
  };
  struct Sphere {
    Eigen::Vector3d center;
    double radius;
    Rgb rgb;
    bool hidden = false;  // not rendered, hides nothing (a hidden target)
  };
  struct Tunnel {
    Eigen::Vector3d start, axis;  // unit axis
    double length, radius, ring_m;
    Rgb rgb, inner_rgb;
  };
  struct Light {
    Eigen::Vector3d position;
    double radius, intensity;
    Rgb rgb;
    bool hidden = false;
  };
  /// Which primitive shows scenario target i: lights[index] or spheres[index].
  struct TargetPrimitive {
    enum class Kind { kLight, kSphere, kNone } kind;  // kNone: a point of the scene (nothing drawn)
    std::size_t index;  // into lights or spheres
  };
  std::vector<Plane> planes;
  std::vector<Box> boxes;
  std::vector<Sphere> spheres;
  std::vector<Tunnel> tunnels;
  std::vector<Light> lights;
  std::vector<TargetPrimitive> targets;
  double ambient = 0.45, sun = 0.55;
  Eigen::Vector3d sun_direction_Base = -Eigen::Vector3d::UnitZ();  // where sunlight travels
  Rgb background;
  double blob_sigma_px = 1.2;
};

/// The scenario's scene (World) and its targets (Base: lights or marker spheres) in Base.
RenderScene makeRenderScene(const SceneSpec& scene, const std::vector<TargetSpec>& targets,
                            const BasePose& base_pose);

class Renderer {
 public:
  static constexpr int kTileSize = 16;
  static constexpr int kTilePixels = kTileSize * kTileSize;

  /// Throws vine::ConfigError naming the camera_effects key of effects out of range.
  Renderer(const visp::FisheyeCamera& camera, RenderScene scene, const NoiseOptions& noise,
           std::uint64_t noise_table_seed, const CameraEffects& effects = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders the view of a camera at p_BaseCamera_Base with orientation R_BaseCamera into
  /// `bgr` (width * height * 3 bytes, resized once), without camera effects. `noise` draws
  /// the per-frame offsets.
  void render(const Eigen::Matrix3d& R_BaseCamera, const Eigen::Vector3d& p_BaseCamera_Base,
              RandomStream& noise, std::vector<std::uint8_t>& bgr);

  /// Renders the frame whose readout ends at frame_us with the camera effects, the camera
  /// posed as `poses` says at each row's sub-exposure times (camera_effects.hpp). Frames are
  /// rendered in time order (auto-exposure steps from one to the next). With every effect
  /// off it is render(R, p) of poses.at(frame_us), bit for bit.
  void render(const CameraPoseHistory& poses, std::int64_t frame_us, RandomStream& noise,
              std::vector<std::uint8_t>& bgr);
  /// Auto-exposure's gain on the camera's exposure for the latest frame (1 without it).
  double exposureGain() const;
  const CameraEffects& effects() const;

  /// Distance along the ray from origin_Base in direction_Base (unit) to the first surface
  /// (lights are not surfaces); infinity if none. Same intersection code as render().
  double castRay(const Eigen::Vector3d& origin_Base, const Eigen::Vector3d& direction_Base);

  const visp::FisheyeCamera& camera() const { return camera_; }
  const RenderScene& scene() const { return scene_; }
  /// Hides (or shows again) scenario target `index` from the next render() and castRay().
  void setTargetHidden(std::size_t index, bool hidden);
  /// Pixels whose ray lies within the field of view.
  std::size_t validPixelCount() const;

  struct Impl;  // tile data, per-frame geometry and kernels (renderer.cpp)

 private:
  void setUpEffects(const CameraEffects& effects);

  visp::FisheyeCamera camera_;
  RenderScene scene_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vine::sim
