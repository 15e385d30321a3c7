#include "arm/triangle.hpp"

#include <gtest/gtest.h>

#include <random>

namespace tonus::arm {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// Property: for thousands of seeded random arm triangles, the forward kinematics of the mapped
// q puts the elbow at l_u r and the wrist at l_u r + l_l f (1e-9 m).
TEST(Triangle, RoundTripPlacesElbowAndWrist) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> wrist(-kPi, kPi);
  double worst = 0.0;
  for (int trial = 0; trial < 5000; ++trial) {
    const Eigen::Vector3d r = RandomUnit(rng);
    const Eigen::Vector3d f = RandomUnit(rng);
    TriangleMappingStatus status;
    const ArmTriangle triangle = TriangleFromDirections(r, f, -Eigen::Vector3d::UnitZ(), &status);
    JointVector q;
    for (int i = 4; i < 7; ++i) q[i] = wrist(rng);
    TriangleToJoints(triangle, kPi / 2, &q, &status);
    ArmFrames frames;
    ForwardKinematics(arm, q, &frames);
    const Eigen::Vector3d elbow = arm.upper_arm_length * r;
    const Eigen::Vector3d wrist_pos = elbow + arm.forearm_length * f;
    worst = std::max({worst, (frames.elbow() - elbow).norm(), (frames.wrist() - wrist_pos).norm()});
    ASSERT_LT((frames.elbow() - elbow).norm(), 1e-9) << "trial " << trial;
    ASSERT_LT((frames.wrist() - wrist_pos).norm(), 1e-9) << "trial " << trial;
  }
  RecordProperty("worst_position_error_m", std::to_string(worst));
}

// Forward then inverse: q -> frames -> triangle -> q' reproduces the positions of q.
TEST(Triangle, JointsToTriangleToJointsReproducesPositions) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int trial = 0; trial < 2000; ++trial) {
    JointVector q;
    for (int i = 0; i < 7; ++i) q[i] = angle(rng);
    ArmFrames frames, back;
    ForwardKinematics(arm, q, &frames);
    TriangleMappingStatus status;
    const ArmTriangle triangle = TriangleFromFrames(frames, -Eigen::Vector3d::UnitZ(), &status);
    JointVector q_back = q;
    TriangleToJoints(triangle, q[0], &q_back, &status);
    ForwardKinematics(arm, q_back, &back);
    ASSERT_LT((back.elbow() - frames.elbow()).norm(), 1e-9);
    ASSERT_LT((back.wrist() - frames.wrist()).norm(), 1e-9);
    // The elbow angle is unique up to the mirror q4 -> -q4 (the mapping returns q4 in [-pi, 0]).
    EXPECT_NEAR(std::cos(q_back[3]), std::cos(q[3]), 1e-9);
    EXPECT_LE(q_back[3], 1e-12);
  }
}

// Singularities: r sweeping through joint 1's axis, and the arm straightening. Output finite,
// elbow and wrist continuous (no jump larger than the input step allows), the held flags set.
TEST(Triangle, SingularitiesStayFiniteAndContinuous) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  const double step = 1e-4;  // rad of sweep per sample
  Eigen::Vector3d previous_elbow = Eigen::Vector3d::Zero(), previous_wrist = previous_elbow;
  double q1 = kPi / 2;
  Eigen::Vector3d l = -Eigen::Vector3d::UnitZ();
  bool saw_longitude_held = false, saw_plane_held = false;
  for (int k = -2000; k <= 2000; ++k) {
    const double s = k * step;
    // Upper arm through +x (exactly at k = 0), forearm straightening through alpha = pi at k = 0.
    const Eigen::Vector3d r = Eigen::Vector3d(std::cos(s), std::sin(s) * 0.6, std::sin(s) * 0.8);
    const Eigen::Vector3d f =
        (std::cos(s) * r + std::sin(s) * Eigen::Vector3d(0, 0.8, -0.6)).normalized();
    TriangleMappingStatus status;
    const ArmTriangle triangle = TriangleFromDirections(r, f, l, &status);
    saw_plane_held |= status.plane_held;
    l = triangle.l;
    JointVector q = InitialConfiguration();
    TriangleToJoints(triangle, q1, &q, &status);
    saw_longitude_held |= status.longitude_held;
    q1 = q[0];
    ASSERT_TRUE(q.allFinite()) << "k = " << k;
    ArmFrames frames;
    ForwardKinematics(arm, q, &frames);
    const double reach = arm.upper_arm_length + arm.forearm_length;
    if (k > -2000) {
      EXPECT_LT((frames.elbow() - previous_elbow).norm(), 2 * step * reach) << "k = " << k;
      EXPECT_LT((frames.wrist() - previous_wrist).norm(), 4 * step * reach) << "k = " << k;
    }
    EXPECT_LT((frames.wrist() - (arm.upper_arm_length * r + arm.forearm_length * f)).norm(), 1e-9);
    previous_elbow = frames.elbow();
    previous_wrist = frames.wrist();
  }
  EXPECT_TRUE(saw_longitude_held);
  EXPECT_TRUE(saw_plane_held);
}

}  // namespace
}  // namespace tonus::arm
