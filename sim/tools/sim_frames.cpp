// vine_sim_frames: renders a scenario's tip-camera frames to PNG files (the pictures in
// docs/simulator.md), without a servo: the scenario's operator acts (growth, targets,
// open-loop set-points) and --pressures holds constant sPAM set-points instead.
//
//   vine_sim_frames SCENARIO.yaml OUT_PREFIX [--at T1,T2,...] [--pressures P1,P2,P3]
//
// writes OUT_PREFIX_<t>s.png for each time (default: 0 and the end) and prints the ground
// truth at each (alpha, beta, tip, the designated target's pixel).
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/sim/scenario_operator.hpp"
#include "vine/sim/simulator.hpp"

namespace {

std::vector<double> parseList(const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) values.push_back(std::stod(item));
  return values;
}

int run(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: vine_sim_frames SCENARIO.yaml OUT_PREFIX [--at T1,T2,...] [--pressures P1,P2,P3]\n";
    return 2;
  }
  const vine::sim::Scenario scenario = vine::sim::loadScenarioYaml(argv[1]);
  const std::string prefix = argv[2];
  std::vector<double> times{0.0, scenario.duration_s};
  std::vector<double> pressures;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--at") {
      times = parseList(argv[i + 1]);
    } else if (flag == "--pressures") {
      pressures = parseList(argv[i + 1]);
      if (pressures.size() != 3) throw vine::InvalidInput("--pressures: give three values in kPa");
    } else {
      throw vine::InvalidInput("unknown option " + flag);
    }
  }
  vine::sim::Simulator sim(scenario);
  vine::sim::ScenarioOperator op(scenario);
  vine::sim::CameraFrame frame;
  const double control_period_s = 1.0 / scenario.camera.rate_hz;
  for (double t : times) {
    while (sim.nowUs() * 1e-6 < t - 1e-9) {
      op.act(sim);
      if (!pressures.empty()) {
        sim.setPressureSetpoints({vine::Pressures(pressures[0], pressures[1], pressures[2]), scenario.growth.main_tube_kpa});
      }
      sim.step(std::min(control_period_s, t - sim.nowUs() * 1e-6));
    }
    sim.renderFrame(frame);
    char name[64];
    std::snprintf(name, sizeof name, "_%05.2fs.png", t);
    const cv::Mat image(static_cast<int>(frame.height), static_cast<int>(frame.width), CV_8UC3, frame.bgr.data());
    cv::imwrite(prefix + name, image);
    const vine::sim::GroundTruth& truth = sim.groundTruth();
    std::cout << prefix << name << ": t " << t << " s, alpha " << truth.alpha << ", beta "
              << truth.beta_rad * 180.0 / vine::kPi << " deg, tip [" << truth.tip.p_BaseTip_Base.transpose()
              << "] m";
    if (op.designatedTarget() >= 0) {
      const vine::sim::TargetTruth target = sim.targetTruth(static_cast<std::size_t>(op.designatedTarget()));
      std::cout << ", target " << op.designatedTarget() << " at " << target.off_axis_deg << " deg, pixel ["
                << target.pixel_uv.transpose() << "]" << (target.occluded ? " (occluded)" : "");
    }
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "vine_sim_frames: " << e.what() << "\n";
    return 1;
  }
}
