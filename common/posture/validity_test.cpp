// Validity flags, invalid inputs, singular postures and the config checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "messages/messages.hpp"
#include "posture/estimator.hpp"
#include "posture/test_util.hpp"

namespace tonus::posture {
namespace {

using namespace testing;  // NOLINT: test helpers

constexpr int64_t kNow = 9'000'000'000;  // ns

// Bits 0..8 must stay the message's, so the DDS adapter copies the mask unchanged.
TEST(PostureFlags, MatchMessageBits) {
  EXPECT_EQ(kStaleUpperImu, msg::kPostureStaleUpperImu);
  EXPECT_EQ(kStaleForearmImu, msg::kPostureStaleForearmImu);
  EXPECT_EQ(kNonUnitQuaternion, msg::kPostureNonUnitQuaternion);
  EXPECT_EQ(kNotFinite, msg::kPostureNotFinite);
  EXPECT_EQ(kWristAtReference, msg::kPostureWristAtReference);
  EXPECT_EQ(kNotCalibrated, msg::kPostureNotCalibrated);
  EXPECT_EQ(kShoulderSingular, msg::kPostureShoulderSingular);
  EXPECT_EQ(kElbowStraight, msg::kPostureElbowStraight);
  EXPECT_EQ(kStaleRobotState, msg::kPostureStaleRobotState);
  EXPECT_EQ(kInvalidatingFlags, msg::kPostureInvalidating);
  EXPECT_STREQ(FlagName(kWristResidualHigh), "wrist_residual_high");
}

struct Fixture {
  arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  PostureConfig config;
  arm::ArmbandMounting upper{0.7, -2.0}, fore{-1.9, 0.4};
  PostureEstimator est{arm, config};

