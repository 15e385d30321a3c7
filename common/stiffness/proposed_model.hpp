#pragma once
// The reduced-complexity endpoint stiffness model (thesis eq. 3.12, spec §2.6):
//
//   K_C(p, q) = J+^T(q) [ c(p) Kbar_J - G(q) ] J+(q)
//
// Translational 3x3 from the 3x7 position Jacobian of the endpoint (what the admittance
// controller needs), and optionally the 6x6 form from the 6x7 geometric Jacobian (the 3x3 is not
// the corner of the 6x6: the pseudo-inverses differ). J+ = J^T (J J^T)^-1; near singular postures
// (manipulability sqrt(det J J^T) below a threshold) damped least squares with a damping that
// grows continuously from 0 at the threshold, and the estimate is flagged degraded.

#include <Eigen/Core>
#include <string>

#include "arm/gravity.hpp"
#include "arm/kinematics.hpp"
#include "stiffness/size_index.hpp"

namespace tonus::stiffness {

using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct ProposedModelOptions {
  arm::Endpoint endpoint = arm::Endpoint::kPalm;  // where K_C acts (spec §2.1 default: palm)
  bool compute_6x6 = false;                       // also the 6x6 from the geometric Jacobian
  // Manipulability sqrt(det(J J^T)) of the 3x7 position Jacobian [m^3] below which the
  // pseudo-inverse is damped and the estimate flagged degraded. The thesis' trial postures have
  // 0.021-0.054 m^3; q_init itself is singular (0: joints 1 and 3 aligned, no horizontal shoulder
  // swing) and a noisy posture near it reaches 1e-3-1e-2 with endpoint stiffness of 1e5-1e6 N/m
  // along the singular direction: 0.01 flags those and none of the trials.
  double min_manipulability = 1e-2;
  // Largest damping lambda [m] of the damped least squares (reached at zero manipulability):
  // bounds |J+| by 1 / (2 lambda) = 10 /m along a singular direction.
  double max_damping = 0.05;
  // Same two for the 6x7 geometric Jacobian (mixed units, m^3 rad^3 / m^0).
  double min_manipulability_6 = 1e-5;
  double max_damping_6 = 0.02;
  // Largest plausible endpoint stiffness [N/m] (largest eigenvalue of sym(K_C)): several thousand
  // N/m co-contracted (Gomi & Osu 1998; Perreault et al. 2004), the retuner's k_h_max. Above it
  // the estimate is flagged degraded (valid = 0 downstream): near q_init the pseudo-inverse still
  // amplifies K_J to 1e4-1e5 N/m at manipulabilities just above min_manipulability.
  double max_endpoint_stiffness = 5000.0;

  bool IsValid(std::string* why) const;
};

// Everything the estimator needs that does not change per sample.
struct ProposedModel {
  arm::ArmParameters arm;
  arm::JointMatrix kbar_j = arm::JointMatrix::Zero();  // [N m/rad], joint stiffness at rest
  SizeIndexParameters size_index;
  ProposedModelOptions options;

  bool IsValid(std::string* why) const;
};

struct StiffnessInput {
  arm::JointVector q = arm::JointVector::Zero();  // [rad]
  double p = 0.0;                                 // co-activation index (eq. 3.20)
  Eigen::Vector3d f0 = Eigen::Vector3d::Zero();   // handle force on the hand [N, base frame]
};

struct StiffnessEstimate {
  bool valid = false;            // false: input rejected, `reason` says why, matrices are zero
  bool degraded = false;         // near a singular posture: damped pseudo-inverse used
  std::string reason;            // empty when valid and not degraded
  Matrix3 k = Matrix3::Zero();   // translational endpoint stiffness [N/m], base frame
  Matrix6 k6 = Matrix6::Zero();  // 6x6 (if computed): [N/m, N/rad; N m/m, N m/rad]
  double c = 1.0;                // c(p)
  double manipulability = 0.0;   // sqrt(det(J J^T)) of the 3x7 position Jacobian [m^3]
  Eigen::Vector3d endpoint = Eigen::Vector3d::Zero();  // [m, base frame]
};

// Preallocated scratch so a sample allocates nothing (the reason string aside, which only
// allocates on the rare rejected or degraded sample).
struct ProposedWorkspace {
  arm::ArmFrames frames;
  arm::PositionJacobian j3;
  arm::GeometricJacobian j6;
  arm::JointMatrix joint_stiffness;
  Eigen::Matrix<double, arm::kNumJoints, 3> pinv3;
  Eigen::Matrix<double, arm::kNumJoints, 6> pinv6;
};

// One estimate. Never throws; rejects non-finite or out-of-range input with a reason.
void EstimateProposed(const ProposedModel& model, const StiffnessInput& input,
                      ProposedWorkspace* workspace, StiffnessEstimate* out);

// J+ (7xN) of a full-row-rank N x 7 Jacobian, damped below `min_manipulability`.
// Returns true when damping was applied. `manipulability` receives sqrt(det(J J^T)).
template <int Rows>
bool DampedPseudoInverse(const Eigen::Matrix<double, Rows, arm::kNumJoints>& j,
                         double min_manipulability, double max_damping,
                         Eigen::Matrix<double, arm::kNumJoints, Rows>* pinv,
                         double* manipulability);

}  // namespace tonus::stiffness
