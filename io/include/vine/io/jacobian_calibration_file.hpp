#pragma once
// The start-up image-Jacobian calibration on disk (YAML), so that it can be reused with its
// conditions. Schema (every key required except gravity_camera):
//
//   format: vine.jacobian_calibration.v1
//   utime_us: 1700000000000000        # when it finished
//   alpha: 1.0                        # growth at calibration
//   pressures_kpa: [0, 0, 0]          # the base set-point (straight)
//   image_jacobian_per_kpa:           # J_hat (Eqs. 45-47), beta = 0, rows x and y of s
//     x: [j11, j12, j13]
//     y: [j21, j22, j23]
//   s0: [x0, y0]                      # the feature at the base level (normalised)
//   feature_noise: 0.001              # per-frame feature noise (normalised)
//   delta_kpa: 0.5
//   strokes_per_spam: 2
//   gravity_camera: [gx, gy, gz]      # optional: the IMU at the end (the beta = 0 reference)
//
// Numbers are written with round-trip precision. Errors name the file, the line and the key.
#include <string>

#include "vine/servo/jacobian_calibration.hpp"

namespace vine::io {

servo::JacobianCalibrationRecord parseJacobianCalibration(const std::string& text,
                                                          const std::string& source_name);
servo::JacobianCalibrationRecord loadJacobianCalibration(const std::string& path);

/// Also checks the record (servo::fromRecord), so a loaded file is always usable.
servo::CalibratedJacobian loadCalibratedJacobian(const std::string& path);

std::string jacobianCalibrationYamlText(const servo::JacobianCalibrationRecord& record);

/// Atomic write (temporary file + rename).
void writeJacobianCalibration(const servo::JacobianCalibrationRecord& record,
                              const std::string& path);

}  // namespace vine::io
