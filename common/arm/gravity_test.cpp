#include "arm/gravity.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

namespace tonus::arm {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Potential energy of the two segments [J], the independent oracle for tau_g = -dV/dq.
double PotentialEnergy(const ArmParameters& arm, const JointVector& q) {
  ArmFrames frames;
  ForwardKinematics(arm, q, &frames);
  return kGravity * (arm.upper_arm_mass * UpperArmCom(arm, frames).position.z() +
                     arm.forearm_mass * ForearmCom(arm, frames).position.z());
}

JointVector TorqueAt(const ArmParameters& arm, const JointVector& q, const Eigen::Vector3d& f0) {
  ArmFrames frames;
  ForwardKinematics(arm, q, &frames);
  PositionJacobian j;
  PointJacobian(frames, EndpointPoint(frames, Endpoint::kPalm), &j);
  return GravityTorque(arm, frames) + j.transpose() * f0;
}

JointVector RandomPosture(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = angle(rng);
  return q;
}

TEST(Gravity, TorqueIsMinusGradientOfPotential) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(21);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector q = RandomPosture(rng);
    ArmFrames frames;
    ForwardKinematics(arm, q, &frames);
    const JointVector tau = GravityTorque(arm, frames);
    for (int k = 0; k < kNumJoints; ++k) {
      JointVector dq = JointVector::Zero();
      dq[k] = h;
      const double grad = (PotentialEnergy(arm, q + dq) - PotentialEnergy(arm, q - dq)) / (2 * h);
      EXPECT_NEAR(tau[k], -grad, 1e-7) << "joint " << k + 1;
    }
  }
}

// G(q) against central differences of tau_g (+ J^T f0), with and without a handle force.
TEST(Gravity, StiffnessMatchesCentralDifferencesOfTorque) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> force(-20.0, 20.0);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector q = RandomPosture(rng);
    const Eigen::Vector3d f0 =
        trial % 2 ? Eigen::Vector3d(force(rng), force(rng), force(rng)) : Eigen::Vector3d::Zero();
    ArmFrames frames;
    ForwardKinematics(arm, q, &frames);
    const JointMatrix g = GravityStiffness(arm, frames, f0);
    JointMatrix numeric;
    for (int k = 0; k < kNumJoints; ++k) {
      JointVector dq = JointVector::Zero();
      dq[k] = h;
      numeric.col(k) = (TorqueAt(arm, q + dq, f0) - TorqueAt(arm, q - dq, f0)) / (2 * h);
    }
    EXPECT_LT((g - numeric).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
  }
}

TEST(Gravity, StiffnessIsSymmetricWithoutHandleForce) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(29);
  for (int trial = 0; trial < 200; ++trial) {
    ArmFrames frames;
    ForwardKinematics(arm, RandomPosture(rng), &frames);
    const JointMatrix g = GravityStiffness(arm, frames);
    EXPECT_LT((g - g.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// A hanging arm is at a minimum of the potential: -G is positive semidefinite there (it adds
// stiffness); the arm raised straight up is at a maximum: -G is negative semidefinite.
TEST(Gravity, HangingArmGainsStiffnessRaisedArmLoses) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  // Search a posture with the arm straight down (palm, elbow below the shoulder): from q_init,
  // joint 2 lowers the upper arm in the thesis' DH; find it numerically to not depend on signs.
  double best = 1e9;
  JointVector hanging = InitialConfiguration(), raised = InitialConfiguration();
  double highest = -1e9;
  for (double q2 = -kPi; q2 <= kPi; q2 += kPi / 180.0)
    for (double q1 = -kPi; q1 <= kPi; q1 += kPi / 180.0) {
      JointVector q = InitialConfiguration();
      q[0] = q1;
      q[1] = q2;
      q[3] = 0.0;  // elbow straight
      ArmFrames f;
      ForwardKinematics(arm, q, &f);
      if (f.wrist().z() < best) best = f.wrist().z(), hanging = q;
      if (f.wrist().z() > highest) highest = f.wrist().z(), raised = q;
    }
  ASSERT_NEAR(best, -(arm.upper_arm_length + arm.forearm_length), 1e-3);
  ArmFrames frames;
  ForwardKinematics(arm, hanging, &frames);
  const Eigen::SelfAdjointEigenSolver<JointMatrix> hang(-GravityStiffness(arm, frames));
  EXPECT_GT(hang.eigenvalues().minCoeff(), -1e-3);
  EXPECT_GT(hang.eigenvalues().maxCoeff(), 1.0);  // N m/rad: it really adds stiffness
  ForwardKinematics(arm, raised, &frames);
  const Eigen::SelfAdjointEigenSolver<JointMatrix> up(-GravityStiffness(arm, frames));
  EXPECT_LT(up.eigenvalues().maxCoeff(), 1e-3);
  EXPECT_LT(up.eigenvalues().minCoeff(), -1.0);
}

}  // namespace
}  // namespace tonus::arm
