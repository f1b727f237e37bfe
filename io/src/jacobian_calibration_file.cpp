#include "vine/io/jacobian_calibration_file.hpp"

#include "vine/io/csv.hpp"
#include "vine/io/yaml_archive.hpp"

namespace vine::servo {

// The file's description (schema in jacobian_calibration_file.hpp): every key required but
// gravity_camera.
template <typename Archive>
void describe(Archive& a, JacobianCalibrationRecord& r) {
  a.field("format", io::Constant{"vine.jacobian_calibration.v1"});
  a.field("utime_us", r.utime_us);
  a.field("alpha", r.alpha);
  a.field("pressures_kpa", r.pressures_kpa);
  a.field("image_jacobian_per_kpa", io::group([&](auto& jacobian) {
            jacobian.field("x", r.image_jacobian_x_per_kpa);
            jacobian.field("y", r.image_jacobian_y_per_kpa);
          }));
  a.field("s0", r.s0);
  a.field("feature_noise", r.feature_noise);
  a.field("delta_kpa", r.delta_kpa);
  a.field("strokes_per_spam", r.strokes_per_spam);
  a.field("gravity_camera", io::flagged(r.gravity_camera, r.has_gravity));
}

}  // namespace vine::servo

namespace vine::io {

servo::JacobianCalibrationRecord parseJacobianCalibration(const std::string& text,
                                                          const std::string& source_name) {
  YamlDocument document = YamlDocument::parse(text, source_name);
  const auto record = readYaml<servo::JacobianCalibrationRecord>(document, Presence::kRequired);
  document.validateWithLines([&] { servo::fromRecord(record); });
  return record;
}

servo::JacobianCalibrationRecord loadJacobianCalibration(const std::string& path) {
  return parseJacobianCalibration(readTextFile(path), path);
}

servo::CalibratedJacobian loadCalibratedJacobian(const std::string& path) {
  return servo::fromRecord(loadJacobianCalibration(path));
}

std::string jacobianCalibrationYamlText(const servo::JacobianCalibrationRecord& record) {
  return "# Vine start-up image-Jacobian calibration (Eqs. 45-47); see "
         "io/include/vine/io/jacobian_calibration_file.hpp\n" +
         yamlText(record);
}

void writeJacobianCalibration(const servo::JacobianCalibrationRecord& record,
                              const std::string& path) {
  writeTextFileAtomically(path, jacobianCalibrationYamlText(record));
}

}  // namespace vine::io
