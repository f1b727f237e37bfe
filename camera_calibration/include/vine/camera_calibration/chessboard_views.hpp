#pragma once
// Where `vine camera synthesize` puts the chessboard: poses that spread the board over the
// whole fisheye field (the calibration needs corners out to the edge of the image), and the
// sensor noise added to each rendered view. Deterministic for a seed on every platform
// (sim::RandomStream, not std::*_distribution: sim/random.hpp says why).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "vine/sim/chessboard_view.hpp"
#include "vine/visp/fisheye_camera.hpp"
#include "vine/sim/random.hpp"

namespace vine::camcal {

/// The board frame in the camera frame: p_Camera = R_CameraBoard p_Board + p_CameraBoard_Camera.
struct BoardPose {
  Eigen::Matrix3d R_CameraBoard;
  Eigen::Vector3d p_CameraBoard_Camera;
};

/// Whether the whole board (its margin included, edges sampled) lies in the image, 4 px in.
bool boardInImage(const visp::FisheyeCamera& camera, const sim::Chessboard& board, const BoardPose& pose);

/// View i of n: the board's centre spread over the field (equal area out to `max_angle_deg`
/// off the axis, golden-angle azimuths), facing the camera within 40 degrees, turned in its
/// plane, at 0.6-1.1 board widths; pulled toward the axis until the whole board is in the
/// image. Throws vine::InvalidInput when no pose keeps the board in the image.
BoardPose chessboardViewPose(int i, int n, double max_angle_deg, const visp::FisheyeCamera& camera,
                             const sim::Chessboard& board, sim::RandomStream& rng);

/// Adds N(0, noise_dn^2) to each grey level, rounded and clamped to 0..255.
void addPixelNoise(std::vector<std::uint8_t>& grey, double noise_dn, sim::RandomStream& rng);

}  // namespace vine::camcal
