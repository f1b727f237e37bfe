#pragma once
// Closed-loop runs of a scenario with every node in lockstep (Figs. 17, 19, 20), with the
// simulator's ground truth sampled at the camera rate, and the step-response measures used by
// the report's law comparison.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vine/nodes/lockstep_system.hpp"

namespace vine::experiments {

/// The truth every frame (33 ms) of the scenario phase (after the start-up calibration),
/// times from the start of that phase.
struct ClosedLoopTrace {
  std::vector<double> t_s;
  std::vector<int> designated;           // the servo's target (its status; -1: none)
  std::vector<double> error_deg;         // true angle between the optical axis and it
  std::vector<Eigen::Vector2d> error_s;  // its true normalised image position (s* = 0)
  std::vector<double> distance_m;        // from the tip to it
  std::vector<Pressures> pressure_kpa;   // in the chambers
  std::vector<double> alpha;
  std::vector<Eigen::Vector3d> p_BaseTip_Base;  // the true tip
};

/// Step-response measures of the last target the servo engages after the start-up calibration
/// (Fig. 17's newly designated light B), until the run ends or the tip passes it (the closest approach, when the target
/// ends up more than 45 deg off the axis after it; growing runs):
/// the true error when it engages is the step (Fig. 17: "a new visual feature is designated").
struct StepMetrics {
  double step_at_s = 0.0;                // when the servo engages the target
  double initial_error_deg = 0.0;
  double settle_s = std::numeric_limits<double>::infinity();  // after the step: error stays
                                                              // below 5% of the initial until
                                                              // the end of the segment
  double overshoot_percent = 0.0;        // the image error past s*, along the step's direction
  double final_error_deg = 0.0;          // at the end of the segment
  double end_s = 0.0;                    // the end of the segment
};

struct ClosedLoopRun {
  nodes::RunSummary summary;
  ClosedLoopTrace trace;
  StepMetrics step;
  double mean_total_pressure_kpa = 0.0;  // sum of the three sPAMs, averaged over the phase
  std::vector<nodes::RecordedMessage> recorded;  // when record is on
};

/// Where the tip passed a target: its closest approach while the servo was engaged on it, when
/// the target ended up more than 45 deg off the axis afterwards (the same test as StepMetrics).
struct TargetPass {
  int target = -1;
  double t_s = 0.0;
  double distance_m = 0.0;
};

/// Every target of `trace` that the tip passed (one per engaged segment at most), in time order.
std::vector<TargetPass> targetPasses(const ClosedLoopTrace& trace);

/// The threshold of Fig. 17: "pixel error below 5%" (of the step).
inline constexpr double kSettleFraction = 0.05;

/// Runs `scenario` with `options` (the start-up calibration included).
ClosedLoopRun runClosedLoop(const sim::Scenario& scenario, const nodes::LockstepOptions& options);

/// The step metrics of `trace` (above).
StepMetrics stepMetrics(const ClosedLoopTrace& trace, double settle_fraction = kSettleFraction);

}  // namespace vine::experiments
