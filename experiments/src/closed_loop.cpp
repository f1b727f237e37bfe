#include "vine/experiments/closed_loop.hpp"

#include <algorithm>

#include "vine/bus/typed_channel.hpp"
#include "vine/settling_time.hpp"

namespace vine::experiments {
namespace {

constexpr std::int64_t kFrameUs = 33000;
constexpr double kPassedDeg = 45.0;  // a target this far off the axis after the closest approach was passed

void sample(sim::Simulator& sim, int target, double t_s, ClosedLoopTrace& trace) {
  const sim::GroundTruth& g = sim.groundTruth();
  trace.t_s.push_back(t_s);
  trace.designated.push_back(target);
  trace.pressure_kpa.push_back(g.spam_pressure_kpa);
  trace.alpha.push_back(g.alpha);
  trace.p_BaseTip_Base.push_back(g.tip.p_BaseTip_Base);
  if (target < 0) {
    trace.error_deg.push_back(0.0);
    trace.error_s.push_back(Eigen::Vector2d::Zero());
    trace.distance_m.push_back(0.0);
    return;
  }
  const sim::TargetTruth truth = sim.targetTruth(static_cast<std::size_t>(target));
  trace.error_deg.push_back(truth.off_axis_deg);
  trace.error_s.push_back(truth.normalised_xy);
  trace.distance_m.push_back(truth.distance_from_tip_m);
}

// The closest approach in [first, end), and whether the tip passed the target there: after it
// the target ends up far off the axis.
std::size_t closestApproach(const ClosedLoopTrace& trace, std::size_t first, std::size_t end) {
  std::size_t closest = first;
  for (std::size_t k = first; k < end; ++k) {
    if (trace.distance_m[k] < trace.distance_m[closest]) closest = k;
  }
  return closest;
}

bool passedAfter(const ClosedLoopTrace& trace, std::size_t closest, std::size_t end) {
  return std::any_of(trace.error_deg.begin() + closest, trace.error_deg.begin() + end,
                     [](double e) { return e > kPassedDeg; });
}

}  // namespace

std::vector<TargetPass> targetPasses(const ClosedLoopTrace& trace) {
  std::vector<TargetPass> passes;
  for (std::size_t first = 0; first < trace.t_s.size();) {
    std::size_t end = first + 1;
    while (end < trace.t_s.size() && trace.designated[end] == trace.designated[first]) ++end;
    const std::size_t closest = closestApproach(trace, first, end);
    if (trace.designated[first] >= 0 && passedAfter(trace, closest, end)) {
      passes.push_back({trace.designated[first], trace.t_s[closest], trace.distance_m[closest]});
    }
    first = end;
  }
  return passes;
}

StepMetrics stepMetrics(const ClosedLoopTrace& trace, double settle_fraction) {
  StepMetrics m;
  // The step: the last target the servo engages (Fig. 17: "a new visual feature is
  // designated", light B after light A; a single target otherwise), to the end of the run.
  std::size_t first = trace.t_s.size();
  while (first > 0 && trace.designated[first - 1] < 0) --first;  // trailing rows without a target
  const std::size_t end_of_target = first;
  if (end_of_target == 0) return m;
  first = end_of_target - 1;
  while (first > 0 && trace.designated[first - 1] == trace.designated[end_of_target - 1]) --first;
  std::size_t end = end_of_target;
  const std::size_t closest = closestApproach(trace, first, end);
  if (passedAfter(trace, closest, end)) end = closest + 1;  // the segment ends where the tip passed it
  m.step_at_s = trace.t_s[first];
  m.initial_error_deg = trace.error_deg[first];
  m.final_error_deg = trace.error_deg[end - 1];
  m.end_s = trace.t_s[end - 1];
  const std::vector<double> t(trace.t_s.begin() + first, trace.t_s.begin() + end);
  const std::vector<double> e(trace.error_deg.begin() + first, trace.error_deg.begin() + end);
  // Settled only if it stays settled to the end of the segment.
  m.settle_s = settlingTime(t, e, settle_fraction * m.initial_error_deg) - m.step_at_s;
  const Eigen::Vector2d s0 = trace.error_s[first];
  if (s0.norm() > 0.0) {
    double past = 0.0;  // s moves from s0 toward 0: negative along s0 is past the target
    for (std::size_t k = first; k < end; ++k) past = std::max(past, -trace.error_s[k].dot(s0) / s0.squaredNorm());
    m.overshoot_percent = 100.0 * past;
  }
  return m;
}

namespace {

// Keeps the rows from `from_s` on, with times from there.
ClosedLoopTrace tail(const ClosedLoopTrace& all, double from_s) {
  ClosedLoopTrace out;
  for (std::size_t k = 0; k < all.t_s.size(); ++k) {
    if (all.t_s[k] < from_s - 1e-9) continue;
    out.t_s.push_back(all.t_s[k] - from_s);
    out.designated.push_back(all.designated[k]);
    out.error_deg.push_back(all.error_deg[k]);
    out.error_s.push_back(all.error_s[k]);
    out.distance_m.push_back(all.distance_m[k]);
    out.pressure_kpa.push_back(all.pressure_kpa[k]);
    out.alpha.push_back(all.alpha[k]);
    out.p_BaseTip_Base.push_back(all.p_BaseTip_Base[k]);
  }
  return out;
}

}  // namespace

ClosedLoopRun runClosedLoop(const sim::Scenario& scenario, const nodes::LockstepOptions& options) {
  nodes::LockstepSystem system(scenario, options);
  int servo_target = -1;  // the target the servo is steering to (its status), -1: none yet
  bus::Subscription<vine_lcm::servo_status_t> status(system.bus(), bus::channels::kServoStatus,
                                                     [&](const vine_lcm::servo_status_t& m) { servo_target = m.target_id; });
  ClosedLoopTrace all;
  ClosedLoopRun run;
  run.summary = system.run([&](std::int64_t now_us) {
    const std::int64_t since_start_us = now_us - options.start_utime;
    const bool valid = servo_target >= 0 && servo_target < static_cast<int>(scenario.targets.size());
    if (since_start_us % kFrameUs == 0) sample(system.simulator(), valid ? servo_target : -1, since_start_us * 1e-6, all);
  });
  // The scenario phase starts when the start-up calibration ends (RunSummary::calibration_s).
  run.trace = tail(all, run.summary.calibration_s);
  run.step = stepMetrics(run.trace);
  for (const Pressures& p : run.trace.pressure_kpa) run.mean_total_pressure_kpa += p.sum();
  if (!run.trace.t_s.empty()) run.mean_total_pressure_kpa /= static_cast<double>(run.trace.t_s.size());
  if (options.record) run.recorded = system.recorded();
  return run;
}

}  // namespace vine::experiments
