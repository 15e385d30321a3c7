// One source of truth for the arm (issue 14): the posture service takes its segment lengths from
// the calibration file, so changing the arm there changes the posture's model. A session is
// synthesised for a 1.85 m, 80 kg subject; the node, configured by the shipped posture.yaml (no
// arm: block) plus ApplyCalibrationArm of a calibration file, must put the elbow at the
// subject's upper-arm length and on the truth; with the shipped (thesis subject's) calibration
// the same session gives the thesis' length and an elbow centimetres off (the control).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "arm/kinematics.hpp"
#include "calibration/calibration_file.hpp"
#include "config/yaml_config.hpp"
#include "core/csv.hpp"
#include "dds/in_memory_transport.hpp"
#include "recording/myo_csv.hpp"
#include "recording/robot_state_csv.hpp"
#include "recording/synthesis.hpp"
#include "services/posture/posture_node.hpp"
#include "services/posture/session_feed_test_support.hpp"

namespace tonus::posture_service {
namespace {

namespace fs = std::filesystem;

const std::string kShippedCalibration =
    std::string(TONUS_SOURCE_DIR) + "/deploy/config/calibration.yaml";

struct Outcome {
  std::size_t valid = 0;
  double elbow_norm_min = 1e9, elbow_norm_max = 0.0;  // m, |elbow| over valid postures
  double elbow_rms_m = 0.0;                           // against the subject's true elbow
};

// The posture node over the session in `dir` with `config`; elbow against the truth's q through
// the subject's arm `truth_arm`.
Outcome RunNode(const fs::path& dir, const recording::SynthesisOptions& o,
                const PostureNodeConfig& config) {
  const std::vector<msg::ArmPosture> got =
      testing::FeedSession(dir, config, [](const PostureNode&) {});

  const core::CsvTable truth = core::ReadCsv((dir / "truth.csv").string(), {"t"});
  std::size_t q_col[7];
  for (int i = 0; i < 7; ++i) q_col[i] = truth.Require("q" + std::to_string(i + 1));
  Outcome out;
  double sum2 = 0.0;
  for (const auto& m : got) {
    if (!m.valid) continue;
    const double t = static_cast<double>(m.stamp_ns - o.start_stamp_ns) * 1e-9;
    const auto row = static_cast<std::size_t>(std::llround(t * o.truth_rate_hz));
    if (row >= truth.rows.size()) continue;
    ++out.valid;
    arm::JointVector q;
    for (int i = 0; i < 7; ++i) q[i] = truth.rows[row][q_col[i]];
    arm::ArmFrames f;
    arm::ForwardKinematics(o.arm, q, &f);
    const Eigen::Vector3d elbow(m.elbow[0], m.elbow[1], m.elbow[2]);
    out.elbow_norm_min = std::min(out.elbow_norm_min, elbow.norm());
    out.elbow_norm_max = std::max(out.elbow_norm_max, elbow.norm());
    sum2 += (elbow - f.elbow()).squaredNorm();
  }
  if (out.valid) out.elbow_rms_m = std::sqrt(sum2 / static_cast<double>(out.valid));
  std::printf("valid %zu, |elbow| %.6f..%.6f m, elbow rms vs truth %.2f mm\n", out.valid,
              out.elbow_norm_min, out.elbow_norm_max, out.elbow_rms_m * 1e3);
  return out;
}

PostureNodeConfig ShippedConfigWith(const std::string& calibration_path, bool* redundant) {
  auto reader =
      config::ConfigReader::FromFile(std::string(TONUS_SOURCE_DIR) + "/deploy/config/posture.yaml");
  PostureNodeConfig config = ReadConfig(reader);
  EXPECT_FALSE(config.arm_from_config);  // the shipped config no longer has an arm: block
  const auto cal = calibration::LoadCalibration(calibration_path);
  ApplyCalibrationArm(cal.model.arm, calibration_path, &config, redundant);
  return config;
}

TEST(PostureArmFromCalibration, ChangingTheCalibrationsArmChangesThePostureModel) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("tonus_posture_arm_" + std::to_string(::getpid()));
  recording::SynthesisOptions o;
  o.output_dir = (dir / "session").string();
  o.myo_readings_dir = std::string(TONUS_SOURCE_DIR) + "/deploy/data/myo-readings";
  o.repetitions = 1;
  o.arm = arm::ArmParameters::FromAnthropometry(1.85, 80.0);
  recording::SynthesizeSession(o);

  // The subject's calibration: the shipped one with the subject's arm (what tonus subject init
  // writes).
  auto cal = calibration::LoadCalibration(kShippedCalibration);
  cal.model.arm = o.arm;
  const std::string subject_cal = (dir / "subject.yaml").string();
  calibration::SaveCalibration(cal, subject_cal);

  bool redundant = true;
  const Outcome subject = RunNode(dir / "session", o, ShippedConfigWith(subject_cal, &redundant));
  EXPECT_FALSE(redundant);
  ASSERT_GT(subject.valid, 500u);
  EXPECT_NEAR(subject.elbow_norm_min, o.arm.upper_arm_length, 1e-9);  // 0.3441 m
  EXPECT_NEAR(subject.elbow_norm_max, o.arm.upper_arm_length, 1e-9);
  EXPECT_LT(subject.elbow_rms_m, 0.005);

  // Control: the thesis subject's calibration on the same session.
  const Outcome thesis =
      RunNode(dir / "session", o, ShippedConfigWith(kShippedCalibration, &redundant));
  ASSERT_GT(thesis.valid, 500u);
  EXPECT_NEAR(thesis.elbow_norm_max, arm::ArmParameters::ThesisSubject().upper_arm_length, 1e-9);
  EXPECT_GT(thesis.elbow_rms_m, 0.03);  // 4 cm shorter upper arm
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// The old form: an arm: block in the posture config must equal the calibration's.
TEST(PostureArmFromCalibration, AnOldConfigArmMustEqualTheCalibrations) {
  PostureNodeConfig config;
  config.arm_from_config = true;
  config.arm = arm::ArmParameters::ThesisSubject();
  bool redundant = false;
  ApplyCalibrationArm(arm::ArmParameters::ThesisSubject(), "cal.yaml", &config, &redundant);
  EXPECT_TRUE(redundant);
  config.arm.upper_arm_length = 0.354;
  try {
    ApplyCalibrationArm(arm::ArmParameters::ThesisSubject(), "cal.yaml", &config, &redundant);
    FAIL() << "a different arm in the config was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("arm.upper_arm_length = 0.354"), std::string::npos) << what;
    EXPECT_NE(what.find("cal.yaml"), std::string::npos) << what;
  }
  // A calibration's arm outside the human range is refused like a config's.
  PostureNodeConfig fresh;
  arm::ArmParameters huge = arm::ArmParameters::ThesisSubject();
  huge.upper_arm_length = 3.0;
  EXPECT_THROW(ApplyCalibrationArm(huge, "cal.yaml", &fresh, &redundant), std::invalid_argument);
}

}  // namespace
}  // namespace tonus::posture_service
