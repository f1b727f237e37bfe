// Every configuration loader (and the CSV reader of vine calibrate) on any file contents: each either loads or throws
// vine::InvalidInput (the error that names the file, line and key); any other exception
// escapes and libFuzzer reports it. One target per loader, each this source and
// config_loader_name.cpp compiled with VINE_FUZZ_LOADER naming a row of the table below
// (fuzz/CMakeLists.txt). Seeds: the shipped files under config/ that the loader reads.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>

#include "fuzz_target.hpp"
#include "vine/io/process_configs.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/jacobian_calibration_file.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/launcher/launcher.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::fuzz {
const char* configLoaderName();  // config_loader_name.cpp
}  // namespace vine::fuzz

namespace {

struct Loader {
  const char* name;
  const char* extension;
  std::function<void(const std::string& path)> load;
};

const Loader& selectedLoader() {
  static const Loader loaders[] = {
      {"robot", ".yaml", [](const std::string& p) { vine::io::loadRobotYaml(p); }},
      {"servo", ".yaml", [](const std::string& p) { vine::io::loadServoYaml(p, vine::RobotParameters::paperDefault()); }},
      {"camera_yaml", ".yaml", [](const std::string& p) { vine::visp::loadCamera(p); }},
      {"camera_xml", ".xml", [](const std::string& p) { vine::visp::loadCamera(p); }},
      {"scenario", ".yaml", [](const std::string& p) { vine::sim::loadScenarioYaml(p); }},
      {"physics", ".yaml", [](const std::string& p) { vine::sim::loadPhysicsYaml(p); }},
      {"jacobian_calibration", ".yaml", [](const std::string& p) { vine::io::loadJacobianCalibration(p); }},
      {"valves", ".yaml", [](const std::string& p) { vine::io::loadValvesConfig(p); }},
      {"imu", ".yaml", [](const std::string& p) { vine::io::loadImuConfig(p); }},
      {"launch", ".yaml", [](const std::string& p) { vine::launcher::loadLaunchConfig(p); }},
      {"csv", ".csv", [](const std::string& p) { vine::io::readNumericCsv(p, {"p1_kpa", "p2_kpa", "p3_kpa"}, true); }},
  };
  for (const Loader& loader : loaders)
    if (std::strcmp(loader.name, vine::fuzz::configLoaderName()) == 0) return loader;
  std::fprintf(stderr, "config_loader_fuzz: no loader named %s\n", vine::fuzz::configLoaderName());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Loader& loader = selectedLoader();
  const vine::fuzz::InputFile file(data, size, loader.extension);
  try {
    loader.load(file.path());
  } catch (const vine::InvalidInput&) {
  }
  return 0;
}
