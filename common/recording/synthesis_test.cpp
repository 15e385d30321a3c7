#include "recording/synthesis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "arm/armband_model.hpp"
#include "core/csv.hpp"
#include "recording/myo_csv.hpp"
#include "recording/robot_state_csv.hpp"
#include "recording/test_util.hpp"

namespace tonus::recording {
namespace {

using testing::ReadText;
using testing::TempDir;
constexpr double kPi = 3.14159265358979323846;

SynthesisOptions Options(const std::string& out) {
  SynthesisOptions o;
  o.output_dir = out;
  o.myo_readings_dir = std::string(TONUS_DATA_DIR) + "/myo-readings";
  return o;
}

// Palm target of the scenario computed here from the phase list, independently of the library's
// interpolation: minimum jerk 10 s^3 - 15 s^4 + 6 s^5.
Eigen::Vector2d Target(const SessionScenario& s, double t) {
  for (const auto& p : s.phases)
    if (t < p.end_s || &p == &s.phases.back()) {
      const double tau = std::clamp((t - p.start_s) / (p.end_s - p.start_s), 0.0, 1.0);
      const double m = 10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5);
      return p.from + m * (p.to - p.from);
    }
  return {};
}

const SynthesisPhase& PhaseAt(const SessionScenario& s, double t) {
  for (const auto& p : s.phases)
    if (t < p.end_s) return p;
  return s.phases.back();
}

class Synthesis : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("synth");
    summary_ = new SynthesisSummary(SynthesizeSession(Options(dir_->path() + "/a")));
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete dir_;
  }
  static TempDir* dir_;
  static SynthesisSummary* summary_;
};
TempDir* Synthesis::dir_ = nullptr;
SynthesisSummary* Synthesis::summary_ = nullptr;

TEST_F(Synthesis, DeterministicForASeed) {
  const auto again = SynthesizeSession(Options(dir_->path() + "/b"));
  auto other_options = Options(dir_->path() + "/c");
  other_options.seed = 999;
  const auto other = SynthesizeSession(other_options);
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir_->path() + "/a")) {
    if (!entry.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(entry.path(), dir_->path() + "/a").string();
    EXPECT_EQ(ReadText(entry.path().string()), ReadText(dir_->path() + "/b/" + rel)) << rel;
    if (rel.find("emg-") != std::string::npos || rel.find("orientation-") != std::string::npos) {
      EXPECT_NE(ReadText(entry.path().string()), ReadText(dir_->path() + "/c/" + rel)) << rel;
    }
  }
  EXPECT_EQ(ReadText(summary_->truth_csv), ReadText(other.truth_csv));  // truth has no noise
}

TEST_F(Synthesis, SampleRatesAndUnitQuaternions) {
  const double duration = summary_->scenario.duration_s;
  EXPECT_NEAR(duration, 3 + 2 + 1 + 1.5 + 3 * (2 * 1.0 + 2 * 1.5) + 1.0, 1e-12);
  for (const auto& dir : {summary_->upper_dir, summary_->forearm_dir}) {
    const MyoCsvData data = ReadMyoCsvSet(FindMyoCsvSet(dir));
    EXPECT_TRUE(data.report.clean()) << data.report.Summary();
    EXPECT_TRUE(data.report.notes.empty()) << data.report.Summary();
    ASSERT_EQ(data.emg.size(), static_cast<std::size_t>(duration * 200) + 1);
    ASSERT_EQ(data.imu.size(), static_cast<std::size_t>(duration * 50) + 1);
    EXPECT_EQ(data.emg.front().stamp_ns, 1700000000000000000);
    for (std::size_t k = 1; k < data.emg.size(); ++k)
      ASSERT_EQ(data.emg[k].stamp_ns - data.emg[k - 1].stamp_ns, 5000000);
    for (std::size_t k = 1; k < data.imu.size(); ++k)
      ASSERT_EQ(data.imu[k].stamp_ns - data.imu[k - 1].stamp_ns, 20000000);
    for (const auto& r : data.imu) {
      ASSERT_NEAR(r.orientation.norm(), 1.0, 1e-12);
      ASSERT_TRUE(r.has_accel && r.has_gyro);
    }
  }
  const auto robot = ReadRobotStateCsv(summary_->robot_state_csv);
  EXPECT_TRUE(robot.report.clean());
  ASSERT_EQ(robot.states.size(), static_cast<std::size_t>(duration * 200) + 1);
  for (std::size_t k = 1; k < robot.states.size(); ++k)
    ASSERT_EQ(robot.states[k].stamp_ns - robot.states[k - 1].stamp_ns, 5000000);
  for (const auto& s : robot.states) ASSERT_NEAR(s.orientation.norm(), 1.0, 1e-12);
  // The licence notice of the EMG source travels with the data.
  EXPECT_NE(ReadText(summary_->license).find("MIT License"), std::string::npos);
}

