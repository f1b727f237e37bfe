#pragma once
// The operator of a scenario: what a person at the robot would do, scripted. It commands
// growth (rate_per_s from start_s to stop_s), designates the scenario's targets in order
// (switching at a time or when the tip reaches the current one, like the paper's operator
// in Figs. 1 and 20), and, in open-loop scenarios, commands the pressure set-points
// (constant, Fig. 15, or an antagonistic sinusoidal sweep, Fig. 16). The servo never
// commands growth (DESIGN.md sec. 4).
#include <cstdint>
#include <vector>

#include "vine/sim/scenario.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::sim {

struct SweepSegment {
  double frequency_hz = 0.0;
  double start_s = 0.0;
  double end_s = 0.0;
};

/// The sweep's schedule: settle_s at the offset, then cycles_per_frequency cycles of each
/// frequency in order, each starting at phase 0.
std::vector<SweepSegment> sweepSchedule(const SweepSpec& sweep);

/// The open-loop set-points at scenario time t_s, `schedule` = sweepSchedule(sweep) (outside
/// the sweep's segments: the offset).
PressureSetpoints openLoopSetpoints(const OpenLoopSpec& open_loop,
                                    const std::vector<SweepSegment>& schedule,
                                    double main_tube_kpa, double t_s);

class ScenarioOperator {
 public:
  explicit ScenarioOperator(const Scenario& scenario);

  /// Acts at sim.nowUs(): growth command, target switches, open-loop set-points. Call it
  /// once per control step, before stepping the simulator.
  void act(Simulator& sim);
  /// The scenario's clock starts at simulator time `sim_now_us` (default 0): growth start_s,
  /// stop_s, switch_at_s and the open-loop sweep are times since then. A start-up phase
  /// (the servo's calibration, Sec. IV-D) runs before it.
  void start(std::int64_t sim_now_us) { start_us_ = sim_now_us; }
  std::int64_t startUs() const { return start_us_; }

  /// The designated target (index into scenario.targets), -1 if there are none.
  int designatedTarget() const { return designated_; }
  std::int64_t designatedSinceUs() const { return designated_since_us_; }
  /// When each target was first reached (tip within reach_radius_m; simulator time), -1 if
  /// not yet.
  const std::vector<std::int64_t>& reachedUs() const { return reached_us_; }

 private:
  void updateTargets(const Simulator& sim, double t_s);

  Scenario scenario_;
  std::vector<SweepSegment> sweep_;
  int designated_;
  std::int64_t designated_since_us_ = 0;
  std::int64_t start_us_ = 0;
  std::vector<std::int64_t> reached_us_;
};

}  // namespace vine::sim
