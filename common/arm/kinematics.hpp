#pragma once
// Forward kinematics and Jacobians of the 7-DOF arm (spec §2.1).
//
// Base frame: origin at the shoulder centre, z up, x to the subject's right, y forward.
// Standard (distal) Denavit-Hartenberg, T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), q_i =
// theta_i. A fixed row 0 (theta = -90 deg, alpha = -90 deg) maps the base frame to frame 0.
// Joint i (1..7) turns about z_{i-1} through o_{i-1}. Frame 3's origin is the elbow, frame 5's
// the wrist centre, frame 7's the palm centre.

#include <Eigen/Core>
#include <array>

#include "arm/arm_parameters.hpp"

namespace tonus::arm {

constexpr int kNumJoints = 7;
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;         // [rad]
using JointMatrix = Eigen::Matrix<double, kNumJoints, kNumJoints>;
using PositionJacobian = Eigen::Matrix<double, 3, kNumJoints>;    // [m/rad]
using GeometricJacobian = Eigen::Matrix<double, 6, kNumJoints>;   // rows: linear [m/rad], angular [1]

// The thesis' initial configuration (eq. 4.1): upper arm along +x, elbow flexed 90 deg, forearm
// along +y, in the horizontal plane through the shoulder.
JointVector InitialConfiguration();

// Where the endpoint of the stiffness model sits: palm centre (default) or wrist centre.
enum class Endpoint { kPalm, kWrist };

// Index of the frame whose origin is the endpoint (7 = palm, 5 = wrist).
int EndpointFrame(Endpoint endpoint);

// Every frame of one configuration, in the base frame. Frame k = 0..7; frame 0 is the fixed row.
struct ArmFrames {
  std::array<Eigen::Matrix3d, kNumJoints + 1> rotation;  // columns: x_k, y_k, z_k in base
  std::array<Eigen::Vector3d, kNumJoints + 1> origin;    // o_k in base [m]

  const Eigen::Vector3d& elbow() const { return origin[3]; }
  const Eigen::Vector3d& wrist() const { return origin[5]; }
  const Eigen::Vector3d& palm() const { return origin[7]; }
  // Axis of joint i (1..7) in base: z_{i-1}.
  Eigen::Vector3d JointAxis(int joint) const { return rotation[joint - 1].col(2); }
  // A point on the axis of joint i: o_{i-1}.
  const Eigen::Vector3d& JointOrigin(int joint) const { return origin[joint - 1]; }
};

// Forward kinematics: fills every frame. No allocation.
void ForwardKinematics(const ArmParameters& arm, const JointVector& q, ArmFrames* frames);

// A point rigidly attached to frame `frame` (so moved by joints 1..frame), e.g. a segment's
// centre of mass, the elbow (3), the wrist (5) or the palm (7).
struct BodyPoint {
  int frame = kNumJoints;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // in base [m]
};

// Centres of mass: upper arm on frame 2's z axis, forearm+hand on frame 4's z axis.
BodyPoint UpperArmCom(const ArmParameters& arm, const ArmFrames& frames);
BodyPoint ForearmCom(const ArmParameters& arm, const ArmFrames& frames);
BodyPoint EndpointPoint(const ArmFrames& frames, Endpoint endpoint);

// 3x7 position Jacobian d(point)/dq: column i = z_{i-1} x (p - o_{i-1}) for joints moving it.
void PointJacobian(const ArmFrames& frames, const BodyPoint& point, PositionJacobian* jacobian);

// 6x7 geometric Jacobian of the endpoint frame (linear velocity of the endpoint; angular velocity
// of the endpoint's frame), base-frame coordinates.
void EndpointGeometricJacobian(const ArmFrames& frames, Endpoint endpoint, GeometricJacobian* j);

// d(column i of the point's Jacobian)/d q_j, the exact second derivative of the kinematics.
Eigen::Vector3d PointJacobianColumnDerivative(const ArmFrames& frames, const BodyPoint& point,
                                              int column, int joint);

}  // namespace tonus::arm
