#pragma once
// Live-mode pairing of the posture service (mode: live, docs/services-sensing.md): an upper-arm
// sample is estimated when it arrives, with the newest forearm sample and the robot pose at its
// stamp when the robot stream brackets it (interpolated), else the newest robot pose. Ages are
// then bounded by the estimator (forearm: posture.max_imu_age_ns, kPostureStaleForearmImu;
// robot: pairing.live_max_robot_age_s, kPostureStaleRobotState). Header-only, no allocation.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>

#include "posture/types.hpp"

namespace tonus::posture_service {

// Pose at t_ns between a (stamp <= t) and b (stamp >= t): position linear, orientation slerp
// (shortest arc), stamp t_ns. Equal stamps give a.
inline posture::RobotPose InterpolatePose(const posture::RobotPose& a, const posture::RobotPose& b,
                                          int64_t t_ns) {
  if (b.stamp_ns <= a.stamp_ns) return a;
  const double s =
      static_cast<double>(t_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  posture::RobotPose out;
  out.stamp_ns = t_ns;
  for (std::size_t i = 0; i < 3; ++i)
    out.position[i] = a.position[i] + s * (b.position[i] - a.position[i]);
  const Eigen::Quaterniond qa(a.orientation[3], a.orientation[0], a.orientation[1],
                              a.orientation[2]);
  const Eigen::Quaterniond qb(b.orientation[3], b.orientation[0], b.orientation[1],
                              b.orientation[2]);
  const Eigen::Quaterniond q = qa.slerp(s, qb);
  out.orientation = {q.x(), q.y(), q.z(), q.w()};
  return out;
}

// The live robot pose for an upper sample stamped t_ns from `ring` (items in arrival order,
// At(0) oldest, stamps ascending as one writer sends them): interpolated between the newest
// state stamped <= t and its successor when one is stamped after t; the newest state when the
// stream has not reached t (the usual live case: ~half a robot period old); the oldest kept when
// every kept state is newer than t. False when the ring is empty.
template <class RobotRing>
bool LiveRobotPose(const RobotRing& ring, int64_t t_ns, posture::RobotPose* out) {
  if (ring.count == 0) return false;
  const std::size_t newest = ring.count - 1;
  if (ring.At(newest).stamp_ns <= t_ns) {
    *out = ring.At(newest);
    return true;
  }
  for (std::size_t i = newest; i-- > 0;)
    if (ring.At(i).stamp_ns <= t_ns) {
      *out = InterpolatePose(ring.At(i), ring.At(i + 1), t_ns);
      return true;
    }
  *out = ring.At(0);
  return true;
}

}  // namespace tonus::posture_service
