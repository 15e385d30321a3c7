#include "posture/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "posture/rotation_fit.hpp"

namespace tonus::posture {

ArmbandCalibration FitArmband(const arm::ArmFrames& reference, arm::Segment segment,
                              const Eigen::Quaterniond& measured) {
  // q_band = Rz(h) * [R_k Rz(pi/2)] * Rx(roll): a two-axis fit with a = world z, b = sensor x.
  const Eigen::Matrix3d c = reference.rotation[arm::SegmentFrame(segment)] *
                            arm::MountingRotation(0.0).toRotationMatrix();
  const TwoAxisFit fit =
      FitTwoAxisRotation(Eigen::Vector3d::UnitZ(), c, Eigen::Vector3d::UnitX(),
                         measured.normalized().toRotationMatrix(), /*global_search=*/true);
  ArmbandCalibration out;
  out.heading = fit.theta_a;
  out.roll = fit.theta_b;
  out.residual_rad = fit.residual_rad;
  out.samples = 1;
  return out;
}

Eigen::Matrix3d SegmentRotation(const Eigen::Quaterniond& measured,
                                const ArmbandCalibration& calibration) {
  const Eigen::Quaterniond heading_inverse(
      Eigen::AngleAxisd(-calibration.heading, Eigen::Vector3d::UnitZ()));
  return (heading_inverse * measured * arm::MountingRotation(calibration.roll).conjugate())
      .toRotationMatrix();
}

double GravityTiltRad(const Eigen::Quaterniond& measured, const Eigen::Vector3d& accel_sensor) {
  const double norm = accel_sensor.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d claimed_up = measured.normalized().conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d measured_up = accel_sensor / norm;
  return std::atan2(claimed_up.cross(measured_up).norm(), claimed_up.dot(measured_up));
}

double SegmentAxisErrorRad(const arm::ArmFrames& check, arm::Segment segment,
                           const Eigen::Quaterniond& measured,
                           const ArmbandCalibration& calibration) {
  // Segment axis = +y of the segment body frame (arm/armband_model.hpp), distal.
  const Eigen::Vector3d inferred = SegmentRotation(measured, calibration).col(1);
  const Eigen::Vector3d truth = check.rotation[arm::SegmentFrame(segment)].col(1);
  return std::atan2(inferred.cross(truth).norm(), inferred.dot(truth));
}

bool CalibrationCheckOptions::IsValid(std::string* why) const {
  std::ostringstream s;
  if (!(max_gravity_tilt_rad > 0.0 && max_gravity_tilt_rad < 0.5))
    s << "posture.check.max_gravity_tilt_rad = " << max_gravity_tilt_rad << " must be in (0, 0.5)";
  else if (!(max_axis_error_rad > 0.0 && max_axis_error_rad < 0.5))
    s << "posture.check.max_axis_error_rad = " << max_axis_error_rad << " must be in (0, 0.5)";
  else if (!(min_check_inclination_rad > 0.0 && min_check_inclination_rad <= 1.5708))
    s << "posture.check.min_check_inclination_rad = " << min_check_inclination_rad
      << " must be in (0, pi/2]";
  else
    return true;
  if (why) *why = s.str();
  return false;
}

CalibrationCheck CheckArmbandCalibration(const ArmbandCalibration& calibration,
                                         arm::Segment segment,
                                         const Eigen::Quaterniond& measured_at_reference,
                                         const Eigen::Vector3d& accel_at_reference,
                                         const arm::ArmFrames* check_posture,
                                         const Eigen::Quaterniond& measured_at_check,
                                         const CalibrationCheckOptions& options) {
  CalibrationCheck out;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  const char* name = segment == arm::Segment::kUpperArm ? "upper-arm" : "forearm";
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  std::ostringstream reason;
  auto add = [&reason](const std::string& text) {
    if (reason.tellp() > 0) reason << "; ";
    reason << text;
  };
  std::ostringstream msg;
  msg.precision(3);
  out.gravity_tilt_rad = GravityTiltRad(measured_at_reference, accel_at_reference);
  if (!std::isfinite(out.gravity_tilt_rad)) {
    add(std::string(name) +
        " band: no accelerometer reading at the reference: world-frame tilt "
        "not checked");
  } else if (out.gravity_tilt_rad > options.max_gravity_tilt_rad) {
    msg.str("");
    msg << name << " band: its world frame is tilted " << out.gravity_tilt_rad * kDeg
        << " deg from the accelerometer's gravity (limit " << options.max_gravity_tilt_rad * kDeg
        << " deg)";
    add(msg.str());
  }
  out.axis_error_rad = std::numeric_limits<double>::quiet_NaN();
  if (check_posture == nullptr) {
    add(std::string(name) +
        " band: no second reference posture: a reversed band or one off the segment axis "
        "cannot be told at a horizontal reference");
  } else {
    const double inclination = std::asin(
        std::min(1.0, std::abs(check_posture->rotation[arm::SegmentFrame(segment)].col(1).z())));
    if (inclination < options.min_check_inclination_rad) {
      msg.str("");
      msg << name << " band: the second posture inclines the segment only " << inclination * kDeg
          << " deg (need >= " << options.min_check_inclination_rad * kDeg
          << " deg to show a reversal)";
      add(msg.str());
    } else {
      out.axis_error_rad =
          SegmentAxisErrorRad(*check_posture, segment, measured_at_check, calibration);
      if (out.axis_error_rad > options.max_axis_error_rad) {
        msg.str("");
        msg << name << " band: at the second posture the calibrated segment axis is "
            << out.axis_error_rad * kDeg << " deg off the true one (limit "
            << options.max_axis_error_rad * kDeg
            << " deg)"
            // A reversed band mirrors the elevation: the error is twice the inclination.
            << (out.axis_error_rad > 1.5 * inclination
                    ? ": twice the segment's inclination, the band is worn the other way round"
                    : "");
        add(msg.str());
      }
    }
  }
  out.reason = reason.str();
  out.passed = out.reason.empty();
  return out;
}

}  // namespace tonus::posture
