#include "arm/armband_model.hpp"

#include <gtest/gtest.h>

#include <random>

namespace tonus::arm {
namespace {

// The sensor's x axis points along the segment, distally, rotated by the heading only.
TEST(ArmbandModel, SensorXAxisIsTheSegmentDirection) {
  const ArmParameters arm = ArmParameters::ThesisSubject();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  for (int trial = 0; trial < 500; ++trial) {
    JointVector q;
    for (int i = 0; i < 7; ++i) q[i] = angle(rng);
    ArmFrames frames;
    ForwardKinematics(arm, q, &frames);
    const ArmbandMounting mounting{angle(rng), angle(rng)};
    const Eigen::AngleAxisd heading(mounting.heading, Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d upper = (frames.elbow() - frames.origin[0]).normalized();
    const Eigen::Vector3d fore = (frames.wrist() - frames.elbow()).normalized();
    const Eigen::Vector3d x_upper =
        ArmbandOrientation(frames, Segment::kUpperArm, mounting) * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d x_fore =
        ArmbandOrientation(frames, Segment::kForearm, mounting) * Eigen::Vector3d::UnitX();
    EXPECT_LT((x_upper - heading * upper).norm(), 1e-12);
    EXPECT_LT((x_fore - heading * fore).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace tonus::arm
