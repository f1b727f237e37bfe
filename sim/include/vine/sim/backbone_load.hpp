#pragma once
// The loads the simulator puts on the true robot's backbone, for static shapes outside a run
// (e.g. drawing targets the true robot can reach, experiments/scenario_generator.hpp).
#include "vine/sim/discrete_backbone.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::sim {

/// Gravity in Base (World z down, through base_pose), backbone and tip masses, as
/// scenario.effects say (no gravity: no load).
BackboneLoad backboneLoadOf(const Scenario& scenario);

}  // namespace vine::sim
