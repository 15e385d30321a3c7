// Sensor-to-segment calibration: residuals, what one posture can and cannot see, averaging,
// handle-to-palm, and setup errors.
#include "posture/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "posture/estimator.hpp"
#include "posture/test_util.hpp"

namespace tonus::posture {
namespace {

using namespace testing;  // NOLINT: test helpers

constexpr int64_t kNow = 1'000'000'000;  // ns

// Model data at random reference postures (not only q_init): heading, roll exact, residual ~0.
TEST(PostureCalibration, ModelDataFitsExactly) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  const arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const arm::JointVector q = RandomPosture(rng);
    arm::ArmFrames ref;
    arm::ForwardKinematics(arm, q, &ref);
    for (arm::Segment seg : {arm::Segment::kUpperArm, arm::Segment::kForearm}) {
      if (std::abs(ref.rotation[arm::SegmentFrame(seg)].col(1).z()) > 0.95) continue;
      const arm::ArmbandMounting m{angle(rng), angle(rng)};
      const ArmbandCalibration cal = FitArmband(ref, seg, arm::ArmbandOrientation(ref, seg, m));
      EXPECT_LT(cal.residual_rad, 1e-9);
      EXPECT_NEAR(WrapAngle(cal.heading - m.heading), 0.0, 1e-9);
      EXPECT_NEAR(WrapAngle(cal.roll - m.roll), 0.0, 1e-9);
      // The inverse model gives the segment frame back.
      const Eigen::Matrix3d seg_frame = SegmentRotation(arm::ArmbandOrientation(ref, seg, m), cal);
      EXPECT_LT(RotationAngle(seg_frame.transpose() * ref.rotation[arm::SegmentFrame(seg)]), 1e-9);
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

// A mounting tilt out of the model. At q_init both segments are horizontal: a tilt that changes
// the sensor axis' inclination shows as residual = tilt; a tilt about the vertical is absorbed
// into the heading (residual ~0) and only appears later as direction errors: the limit of a
// one-posture calibration (docs/posture.md).
TEST(PostureCalibration, ResidualSeesInclinationTiltNotVerticalTilt) {
  const arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  arm::ArmFrames ref;
  arm::ForwardKinematics(arm, arm::InitialConfiguration(), &ref);
  const arm::ArmbandMounting m{1.1, -0.6};
  const Eigen::Matrix3d r3 = ref.rotation[3];
  // Axes in the segment body frame that are, at the reference, horizontal-normal to the
  // segment (visible) and vertical (invisible).
  const Eigen::Vector3d segment = r3.col(1);
  const Eigen::Vector3d horizontal_normal = Eigen::Vector3d::UnitZ().cross(segment).normalized();
  const Eigen::Vector3d visible_axis = r3.transpose() * horizontal_normal;
  const Eigen::Vector3d invisible_axis = r3.transpose() * Eigen::Vector3d::UnitZ();
  double previous = 0.0;
  for (double deg : {0.0, 1.0, 3.0, 6.0, 12.0}) {
    const Eigen::Quaterniond tilt(Eigen::AngleAxisd(deg * kDeg, visible_axis));
    const ArmbandSample s =
        Band(ref, arm::Segment::kUpperArm, m, 0, Eigen::Quaterniond::Identity(), tilt);
    const ArmbandCalibration cal =
        FitArmband(ref, arm::Segment::kUpperArm, FromXyzw(s.orientation));
    EXPECT_NEAR(cal.residual_rad, deg * kDeg, 1e-9) << deg;
    EXPECT_GE(cal.residual_rad, previous);
    previous = cal.residual_rad;

    const Eigen::Quaterniond hidden(Eigen::AngleAxisd(deg * kDeg, invisible_axis));
    const ArmbandSample h =
        Band(ref, arm::Segment::kUpperArm, m, 0, Eigen::Quaterniond::Identity(), hidden);
    const ArmbandCalibration cal_h =
        FitArmband(ref, arm::Segment::kUpperArm, FromXyzw(h.orientation));
    EXPECT_LT(cal_h.residual_rad, 1e-9) << deg;
    EXPECT_NEAR(WrapAngle(cal_h.heading - m.heading), deg * kDeg, 1e-9);  // absorbed
  }
}

struct CalRig {
  arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  PostureConfig config;
  arm::ArmbandMounting upper{-2.5, 1.2}, fore{0.3, 2.9};
  arm::ArmFrames ref;
  CalRig() { arm::ForwardKinematics(arm, config.reference_posture, &ref); }
};

// Rejected above the threshold: the estimator stays uncalibrated and says why.
TEST(PostureCalibration, RejectsLargeResidual) {
  CalRig s;
  PostureEstimator est(s.arm, s.config);
  const Eigen::Vector3d axis =
      s.ref.rotation[5].transpose() *
      Eigen::Vector3d::UnitZ().cross(s.ref.rotation[5].col(1)).normalized();
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(10.0 * kDeg, axis));
  CalibrationSummary sum = est.Calibrate(
      {Band(s.ref, arm::Segment::kUpperArm, s.upper, 0)},
      {Band(s.ref, arm::Segment::kForearm, s.fore, 0, Eigen::Quaterniond::Identity(), tilt)});
  EXPECT_FALSE(sum.applied);
  EXPECT_FALSE(est.calibrated());
  EXPECT_NEAR(sum.forearm.residual_rad, 10.0 * kDeg, 1e-9);
  EXPECT_NE(sum.message.find("REJECTED"), std::string::npos) << sum.message;
  // 3 deg passes (limit 5 deg) and is applied.
  const Eigen::Quaterniond small(Eigen::AngleAxisd(3.0 * kDeg, axis));
  sum = est.Calibrate(
      {Band(s.ref, arm::Segment::kUpperArm, s.upper, 0)},
      {Band(s.ref, arm::Segment::kForearm, s.fore, 0, Eigen::Quaterniond::Identity(), small)});
  EXPECT_TRUE(sum.applied) << sum.message;
  EXPECT_TRUE(est.calibrated());
}

// Averaging many noisy samples calibrates far better than one; the spread is reported.
TEST(PostureCalibration, AveragingNoisySamples) {
  CalRig s;
  std::mt19937_64 rng(99);
  const double sigma = 1.0 * kDeg;
  double err_one = 0.0, err_many = 0.0;
  const int kRuns = 20;
  for (int run = 0; run < kRuns; ++run) {
    std::vector<ArmbandSample> u, f;
    for (int i = 0; i < 100; ++i) {
      u.push_back(Band(s.ref, arm::Segment::kUpperArm, s.upper, i, Noise(rng, sigma)));
      f.push_back(Band(s.ref, arm::Segment::kForearm, s.fore, i, Noise(rng, sigma)));
      if (i % 2)
        for (double& c : u.back().orientation) c = -c;  // sign flips must not matter
    }
    PostureEstimator est(s.arm, s.config);
    const CalibrationSummary many = est.Calibrate(u, f);
    ASSERT_TRUE(many.applied) << many.message;
    EXPECT_EQ(many.upper.samples, 100u);
    EXPECT_GT(many.upper.rms_spread_rad, 1.2 * sigma);  // ~ sqrt(3) sigma
    EXPECT_LT(many.upper.rms_spread_rad, 2.2 * sigma);
    const CalibrationSummary one = est.Calibrate({u[0]}, {f[0]});
    err_many += std::pow(WrapAngle(many.upper.heading - s.upper.heading), 2) +
                std::pow(WrapAngle(many.forearm.roll - s.fore.roll), 2);
    err_one += std::pow(WrapAngle(one.upper.heading - s.upper.heading), 2) +
               std::pow(WrapAngle(one.forearm.roll - s.fore.roll), 2);
  }
  err_one = std::sqrt(err_one / (2 * kRuns));
  err_many = std::sqrt(err_many / (2 * kRuns));
  EXPECT_LT(err_many, 0.3 * err_one) << err_many / kDeg << " vs " << err_one / kDeg << " deg";
  EXPECT_LT(err_many, 0.3 * kDeg);
}

// handle_to_palm from robot poses recorded at the reference posture; then the wrist is
// recovered at other postures from the robot orientation alone.
TEST(PostureCalibration, HandleToPalmFromRobotPoses) {
  CalRig s;
  std::mt19937_64 rng(17);
  const Eigen::Quaterniond h2p_true = RandomRotation(rng);
  const Eigen::Vector3d h2p_t_true(0.02, 0.01, -0.06);
  s.config.robot_base_to_shoulder_rotation = RandomRotation(rng);
  s.config.robot_base_to_shoulder_translation = Eigen::Vector3d(0.5, 0.3, 0.1);
  PostureEstimator est(s.arm, s.config);  // handle_to_palm identity: wrong until calibrated
  const RobotPose at_ref =
      RobotFromPalm(s.ref, h2p_true, h2p_t_true, s.config.robot_base_to_shoulder_rotation,
                    s.config.robot_base_to_shoulder_translation, 0);
  const std::vector<RobotPose> robot(4, at_ref);
  const CalibrationSummary sum =
      est.Calibrate({Band(s.ref, arm::Segment::kUpperArm, s.upper, 0)},
                    {Band(s.ref, arm::Segment::kForearm, s.fore, 0)}, &robot);
  ASSERT_TRUE(sum.applied) << sum.message;
  EXPECT_TRUE(sum.handle_to_palm_calibrated);
  EXPECT_LT(QuaternionDistance(sum.handle_to_palm_rotation, h2p_true), 1e-9);
  EXPECT_LT((sum.handle_to_palm_translation - h2p_t_true).norm(), 1e-9);
  for (int trial = 0; trial < 50; ++trial) {
    const arm::JointVector q = RandomPosture(rng);
    arm::ArmFrames truth;
    arm::ForwardKinematics(s.arm, q, &truth);
    const RobotPose pose =
        RobotFromPalm(truth, h2p_true, h2p_t_true, s.config.robot_base_to_shoulder_rotation,
                      s.config.robot_base_to_shoulder_translation, kNow);
    const PostureResult res =
        est.Estimate(kNow, Band(truth, arm::Segment::kUpperArm, s.upper, kNow),
                     Band(truth, arm::Segment::kForearm, s.fore, kNow), &pose);
    ASSERT_TRUE(res.valid) << res.Reason();
    EXPECT_NEAR(WrapAngle(res.q[5] - q[5]), 0.0, 1e-9);
    EXPECT_NEAR(WrapAngle(res.q[6] - q[6]), 0.0, 1e-9);
    EXPECT_LT((res.palm - truth.palm()).norm(), 1e-9);
    EXPECT_LT(res.palm_position_residual_m, 1e-9);
  }
}

TEST(PostureCalibration, SetupErrorsThrowWithTheSample) {
  CalRig s;
  PostureEstimator est(s.arm, s.config);
  const ArmbandSample good = Band(s.ref, arm::Segment::kUpperArm, s.upper, 0);
  EXPECT_THROW(est.Calibrate({}, {good}), std::runtime_error);
  ArmbandSample bad = good;
  bad.orientation[3] += 0.1;
  bad.stamp_ns = 42;
  try {
    est.Calibrate({good}, {good, bad});
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("forearm sample 1 (stamp 42 ns)"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(est.calibrated());
}

}  // namespace
}  // namespace tonus::posture
