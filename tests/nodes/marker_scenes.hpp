#pragma once
// Frames for the tracker tests of coloured markers: the simulator's rendering (shading, camera
// noise) of uniformly coloured marker spheres placed in the tip camera's frame of a shipped
// scenario's start, the camera possibly shifted, in grey as the tracker node converts a BGR
// frame (ITU-R BT.601, lcm_frame_source.cpp). A marker 10 cm from the tip fills a disc of
// about 100 px without any texture inside: what `vine evaluate`'s marker targets look like.
// A "marker" with an intensity is a light target (a lamp) instead, with its glare.
#include <visp3/core/vpImage.h>

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vine/sim/renderer.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/sim/simulator.hpp"
#include "vine/visp/colour_key.hpp"

namespace vine::testing {

class MarkerScene {
 public:
  struct Marker {
    Eigen::Vector3d p_CameraMarker_Camera;  // the sphere's centre at the unshifted camera [m]
    double radius_m = 0.025;
    sim::Rgb rgb;
    double intensity = 0.0;  // > 0: a light (a lamp of this peak radiance, radius_m) instead of a sphere
  };

  explicit MarkerScene(const std::vector<Marker>& markers, const std::string& scenario = "fig19_grow_to_light.yaml")
      : scenario_(sim::loadScenarioYaml(std::string(VINE_SOURCE_DIR) + "/config/scenarios/" + scenario)),
        camera_(scenario_.camera) {
    scenario_.scene.boxes.clear();  // the room (floor, walls) without furniture, as `vine evaluate` draws it
    const sim::GroundTruth truth = sim::Simulator(scenario_).groundTruth();
    R_BaseCamera_ = truth.R_BaseCamera;
    p_BaseCamera_Base_ = truth.p_BaseCamera_Base;
    std::vector<sim::TargetSpec> targets;
    for (const Marker& m : markers) {
      sim::TargetSpec t;
      t.name = "marker_" + std::to_string(targets.size());
      t.kind = m.intensity > 0.0 ? sim::TargetKind::kLight : sim::TargetKind::kMarker;
      t.position_m = p_BaseCamera_Base_ + R_BaseCamera_ * m.p_CameraMarker_Camera;
      t.marker.position_m = t.light.position_m = t.position_m;
      t.marker.radius_m = t.light.radius_m = m.radius_m;
      t.marker.rgb = t.light.rgb = m.rgb;
      t.light.intensity = m.intensity;
      targets.push_back(t);
      centres_Base_.push_back(t.position_m);
    }
    renderer_ = std::make_unique<sim::Renderer>(camera_, sim::makeRenderScene(scenario_.scene, targets, scenario_.base_pose),
                                                scenario_.noise, 20261217);
  }

  /// A frame (new camera noise each call) from the camera shifted by shift_Camera [m] and
  /// turned by the rotation vector turn_Camera [rad] (both in the unmoved camera's frame).
  void render(const Eigen::Vector3d& shift_Camera, vpImage<unsigned char>& grey,
              const Eigen::Vector3d& turn_Camera = Eigen::Vector3d::Zero()) {
    renderer_->render(R_BaseCamera_ * turn(turn_Camera), p_BaseCamera_Base_ + R_BaseCamera_ * shift_Camera, noise_, bgr_);
    grey.resize(camera_.intrinsics().height, camera_.intrinsics().width);
    for (std::size_t k = 0; k < grey.getSize(); ++k) {
      const std::uint8_t* p = &bgr_[3 * k];
      grey.bitmap[k] = static_cast<unsigned char>(visp::greyOfBgr(p[0], p[1], p[2]));
    }
  }

  /// The last render() in colour (8-bit BGR; a header on the scene's buffer).
  cv::Mat bgr() {
    return cv::Mat(static_cast<int>(camera_.intrinsics().height), static_cast<int>(camera_.intrinsics().width), CV_8UC3,
                   bgr_.data());
  }

  /// Where marker i's centre projects from the camera shifted and turned as in render().
  Eigen::Vector2d pixel(std::size_t i, const Eigen::Vector3d& shift_Camera = Eigen::Vector3d::Zero(),
                        const Eigen::Vector3d& turn_Camera = Eigen::Vector3d::Zero()) const {
    Eigen::Vector2d uv;
    camera_.project(turn(turn_Camera).transpose() * (R_BaseCamera_.transpose() * (centres_Base_[i] - p_BaseCamera_Base_) - shift_Camera), uv);
    return uv;
  }

 private:
  static Eigen::Matrix3d turn(const Eigen::Vector3d& rotation_vector) {
    const double angle = rotation_vector.norm();
    if (angle == 0.0) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(angle, rotation_vector / angle).toRotationMatrix();
  }

  sim::Scenario scenario_;
  visp::FisheyeCamera camera_;
  Eigen::Matrix3d R_BaseCamera_;
  Eigen::Vector3d p_BaseCamera_Base_;
  std::vector<Eigen::Vector3d> centres_Base_;
  std::unique_ptr<sim::Renderer> renderer_;
  sim::RandomStream noise_{20261217, sim::StreamId::kCamera};
  std::vector<std::uint8_t> bgr_;
};

}  // namespace vine::testing
