#include "stiffness/proposed_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

namespace tonus::stiffness {
namespace {

constexpr double kPi = 3.14159265358979323846;

arm::JointVector RandomPosture(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  arm::JointVector q;
  for (int i = 0; i < arm::kNumJoints; ++i) q[i] = angle(rng);
  return q;
}

Matrix3 RandomSpd(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Matrix3 a;
  for (int i = 0; i < 9; ++i) a(i) = u(rng);
  return 300.0 * (a * a.transpose() + Matrix3::Identity());
}

ProposedModel MasslessModel() {
  ProposedModel model;
  model.arm = arm::ArmParameters::ThesisSubject();
  model.arm.upper_arm_mass = 1e-300;  // G(q) ~ 0: only the joint stiffness maps
  model.arm.forearm_mass = 1e-300;
  return model;
}

// Closed form: with G = 0 and Kbar_J = J^T K J at q, J J+ = I gives K_C = c(p) K exactly.
TEST(ProposedModel, ReproducesAJointStiffnessBuiltFromACartesianOne) {
  std::mt19937_64 rng(31);
  ProposedModel model = MasslessModel();
  model.size_index = {1.0, 2.0, 0.0};
  ProposedWorkspace ws;
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const arm::JointVector q = RandomPosture(rng);
    arm::ArmFrames frames;
    arm::ForwardKinematics(model.arm, q, &frames);
    arm::PositionJacobian j;
    arm::PointJacobian(frames, arm::EndpointPoint(frames, arm::Endpoint::kPalm), &j);
    const double w = std::sqrt((j * j.transpose()).determinant());
    if (w < 1.5 * model.options.min_manipulability) continue;
    const Matrix3 k_target = RandomSpd(rng);
    model.kbar_j = j.transpose() * k_target * j;
    for (double p : {0.0, 0.7}) {
      StiffnessEstimate out;
      EstimateProposed(model, {q, p, Eigen::Vector3d::Zero()}, &ws, &out);
      ASSERT_TRUE(out.valid);
      EXPECT_FALSE(out.degraded);
      const double c = SizeIndex(p, model.size_index);
      EXPECT_LT((out.k - c * k_target).norm() / k_target.norm(), 1e-9) << "trial " << trial;
      EXPECT_DOUBLE_EQ(out.c, c);
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(ProposedModel, SixBySixReproducesACartesianOneAndDiffersFromThe3x3Corner) {
  std::mt19937_64 rng(37);
  ProposedModel model = MasslessModel();
  model.options.compute_6x6 = true;
  ProposedWorkspace ws;
  const arm::JointVector q = arm::InitialConfiguration() + arm::JointVector::Constant(0.3);
  arm::ArmFrames frames;
  arm::ForwardKinematics(model.arm, q, &frames);
  arm::GeometricJacobian j6;
  arm::EndpointGeometricJacobian(frames, arm::Endpoint::kPalm, &j6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Matrix6 a;
  for (int i = 0; i < 36; ++i) a(i) = u(rng);
  const Matrix6 k_target = 100.0 * (a * a.transpose() + Matrix6::Identity());
  model.kbar_j = j6.transpose() * k_target * j6;
  StiffnessEstimate out;
  EstimateProposed(model, {q, 0.0, Eigen::Vector3d::Zero()}, &ws, &out);
  ASSERT_TRUE(out.valid);
  EXPECT_LT((out.k6 - k_target).norm() / k_target.norm(), 1e-8);
  // The 3x3 from the position Jacobian is not the translational corner of the 6x6.
  EXPECT_GT((out.k - out.k6.topLeftCorner<3, 3>()).norm() / out.k.norm(), 1e-3);
}

// Gravity alone (Kbar = 0): K_C = -J+^T G J+, compared with G and J by central differences.
TEST(ProposedModel, GravityTermMatchesFiniteDifferenceOracle) {
  ProposedModel model;
  model.arm = arm::ArmParameters::ThesisSubject();
  std::mt19937_64 rng(41);
  ProposedWorkspace ws;
  for (int trial = 0; trial < 30; ++trial) {
    const arm::JointVector q = RandomPosture(rng);
    StiffnessEstimate out;
    EstimateProposed(model, {q, 0.0, Eigen::Vector3d::Zero()}, &ws, &out);
    if (out.degraded) continue;
    const double h = 1e-5;
    arm::JointMatrix g;
    arm::PositionJacobian j;
    for (int k = 0; k < 7; ++k) {
      arm::JointVector dq = arm::JointVector::Zero();
      dq[k] = h;
      arm::ArmFrames plus, minus;
      arm::ForwardKinematics(model.arm, q + dq, &plus);
      arm::ForwardKinematics(model.arm, q - dq, &minus);
      g.col(k) =
          (arm::GravityTorque(model.arm, plus) - arm::GravityTorque(model.arm, minus)) / (2 * h);
      j.col(k) = (plus.palm() - minus.palm()) / (2 * h);
    }
    const Eigen::Matrix<double, 7, 3> pinv = j.transpose() * (j * j.transpose()).inverse();
    const Matrix3 expected = -pinv.transpose() * g * pinv;
    EXPECT_LT((out.k - expected).norm(), 1e-4 * (1.0 + expected.norm())) << "trial " << trial;
  }
}

TEST(ProposedModel, SymmetricJointStiffnessGivesSymmetricEndpointStiffness) {
  std::mt19937_64 rng(43);
  ProposedModel model;
  model.arm = arm::ArmParameters::ThesisSubject();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  arm::JointMatrix a;
  for (int i = 0; i < 49; ++i) a(i) = u(rng);
  model.kbar_j = 5.0 * (a * a.transpose());
  ProposedWorkspace ws;
  for (int trial = 0; trial < 100; ++trial) {
    StiffnessEstimate out;
    EstimateProposed(model, {RandomPosture(rng), 0.4, Eigen::Vector3d::Zero()}, &ws, &out);
    ASSERT_TRUE(out.valid);
    EXPECT_LT((out.k - out.k.transpose()).norm(), 1e-9 * (1.0 + out.k.norm()));
  }
}

// A straightened arm is singular for radial motion: the estimate stays bounded, is flagged
// degraded, and changes continuously as the elbow straightens.
TEST(ProposedModel, NearSingularPostureIsBoundedContinuousAndDegraded) {
  ProposedModel model;
  model.arm = arm::ArmParameters::ThesisSubject();
  model.kbar_j = 10.0 * arm::JointMatrix::Identity();
  ProposedWorkspace ws;
  Matrix3 previous = Matrix3::Zero();
  bool saw_degraded = false;
  for (int k = 0; k <= 400; ++k) {
    arm::JointVector q = arm::InitialConfiguration();
    q[3] = -kPi / 2 * (1.0 - k / 400.0);  // elbow from 90 deg flexed to straight
    q[5] = kPi / 2;                       // wrist straight
    StiffnessEstimate out;
    EstimateProposed(model, {q, 0.0, Eigen::Vector3d::Zero()}, &ws, &out);
    ASSERT_TRUE(out.valid);
    ASSERT_TRUE(out.k.allFinite());
    saw_degraded |= out.degraded;
    if (out.degraded) {
      EXPECT_FALSE(out.reason.empty());
    }
    EXPECT_LT(out.k.norm(), 1e6);
    if (k > 0) {
      EXPECT_LT((out.k - previous).norm(), 0.05 * (1.0 + out.k.norm()) + 50.0) << k;
    }
    previous = out.k;
  }
  EXPECT_TRUE(saw_degraded);
}

// Issue 13 / 12: noisy postures near q_init (manipulability just above min_manipulability) used to
// give valid estimates of 1e4-1e5 N/m. No estimate trusted downstream exceeds the bound now.
TEST(ProposedModel, NearInitialConfigurationNoTrustedImplausibleStiffness) {
  ProposedModel model;
  model.arm = arm::ArmParameters::ThesisSubject();
  model.kbar_j = 40.0 * arm::JointMatrix::Identity();
  ProposedWorkspace ws;
  std::mt19937_64 rng(13);
  std::normal_distribution<double> noise(0.0, 0.15);
  int implausible = 0, trusted = 0;
  for (int k = 0; k < 2000; ++k) {
    arm::JointVector q = arm::InitialConfiguration();
    for (int i = 0; i < arm::kNumJoints; ++i) q[i] += noise(rng);
    StiffnessEstimate out;
    EstimateProposed(model, {q, 1.0, Eigen::Vector3d::Zero()}, &ws, &out);
    ASSERT_TRUE(out.valid);
    const double k_max =
        Eigen::SelfAdjointEigenSolver<Matrix3>(0.5 * (out.k + out.k.transpose())).eigenvalues()(2);
    if (!out.degraded) {
      ++trusted;
      EXPECT_LE(k_max, model.options.max_endpoint_stiffness) << k;
    } else if (out.reason.find("implausible") != std::string::npos) {
      ++implausible;
      EXPECT_GT(k_max, model.options.max_endpoint_stiffness);
    }
  }
  EXPECT_GT(implausible, 20);  // the bound is what catches them (not the manipulability alone)
  EXPECT_GT(trusted, 20);
  std::printf("near q_init: %d trusted, %d implausible of 2000\n", trusted, implausible);
}

TEST(ProposedModel, NonFiniteInputIsRejectedWithAReason) {
  ProposedModel model;
  model.arm = arm::ArmParameters::ThesisSubject();
  ProposedWorkspace ws;
  StiffnessEstimate out;
  StiffnessInput input{arm::InitialConfiguration(), 0.1, Eigen::Vector3d::Zero()};
  input.q[2] = NAN;
  EstimateProposed(model, input, &ws, &out);
  EXPECT_FALSE(out.valid);
  EXPECT_NE(out.reason.find("q"), std::string::npos);
  EXPECT_TRUE(out.k.isZero());
  input.q = arm::InitialConfiguration();
  input.p = INFINITY;
  EstimateProposed(model, input, &ws, &out);
  EXPECT_FALSE(out.valid);
  EXPECT_NE(out.reason.find("p"), std::string::npos);
  input.p = 0.0;
  input.f0.x() = NAN;
  EstimateProposed(model, input, &ws, &out);
  EXPECT_FALSE(out.valid);
}

TEST(ProposedModel, InvalidModelNamesTheField) {
  ProposedModel model;
  model.arm = arm::ArmParameters::ThesisSubject();
  model.kbar_j(4, 4) = -1.0;
  std::string why;
  EXPECT_FALSE(model.IsValid(&why));
  EXPECT_NE(why.find("kbar_j[4][4]"), std::string::npos) << why;
}

}  // namespace
}  // namespace tonus::stiffness