TEST_F(Synthesis, ForwardKinematicsOfTruthFollowsTheTargetPath) {
  const auto truth = core::ReadCsv(summary_->truth_csv, {"t", "q1", "q7", "p", "level"});
  const auto options = Options("");
  const arm::JointVector q_init = arm::InitialConfiguration();
  arm::ArmFrames frames;
  arm::ForwardKinematics(options.arm, q_init, &frames);
  const Eigen::Vector2d reference = frames.palm().head<2>();
  const auto robot = ReadRobotStateCsv(summary_->robot_state_csv);
  double worst = 0.0;
  for (std::size_t i = 0; i < truth.rows.size(); ++i) {
    const auto& row = truth.rows[i];
    arm::JointVector q;
    for (int j = 0; j < 7; ++j) q[j] = row[static_cast<std::size_t>(1 + j)];
    arm::ForwardKinematics(options.arm, q, &frames);
    const double t = row[0];
    const auto& phase = PhaseAt(summary_->scenario, t);
    if (phase.at_reference) {
      ASSERT_LT((q - q_init).norm(), 1e-12) << t;
    }
    const Eigen::Vector2d target = phase.at_reference ? reference : Target(summary_->scenario, t);
    worst = std::max(worst, (frames.palm() - Eigen::Vector3d(target.x(), target.y(), 0)).norm());
    if (phase.name == "hold_p5") {
      ASSERT_LT((frames.palm().head<2>() - options.p5).norm(), 1e-9);
    }
    if (phase.name == "hold_p7") {
      ASSERT_LT((frames.palm().head<2>() - options.p7).norm(), 1e-9);
    }
    // Robot end effector (200 Hz, every second sample at a truth instant) = palm.
    const auto& state = robot.states[2 * i];
    ASSERT_EQ(state.stamp_ns - 1700000000000000000, static_cast<int64_t>(std::llround(t * 1e9)));
    ASSERT_LT((state.position - frames.palm()).norm(), 1e-12) << t;
    ASSERT_LT(state.orientation.angularDistance(Eigen::Quaterniond(frames.rotation[7])), 1e-9);
    // p and level.
    const int level = static_cast<int>(row[9]);
    ASSERT_EQ(level, static_cast<int>(phase.level));
    const double expected_p = level == 0 ? 0.0 : level == 1 ? 0.6 : level == 2 ? 1.4 : 2.0;
    ASSERT_NEAR(row[8], expected_p, 1e-12);
  }
  EXPECT_LT(worst, 1e-9);
}

