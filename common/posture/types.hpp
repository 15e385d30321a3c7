#pragma once
// Inputs, validity flags and result of the posture estimator (spec §2.4). Plain structs; the DDS
// adapter copies msg::ImuSample / msg::RobotState into these.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string_view>

#include "arm/kinematics.hpp"

namespace tonus::posture {

// One orientation sample of one Myo armband.
struct ArmbandSample {
  int64_t stamp_ns = 0;                           // ns, sensor time of the sample
  std::array<double, 4> orientation{0, 0, 0, 1};  // quaternion (x, y, z, w): sensor frame ->
                                                  // the armband's own gravity-aligned world frame
};

// The robot end effector (handle) pose, in the ROBOT base frame (as robot/state carries it);
// PostureConfig::robot_base_to_shoulder maps it into the arm base frame.
struct RobotPose {
  int64_t stamp_ns = 0;                           // ns, sensor time of the robot state
  std::array<double, 3> position{};               // m, end effector origin, robot base frame
  std::array<double, 4> orientation{0, 0, 0, 1};  // quaternion (x, y, z, w): EE -> robot base
};

// One bit per reason. Bits 0..8 have the values of msg::PostureFlag (common/messages) so the DDS
// adapter copies the mask; bits 9, 10 are this library's additions.
enum PostureFlag : uint32_t {
  kStaleUpperImu = 1u << 0,      // |now - upper stamp| > max_imu_age_ns          (invalidating)
  kStaleForearmImu = 1u << 1,    // |now - forearm stamp| > max_imu_age_ns        (invalidating)
  kNonUnitQuaternion = 1u << 2,  // | |q| - 1 | > core::kUnitQuaternionTolerance (an armband) (invalidating)
  kNotFinite = 1u << 3,          // NaN/inf in an armband quaternion or result    (invalidating)
  kWristAtReference = 1u << 4,   // no usable robot pose: q6, q7 = reference posture's
  kNotCalibrated = 1u << 5,      // no sensor-to-segment calibration yet          (invalidating)
  kShoulderSingular = 1u << 6,   // r along (or within shoulder_near_singular_radius of)
                                 // joint 1's axis: q1 held / q1, q3 trade off
  kElbowStraight = 1u << 7,      // alpha ~ pi: arm-plane normal l from the held source
  kStaleRobotState = 1u << 8,    // robot pose older than max_robot_age_ns (wrist held)
  kWristResidualHigh = 1u << 9,  // palm orientation not reachable by q6, q7 within threshold
  kRobotPoseInvalid = 1u << 10,  // robot quaternion NaN/inf or not unit (wrist held)
};
inline constexpr uint32_t kInvalidatingFlags =
    kStaleUpperImu | kStaleForearmImu | kNonUnitQuaternion | kNotFinite | kNotCalibrated;

// Short name of one flag bit ("stale_upper_imu", ...), "unknown" for other values.
const char* FlagName(uint32_t bit);

// Estimate of one sample. Every number is finite. When valid is false the numbers are those of
// the last valid estimate (the reference posture before the first one): they are never silent
// new numbers from bad inputs.
struct PostureResult {
  int64_t stamp_ns = 0;                             // ns, newest input stamp used (armbands, robot)
  int64_t source_stamp_ns = 0;                      // ns, stamp of the upper-arm sample
  arm::JointVector q = arm::JointVector::Zero();    // rad, q1..q7 (spec §2.1)
  Eigen::Vector3d r = Eigen::Vector3d::UnitX();     // unit upper-arm direction, base frame
  Eigen::Vector3d l = -Eigen::Vector3d::UnitZ();    // unit arm-plane normal f x r / |f x r|
  double alpha = 0.0;                               // rad, elbow angle (pi straight)
  Eigen::Vector3d elbow = Eigen::Vector3d::Zero();  // m, FK of q, base frame
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();  // m, FK of q, base frame
  Eigen::Vector3d palm = Eigen::Vector3d::Zero();   // m, FK of q, base frame
  double forearm_twist_residual_rad = 0.0;  // rad, misfit of the forearm frame by q5 (0 exact)
  double wrist_residual_rad = 0.0;          // rad, palm orientation misfit of q6, q7 (0 when held)
  double palm_position_residual_m = 0.0;    // m, |FK palm - palm from robot pose| (0 when held)
  uint32_t flags = 0;                       // PostureFlag bits, every reason that applies
  bool valid = false;                       // no kInvalidatingFlags bit set
  std::array<char, 256> reason{};           // human-readable, NUL-terminated, fixed storage

  std::string_view Reason() const;
};

}  // namespace tonus::posture