  void Calibrate() {
    arm::ArmFrames ref;
    arm::ForwardKinematics(arm, config.reference_posture, &ref);
    const CalibrationSummary s = est.Calibrate({Band(ref, arm::Segment::kUpperArm, upper, 0)},
                                               {Band(ref, arm::Segment::kForearm, fore, 0)});
    ASSERT_TRUE(s.applied) << s.message;
  }
  PostureResult At(const arm::JointVector& q, int64_t stamp = kNow) {
    arm::ArmFrames frames;
    arm::ForwardKinematics(arm, q, &frames);
    return est.Estimate(kNow, Band(frames, arm::Segment::kUpperArm, upper, stamp),
                        Band(frames, arm::Segment::kForearm, fore, stamp), nullptr);
  }
};

bool AllFinite(const PostureResult& r) {
  return r.q.allFinite() && r.r.allFinite() && r.l.allFinite() && std::isfinite(r.alpha) &&
         r.elbow.allFinite() && r.wrist.allFinite() && r.palm.allFinite();
}

TEST(PostureValidity, NotCalibratedIsInvalidWithReferenceNumbers) {
  Fixture fx;
  const PostureResult res = fx.At(arm::InitialConfiguration());
  EXPECT_FALSE(res.valid);
  EXPECT_TRUE(res.flags & kNotCalibrated);
  EXPECT_EQ(res.q, fx.config.reference_posture);
  EXPECT_TRUE(AllFinite(res));
  EXPECT_NE(res.Reason().find("not calibrated"), std::string_view::npos) << res.Reason();
}

TEST(PostureValidity, BadInputsAreInvalidAndKeepTheLastValidNumbers) {
  Fixture fx;
  fx.Calibrate();
  std::mt19937_64 rng(12345);
  const arm::JointVector q_good = RandomPosture(rng);
  const PostureResult good = fx.At(q_good);
  ASSERT_TRUE(good.valid) << good.Reason();
  arm::ArmFrames frames;
  arm::ForwardKinematics(fx.arm, RandomPosture(rng), &frames);  // another posture
  const ArmbandSample u = Band(frames, arm::Segment::kUpperArm, fx.upper, kNow);
  const ArmbandSample f = Band(frames, arm::Segment::kForearm, fx.fore, kNow);

  auto expect_invalid = [&](const ArmbandSample& a, const ArmbandSample& b, uint32_t flag,
                            const char* text) {
    const PostureResult res = fx.est.Estimate(kNow, a, b, nullptr);
    EXPECT_FALSE(res.valid) << text;
    EXPECT_EQ(res.flags & kInvalidatingFlags, flag) << text << ": " << res.Reason();
    EXPECT_EQ(res.q, good.q) << text;  // last valid numbers, not new ones
    EXPECT_TRUE(AllFinite(res)) << text;
    EXPECT_NE(res.Reason().find(text), std::string_view::npos) << res.Reason();
  };
  ArmbandSample bad = u;
  for (double& c : bad.orientation) c *= 1.0 + 2e-3;  // |q| = 1.002
  expect_invalid(bad, f, kNonUnitQuaternion, "upper-arm quaternion |q| = 1.002");
  bad = f;
  bad.orientation[2] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(u, bad, kNotFinite, "forearm quaternion not finite");
  bad.orientation[2] = std::numeric_limits<double>::infinity();
  expect_invalid(u, bad, kNotFinite, "forearm quaternion not finite");
  bad = u;
  bad.stamp_ns = kNow - 150'000'000;  // 150 ms > 100 ms
  expect_invalid(bad, f, kStaleUpperImu, "upper-arm sample stale: age 0.150 s");
  bad = f;
  bad.stamp_ns = kNow + 150'000'000;  // a stamp from the future: a clock jump
  expect_invalid(u, bad, kStaleForearmImu, "forearm sample stale");
  bad = u;
  bad.orientation = {0, 0, 0, 0};
  expect_invalid(bad, f, kNonUnitQuaternion, "upper-arm quaternion |q| = 0");

  // Within the tolerance (|q| = 1 + 5e-4) and within the age limit: valid.
  bad = u;
  for (double& c : bad.orientation) c *= 1.0 + 5e-4;
  bad.stamp_ns = kNow - 90'000'000;
  const PostureResult ok = fx.est.Estimate(kNow, bad, f, nullptr);
  EXPECT_TRUE(ok.valid) << ok.Reason();
}

// Singular postures: finite, flagged, still valid, and the positions still exact.
TEST(PostureValidity, SingularPosturesAreFiniteAndFlagged) {
  Fixture fx;
  fx.Calibrate();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int trial = 0; trial < 200; ++trial) {
    arm::JointVector q = RandomPosture(rng);
    uint32_t expected = 0;
    switch (trial % 4) {
      case 0:  // upper arm along +x (q2 = 0): longitude undefined
        q[1] = 0.0;
        expected = kShoulderSingular;
        break;
      case 1:  // within 1e-11 of it (below the 1e-9 radius)
        q[1] = -1e-11;
        expected = kShoulderSingular;
        break;
      case 2:  // straight arm (upper arm away from the shoulder's axis)
        q[1] = std::min(q[1], -0.2);
        q[3] = 0.0;
        expected = kElbowStraight;
        break;
      case 3:  // nearly straight (0.5 deg) and on the shoulder axis at once
        q[3] = -0.5 * kDeg;
        q[1] = 0.0;
        expected = kElbowStraight | kShoulderSingular;
        break;
    }
    arm::ArmFrames truth;
    arm::ForwardKinematics(fx.arm, q, &truth);
    const PostureResult res = fx.At(q);
    EXPECT_TRUE(res.valid) << trial << " " << res.Reason();
    EXPECT_TRUE(AllFinite(res));
    EXPECT_EQ(res.flags & ~kWristAtReference, expected) << trial << " " << res.Reason();
    EXPECT_LT((res.elbow - truth.elbow()).norm(), 1e-9) << trial;
    EXPECT_LT((res.wrist - truth.wrist()).norm(), 1e-9) << trial;
    // Frame 5 (forearm, with its twist) is reproduced even where q1/q3 or q3/q5 trade off.
    arm::ArmFrames got;
    arm::ForwardKinematics(fx.arm, res.q, &got);
    EXPECT_LT(RotationAngle(got.rotation[5].transpose() * truth.rotation[5]), 1e-9) << trial;
  }
}

// Near the shoulder's gimbal lock (2 deg from the axis): flagged, q1 not held, still exact.
TEST(PostureValidity, NearShoulderSingularFlagged) {
  Fixture fx;
  fx.Calibrate();
  arm::JointVector q = arm::InitialConfiguration();
  q[0] = 1.0;
  q[3] = -1.0;
  for (double deg : {2.0, 10.0}) {
    q[1] = -deg * kDeg;
    arm::ArmFrames truth;
    arm::ForwardKinematics(fx.arm, q, &truth);
    const PostureResult res = fx.At(q);
    EXPECT_TRUE(res.valid);
    EXPECT_EQ((res.flags & kShoulderSingular) != 0, deg < 5.0) << deg << " " << res.Reason();
    EXPECT_NEAR(res.q[0], 1.0, 1e-9);  // not held: the longitude is still defined
    EXPECT_LT((res.wrist - truth.wrist()).norm(), 1e-9);
    if (deg < 5.0) {
      EXPECT_NE(res.Reason().find("near singular"), std::string_view::npos);
    }
  }
}

// Straight arm with the previous-l option: still finite and flagged, positions exact.
TEST(PostureValidity, StraightArmWithPreviousPlane) {
  Fixture fx;
  fx.config.straight_arm_plane_from_upper_twist = false;
  PostureEstimator est(fx.arm, fx.config);
  arm::ArmFrames ref;
  arm::ForwardKinematics(fx.arm, fx.config.reference_posture, &ref);
  ASSERT_TRUE(est.Calibrate({Band(ref, arm::Segment::kUpperArm, fx.upper, 0)},
                            {Band(ref, arm::Segment::kForearm, fx.fore, 0)})
                  .applied);
  arm::JointVector q = arm::InitialConfiguration();
  q[1] = -0.4;
  q[3] = 0.0;
  arm::ArmFrames truth;
  arm::ForwardKinematics(fx.arm, q, &truth);
  const PostureResult res =
      est.Estimate(kNow, Band(truth, arm::Segment::kUpperArm, fx.upper, kNow),
                   Band(truth, arm::Segment::kForearm, fx.fore, kNow), nullptr);
  EXPECT_TRUE(res.valid);
  EXPECT_TRUE(res.flags & kElbowStraight);
  EXPECT_TRUE(AllFinite(res));
  EXPECT_LT((res.wrist - truth.wrist()).norm(), 1e-9);
  EXPECT_NE(res.Reason().find("previous l"), std::string_view::npos);
}

TEST(PostureConfig, DefaultsValidAndBadFieldsNamed) {
  PostureConfig config;
  std::string why;
  EXPECT_TRUE(config.IsValid(&why)) << why;
  auto expect_bad = [](const PostureConfig& c, const std::string& field) {
    std::string w;
    EXPECT_FALSE(c.IsValid(&w)) << field;
    EXPECT_NE(w.find(field), std::string::npos) << w;
  };
  PostureConfig c = config;
  c.max_imu_age_ns = 0;
  expect_bad(c, "posture.max_imu_age_ns = 0");
  c = config;
  c = config;
  c.max_wrist_residual_rad = std::nan("");
  expect_bad(c, "posture.max_wrist_residual_rad");
  c = config;
  c.shoulder_near_singular_radius = 1e-12;
  expect_bad(c, "posture.shoulder_near_singular_radius");
  c = config;
  c.handle_to_palm_rotation.coeffs() << 0, 0, 0, 2;
  expect_bad(c, "posture.handle_to_palm_rotation");
  c = config;
  c.robot_base_to_shoulder_translation.x() = INFINITY;
  expect_bad(c, "posture.robot_base_to_shoulder_translation");
  c = config;
  c.reference_posture[1] = -kPi / 2.0;  // upper arm straight down: heading ~ roll
  expect_bad(c, "upper arm within 30 deg of vertical");
  EXPECT_THROW(PostureEstimator(arm::ArmParameters::ThesisSubject(), c), std::runtime_error);
}

}  // namespace
}  // namespace tonus::posture
