#include "arm/kinematics.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace tonus::arm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfPi = kPi / 2.0;

// DH row (theta offset is never added: q_i = theta_i), d and a in metres, alpha in rad.
struct DhRow {
  double d;
  double a;
  double alpha;
};

// Rz(theta) Tz(d) Tx(a) Rx(alpha), written out (closed form avoids building 4x4 products).
void DhStep(double theta, const DhRow& row, const Eigen::Matrix3d& r_prev,
            const Eigen::Vector3d& o_prev, Eigen::Matrix3d* r, Eigen::Vector3d* o) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  Eigen::Matrix3d local;
  local << ct, -st * ca, st * sa,  //
      st, ct * ca, -ct * sa,       //
      0.0, sa, ca;
  const Eigen::Vector3d offset(row.a * ct, row.a * st, row.d);
  *o = o_prev + r_prev * offset;
  *r = r_prev * local;
}

}  // namespace

JointVector InitialConfiguration() {
  JointVector q;
  q << kHalfPi, 0.0, kHalfPi, -kHalfPi, -kHalfPi, kHalfPi, 0.0;
  return q;
}

int EndpointFrame(Endpoint endpoint) { return endpoint == Endpoint::kPalm ? 7 : 5; }

void ForwardKinematics(const ArmParameters& arm, const JointVector& q, ArmFrames* frames) {
  const DhRow rows[kNumJoints] = {
      {0.0, 0.0, kHalfPi},                  // 1
      {0.0, 0.0, -kHalfPi},                 // 2
      {arm.upper_arm_length, 0.0, kHalfPi},  // 3: elbow at l_u along z_2
      {0.0, 0.0, -kHalfPi},                 // 4
      {arm.forearm_length, 0.0, kHalfPi},   // 5: wrist at l_l along z_4
      {0.0, 0.0, -kHalfPi},                 // 6
      {0.0, arm.hand_length, kPi},          // 7: palm at l_h along x_7
  };
  // Fixed row 0: theta = -90 deg, d = a = 0, alpha = -90 deg.
  DhStep(-kHalfPi, DhRow{0.0, 0.0, -kHalfPi}, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
         &frames->rotation[0], &frames->origin[0]);
  for (int i = 0; i < kNumJoints; ++i)
    DhStep(q[i], rows[i], frames->rotation[i], frames->origin[i], &frames->rotation[i + 1],
           &frames->origin[i + 1]);
}

BodyPoint UpperArmCom(const ArmParameters& arm, const ArmFrames& frames) {
  return {2, frames.origin[2] + arm.upper_arm_com * frames.rotation[2].col(2)};
}

BodyPoint ForearmCom(const ArmParameters& arm, const ArmFrames& frames) {
  return {4, frames.origin[4] + arm.forearm_com * frames.rotation[4].col(2)};
}

BodyPoint EndpointPoint(const ArmFrames& frames, Endpoint endpoint) {
  const int frame = EndpointFrame(endpoint);
  return {frame, frames.origin[frame]};
}

void PointJacobian(const ArmFrames& frames, const BodyPoint& point, PositionJacobian* jacobian) {
  for (int i = 1; i <= kNumJoints; ++i) {
    if (i <= point.frame)
      jacobian->col(i - 1) = frames.JointAxis(i).cross(point.position - frames.JointOrigin(i));
    else
      jacobian->col(i - 1).setZero();
  }
}

void EndpointGeometricJacobian(const ArmFrames& frames, Endpoint endpoint, GeometricJacobian* j) {
  const BodyPoint point = EndpointPoint(frames, endpoint);
  for (int i = 1; i <= kNumJoints; ++i) {
    if (i <= point.frame) {
      const Eigen::Vector3d axis = frames.JointAxis(i);
      j->block<3, 1>(0, i - 1) = axis.cross(point.position - frames.JointOrigin(i));
      j->block<3, 1>(3, i - 1) = axis;
    } else {
      j->col(i - 1).setZero();
    }
  }
}

Eigen::Vector3d PointJacobianColumnDerivative(const ArmFrames& frames, const BodyPoint& point,
                                              int column, int joint) {
  // Column i = z_{i-1} x (p - o_{i-1}). Turning joint j moves every frame >= j rigidly about
  // axis w_j = z_{j-1} through o_{j-1}:
  //  j < i:  z_{i-1} and (p - o_{i-1}) both turn, so d col_i = w_j x col_i;
  //  j >= i: only p moves (if j <= frame of p), so d col_i = z_{i-1} x (w_j x (p - o_{j-1})).
  const int i = column, j = joint;
  if (i > point.frame || j > point.frame) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d w_j = frames.JointAxis(j);
  const Eigen::Vector3d z_i = frames.JointAxis(i);
  if (j < i) return w_j.cross(z_i.cross(point.position - frames.JointOrigin(i)));
  return z_i.cross(w_j.cross(point.position - frames.JointOrigin(j)));
}

}  // namespace tonus::arm
