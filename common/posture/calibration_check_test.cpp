// What the q_init hold cannot see (issue 13): a reversed band, a tilted world frame and a band
// off the segment axis all pass FitArmband at q_init; CheckArmbandCalibration must flag each,
// from the armband model (arm/armband_model.hpp) as an independent generator, and pass a
// correctly worn band with the synthesiser's noise level.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "posture/calibration.hpp"
#include "posture/config.hpp"

namespace tonus::posture {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
const arm::ArmParameters kArm = arm::ArmParameters::ThesisSubject();
const arm::ArmbandMounting kMount{0.6, 0.2};  // the synthesiser's upper-arm mounting

arm::ArmFrames Frames(const arm::JointVector& q) {
  arm::ArmFrames f;
  arm::ForwardKinematics(kArm, q, &f);
  return f;
}

// The second reference posture of docs/posture.md: from q_init, upper arm lowered 40 deg
// (q2 = -0.7 rad) and turned about its axis so the forearm points 43 deg up (q3 = pi/2 + 1.1
// rad), elbow still at 90 deg: both segments inclined.
arm::JointVector CheckPosture() {
  arm::JointVector q = arm::InitialConfiguration();
  q[1] = -0.7;  // rad
  q[2] += 1.1;  // rad
  return q;
}

Eigen::Quaterniond Reading(const arm::ArmFrames& f, arm::Segment s,
                           const Eigen::Quaterniond& mount) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(kMount.heading, Eigen::Vector3d::UnitZ())) *
         Eigen::Quaterniond(f.rotation[arm::SegmentFrame(s)]) * mount;
}

Eigen::Quaterniond Mount(double extra_about_sensor_z) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ())) *
         Eigen::Quaterniond(Eigen::AngleAxisd(kMount.roll, Eigen::Vector3d::UnitX())) *
         Eigen::Quaterniond(Eigen::AngleAxisd(extra_about_sensor_z, Eigen::Vector3d::UnitZ()));
}

Eigen::Vector3d AccelAtRest(const Eigen::Quaterniond& true_reading) {
  return 9.81 * (true_reading.conjugate() * Eigen::Vector3d::UnitZ());  // specific force, up
}

struct Case {
  const char* name;
  Eigen::Quaterniond mount;       // sensor in the segment frame
  Eigen::Quaterniond world_tilt;  // fusion's world frame error (applied to the reading)
};

TEST(CalibrationCheck, ModelBandsThatPassTheHoldAreFlaggedByTheChecks) {
  const arm::ArmFrames reference = Frames(arm::InitialConfiguration());
  const arm::ArmFrames check = Frames(CheckPosture());
  for (arm::Segment seg : {arm::Segment::kUpperArm, arm::Segment::kForearm}) {
    const double inclination =
        std::asin(std::abs(check.rotation[arm::SegmentFrame(seg)].col(1).z()));
    ASSERT_GT(inclination, 30 * kDeg) << "check posture must incline both segments";
  }
  const Eigen::Quaterniond none = Eigen::Quaterniond::Identity();
  const Case cases[] = {
      {"good", Mount(0.0), none},
      {"reversed", Mount(kPi), none},
      {"tilted world 5 deg", Mount(0.0),
       Eigen::Quaterniond(Eigen::AngleAxisd(5 * kDeg, Eigen::Vector3d(1, 1, 0).normalized()))},
      {"5 deg off the axis", Mount(5 * kDeg), none},
  };
  const PostureConfig defaults;
  for (arm::Segment seg : {arm::Segment::kUpperArm, arm::Segment::kForearm}) {
    for (const Case& c : cases) {
      const Eigen::Quaterniond true_ref = Reading(reference, seg, c.mount);
      const Eigen::Quaterniond ref_reading = c.world_tilt * true_ref;
      const Eigen::Quaterniond check_reading = c.world_tilt * Reading(check, seg, c.mount);
      const ArmbandCalibration cal = FitArmband(reference, seg, ref_reading);
      // Before: the hold alone accepts every case (that is the defect).
      EXPECT_LT(cal.residual_rad, defaults.max_calibration_residual_rad) << c.name;
      const CalibrationCheck r = CheckArmbandCalibration(
          cal, seg, ref_reading, AccelAtRest(true_ref), &check, check_reading);
      const bool good = std::string(c.name) == "good";
      EXPECT_EQ(r.passed, good) << c.name << ": " << r.reason;
      if (!good) {
        EXPECT_FALSE(r.reason.empty()) << c.name;
      }
      if (std::string(c.name) == "reversed") {
        // The elevation is mirrored: the error is twice the segment's inclination.
        const double inclination =
            std::asin(std::abs(check.rotation[arm::SegmentFrame(seg)].col(1).z()));
        EXPECT_NEAR(r.axis_error_rad, 2.0 * inclination, 1e-6) << c.name;
        EXPECT_NE(r.reason.find("other way round"), std::string::npos) << r.reason;
      }
      if (std::string(c.name).rfind("tilted", 0) == 0) {
        EXPECT_NEAR(r.gravity_tilt_rad, 5 * kDeg, 1e-9);
      }
      if (good) {
        EXPECT_LT(r.gravity_tilt_rad, 1e-9);
        EXPECT_LT(r.axis_error_rad, 1e-9);
      }
    }
  }
}

