#pragma once
// Configuration of the posture estimator (spec §2.4). Defaults are the thesis setup; every field
// has its unit beside it.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "arm/kinematics.hpp"

namespace tonus::posture {

struct PostureConfig {
  // Posture held during the sensor-to-segment calibration (and the wrist's held posture when
  // there is no robot state). Both segments must be at least 30 deg from vertical there: with a
  // vertical segment heading and roll turn about the same axis and cannot be told apart.
  arm::JointVector reference_posture = arm::InitialConfiguration();  // rad, q1..q7

  int64_t max_imu_age_ns = 100'000'000;    // ns, an armband sample older than this is stale
                                           // (Myo IMU at 50 Hz: 5 periods)
  int64_t max_robot_age_ns = 100'000'000;  // ns, robot pose older than this: wrist held
  // Input quaternions: | |q| - 1 | <= core::kUnitQuaternionTolerance (1e-3, spec §2.4), not
  // configurable (one tolerance for readers, estimator and service).
  double max_wrist_residual_rad = 0.26;    // rad (15 deg), wrist IK misfit above this is flagged
  double max_calibration_residual_rad = 0.087;  // rad (5 deg), calibration rejected above this

  // Singular-case tolerances of the triangle mapping (arm/triangle.hpp). The longitude one is
  // kept tiny: holding q1 earlier would move the elbow off l_u r. The straight-arm one can be
  // larger because the held plane normal comes from the upper-arm armband's twist, exact for
  // the model, and far less noisy than f x r when the arm is nearly straight.
  double longitude_min_radius = 1e-9;  // unit vector, |(r_y, r_z)| below: q1 held
  // Near the shoulder's gimbal lock (upper arm along +-x, q_init included) q1 and q3 trade off
  // and swing with sensor noise while the positions stay right: flag kShoulderSingular below
  // this radius too (informational, the posture stays valid).
  double shoulder_near_singular_radius = 0.087;  // unit vector (sin 5 deg)
  double straight_arm_min_sine = 0.02;  // |f x r| below (1.15 deg from straight): plane held
  // Plane normal used when the arm is straight: true = z axis of the upper-arm segment frame as
  // measured by its armband (its twist); false = the previous estimate's l (arm library default;
  // then keep straight_arm_min_sine tiny, e.g. 1e-9: a stale plane bends the wrist off by up to
  // 2 l_l straight_arm_min_sine).
  bool straight_arm_plane_from_upper_twist = true;

  // Hand fixed to the handle: palm frame 7 = EE frame * handle_to_palm. Rotation: palm axes in
  // EE coordinates; translation: palm centre in EE coordinates [m]. Identity until calibrated
  // (PostureEstimator::Calibrate with robot poses does it at the reference posture).
  Eigen::Quaterniond handle_to_palm_rotation = Eigen::Quaterniond::Identity();  // unit
  Eigen::Vector3d handle_to_palm_translation = Eigen::Vector3d::Zero();         // m, EE frame

  // Robot base in the arm base frame: p_arm = R * p_robot + t (fixed during a session).
  Eigen::Quaterniond robot_base_to_shoulder_rotation = Eigen::Quaterniond::Identity();  // unit
  Eigen::Vector3d robot_base_to_shoulder_translation = Eigen::Vector3d::Zero();  // m, arm base

  // Every field finite and in range; `why` names the field and its value.
  bool IsValid(std::string* why) const;
};

}  // namespace tonus::posture
