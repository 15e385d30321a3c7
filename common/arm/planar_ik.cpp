#include "arm/planar_ik.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "arm/triangle.hpp"

namespace tonus::arm {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

PlanarIkResult SolvePlanarIk(const ArmParameters& arm, const Eigen::Vector2d& target,
                             Endpoint endpoint, double min_flexion) {
  PlanarIkResult result;
  const double l1 = arm.upper_arm_length;
  const double l2 = arm.forearm_length + (endpoint == Endpoint::kPalm ? arm.hand_length : 0.0);
  const double d = target.norm();
  // Law of cosines; the elbow angle alpha is the triangle's angle at the elbow.
  const double cos_alpha = (l1 * l1 + l2 * l2 - d * d) / (2.0 * l1 * l2);
  const double alpha = std::acos(std::clamp(cos_alpha, -1.0, 1.0));
  if (!std::isfinite(d) || d < std::abs(l1 - l2) || cos_alpha < std::cos(kPi - min_flexion)) {
    std::ostringstream why;
    why << "target (" << target.x() << ", " << target.y() << ") m at distance " << d
        << " m is outside the reach [" << std::abs(l1 - l2) << ", "
        << std::sqrt(l1 * l1 + l2 * l2 - 2 * l1 * l2 * std::cos(kPi - min_flexion))
        << "] m of an arm with l_u = " << l1 << " m and forearm+hand = " << l2 << " m";
    result.reason = why.str();
    return result;
  }
  // Shoulder angle between the hand line and the upper arm; elbow outside = clockwise of it.
  const double beta = std::acos(std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0));
  const double phi = std::atan2(target.y(), target.x()) - beta;
  const Eigen::Vector3d r(std::cos(phi), std::sin(phi), 0.0);
  const Eigen::Vector3d hand(target.x(), target.y(), 0.0);
  const Eigen::Vector3d f = (hand - l1 * r).normalized();
  TriangleMappingStatus status;
  const ArmTriangle triangle = TriangleFromDirections(r, f, -Eigen::Vector3d::UnitZ(), &status);
  result.q = InitialConfiguration();  // wrist straight, palm as at q_init: q5..q7 kept
  TriangleToJoints(triangle, result.q[0], &result.q, &status);
  ArmFrames frames;
  ForwardKinematics(arm, result.q, &frames);
  result.reach_residual = (frames.origin[EndpointFrame(endpoint)] - hand).norm();
  result.elbow_angle = alpha;
  result.reachable = true;
  return result;
}

}  // namespace tonus::arm
