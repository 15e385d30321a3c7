// Estimate() allocates nothing: counts global operator new calls around the per-sample loop.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "posture/estimator.hpp"
#include "posture/test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tonus::posture {
namespace {

using namespace testing;  // NOLINT: test helpers

TEST(PostureAllocation, EstimateAllocatesNothing) {
  const arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  PostureEstimator est(arm, PostureConfig{});
  arm::ArmFrames ref;
  arm::ForwardKinematics(arm, arm::InitialConfiguration(), &ref);
  const arm::ArmbandMounting mu{0.3, 1.0}, mf{-1.0, 2.0};
  ASSERT_TRUE(est.Calibrate({Band(ref, arm::Segment::kUpperArm, mu, 0)},
                            {Band(ref, arm::Segment::kForearm, mf, 0)})
                  .applied);
  std::mt19937_64 rng(12345);
  std::vector<ArmbandSample> u, f;
  std::vector<RobotPose> robot;
  for (int i = 0; i < 100; ++i) {
    arm::ArmFrames frames;
    arm::ForwardKinematics(arm, RandomPosture(rng), &frames);
    u.push_back(Band(frames, arm::Segment::kUpperArm, mu, 0, Noise(rng, 0.01)));
    f.push_back(Band(frames, arm::Segment::kForearm, mf, 0, Noise(rng, 0.01)));
    robot.push_back(RobotFromPalm(frames, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(),
                                  Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), 0));
  }
  u[7].orientation[0] = 2.0;  // an invalid one and a stale one take the other paths
  f[9].stamp_ns = -1'000'000'000;
  const long before = g_allocations.load();
  int valid = 0;
  for (int i = 0; i < 100; ++i) {
    const PostureResult res = est.Estimate(0, u[i], f[i], i % 3 ? &robot[i] : nullptr);
    valid += res.valid ? 1 : 0;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(valid, 98);
}

}  // namespace
}  // namespace tonus::posture
