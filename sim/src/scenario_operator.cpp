#include "vine/sim/scenario_operator.hpp"

#include <cmath>

#include "vine/angles.hpp"

namespace vine::sim {

std::vector<SweepSegment> sweepSchedule(const SweepSpec& sweep) {
  std::vector<SweepSegment> segments;
  double t = sweep.settle_s;
  for (double f : sweep.frequencies_hz) {
    const double duration = sweep.cycles_per_frequency / f;
    segments.push_back({f, t, t + duration});
    t += duration;
  }
  return segments;
}

PressureSetpoints openLoopSetpoints(const OpenLoopSpec& open_loop, const std::vector<SweepSegment>& schedule,
                                    double main_tube_kpa, double t_s) {
  PressureSetpoints s;
  s.main_tube_kpa = main_tube_kpa;
  s.spam_kpa = open_loop.spam_pressures_kpa;
  if (!open_loop.has_sweep) return s;
  double wave = 0.0;
  for (const SweepSegment& segment : schedule) {
    if (t_s >= segment.start_s && t_s < segment.end_s) {
      wave = std::sin(2.0 * kPi * segment.frequency_hz * (t_s - segment.start_s));
      break;
    }
  }
  const SweepSpec& sweep = open_loop.sweep;
  s.spam_kpa[sweep.spams[0]] = sweep.offset_kpa + sweep.amplitude_kpa * wave;
  s.spam_kpa[sweep.spams[1]] = sweep.offset_kpa - sweep.amplitude_kpa * wave;
  return s;
}

ScenarioOperator::ScenarioOperator(const Scenario& scenario)
    : scenario_(scenario),
      sweep_(scenario.open_loop.has_sweep ? sweepSchedule(scenario.open_loop.sweep) : std::vector<SweepSegment>{}),
      designated_(scenario.targets.empty() ? -1 : 0),
      reached_us_(scenario.targets.size(), -1) {}

void ScenarioOperator::act(Simulator& sim) {
  const double t_s = (sim.nowUs() - start_us_) * 1e-6;  // scenario time
  const GrowthSchedule& growth = scenario_.growth;
  sim.setGrowthRate(t_s >= growth.start_s && t_s < growth.stop_s ? growth.rate_per_s : 0.0);
  updateTargets(sim, t_s);
  if (scenario_.open_loop.enabled) {
    sim.setPressureSetpoints(openLoopSetpoints(scenario_.open_loop, sweep_, growth.main_tube_kpa, t_s));
  }
}

void ScenarioOperator::updateTargets(const Simulator& sim, double t_s) {
  const Eigen::Vector3d& tip = sim.groundTruth().tip.p_BaseTip_Base;
  for (std::size_t i = 0; i < scenario_.targets.size(); ++i) {
    const TargetSpec& target = scenario_.targets[i];
    if (reached_us_[i] < 0 && (tip - target.position_m).norm() <= target.reach_radius_m) {
      reached_us_[i] = sim.nowUs();
    }
  }
  if (designated_ < 0 || designated_ + 1 >= static_cast<int>(scenario_.targets.size())) return;
  const TargetSpec& current = scenario_.targets[designated_];
  const bool switch_now =
      (current.switch_rule == SwitchRule::kAtTime && t_s >= current.switch_at_s) ||
      (current.switch_rule == SwitchRule::kWhenReached && reached_us_[designated_] >= 0);
  if (switch_now) {
    ++designated_;
    designated_since_us_ = sim.nowUs();
  }
}

}  // namespace vine::sim
