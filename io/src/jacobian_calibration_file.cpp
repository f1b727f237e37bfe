#include "vine/io/jacobian_calibration_file.hpp"

#include <vector>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/strict_yaml.hpp"

namespace vine::io {
namespace {

constexpr const char* kFormat = "vine.jacobian_calibration.v1";

template <std::size_t N>
std::array<double, N> fixedNumbers(StrictYamlMap& map, const std::string& key) {
  const std::vector<double> values = map.numbers(key, N);
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = values[i];
  return out;
}

template <std::size_t N>
void appendList(std::string& out, const std::array<double, N>& values) {
  out += '[';
  for (std::size_t i = 0; i < N; ++i) {
    if (i) out += ", ";
    appendNumber(out, values[i]);
  }
  out += ']';
}

servo::JacobianCalibrationRecord readRecord(YamlDocument& document) {
  StrictYamlMap top = StrictYamlMap::root(document);
  if (top.string("format") != kFormat) {
    top.fail(top.node()["format"], std::string("format: must be ") + kFormat);
  }
  servo::JacobianCalibrationRecord r;
  r.utime_us = top.integer("utime_us");
  r.alpha = top.number("alpha");
  r.pressures_kpa = fixedNumbers<3>(top, "pressures_kpa");
  StrictYamlMap jacobian = top.map("image_jacobian_per_kpa");
  r.image_jacobian_x_per_kpa = fixedNumbers<3>(jacobian, "x");
  r.image_jacobian_y_per_kpa = fixedNumbers<3>(jacobian, "y");
  jacobian.rejectUnknownKeys();
  r.s0 = fixedNumbers<2>(top, "s0");
  r.feature_noise = top.number("feature_noise");
  r.delta_kpa = top.number("delta_kpa");
  r.strokes_per_spam = static_cast<int>(top.integer("strokes_per_spam"));
  r.has_gravity = top.has("gravity_camera");
  if (r.has_gravity) r.gravity_camera = fixedNumbers<3>(top, "gravity_camera");
  top.rejectUnknownKeys();
  return r;
}

}  // namespace

servo::JacobianCalibrationRecord parseJacobianCalibration(const std::string& text,
                                                          const std::string& source_name) {
  YamlDocument document = YamlDocument::parse(text, source_name);
  const servo::JacobianCalibrationRecord record = readRecord(document);
  try {
    servo::fromRecord(record);
  } catch (const InvalidInput& e) {
    document.rethrowWithLocation(e);
  }
  return record;
}

servo::JacobianCalibrationRecord loadJacobianCalibration(const std::string& path) {
  return parseJacobianCalibration(readTextFile(path), path);
}

servo::CalibratedJacobian loadCalibratedJacobian(const std::string& path) {
  return servo::fromRecord(loadJacobianCalibration(path));
}

std::string jacobianCalibrationText(const servo::JacobianCalibrationRecord& r) {
  std::string out = "# Vine start-up image-Jacobian calibration (Eqs. 45-47); see "
                    "io/include/vine/io/jacobian_calibration_file.hpp\n";
  out += std::string("format: ") + kFormat + "\nutime_us: " + std::to_string(r.utime_us);
  out += "\nalpha: ";
  appendNumber(out, r.alpha);
  out += "\npressures_kpa: ";
  appendList(out, r.pressures_kpa);
  out += "\nimage_jacobian_per_kpa:\n  x: ";
  appendList(out, r.image_jacobian_x_per_kpa);
  out += "\n  y: ";
  appendList(out, r.image_jacobian_y_per_kpa);
  out += "\ns0: ";
  appendList(out, r.s0);
  out += "\nfeature_noise: ";
  appendNumber(out, r.feature_noise);
  out += "\ndelta_kpa: ";
  appendNumber(out, r.delta_kpa);
  out += "\nstrokes_per_spam: " + std::to_string(r.strokes_per_spam) + "\n";
  if (r.has_gravity) {
    out += "gravity_camera: ";
    appendList(out, r.gravity_camera);
    out += "\n";
  }
  return out;
}

void writeJacobianCalibration(const servo::JacobianCalibrationRecord& record,
                              const std::string& path) {
  writeTextFileAtomically(path, jacobianCalibrationText(record));
}

}  // namespace vine::io
