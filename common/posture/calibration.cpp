#include "posture/calibration.hpp"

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

}  // namespace tonus::posture
