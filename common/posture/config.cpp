#include "posture/config.hpp"

#include <cmath>
#include <sstream>

#include "arm/armband_model.hpp"

namespace tonus::posture {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

bool QuaternionIsUnit(const Eigen::Quaterniond& q) {
  return q.coeffs().allFinite() && std::abs(q.norm() - 1.0) <= 1e-6;
}

}  // namespace

bool PostureConfig::IsValid(std::string* why) const {
  std::ostringstream s;
  if (!reference_posture.allFinite()) {
    s << "posture.reference_posture = [" << reference_posture.transpose() << "] must be finite";
    return Fail(why, s.str());
  }
  {
    // Frame rotations do not depend on the segment lengths: any valid arm will do here.
    arm::ArmFrames frames;
    arm::ForwardKinematics(arm::ArmParameters::ThesisSubject(), reference_posture, &frames);
    const double kMaxVerticalCosine = std::cos(30.0 * kPi / 180.0);
    for (arm::Segment segment : {arm::Segment::kUpperArm, arm::Segment::kForearm}) {
      const double up = frames.rotation[arm::SegmentFrame(segment)].col(1).z();
      if (std::abs(up) > kMaxVerticalCosine) {
        s << "posture.reference_posture = [" << reference_posture.transpose() << "] puts the "
          << (segment == arm::Segment::kUpperArm ? "upper arm" : "forearm")
          << " within 30 deg of vertical (axis z = " << up
          << "): heading and roll cannot be separated there";
        return Fail(why, s.str());
      }
    }
  }
  if (max_imu_age_ns <= 0) {
    s << "posture.max_imu_age_ns = " << max_imu_age_ns << " must be > 0";
    return Fail(why, s.str());
  }
  if (max_robot_age_ns <= 0) {
    s << "posture.max_robot_age_ns = " << max_robot_age_ns << " must be > 0";
    return Fail(why, s.str());
  }
  if (!(max_wrist_residual_rad > 0.0 && max_wrist_residual_rad <= kPi)) {
    s << "posture.max_wrist_residual_rad = " << max_wrist_residual_rad << " must be in (0, pi]";
    return Fail(why, s.str());
  }
  if (!(max_calibration_residual_rad > 0.0 && max_calibration_residual_rad <= kPi)) {
    s << "posture.max_calibration_residual_rad = " << max_calibration_residual_rad
      << " must be in (0, pi]";
    return Fail(why, s.str());
  }
  if (!(longitude_min_radius > 0.0 && longitude_min_radius < 0.5)) {
    s << "posture.longitude_min_radius = " << longitude_min_radius << " must be in (0, 0.5)";
    return Fail(why, s.str());
  }
  if (!(shoulder_near_singular_radius >= longitude_min_radius &&
        shoulder_near_singular_radius < 0.5)) {
    s << "posture.shoulder_near_singular_radius = " << shoulder_near_singular_radius
      << " must be in [longitude_min_radius = " << longitude_min_radius << ", 0.5)";
    return Fail(why, s.str());
  }
  if (!(straight_arm_min_sine > 0.0 && straight_arm_min_sine < 0.5)) {
    s << "posture.straight_arm_min_sine = " << straight_arm_min_sine << " must be in (0, 0.5)";
    return Fail(why, s.str());
  }
  if (!QuaternionIsUnit(handle_to_palm_rotation)) {
    s << "posture.handle_to_palm_rotation = (x, y, z, w) ("
      << handle_to_palm_rotation.coeffs().transpose() << ") must be a finite unit quaternion";
    return Fail(why, s.str());
  }
  if (!handle_to_palm_translation.allFinite()) {
    s << "posture.handle_to_palm_translation = [" << handle_to_palm_translation.transpose()
      << "] must be finite";
    return Fail(why, s.str());
  }
  if (!QuaternionIsUnit(robot_base_to_shoulder_rotation)) {
    s << "posture.robot_base_to_shoulder_rotation = (x, y, z, w) ("
      << robot_base_to_shoulder_rotation.coeffs().transpose()
      << ") must be a finite unit quaternion";
    return Fail(why, s.str());
  }
  if (!robot_base_to_shoulder_translation.allFinite()) {
    s << "posture.robot_base_to_shoulder_translation = ["
      << robot_base_to_shoulder_translation.transpose() << "] must be finite";
    return Fail(why, s.str());
  }
  return true;
}

}  // namespace tonus::posture
