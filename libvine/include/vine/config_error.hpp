#pragma once
// The error a config struct's validate() throws: which key (its dotted path in the config
// file, "gains.kd_tuned", "spams[1].equilibrium_length_m") and what is wrong with it, kept
// apart so that the configuration layer (vine::io) can add the file and the key's line
// without reading them back out of the message. what() is "key.path: problem".
#include <string>

#include "vine/demand.hpp"

namespace vine {

class ConfigError : public InvalidInput {
 public:
  ConfigError(std::string key_path, std::string problem)
      : InvalidInput(key_path + ": " + problem), key_path_(std::move(key_path)), problem_(std::move(problem)) {}
  const std::string& keyPath() const { return key_path_; }
  const std::string& problem() const { return problem_; }
  /// The same problem under an enclosing key ("camera" + "px" -> "camera.px").
  ConfigError within(const std::string& prefix) const { return {prefix + "." + key_path_, problem_}; }

 private:
  std::string key_path_;
  std::string problem_;
};

}  // namespace vine
