#include "arm/kinematics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace tonus::arm {
namespace {

constexpr double kPi = 3.14159265358979323846;

JointVector RandomPosture(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = angle(rng);
  return q;
}

TEST(ArmParameters, ThesisSubjectFollowsTheRatios) {
  const ArmParameters p = ArmParameters::ThesisSubject();
  EXPECT_NEAR(p.upper_arm_length, 0.186 * 1.635, 1e-12);
  EXPECT_NEAR(p.forearm_length, 0.146 * 1.635, 1e-12);
  EXPECT_NEAR(p.hand_length, 0.5 * 0.108 * 1.635, 1e-12);
  EXPECT_NEAR(p.upper_arm_mass, 0.028 * 59, 1e-12);
  EXPECT_NEAR(p.upper_arm_com, 0.436 * p.upper_arm_length, 1e-12);
  EXPECT_NEAR(p.forearm_mass, 0.022 * 59, 1e-12);
  EXPECT_NEAR(p.forearm_com, 0.682 * p.forearm_length, 1e-12);
  std::string why;
  EXPECT_TRUE(p.IsValid(&why)) << why;
}

TEST(ArmParameters, InvalidFieldIsNamed) {
  ArmParameters p = ArmParameters::ThesisSubject();
  p.forearm_mass = -1.0;
  std::string why;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("forearm_mass"), std::string::npos) << why;
  p = ArmParameters::ThesisSubject();
  p.upper_arm_com = 1.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("upper_arm_com"), std::string::npos) << why;
}

// Spec §2.1: at q_init the upper arm points along +x, the elbow is flexed 90 deg and the
// forearm points along +y, all in the horizontal plane through the shoulder.
TEST(Kinematics, InitialConfigurationIsThePlanarPosture) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  ArmFrames frames;
  ForwardKinematics(arm, InitialConfiguration(), &frames);
  EXPECT_TRUE(frames.elbow().isApprox(Eigen::Vector3d(arm.upper_arm_length, 0, 0), 1e-12))
      << frames.elbow().transpose();
  const Eigen::Vector3d forearm = frames.wrist() - frames.elbow();
  EXPECT_TRUE(forearm.isApprox(Eigen::Vector3d(0, arm.forearm_length, 0), 1e-12))
      << forearm.transpose();
  // Wrist straight at q_init: the palm continues along the forearm.
  const Eigen::Vector3d hand = frames.palm() - frames.wrist();
  EXPECT_TRUE(hand.isApprox(Eigen::Vector3d(0, arm.hand_length, 0), 1e-12)) << hand.transpose();
}

TEST(Kinematics, FramesStayOrthonormalAndLinksKeepTheirLengths) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(7);
  ArmFrames frames;
  for (int trial = 0; trial < 200; ++trial) {
    ForwardKinematics(arm, RandomPosture(rng), &frames);
    for (const auto& r : frames.rotation) {
      EXPECT_TRUE((r.transpose() * r).isIdentity(1e-12));
      EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    }
    EXPECT_NEAR(frames.elbow().norm(), arm.upper_arm_length, 1e-12);
    EXPECT_NEAR((frames.wrist() - frames.elbow()).norm(), arm.forearm_length, 1e-12);
    EXPECT_NEAR((frames.palm() - frames.wrist()).norm(), arm.hand_length, 1e-12);
  }
}

// Jacobians against central differences of the forward kinematics.
TEST(Kinematics, JacobiansMatchCentralDifferences) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(11);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector q = RandomPosture(rng);
    ArmFrames frames, plus, minus;
    ForwardKinematics(arm, q, &frames);
    PositionJacobian j_palm, j_upper, j_fore;
    GeometricJacobian j6;
    PointJacobian(frames, EndpointPoint(frames, Endpoint::kPalm), &j_palm);
    PointJacobian(frames, UpperArmCom(arm, frames), &j_upper);
    PointJacobian(frames, ForearmCom(arm, frames), &j_fore);
    EndpointGeometricJacobian(frames, Endpoint::kWrist, &j6);
    for (int k = 0; k < kNumJoints; ++k) {
      JointVector dq = JointVector::Zero();
      dq[k] = h;
      ForwardKinematics(arm, q + dq, &plus);
      ForwardKinematics(arm, q - dq, &minus);
      const Eigen::Vector3d d_palm = (plus.palm() - minus.palm()) / (2 * h);
      const Eigen::Vector3d d_upper =
          (UpperArmCom(arm, plus).position - UpperArmCom(arm, minus).position) / (2 * h);
      const Eigen::Vector3d d_fore =
          (ForearmCom(arm, plus).position - ForearmCom(arm, minus).position) / (2 * h);
      const Eigen::Vector3d d_wrist = (plus.wrist() - minus.wrist()) / (2 * h);
      EXPECT_LT((j_palm.col(k) - d_palm).norm(), 1e-8) << "palm joint " << k + 1;
      EXPECT_LT((j_upper.col(k) - d_upper).norm(), 1e-8) << "upper COM joint " << k + 1;
      EXPECT_LT((j_fore.col(k) - d_fore).norm(), 1e-8) << "forearm COM joint " << k + 1;
      EXPECT_LT((j6.block<3, 1>(0, k) - d_wrist).norm(), 1e-8) << "wrist joint " << k + 1;
      // Angular part: R' R^T = [w]x for the wrist frame (5).
      const Eigen::Matrix3d dr = (plus.rotation[5] - minus.rotation[5]) / (2 * h);
      const Eigen::Matrix3d omega = dr * frames.rotation[5].transpose();
      const Eigen::Vector3d w(omega(2, 1), omega(0, 2), omega(1, 0));
      EXPECT_LT((j6.block<3, 1>(3, k) - w).norm(), 1e-7) << "angular joint " << k + 1;
    }
  }
}

TEST(Kinematics, JacobianColumnDerivativesMatchCentralDifferences) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(13);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomPosture(rng);
    ArmFrames frames, plus, minus;
    ForwardKinematics(arm, q, &frames);
    const BodyPoint palm = EndpointPoint(frames, Endpoint::kPalm);
    for (int j = 1; j <= kNumJoints; ++j) {
      JointVector dq = JointVector::Zero();
      dq[j - 1] = h;
      ForwardKinematics(arm, q + dq, &plus);
      ForwardKinematics(arm, q - dq, &minus);
      PositionJacobian jp, jm;
      PointJacobian(plus, EndpointPoint(plus, Endpoint::kPalm), &jp);
      PointJacobian(minus, EndpointPoint(minus, Endpoint::kPalm), &jm);
      for (int i = 1; i <= kNumJoints; ++i) {
        const Eigen::Vector3d numeric = (jp.col(i - 1) - jm.col(i - 1)) / (2 * h);
        EXPECT_LT((PointJacobianColumnDerivative(frames, palm, i, j) - numeric).norm(), 1e-7)
            << "column " << i << " joint " << j;
      }
    }
  }
}

}  // namespace
}  // namespace tonus::arm
