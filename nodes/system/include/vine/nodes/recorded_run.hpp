#pragma once
// A run's summary from its recorded messages, for runs that are not lockstep (the processes
// of `vine demo` over LCM, recorded by lcm-logger): the same RunSummary as LockstepSystem's,
// computed from what was on the bus rather than from the nodes' insides.
#include <set>
#include <string>
#include <vector>

#include "vine/nodes/lockstep_system.hpp"

namespace vine::nodes {

/// Reads an LCM event log (lcm-logger's, or writeLcmLog's) into messages, leaving out the
/// channels in `skip`. Throws vine::InvalidInput naming the file if it cannot be opened.
std::vector<RecordedMessage> readLcmLog(const std::string& path, const std::set<std::string>& skip = {});

/// Targets from VINE_SIM_TRUTH (the tip within the target's reach_radius_m, Base frame; times
/// in scenario time, from the calibration result that releases the simulator, as
/// LockstepSystem's; without one, from the first truth message), final errors from the last
/// VINE_SERVO_STATUS, the largest accepted sPAM set-point from VINE_PRESSURE_STATE, the
/// calibration from VINE_JACOBIAN_CALIBRATION, messages per channel, and drops per process
/// from each process's last VINE_HEALTH. Undecodable messages are counted as drops of "log".
RunSummary summarizeRecording(const std::vector<RecordedMessage>& messages, const sim::Scenario& scenario);

}  // namespace vine::nodes
