#pragma once
// Inverse kinematics of the planar experiments (spec §2.9): elbow supported, wrist held straight
// by a wristband, so the whole arm lies in the horizontal plane through the shoulder. The hand
// position then fixes a two-link problem (upper arm l_u; forearm + hand l_l + l_h to the palm, or
// l_l to the wrist) with one elbow-outside solution (elbow lateral, x larger, for a right arm).

#include <Eigen/Core>
#include <string>

#include "arm/kinematics.hpp"

namespace tonus::arm {

struct PlanarIkResult {
  bool reachable = false;
  std::string reason;            // why not reachable, with the numbers
  JointVector q = JointVector::Zero();
  double reach_residual = 0.0;   // |FK(q) endpoint - target| [m]
  double elbow_angle = 0.0;      // alpha [rad], pi when straight
};

// Target (x, y) [m] in the base frame at shoulder height (z = 0). The elbow must keep at least
// `min_flexion` [rad] of flexion (alpha <= pi - min_flexion) so the posture is not singular.
PlanarIkResult SolvePlanarIk(const ArmParameters& arm, const Eigen::Vector2d& target,
                             Endpoint endpoint = Endpoint::kPalm, double min_flexion = 0.05);

}  // namespace tonus::arm
