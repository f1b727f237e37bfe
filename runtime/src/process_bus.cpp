#include "vine/app/process_bus.hpp"

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "vine/io/numbers.hpp"

namespace vine::app {

std::string resolveKeyFile(const std::string& command_line, const std::string& config) {
  const char* environment = std::getenv(kKeyFileEnvironment);
  for (const std::string& choice : {command_line, config, std::string(environment ? environment : "")}) {
    if (choice == "none") return "";
    if (!choice.empty()) return choice;
  }
  return "";
}

ProcessBus::ProcessBus(const std::string& lcm_url, const std::string& key_file,
                       const bus::AuthenticationOptions& authentication)
    : key_(key_file.empty() ? std::nullopt : std::optional<bus::BusKey>(bus::BusKey::load(key_file))),
      lcm_(bus::resolveLcmUrl(lcm_url)) {
  if (!key_) {
    description_ = "no key: unauthenticated";
    std::cerr << "warning: no bus key (--key-file, bus.key_file, $" << kKeyFileEnvironment
              << "): every message on the bus is believed (docs/security.md)" << std::endl;
    return;
  }
  const bus::BusKey& key = *key_;
  authenticated_ = std::make_unique<bus::AuthenticatedBus>(lcm_, key, bus::systemClockUtime, authentication);
  char id[9];
  std::snprintf(id, sizeof id, "%02x%02x%02x%02x", key.id()[0], key.id()[1], key.id()[2], key.id()[3]);
  description_ = "key " + key_file + " (id " + id + "), freshness window " +
                 io::formatNumber(authentication.freshness_window_ms) + " ms";
}

}  // namespace vine::app
