#include "arm/gravity.hpp"

namespace tonus::arm {
namespace {

const Eigen::Vector3d kGravityVector(0.0, 0.0, -kGravity);

// Adds scale * (force . d col_i / d q_j) for every (i, j) to `out`.
void AddForceHessian(const ArmFrames& frames, const BodyPoint& point, const Eigen::Vector3d& force,
                     JointMatrix* out) {
  for (int i = 1; i <= point.frame; ++i)
    for (int j = 1; j <= point.frame; ++j)
      (*out)(i - 1, j - 1) += force.dot(PointJacobianColumnDerivative(frames, point, i, j));
}

}  // namespace

JointVector GravityTorque(const ArmParameters& arm, const ArmFrames& frames) {
  PositionJacobian jacobian;
  JointVector tau = JointVector::Zero();
  PointJacobian(frames, UpperArmCom(arm, frames), &jacobian);
  tau += jacobian.transpose() * (arm.upper_arm_mass * kGravityVector);
  PointJacobian(frames, ForearmCom(arm, frames), &jacobian);
  tau += jacobian.transpose() * (arm.forearm_mass * kGravityVector);
  return tau;
}

JointMatrix GravityStiffness(const ArmParameters& arm, const ArmFrames& frames,
                             const Eigen::Vector3d& f0, Endpoint endpoint) {
  JointMatrix g = JointMatrix::Zero();
  AddForceHessian(frames, UpperArmCom(arm, frames), arm.upper_arm_mass * kGravityVector, &g);
  AddForceHessian(frames, ForearmCom(arm, frames), arm.forearm_mass * kGravityVector, &g);
  if (!f0.isZero(0.0)) AddForceHessian(frames, EndpointPoint(frames, endpoint), f0, &g);
  return g;
}

}  // namespace tonus::arm