TEST(CalibrationCheck, NoisyGoodBandPassesAndUnobservedChecksAreFlagged) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> noise(0.0, 0.3 * kDeg);  // the synthesiser's noise per axis
  const arm::ArmFrames reference = Frames(arm::InitialConfiguration());
  const arm::ArmFrames check = Frames(CheckPosture());
  auto noisy = [&](const Eigen::Quaterniond& q) {
    const Eigen::Vector3d v(noise(rng), noise(rng), noise(rng));
    return q * Eigen::Quaterniond(Eigen::AngleAxisd(v.norm(), v.normalized()));
  };
  for (int trial = 0; trial < 50; ++trial) {
    const arm::Segment seg = trial % 2 ? arm::Segment::kForearm : arm::Segment::kUpperArm;
    const Eigen::Quaterniond true_ref = Reading(reference, seg, Mount(0.0));
    const Eigen::Quaterniond ref_reading = noisy(true_ref);
    const ArmbandCalibration cal = FitArmband(reference, seg, ref_reading);
    const CalibrationCheck r =
        CheckArmbandCalibration(cal, seg, ref_reading, AccelAtRest(true_ref), &check,
                                noisy(Reading(check, seg, Mount(0.0))));
    EXPECT_TRUE(r.passed) << r.reason;
  }
  // Nothing observed: not passed, and the reason says what was not checked.
  const Eigen::Quaterniond q = Reading(reference, arm::Segment::kUpperArm, Mount(0.0));
  const CalibrationCheck blind = CheckArmbandCalibration(
      FitArmband(reference, arm::Segment::kUpperArm, q), arm::Segment::kUpperArm, q,
      Eigen::Vector3d::Constant(NAN), nullptr, q);
  EXPECT_FALSE(blind.passed);
  EXPECT_NE(blind.reason.find("no accelerometer"), std::string::npos) << blind.reason;
  EXPECT_NE(blind.reason.find("no second reference posture"), std::string::npos) << blind.reason;
  // A second posture that leaves the segment horizontal cannot show a reversal: flagged.
  const CalibrationCheck flat =
      CheckArmbandCalibration(FitArmband(reference, arm::Segment::kUpperArm, q),
                              arm::Segment::kUpperArm, q, AccelAtRest(q), &reference, q);
  EXPECT_FALSE(flat.passed);
  EXPECT_NE(flat.reason.find("inclines the segment only"), std::string::npos) << flat.reason;
}

}  // namespace
}  // namespace tonus::posture
