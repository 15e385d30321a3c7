#include "viz/scene.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "arm/kinematics.hpp"

namespace tonus::viz {
namespace {

std::array<double, 9> RowMajor(const Eigen::Matrix3d& m) {
  std::array<double, 9> a{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  return a;
}

// The thesis' initial configuration has a known geometry (eq. 4.1): upper arm along +x, elbow
// flexed 90 deg, forearm along +y, all in the horizontal plane through the shoulder.
TEST(VizSkeleton, InitialConfigurationIsTheThesisGeometry) {
  const auto arm = arm::ArmParameters::ThesisSubject();
  std::array<double, 7> q{};
  const arm::JointVector q0 = arm::InitialConfiguration();
  for (int i = 0; i < 7; ++i) q[static_cast<std::size_t>(i)] = q0(i);
  const Skeleton s = ArmSkeleton(arm, q);
  EXPECT_NEAR((s.elbow - Eigen::Vector3d(arm.upper_arm_length, 0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((s.wrist - Eigen::Vector3d(arm.upper_arm_length, arm.forearm_length, 0)).norm(), 0.0,
              1e-9);
  EXPECT_NEAR(s.palm.z(), 0.0, 1e-9);
  EXPECT_NEAR((s.palm - s.wrist).norm(), arm.hand_length, 1e-9);
  EXPECT_EQ(s.shoulder, Eigen::Vector3d::Zero());
}

// Segment lengths stay the arm's at random postures (the skeleton is rigid), and the points are
// the forward kinematics' frame origins 3, 5, 7.
TEST(VizSkeleton, RandomPosturesKeepSegmentLengthsAndMatchTheFrames) {
  const auto arm = arm::ArmParameters::FromAnthropometry(1.80, 75.0);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<double, 7> q{};
    arm::JointVector qv;
    for (int i = 0; i < 7; ++i) qv(i) = q[static_cast<std::size_t>(i)] = angle(rng);
    const Skeleton s = ArmSkeleton(arm, q);
    EXPECT_NEAR(s.elbow.norm(), arm.upper_arm_length, 1e-9);
    EXPECT_NEAR((s.wrist - s.elbow).norm(), arm.forearm_length, 1e-9);
    EXPECT_NEAR((s.palm - s.wrist).norm(), arm.hand_length, 1e-9);
    arm::ArmFrames frames;
    arm::ForwardKinematics(arm, qv, &frames);
    EXPECT_NEAR((s.palm - frames.origin[7]).norm(), 0.0, 1e-12);
  }
}

// Axes and magnitudes reproduce the eigenpairs of the symmetric part; the antisymmetric part of
// K (measured matrices have one) does not change them.
TEST(VizEllipsoid, AxesAreTheEigenpairsOfTheSymmetricPart) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix3d r = Eigen::Matrix3d::NullaryExpr([&] { return n(rng); });
    const Eigen::Matrix3d sym = 200.0 * (r * r.transpose()) + 50.0 * Eigen::Matrix3d::Identity();
    Eigen::Matrix3d skew = Eigen::Matrix3d::NullaryExpr([&] { return 30.0 * n(rng); });
    skew = (0.5 * (skew - skew.transpose())).eval();  // eval: no aliasing with the transpose
    const double scale = 3e-4;                        // m per N/m
    const Ellipsoid e = PrincipalEllipsoid(RowMajor(sym + skew), Eigen::Vector3d(1, 2, 3), scale);
    ASSERT_TRUE(e.finite);
    EXPECT_TRUE(e.definite);
    EXPECT_NEAR(e.axes.determinant(), 1.0, 1e-9);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d v = e.axes.col(i);
      EXPECT_NEAR(v.norm(), 1.0, 1e-9);
      EXPECT_NEAR((sym * v - e.eigenvalues(i) * v).norm(), 0.0, 1e-6 * e.eigenvalues.maxCoeff());
      EXPECT_NEAR(e.size(i), e.eigenvalues(i) * scale, 1e-12);
      // The pose rotation carries the ellipsoid's own axis i onto principal direction i.
      const Eigen::Vector3d unit = Eigen::Vector3d::Unit(i);
      EXPECT_NEAR((e.orientation * unit - v).norm(), 0.0, 1e-9);
    }
    EXPECT_LE(e.eigenvalues(0), e.eigenvalues(1));
    EXPECT_EQ(e.centre, Eigen::Vector3d(1, 2, 3));
  }
}

TEST(VizEllipsoid, IndefiniteAndNonFiniteAreFlagged) {
  Eigen::Matrix3d k = Eigen::Vector3d(300.0, -20.0, 100.0).asDiagonal();
  const Ellipsoid e = PrincipalEllipsoid(RowMajor(k), Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_FALSE(e.definite);
  EXPECT_NEAR(e.size(0), 0.02, 1e-12);  // |-20| * 1e-3
  std::array<double, 9> bad = RowMajor(k);
  bad[4] = std::nan("");
  EXPECT_FALSE(PrincipalEllipsoid(bad, Eigen::Vector3d::Zero(), 1e-3).finite);
}

// The top view agrees with the 3-D ellipsoid of a matrix without z coupling.
TEST(VizEllipse, TopViewMatchesThePlanarEigenproblem) {
  const double angle = 0.4;
  Eigen::Matrix3d rot = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d k =
      rot * Eigen::Vector3d(800.0, 300.0, 10.0).asDiagonal() * rot.transpose();
  const Ellipse2d e = TopViewEllipse(RowMajor(k), 1e-3);
  EXPECT_NEAR(e.major_value, 800.0, 1e-9);
  EXPECT_NEAR(e.minor_value, 300.0, 1e-9);
  EXPECT_NEAR(e.angle_rad, angle, 1e-9);
  EXPECT_NEAR(e.major, 0.4, 1e-12);  // semi-axis = diameter / 2 = 800 * 1e-3 / 2
  EXPECT_NEAR(e.minor, 0.15, 1e-12);
  // A major axis along -x+y direction folds into (-pi/2, pi/2].
  rot = Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d k2 =
      rot * Eigen::Vector3d(800.0, 300.0, 10.0).asDiagonal() * rot.transpose();
  EXPECT_NEAR(TopViewEllipse(RowMajor(k2), 1e-3).angle_rad, 2.5 - M_PI, 1e-9);
}

TEST(VizColour, BlendsFromRelaxedToStiff) {
  const Rgba low = ColourByActivation(0.0, 0.1, 1.0, 0.5);
  const Rgba high = ColourByActivation(2.0, 0.1, 1.0, 0.5);
  const Rgba mid = ColourByActivation(0.55, 0.1, 1.0, 0.5);
  EXPECT_DOUBLE_EQ(low.b, 1.0);
  EXPECT_DOUBLE_EQ(high.r, 1.0);
  EXPECT_NEAR(mid.r, 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(mid.a, 0.5);
  EXPECT_DOUBLE_EQ(ColourByActivation(std::nan(""), 0.1, 1.0, 1.0).r, 0.5);
}

}  // namespace
}  // namespace tonus::viz
