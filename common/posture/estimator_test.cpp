#include "posture/estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "messages/messages.hpp"
#include "posture/test_util.hpp"

namespace tonus::posture {
namespace {

using namespace testing;  // NOLINT: test helpers

constexpr int64_t kNow = 5'000'000'000;  // ns

struct Rig {
  arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  PostureConfig config;
  arm::ArmbandMounting upper{0.0, 0.0}, fore{0.0, 0.0};

  // Random mountings (different headings and rolls per armband) and a random, non-trivial
  // handle-to-palm and robot placement.
  explicit Rig(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> angle(-kPi, kPi);
    upper = {angle(rng), angle(rng)};
    fore = {angle(rng), angle(rng)};
    config.handle_to_palm_rotation = RandomRotation(rng);
    config.handle_to_palm_translation = Eigen::Vector3d(0.01, -0.03, 0.05);
    config.robot_base_to_shoulder_rotation = RandomRotation(rng);
    config.robot_base_to_shoulder_translation = Eigen::Vector3d(0.4, 0.6, -0.2);
  }

  // Calibration samples at the reference posture, each with its own noise.
  CalibrationSummary Calibrate(PostureEstimator* est, std::mt19937_64& rng, double sigma,
                               int n) const {
    arm::ArmFrames ref;
    arm::ForwardKinematics(arm, config.reference_posture, &ref);
    std::vector<ArmbandSample> u, f;
    for (int i = 0; i < n; ++i) {
      u.push_back(Band(ref, arm::Segment::kUpperArm, upper, i, Noise(rng, sigma)));
      f.push_back(Band(ref, arm::Segment::kForearm, fore, i, Noise(rng, sigma)));
    }
    return est->Calibrate(u, f);
  }

