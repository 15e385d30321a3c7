#pragma once
// Gravity load and the G(q) stiffness term of spec §2.3.
//
//   tau_g(q) = sum_i J_com_i(q)^T m_i g,   g = (0, 0, -9.81) m/s^2 in the base frame
//   G(q)     = d(J(q)^T f0)/dq + d tau_g(q)/dq     (f0 held constant)
//
// tau_g is the generalised force of gravity (minus the gradient of the potential energy), so
// -d tau_g/dq is the Hessian of the potential: positive (stabilising) for a hanging arm, which
// then gains endpoint stiffness through K_C = J+^T [c Kbar - G] J+. G is computed analytically
// from the exact second derivatives of the kinematics; finite differences are only a test oracle.

#include "arm/kinematics.hpp"

namespace tonus::arm {

constexpr double kGravity = 9.81;  // [m/s^2], along -z of the base frame

// tau_g [N m] at the configuration whose frames are given.
JointVector GravityTorque(const ArmParameters& arm, const ArmFrames& frames);

// G(q) [N m/rad], 7x7. `f0` [N, base frame] is the static force the handle applies on the hand
// at the endpoint; zero by default. Symmetric when f0 = 0.
JointMatrix GravityStiffness(const ArmParameters& arm, const ArmFrames& frames,
                             const Eigen::Vector3d& f0 = Eigen::Vector3d::Zero(),
                             Endpoint endpoint = Endpoint::kPalm);

}  // namespace tonus::arm
