#pragma once
// The bus of a Vine process: LCM at the resolved URL and, when a bus key is configured, an
// AuthenticatedBus over it (bus/authentication.hpp, docs/security.md): every message the
// process sends is signed, and every message it receives must verify and be fresh.
// The key file: --key-file, else the config's bus.key_file, else $VINE_KEY_FILE (vine-launch
// sets it from the launch file's key_file); "none" (or nothing anywhere) runs without a key,
// as before authentication existed, with a warning.
#include <memory>
#include <optional>
#include <string>

#include "vine/bus/authentication.hpp"
#include "vine/bus/message_bus.hpp"

namespace vine::app {

inline constexpr const char* kKeyFileEnvironment = "VINE_KEY_FILE";
/// The help of every process's --key-file option.
inline constexpr const char* kKeyFileHelp =
    "Bus key file (default: the config's bus.key_file, else $VINE_KEY_FILE; 'none': unauthenticated; docs/security.md)";

/// The key file to use: `command_line` if given, else `config`, else $VINE_KEY_FILE; ""
/// for none (also when any of them says "none").
std::string resolveKeyFile(const std::string& command_line, const std::string& config);

class ProcessBus {
 public:
  /// Throws vine::InvalidInput naming the key file if it cannot be used (docs/security.md),
  /// before LCM starts.
  ProcessBus(const std::string& lcm_url, const std::string& key_file,
             const bus::AuthenticationOptions& authentication = {});
  bus::MessageBus& bus() { return authenticated_ ? static_cast<bus::MessageBus&>(*authenticated_) : lcm_; }
  bool authenticated() const { return authenticated_ != nullptr; }
  /// "key FILE (id 1a2b3c4d), freshness window 500 ms" or "no key: unauthenticated".
  const std::string& describe() const { return description_; }

 private:
  std::optional<bus::BusKey> key_;  // loaded first: a bad key fails before any socket opens
  bus::LcmBus lcm_;
  std::unique_ptr<bus::AuthenticatedBus> authenticated_;
  std::string description_;
};

}  // namespace vine::app