  RobotPose Robot(const arm::ArmFrames& frames, int64_t stamp_ns) const {
    return RobotFromPalm(frames, config.handle_to_palm_rotation, config.handle_to_palm_translation,
                         config.robot_base_to_shoulder_rotation,
                         config.robot_base_to_shoulder_translation, stamp_ns);
  }
};

// Noise-free model data: positions, q1..q7 and the frames are recovered to round-off.
TEST(PostureEstimator, RecoversRandomPosturesNoiseFree) {
  std::mt19937_64 rng(12345);
  for (int rig_index = 0; rig_index < 5; ++rig_index) {
    const Rig rig(rng);
    PostureEstimator est(rig.arm, rig.config);
    const CalibrationSummary cal = rig.Calibrate(&est, rng, 0.0, 3);
    ASSERT_TRUE(cal.applied) << cal.message;
    EXPECT_LT(cal.upper.residual_rad, 1e-9);
    EXPECT_LT(cal.forearm.residual_rad, 1e-9);
    EXPECT_NEAR(WrapAngle(cal.upper.heading - rig.upper.heading), 0.0, 1e-9);
    EXPECT_NEAR(WrapAngle(cal.upper.roll - rig.upper.roll), 0.0, 1e-9);
    EXPECT_NEAR(WrapAngle(cal.forearm.heading - rig.fore.heading), 0.0, 1e-9);
    EXPECT_NEAR(WrapAngle(cal.forearm.roll - rig.fore.roll), 0.0, 1e-9);
    double worst_position = 0.0, worst_q = 0.0, worst_frame = 0.0;
    for (int trial = 0; trial < 400; ++trial) {
      const arm::JointVector q_true = RandomPosture(rng);
      arm::ArmFrames truth;
      arm::ForwardKinematics(rig.arm, q_true, &truth);
      const ArmbandSample u = Band(truth, arm::Segment::kUpperArm, rig.upper, kNow - 1000);
      const ArmbandSample f = Band(truth, arm::Segment::kForearm, rig.fore, kNow - 2000);
      const RobotPose robot = rig.Robot(truth, kNow - 500);
      const PostureResult res = est.Estimate(kNow, u, f, &robot);
      ASSERT_TRUE(res.valid) << res.Reason();
      EXPECT_EQ(res.flags & ~(kShoulderSingular | kElbowStraight), 0u) << res.Reason();
      arm::ArmFrames est_frames;
      arm::ForwardKinematics(rig.arm, res.q, &est_frames);
      worst_position =
          std::max({worst_position, (est_frames.elbow() - truth.elbow()).norm(),
                    (est_frames.wrist() - truth.wrist()).norm(),
                    (est_frames.palm() - truth.palm()).norm(), (res.elbow - truth.elbow()).norm()});
      for (int i = 0; i < 7; ++i)
        worst_q = std::max(worst_q, std::abs(WrapAngle(res.q[i] - q_true[i])));
      for (int k : {3, 5, 7})
        worst_frame = std::max(
            worst_frame, RotationAngle(est_frames.rotation[k].transpose() * truth.rotation[k]));
      EXPECT_LT(res.wrist_residual_rad, 1e-9);
      EXPECT_LT(res.forearm_twist_residual_rad, 1e-9);
      EXPECT_LT(res.palm_position_residual_m, 1e-9);
      // r, l, alpha: the triangle of the true posture.
      const Eigen::Vector3d r = truth.elbow().normalized();
      const Eigen::Vector3d fd = (truth.wrist() - truth.elbow()).normalized();
      EXPECT_LT((res.r - r).norm(), 1e-9);
      EXPECT_LT((res.l - fd.cross(r).normalized()).norm(), 1e-9);
      EXPECT_NEAR(res.alpha, kPi - std::acos(std::clamp(r.dot(fd), -1.0, 1.0)), 1e-9);
    }
    EXPECT_LT(worst_position, 1e-9);
    EXPECT_LT(worst_q, 1e-9);
    EXPECT_LT(worst_frame, 1e-9);
  }
}

// q5 by itself: FK of the estimated q reproduces the forearm armband's frame 5, including its
// twist about the forearm, and turning only q5 turns the estimate by the same amount.
TEST(PostureEstimator, ForearmTwistFollowsQ5) {
  std::mt19937_64 rng(77);
  const Rig rig(rng);
  PostureEstimator est(rig.arm, rig.config);
  ASSERT_TRUE(rig.Calibrate(&est, rng, 0.0, 1).applied);
  arm::JointVector q = RandomPosture(rng);
  for (int k = -6; k <= 6; ++k) {
    q[4] = 0.5 * k;  // rad, spans more than a turn
    arm::ArmFrames truth;
    arm::ForwardKinematics(rig.arm, q, &truth);
    const PostureResult res =
        est.Estimate(kNow, Band(truth, arm::Segment::kUpperArm, rig.upper, kNow),
                     Band(truth, arm::Segment::kForearm, rig.fore, kNow), nullptr);
    ASSERT_TRUE(res.valid);
    EXPECT_NEAR(WrapAngle(res.q[4] - q[4]), 0.0, 1e-9) << k;
    arm::ArmFrames got;
    arm::ForwardKinematics(rig.arm, res.q, &got);
    EXPECT_LT(RotationAngle(got.rotation[5].transpose() * truth.rotation[5]), 1e-9);
  }
}

// Without robot state the wrist is the reference posture's, flagged, and still valid.
TEST(PostureEstimator, WristHeldWithoutRobot) {
  std::mt19937_64 rng(5);
  const Rig rig(rng);
  PostureEstimator est(rig.arm, rig.config);
  ASSERT_TRUE(rig.Calibrate(&est, rng, 0.0, 1).applied);
  const arm::JointVector q_true = RandomPosture(rng);
  arm::ArmFrames truth;
  arm::ForwardKinematics(rig.arm, q_true, &truth);
  const ArmbandSample u = Band(truth, arm::Segment::kUpperArm, rig.upper, kNow);
  const ArmbandSample f = Band(truth, arm::Segment::kForearm, rig.fore, kNow);
  PostureResult res = est.Estimate(kNow, u, f, nullptr);
  EXPECT_TRUE(res.valid);
  EXPECT_TRUE(res.flags & kWristAtReference);
  EXPECT_EQ(res.q[5], rig.config.reference_posture[5]);
  EXPECT_EQ(res.q[6], rig.config.reference_posture[6]);
  EXPECT_LT((res.wrist - truth.wrist()).norm(), 1e-9);

  // A stale robot pose, a non-unit one: the same, with their own flags.
  RobotPose robot = rig.Robot(truth, kNow - 200'000'000);
  res = est.Estimate(kNow, u, f, &robot);
  EXPECT_TRUE(res.valid);
  EXPECT_EQ(res.flags, kWristAtReference | kStaleRobotState) << res.Reason();
  EXPECT_EQ(res.q[5], rig.config.reference_posture[5]);
  robot = rig.Robot(truth, kNow);
  for (double& c : robot.orientation) c *= 1.01;
  res = est.Estimate(kNow, u, f, &robot);
  EXPECT_TRUE(res.valid);
  EXPECT_EQ(res.flags, kWristAtReference | kRobotPoseInvalid) << res.Reason();
  robot.orientation[0] = std::nan("");
  res = est.Estimate(kNow, u, f, &robot);
  EXPECT_EQ(res.flags, kWristAtReference | kRobotPoseInvalid);
}

// A palm orientation the wrist cannot reach (turned about the axis normal to both wrist axes)
// gives that turn as the residual and is flagged above the threshold.
TEST(PostureEstimator, WristResidualMeasuresUnreachableOrientation) {
  std::mt19937_64 rng(31);
  const Rig rig(rng);
  PostureEstimator est(rig.arm, rig.config);
  ASSERT_TRUE(rig.Calibrate(&est, rng, 0.0, 1).applied);
  for (double deg : {2.0, 10.0, 25.0, 40.0}) {
    const arm::JointVector q_true = RandomPosture(rng);
    arm::ArmFrames truth;
    arm::ForwardKinematics(rig.arm, q_true, &truth);
    // z_5 and z_6 are the wrist axes; turning frame 7 about z_5 x z_6 leaves the 2-DOF wrist.
    const Eigen::Vector3d axis =
        truth.rotation[5].col(2).cross(truth.rotation[6].col(2)).normalized();
    arm::ArmFrames bent = truth;
    bent.rotation[7] = Eigen::AngleAxisd(deg * kDeg, axis).toRotationMatrix() * truth.rotation[7];
    const RobotPose robot = rig.Robot(bent, kNow);
    const PostureResult res =
        est.Estimate(kNow, Band(truth, arm::Segment::kUpperArm, rig.upper, kNow),
                     Band(truth, arm::Segment::kForearm, rig.fore, kNow), &robot);
    EXPECT_TRUE(res.valid);
    // A turn about that axis cannot be undone by q6, q7 to first order: residual ~ the turn.
    EXPECT_NEAR(res.wrist_residual_rad, deg * kDeg, 0.05 * deg * kDeg) << deg;
    EXPECT_EQ((res.flags & kWristResidualHigh) != 0, deg * kDeg > rig.config.max_wrist_residual_rad)
        << deg << " " << res.Reason();
  }
}

// Quaternion signs do not matter (q and -q are one rotation).
TEST(PostureEstimator, QuaternionSignInvariant) {
  std::mt19937_64 rng(8);
  const Rig rig(rng);
  PostureEstimator est(rig.arm, rig.config);
  ASSERT_TRUE(rig.Calibrate(&est, rng, 0.0, 1).applied);
  const arm::JointVector q_true = RandomPosture(rng);
  arm::ArmFrames truth;
  arm::ForwardKinematics(rig.arm, q_true, &truth);
  ArmbandSample u = Band(truth, arm::Segment::kUpperArm, rig.upper, kNow);
  ArmbandSample f = Band(truth, arm::Segment::kForearm, rig.fore, kNow);
  const PostureResult a = est.Estimate(kNow, u, f, nullptr);
  for (double& c : u.orientation) c = -c;
  for (double& c : f.orientation) c = -c;
  const PostureResult b = est.Estimate(kNow, u, f, nullptr);
  EXPECT_LT((a.q - b.q).norm(), 1e-12);
}

// Small noise on every quaternion (calibration and use): errors stay proportional. Figures are
// printed (see docs/posture.md).
TEST(PostureEstimator, NoiseGivesProportionalErrors) {
  std::mt19937_64 rng(2024);
  const double sigma = 0.5 * kDeg;  // rad per axis, every armband and robot quaternion
  double sum_elbow = 0, sum_wrist = 0, sum_palm = 0, sum_dir = 0, max_elbow = 0, max_wrist = 0;
  double sum_palm_rot = 0, sum_q5 = 0;
  int n = 0;
  for (int rig_index = 0; rig_index < 4; ++rig_index) {
    const Rig rig(rng);
    PostureEstimator est(rig.arm, rig.config);
    ASSERT_TRUE(rig.Calibrate(&est, rng, sigma, 50).applied);
    for (int trial = 0; trial < 500; ++trial) {
      // Away from straight arms and the shoulder axis, where direction noise is amplified.
      const arm::JointVector q_true = RandomPosture(rng, 0.2);
      arm::ArmFrames truth;
      arm::ForwardKinematics(rig.arm, q_true, &truth);
      RobotPose robot = rig.Robot(truth, kNow);
      robot.orientation = ToXyzw(FromXyzw(robot.orientation) * Noise(rng, sigma));
      const PostureResult res = est.Estimate(
          kNow, Band(truth, arm::Segment::kUpperArm, rig.upper, kNow, Noise(rng, sigma)),
          Band(truth, arm::Segment::kForearm, rig.fore, kNow, Noise(rng, sigma)), &robot);
      ASSERT_TRUE(res.valid) << res.Reason();
      arm::ArmFrames got;
      arm::ForwardKinematics(rig.arm, res.q, &got);
      const double e_elbow = (got.elbow() - truth.elbow()).norm();
      const double e_wrist = (got.wrist() - truth.wrist()).norm();
      sum_elbow += e_elbow * e_elbow;
      sum_wrist += e_wrist * e_wrist;
      sum_palm += (got.palm() - truth.palm()).squaredNorm();
      const double e_dir = std::acos(std::clamp(res.r.dot(truth.elbow().normalized()), -1.0, 1.0));
      sum_dir += e_dir * e_dir;
      const double e_rot = RotationAngle(got.rotation[7].transpose() * truth.rotation[7]);
      sum_palm_rot += e_rot * e_rot;
      const double e_q5 = RotationAngle(got.rotation[5].transpose() * truth.rotation[5]);
      sum_q5 += e_q5 * e_q5;
      max_elbow = std::max(max_elbow, e_elbow);
      max_wrist = std::max(max_wrist, e_wrist);
      ++n;
    }
  }
  const double rms_elbow = std::sqrt(sum_elbow / n), rms_wrist = std::sqrt(sum_wrist / n);
  const double rms_palm = std::sqrt(sum_palm / n), rms_dir = std::sqrt(sum_dir / n);
  const double rms_rot = std::sqrt(sum_palm_rot / n), rms_f5 = std::sqrt(sum_q5 / n);
  std::printf(
      "[posture noise 0.5 deg/axis, %d samples] elbow rms %.2f mm max %.2f mm; wrist rms %.2f mm "
      "max %.2f mm; palm rms %.2f mm; r direction rms %.3f deg; frame 5 rms %.3f deg; frame 7 "
      "rms %.3f deg\n",
      n, rms_elbow * 1e3, max_elbow * 1e3, rms_wrist * 1e3, max_wrist * 1e3, rms_palm * 1e3,
      rms_dir / kDeg, rms_f5 / kDeg, rms_rot / kDeg);
  // A segment direction tilts by the two noise components normal to it: sqrt(2) sigma rms.
  const double tilt = std::sqrt(2.0) * sigma;
  const arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  const double lu = arm.upper_arm_length, ll = arm.forearm_length;
  EXPECT_LT(rms_dir, 1.3 * tilt);
  EXPECT_GT(rms_dir, 0.7 * tilt);  // the noise is really there (the test can fail both ways)
  EXPECT_LT(rms_elbow, 1.3 * tilt * lu);
  EXPECT_LT(rms_wrist, 1.3 * tilt * (lu + ll));
  EXPECT_LT(max_elbow, 5.0 * tilt * lu);
  EXPECT_LT(rms_rot, 4.0 * sigma);
}

}  // namespace
}  // namespace tonus::posture