TEST_F(Synthesis, EmgEnvelopeHigherInHighPhasesThanAtRest) {
  const MyoCsvData data = ReadMyoCsvSet(FindMyoCsvSet(summary_->upper_dir));
  // Mean absolute deviation over each level's samples, both chosen channels.
  std::array<double, 4> sum{}, n{};
  for (const auto& r : data.emg) {
    const double t = static_cast<double>(r.stamp_ns - 1700000000000000000) * 1e-9;
    const int level = static_cast<int>(PhaseAt(summary_->scenario, t).level);
    for (int c : summary_->emg_channels) sum[level] += std::abs(r.emg[static_cast<std::size_t>(c)]);
    n[level] += 2;
  }
  for (int l = 0; l < 4; ++l) sum[l] /= n[l];
  EXPECT_GT(sum[1], 1.5 * sum[0]);  // mid > rest
  EXPECT_GT(sum[2], 1.5 * sum[1]);  // high > mid
  EXPECT_GT(sum[3], sum[2]);        // mvc > high
  EXPECT_NE(summary_->emg_channels[0], summary_->emg_channels[1]);
  for (std::size_t c = 0; c < kEmgChannels; ++c) {
    EXPECT_LE(summary_->contrast[c],
              summary_->contrast[static_cast<std::size_t>(summary_->emg_channels[1])] + 1e-12 +
                  (static_cast<int>(c) == summary_->emg_channels[0] ? 1e9 : 0.0));
  }
}

TEST(SynthesisNoiseFree, ImuConsistentWithTheArmbandModelAndTheMotion) {
  TempDir dir("synth_clean");
  auto o = Options(dir.path());
  o.orientation_noise_deg = 0.0;
  o.accel_noise_g = 0.0;
  o.gyro_noise_dps = 0.0;
  o.repetitions = 1;
  const auto summary = SynthesizeSession(o);
  const MyoCsvData data = ReadMyoCsvSet(FindMyoCsvSet(summary.upper_dir));
  double worst_gyro = 0.0, worst_model = 0.0;
  for (std::size_t k = 0; k + 1 < data.imu.size(); ++k) {
    const auto& r = data.imu[k];
    const double t = static_cast<double>(r.stamp_ns - o.start_stamp_ns) * 1e-9;
    // Orientation = the armband model of the truth posture.
    const auto state = EvaluateScenario(summary.scenario, o, t);
    arm::ArmFrames frames;
    arm::ForwardKinematics(o.arm, state.q, &frames);
    const auto model = arm::ArmbandOrientation(frames, arm::Segment::kUpperArm, o.upper.mounting);
    worst_model = std::max(worst_model, r.orientation.angularDistance(model));
    // Gyro (body rate) against the change of orientation to the next sample (midpoint rule).
    const auto& next = data.imu[k + 1];
    Eigen::Quaterniond rel = r.orientation.conjugate() * next.orientation;
    if (rel.w() < 0) rel.coeffs() *= -1;
    const Eigen::AngleAxisd aa(rel);
    const Eigen::Vector3d rate = aa.axis() * aa.angle() / 0.02;
    worst_gyro = std::max(worst_gyro, (rate - 0.5 * (r.gyro + next.gyro)).norm());
    // At rest the accelerometer reads +1 g along the world's up axis, in the sensor frame.
    if (state.phase->name == "calibration") {
      const Eigen::Vector3d up = r.orientation.conjugate() * Eigen::Vector3d::UnitZ();
      ASSERT_LT((r.accel - 9.80665 * up).norm(), 1e-9);
    }
  }
  EXPECT_LT(worst_model, 1e-9);
  EXPECT_LT(worst_gyro, 2.0 * kPi / 180.0);  // rad/s, finite-difference error of the check
}

TEST(SynthesisOptionsTest, InvalidOptionsNameFieldAndValue) {
  auto o = Options("/tmp/x");
  o.robot_rate_hz = 1000;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("robot_rate_hz = 1000"), std::string::npos) << why;
  o = Options("/tmp/x");
  o.p7 = Eigen::Vector2d(2.0, 0.0);
  EXPECT_THROW(BuildScenario(o), std::runtime_error);
  EXPECT_DOUBLE_EQ(MinimumJerk(0.5), 0.5);
  EXPECT_DOUBLE_EQ(MinimumJerk(2.0), 1.0);
}

}  // namespace
}  // namespace tonus::recording
