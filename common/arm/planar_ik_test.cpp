#include "arm/planar_ik.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

namespace tonus::arm {
namespace {

TEST(PlanarIk, ReachesTargetsInTheHorizontalPlaneWithWristStraight) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> x(-0.3, 0.4), y(0.05, 0.55);
  int solved = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector2d target(x(rng), y(rng));
    for (Endpoint endpoint : {Endpoint::kPalm, Endpoint::kWrist}) {
      const PlanarIkResult ik = SolvePlanarIk(arm, target, endpoint);
      if (!ik.reachable) {
        EXPECT_FALSE(ik.reason.empty());
        continue;
      }
      ++solved;
      ArmFrames frames;
      ForwardKinematics(arm, ik.q, &frames);
      const Eigen::Vector3d hand = frames.origin[EndpointFrame(endpoint)];
      EXPECT_LT((hand - Eigen::Vector3d(target.x(), target.y(), 0)).norm(), 1e-9);
      EXPECT_LT(ik.reach_residual, 1e-9);
      // Whole arm in the horizontal plane, wrist straight (palm continues the forearm).
      EXPECT_NEAR(frames.elbow().z(), 0.0, 1e-12);
      EXPECT_NEAR(frames.palm().z(), 0.0, 1e-12);
      const Eigen::Vector3d forearm = (frames.wrist() - frames.elbow()).normalized();
      const Eigen::Vector3d hand_dir = (frames.palm() - frames.wrist()).normalized();
      EXPECT_NEAR(forearm.dot(hand_dir), 1.0, 1e-12);
      // Elbow outside: lateral (right) of the shoulder-hand line.
      const Eigen::Vector3d line(target.x(), target.y(), 0);
      EXPECT_LT(line.cross(frames.elbow()).z(), 1e-12);
    }
  }
  EXPECT_GT(solved, 1000);
}

TEST(PlanarIk, UnreachableTargetsSayWhy) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  const PlanarIkResult far = SolvePlanarIk(arm, Eigen::Vector2d(0.0, 2.0));
  EXPECT_FALSE(far.reachable);
  EXPECT_NE(far.reason.find("outside the reach"), std::string::npos) << far.reason;
  EXPECT_FALSE(SolvePlanarIk(arm, Eigen::Vector2d(0.0, 0.0)).reachable);
}

}  // namespace
}  // namespace tonus::arm
