#pragma once
// Test helpers: synthetic armband and robot data from the forward model (arm/armband_model.hpp),
// i.e. exactly what the replay synthesiser records, plus optional noise.

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "arm/armband_model.hpp"
#include "arm/kinematics.hpp"
#include "posture/rotation_fit.hpp"
#include "posture/types.hpp"

namespace tonus::posture::testing {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// A posture inside the thesis' joint ranges (q1 0..360, q2 -90..0, q3 -90..270, q4 -180..0 deg),
// kept `margin` [rad] away from the singular edges (q2 = 0, q4 = 0 or -180) so the triangle
// mapping reproduces q1..q4 themselves, not only the positions.
inline arm::JointVector RandomPosture(std::mt19937_64& rng, double margin = 0.05) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  arm::JointVector q;
  q[0] = 2.0 * kPi * u(rng);
  q[1] = -kPi / 2.0 + margin + (kPi / 2.0 - 2.0 * margin) * u(rng);
  q[2] = -kPi / 2.0 + margin + (2.0 * kPi - 2.0 * margin) * u(rng);
  q[3] = -kPi + margin + (kPi - 2.0 * margin) * u(rng);
  q[4] = -kPi + 2.0 * kPi * u(rng);
  q[5] = -kPi + 2.0 * kPi * u(rng);
  q[6] = -kPi + 2.0 * kPi * u(rng);
  return q;
}

inline Eigen::Quaterniond RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

// Rotation by a small random vector, sigma [rad] per axis.
inline Eigen::Quaterniond Noise(std::mt19937_64& rng, double sigma) {
  if (sigma <= 0.0) return Eigen::Quaterniond::Identity();
  std::normal_distribution<double> n(0.0, sigma);
  const Eigen::Vector3d w(n(rng), n(rng), n(rng));
  return Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()));
}

inline ArmbandSample Sample(int64_t stamp_ns, const Eigen::Quaterniond& q) {
  ArmbandSample s;
  s.stamp_ns = stamp_ns;
  s.orientation = ToXyzw(q);
  return s;
}

// What an armband reports at frames `frames`; `extra` is a mounting error in the segment body
// frame the model does not have (q_band = Rz(h) R_k extra Rz(pi/2) Rx(roll)), `noise` is applied
// in the sensor frame.
inline ArmbandSample Band(const arm::ArmFrames& frames, arm::Segment segment,
                          const arm::ArmbandMounting& mounting, int64_t stamp_ns,
                          const Eigen::Quaterniond& noise = Eigen::Quaterniond::Identity(),
                          const Eigen::Quaterniond& extra = Eigen::Quaterniond::Identity()) {
  const Eigen::Quaterniond heading(Eigen::AngleAxisd(mounting.heading, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond body(frames.rotation[arm::SegmentFrame(segment)]);
  Eigen::Quaterniond q;
  if (extra.isApprox(Eigen::Quaterniond::Identity(), 0.0))
    q = arm::ArmbandOrientation(frames, segment, mounting);  // the shared forward model
  else
    q = heading * body * extra * arm::MountingRotation(mounting.roll);
  return Sample(stamp_ns, (q * noise).normalized());
}

// Robot pose (in the robot base) that puts the palm frame at `frames`' frame 7 when the hand is
// fixed to the handle by handle_to_palm, with the robot base placed by robot_base_to_shoulder.
inline RobotPose RobotFromPalm(const arm::ArmFrames& frames, const Eigen::Quaterniond& h2p_q,
                               const Eigen::Vector3d& h2p_t, const Eigen::Quaterniond& rb_q,
                               const Eigen::Vector3d& rb_t, int64_t stamp_ns) {
  const Eigen::Matrix3d ee_arm = frames.rotation[7] * h2p_q.toRotationMatrix().transpose();
  const Eigen::Vector3d p_arm = frames.palm() - ee_arm * h2p_t;
  const Eigen::Matrix3d rb = rb_q.toRotationMatrix();
  RobotPose pose;
  pose.stamp_ns = stamp_ns;
  const Eigen::Vector3d p = rb.transpose() * (p_arm - rb_t);
  pose.position = {p.x(), p.y(), p.z()};
  pose.orientation = ToXyzw(Eigen::Quaterniond(rb.transpose() * ee_arm).normalized());
  return pose;
}

}  // namespace tonus::posture::testing
