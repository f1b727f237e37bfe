// Prints the straight robot's tip; exits non-zero if the installed library disagrees.
#include <cstdio>

#include "vine/kinematics.hpp"

int main() {
  const vine::KinematicsModel model(vine::RobotParameters::paperDefault());
  const vine::TipPose pose = model.tipPose(0.5, vine::Pressures::Zero());
  std::printf("tip z = %.6f m\n", pose.p_BaseTip_Base.z());
  return pose.p_BaseTip_Base.z() == 0.5 * 0.42 ? 0 : 1;
}
