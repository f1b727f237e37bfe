#include "vine/visp/camera_file.hpp"

#include <visp3/core/vpXmlParserCamera.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/strict_yaml.hpp"
#include "vine/visp/camera.hpp"

namespace vine::visp {

using io::StrictYamlMap;
using io::YamlDocument;
using io::formatNumber;
using io::readTextFile;
namespace {

unsigned imageSize(StrictYamlMap& top, const std::string& key) {
  const std::int64_t v = top.integer(key);
  if (v < 1 || v > 65535) top.fail(top.node()[key], key + ": must be a whole number of pixels in 1..65535");
  return static_cast<unsigned>(v);
}

KannalaBrandtCamera readCamera(YamlDocument& document, const std::string& base_dir) {
  StrictYamlMap top = StrictYamlMap::root(document);
  KannalaBrandtCamera camera;
  if (top.has("visp_xml")) {
    const std::string xml = top.string("visp_xml");
    const std::string name = top.string("visp_camera_name");
    try {
      camera = loadCameraXml((std::filesystem::path(base_dir) / xml).string(), name);
    } catch (const InvalidInput& e) {
      top.fail(top.node()["visp_xml"], std::string("visp_xml: ") + e.what());
    }
  } else {
    camera.width = imageSize(top, "image_width");
    camera.height = imageSize(top, "image_height");
    camera.px = top.number("px");
    camera.py = top.number("py");
    camera.u0 = top.number("u0");
    camera.v0 = top.number("v0");
    const YAML::Node kb = top.node()["kb_coefficients"];
    const std::size_t count = kb && kb.IsSequence() && kb.size() == 4 ? 4 : 5;
    const std::vector<double> k = top.numbers("kb_coefficients", count);
    std::copy(k.begin(), k.end(), camera.kb_coefficients.begin());
  }
  top.read("name", camera.name);
  top.read("fov_deg", camera.fov_deg);
  top.read("rate_hz", camera.rate_hz);
  top.read("exposure", camera.exposure);
  top.rejectUnknownKeys();
  return camera;
}

}  // namespace

KannalaBrandtCamera parseCameraYaml(const std::string& text, const std::string& source, const std::string& base_dir) {
  YamlDocument document = YamlDocument::parse(text, source);
  const KannalaBrandtCamera camera = readCamera(document, base_dir);
  try {
    camera.validate();
  } catch (const InvalidInput& e) {
    document.rethrowWithLocation(e);
  }
  return camera;
}

KannalaBrandtCamera loadCameraYaml(const std::string& path) {
  return parseCameraYaml(readTextFile(path), path, std::filesystem::path(path).parent_path().string());
}

KannalaBrandtCamera loadCameraXml(const std::string& path, const std::string& camera_name) {
  readTextFile(path);  // names the file if it cannot be read
  vpXmlParserCamera parser;
  vpCameraParameters visp;
  if (parser.parse(visp, path, camera_name, vpCameraParameters::ProjWithKannalaBrandtDistortion) !=
      vpXmlParserCamera::SEQUENCE_OK) {
    throw InvalidInput(path + ": no camera '" + camera_name + "' with a ProjWithKannalaBrandtDistortion model");
  }
  KannalaBrandtCamera camera;
  camera.name = camera_name;
  camera.width = parser.getWidth();
  camera.height = parser.getHeight();
  camera.px = visp.get_px();
  camera.py = visp.get_py();
  camera.u0 = visp.get_u0();
  camera.v0 = visp.get_v0();
  const std::vector<double> k = visp.getKannalaBrandtDistortionCoefficients();
  for (std::size_t i = 0; i < k.size() && i < camera.kb_coefficients.size(); ++i) camera.kb_coefficients[i] = k[i];
  try {
    camera.validate();
  } catch (const InvalidInput& e) {
    throw InvalidInput(path + ": camera '" + camera_name + "': " + e.what());
  }
  return camera;
}

void writeCameraXml(const KannalaBrandtCamera& camera, const std::string& path) {
  std::filesystem::remove(path);  // vpXmlParserCamera::save adds to an existing file
  vpXmlParserCamera parser;
  if (parser.save(kannalaBrandtParameters(camera), path, camera.name, camera.width, camera.height) != vpXmlParserCamera::SEQUENCE_OK) {
    throw InvalidInput(path + ": cannot write the ViSP camera file");
  }
}

KannalaBrandtCamera loadCamera(const std::string& path) {
  if (std::filesystem::path(path).extension() != ".xml") return loadCameraYaml(path);
  const std::string text = readTextFile(path);
  std::smatch match;
  if (!std::regex_search(text, match, std::regex("<name>\\s*([^<]*?)\\s*</name>"))) {
    throw InvalidInput(path + ": no <name> of a camera in the ViSP file");
  }
  return loadCameraXml(path, match[1].str());
}

std::string formatCameraYaml(const KannalaBrandtCamera& c, const std::string& comment) {
  std::string text;
  std::size_t start = 0;
  while (start < comment.size()) {
    const std::size_t end = std::min(comment.find('\n', start), comment.size());
    text += "# " + comment.substr(start, end - start) + "\n";
    start = end + 1;
  }
  const auto number = [&text](const std::string& key, double value) { text += key + ": " + formatNumber(value) + "\n"; };
  text += "name: " + c.name + "\n";
  text += "image_width: " + std::to_string(c.width) + "\nimage_height: " + std::to_string(c.height) + "\n";
  number("px", c.px);
  number("py", c.py);
  number("u0", c.u0);
  number("v0", c.v0);
  text += "kb_coefficients: [";
  for (std::size_t i = 0; i < c.kb_coefficients.size(); ++i) text += (i ? ", " : "") + formatNumber(c.kb_coefficients[i]);
  text += "]\n";
  number("fov_deg", c.fov_deg);
  number("rate_hz", c.rate_hz);
  number("exposure", c.exposure);
  return text;
}

}  // namespace vine::visp
