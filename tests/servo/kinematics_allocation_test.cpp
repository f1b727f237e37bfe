// The model's hot paths (30 Hz servo, 500 Hz loops, workspace sweeps) allocate nothing per
// call: forward kinematics, tip pose, arc coordinates and the physical Jacobian.
#include <gtest/gtest.h>

#include <cmath>

#include "allocation_counter.hpp"
#include "vine/kinematics.hpp"

namespace vine {
namespace {

TEST(KinematicsAllocation, HotPathsAllocateNothing) {
  const KinematicsModel model(RobotParameters::paperDefault());
  TipPose pose;
  double phi = 0.0, sink = 0.0;
  const long before = servo::testing::allocationCount();
  for (int k = 0; k < 1000; ++k) {
    const Pressures p(0.01 * k, 13.8 - 0.01 * k, 0.005 * k);
    model.forward(0.05 + 0.0009 * k, p, pose, phi);
    sink += pose.p_BaseTip_Base[0] + phi;
    sink += model.physicalJacobian(0.5, p)(0, 1);
    sink += model.arcCoordinates(1.0, p)[2];
  }
  EXPECT_EQ(servo::testing::allocationCount() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace vine
