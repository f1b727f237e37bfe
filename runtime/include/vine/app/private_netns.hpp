#pragma once
// A private network namespace for this process and its children (DESIGN.md section 4: LCM
// multicast only inside one): unshare(CLONE_NEWNET), loopback up, and the multicast route
// 224.0.0.0/4 on it, as `ip netns add; ip link set lo up; ip route add 224.0.0.0/4 dev lo`.
// Processes started afterwards inherit it; it disappears with the last of them.
#include <stdexcept>
#include <string>

namespace vine::app {

/// Why a private namespace could not be made (not root, no CAP_SYS_ADMIN, ...).
struct NetnsUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Moves the calling thread (call it before starting threads or processes) into a new
/// network namespace with multicast on loopback. Throws NetnsUnavailable; on failure the
/// process is left in the host namespace and must not multicast.
void enterPrivateNetworkNamespace();

}  // namespace vine::app
