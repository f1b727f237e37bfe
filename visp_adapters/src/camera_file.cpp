#include "vine/visp/camera_file.hpp"

#include <visp3/core/vpXmlParserCamera.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/yaml_archive.hpp"
#include "vine/visp/camera.hpp"

namespace vine::visp {

using io::Presence;
using io::StrictYamlMap;
using io::YamlDocument;
using io::YamlReader;
using io::readTextFile;

// Adaptors of the camera file (yaml_archive.hpp): an image size in pixels, and ViSP's four or
// five Kannala-Brandt coefficients (the fifth unused by ViSP; absent: 0).
struct ImageSize {
  unsigned& pixels;
};
struct KbCoefficients {
  std::array<double, 5>& k;
};

void readScalar(StrictYamlMap& m, const std::string& key, ImageSize v) {
  const std::int64_t pixels = m.integer(key);
  if (pixels < 1 || pixels > 65535) m.failAt(key, "must be a whole number of pixels in 1..65535");
  v.pixels = static_cast<unsigned>(pixels);
}
std::string writeScalar(const ImageSize& v) { return std::to_string(v.pixels); }

void readScalar(StrictYamlMap& m, const std::string& key, KbCoefficients v) {
  const YAML::Node kb = m.node()[key];
  const std::size_t count = kb && kb.IsSequence() && kb.size() == 4 ? 4 : 5;
  const std::vector<double> k = m.numbers(key, count);
  std::copy(k.begin(), k.end(), v.k.begin());
}
std::string writeScalar(const KbCoefficients& v) { return io::writeScalar(v.k); }

namespace {

// What a camera file adds to the lens (optional, the struct's defaults when absent).
template <typename Archive>
void describeViewing(Archive& a, KannalaBrandtCamera& c) {
  a.optional("fov_deg", c.fov_deg);
  a.optional("rate_hz", c.rate_hz);
  a.optional("exposure", c.exposure);
}

}  // namespace
}  // namespace vine::visp

namespace vine {

// The camera file's description (config/cameras/*.yaml; the keys in camera_file.hpp).
template <typename Archive>
void describe(Archive& a, KannalaBrandtCamera& c) {
  a.optional("name", c.name);
  a.required("image_width", visp::ImageSize{c.width});
  a.required("image_height", visp::ImageSize{c.height});
  a.required("px", c.px);
  a.required("py", c.py);
  a.required("u0", c.u0);
  a.required("v0", c.v0);
  a.required("kb_coefficients", visp::KbCoefficients{c.kb_coefficients});
  visp::describeViewing(a, c);
}

}  // namespace vine

namespace vine::visp {
namespace {

KannalaBrandtCamera readCamera(YamlDocument& document, const std::string& base_dir) {
  StrictYamlMap top = StrictYamlMap::root(document);
  if (!top.has("visp_xml")) return io::readYaml<KannalaBrandtCamera>(document, Presence::kOptional);
  // The lens from a ViSP XML file; the rest from here.
  KannalaBrandtCamera camera;
  const std::string xml = top.string("visp_xml");
  const std::string name = top.string("visp_camera_name");
  try {
    camera = loadCameraXml((std::filesystem::path(base_dir) / xml).string(), name);
  } catch (const InvalidInput& e) {
    top.failAt("visp_xml", e.what());
  }
  YamlReader reader(top, Presence::kOptional);
  reader.optional("name", camera.name);
  describeViewing(reader, camera);
  top.rejectUnknownKeys();
  return camera;
}

}  // namespace

KannalaBrandtCamera parseCameraYaml(const std::string& text, const std::string& source, const std::string& base_dir) {
  YamlDocument document = YamlDocument::parse(text, source);
  const KannalaBrandtCamera camera = readCamera(document, base_dir);
  document.validateWithLines([&] { camera.validate(); });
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

std::string cameraYamlText(const KannalaBrandtCamera& c, const std::string& comment) {
  std::string text;
  std::size_t start = 0;
  while (start < comment.size()) {
    const std::size_t end = std::min(comment.find('\n', start), comment.size());
    text += "# " + comment.substr(start, end - start) + "\n";
    start = end + 1;
  }
  return text + io::yamlText(c);
}

}  // namespace vine::visp
