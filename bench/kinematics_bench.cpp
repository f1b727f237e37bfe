// Speed of the model (Google Benchmark). Targets on one core of the 2-core CI machine:
// forward kinematics <= 160 ns and within 1.5x of the arithmetic floor (one 3x3 solve, a
// sine, a cosine, an arctangent: BM_ArithmeticFloor), the Jacobian <= 300 ns, no allocation
// per call; BM_SixEquationSolve is the generic reference the reduction replaces.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "support/six_equation_solver.hpp"
#include "vine/kinematics.hpp"
#include "vine/workspace.hpp"

namespace vine {
namespace {

constexpr int kInputs = 1024;  // cycled, so that branch prediction sees varied inputs

struct Inputs {
  std::vector<double> alpha;
  std::vector<Pressures> pressures;
  Inputs() {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> a(0.05, 1.0), p(0.0, 13.8);
    for (int k = 0; k < kInputs; ++k) {
      alpha.push_back(a(rng));
      pressures.emplace_back(p(rng), p(rng), p(rng));
    }
  }
};

const Inputs& inputs() {
  static const Inputs in;
  return in;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const Inputs& in = inputs();
  TipPose pose;
  double phi = 0.0;
  int k = 0;
  for (auto _ : state) {
    model.forward(in.alpha[k], in.pressures[k], pose, phi);
    benchmark::DoNotOptimize(pose);
    benchmark::DoNotOptimize(phi);
    k = (k + 1) & (kInputs - 1);
  }
}
BENCHMARK(BM_ForwardKinematics);

// The floor: a generic 3x3 solve (Eigen LDLT on a random SPD matrix), sin, cos and atan2.
void BM_ArithmeticFloor(benchmark::State& state) {
  const Inputs& in = inputs();
  int k = 0;
  for (auto _ : state) {
    const Pressures& p = in.pressures[k];
    Eigen::Matrix3d A;
    A << 10 + p[0], p[1], p[2], p[1], 10 + p[2], p[0], p[2], p[0], 10 + p[1];
    const Eigen::Vector3d x = A.ldlt().solve(Eigen::Vector3d(p[2], in.alpha[k], p[0]));
    double out = std::sin(x[1]) + std::cos(x[2]) + std::atan2(x[2], x[1]);
    benchmark::DoNotOptimize(out);
    k = (k + 1) & (kInputs - 1);
  }
}
BENCHMARK(BM_ArithmeticFloor);

void BM_PhysicalJacobian(benchmark::State& state) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const Inputs& in = inputs();
  int k = 0;
  for (auto _ : state) {
    PhysicalJacobian J = model.physicalJacobian(in.alpha[k], in.pressures[k]);
    benchmark::DoNotOptimize(J);
    k = (k + 1) & (kInputs - 1);
  }
}
BENCHMARK(BM_PhysicalJacobian);

void BM_SixEquationSolve(benchmark::State& state) {
  const RobotParameters robot = RobotParameters::paperDefault();
  const Inputs& in = inputs();
  int k = 0;
  for (auto _ : state) {
    auto s = testing::solveSixEquations(robot, in.alpha[k], in.pressures[k]);
    benchmark::DoNotOptimize(s);
    k = (k + 1) & (kInputs - 1);
  }
}
BENCHMARK(BM_SixEquationSolve);

void BM_Workspace(benchmark::State& state) {
  const KinematicsModel model(RobotParameters::paperDefault());
  WorkspaceSweepOptions options;
  options.samples = static_cast<std::uint64_t>(state.range(0));
  double checksum = 0.0;
  for (auto _ : state) {
    sweepWorkspace(model, options, [&](const std::vector<WorkspaceSample>& chunk) {
      checksum += chunk.back().p_BaseTip_Base[2];
    });
  }
  benchmark::DoNotOptimize(checksum);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Workspace)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vine

BENCHMARK_MAIN();
