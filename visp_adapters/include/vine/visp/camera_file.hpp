#pragma once
// Tip-camera files: a strict YAML format (config/cameras/*.yaml) and ViSP's XML camera files
// (vpXmlParserCamera, Kannala-Brandt model). Errors name the file, the line and the key:
// "config/cameras/x.yaml:4: px: must be finite and > 0".
//
// YAML keys: image_width, image_height, px, py, u0, v0, kb_coefficients (4 or 5 numbers:
// ViSP's k1..k5, the fifth unused), and optional name, fov_deg (170), rate_hz (30),
// exposure (1). Instead of px..kb_coefficients a YAML file may name a ViSP XML file:
// visp_xml (relative to the YAML file) and visp_camera_name.
// They fill vine::KannalaBrandtCamera, the one camera model (libvine); they live in the ViSP
// adapter library because the YAML may name a ViSP XML file.
#include <string>

#include "vine/kannala_brandt_camera.hpp"

namespace vine::visp {

/// Throws vine::InvalidInput (file:line: key: problem).
KannalaBrandtCamera loadCameraYaml(const std::string& path);
/// `source_name` stands in for the file name in messages; `base_dir` resolves visp_xml.
KannalaBrandtCamera parseCameraYaml(const std::string& text, const std::string& source_name,
                                      const std::string& base_dir);

/// Camera `camera_name` with a ProjWithKannalaBrandtDistortion model from a ViSP XML file
/// (image size from the file; fov_deg, rate_hz, exposure keep their defaults).
KannalaBrandtCamera loadCameraXml(const std::string& path, const std::string& camera_name);
/// Writes (replaces) `path` as a ViSP XML file holding `camera` (vpXmlParserCamera::save).
void writeCameraXml(const KannalaBrandtCamera& camera, const std::string& path);

/// The camera YAML text of `camera` (every key, numbers with round-trip precision), after
/// `comment` (each line prefixed with "# "); loadCameraYaml reads it back exactly.
std::string cameraYamlText(const KannalaBrandtCamera& camera, const std::string& comment);

/// loadCameraXml(path, first camera name in the file) for ".xml", else loadCameraYaml.
KannalaBrandtCamera loadCamera(const std::string& path);

}  // namespace vine::visp
