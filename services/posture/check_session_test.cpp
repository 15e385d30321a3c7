// The posture service's calibration check on sessions from the synthesiser (`tonus synthesize
// --check-hold 3 [--upper-mount-turn 180]`, recording::SynthesizeSession): the subject holds
// q_init (0..3 s), then after the MVC and settle phases the check posture (7.5..10.5 s). The
// shipped posture config with calibration.check.mode = window (issue 13 §1):
//   - a correctly worn pair of bands is applied when the check window closes (10 s) and the
//     postures then follow the truth;
//   - a band worn the other way round, or turned 5 deg off the segment axis, fits the hold but
//     is refused at the check posture: nothing valid is published;
//   - control: with the check off the reversed band is applied and mirrors the elbow.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "arm/kinematics.hpp"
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
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Outcome {
  PostureNodeCounters counters;
  CheckOutcome check;
  std::size_t published = 0, valid = 0;
  int64_t first_valid_ns = -1;                  // ns since the session start
  double elbow_rms_m = 0.0, elbow_max_m = 0.0;  // valid postures against truth.csv's q
};

Outcome RunSession(const std::string& name, double upper_turn_deg, double forearm_turn_deg,
                   CheckMode mode) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("tonus_check_" + std::to_string(::getpid()) + "_" + name);
  recording::SynthesisOptions o;
  o.output_dir = dir.string();
  o.myo_readings_dir = std::string(TONUS_SOURCE_DIR) + "/deploy/data/myo-readings";
  o.check_hold_s = 3.0;
  o.repetitions = 1;
  o.upper.mount_turn_rad = upper_turn_deg * kDeg;
  o.forearm.mount_turn_rad = forearm_turn_deg * kDeg;
  recording::SynthesizeSession(o);

  auto reader =
      config::ConfigReader::FromFile(std::string(TONUS_SOURCE_DIR) + "/deploy/config/posture.yaml");
  PostureNodeConfig config = ReadConfig(reader);
  config.check.mode = mode;

  Outcome out;
  const std::vector<msg::ArmPosture> got =
      testing::FeedSession(dir, config, [&](const PostureNode& node) {
        out.counters = node.counters();
        out.check = node.last_check();
      });
  out.published = got.size();
  const core::CsvTable truth = core::ReadCsv((dir / "truth.csv").string(), {"t"});
  const std::size_t t_col = truth.Require("t");
  std::size_t q_col[7];
  for (int i = 0; i < 7; ++i) q_col[i] = truth.Require("q" + std::to_string(i + 1));
  double sum2 = 0.0;
  for (const auto& m : got) {
    if (!m.valid) continue;
    if (out.first_valid_ns < 0) out.first_valid_ns = m.stamp_ns - o.start_stamp_ns;
    ++out.valid;
    const double t = static_cast<double>(m.stamp_ns - o.start_stamp_ns) * 1e-9;
    const auto row = static_cast<std::size_t>(std::llround(t * o.truth_rate_hz));
    if (row >= truth.rows.size()) continue;
    EXPECT_NEAR(truth.rows[row][t_col], t, 1e-6);
    arm::JointVector q;
    for (int i = 0; i < 7; ++i) q[i] = truth.rows[row][q_col[i]];
    arm::ArmFrames f;
    arm::ForwardKinematics(config.arm, q, &f);
    const double e = (Eigen::Vector3d(m.elbow[0], m.elbow[1], m.elbow[2]) - f.elbow()).norm();
    sum2 += e * e;
    out.elbow_max_m = std::max(out.elbow_max_m, e);
  }
  if (out.valid > 0) out.elbow_rms_m = std::sqrt(sum2 / static_cast<double>(out.valid));
  std::printf(
      "%-22s published %zu, valid %zu from %.2f s; check: resolved %d passed %d, axis "
      "error upper %.2f deg (reversed %d), forearm %.2f deg (reversed %d); elbow rms %.1f "
      "mm, max %.1f mm\n",
      name.c_str(), out.published, out.valid, static_cast<double>(out.first_valid_ns) * 1e-9,
      out.check.resolved, out.check.passed, out.check.upper_axis_error_rad / kDeg,
      out.check.upper_reversed, out.check.forearm_axis_error_rad / kDeg, out.check.forearm_reversed,
      out.elbow_rms_m * 1e3, out.elbow_max_m * 1e3);
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
  return out;
}

TEST(PostureCheckSession, GoodBandsAreAppliedAtTheCheckPosture) {
  const Outcome o = RunSession("good", 0.0, 0.0, CheckMode::kWindow);
  EXPECT_EQ(o.counters.calibrations_applied, 1u);
  EXPECT_TRUE(o.check.passed);
  EXPECT_LT(o.check.upper_axis_error_rad, 1.0 * kDeg);
  EXPECT_LT(o.check.forearm_axis_error_rad, 1.0 * kDeg);
  // Valid from the end of the check window (calibration.check.end_s = 10 s after the first
  // sample), not before.
  EXPECT_GE(o.first_valid_ns, 10'000'000'000);
  EXPECT_LT(o.first_valid_ns, 10'100'000'000);
  EXPECT_EQ(o.valid, o.published - 500);  // every upper sample from 10 s on (50 Hz)
  EXPECT_LT(o.elbow_rms_m, 0.010);
}

TEST(PostureCheckSession, ReversedOrOffAxisBandIsRejected) {
  {
    const Outcome o = RunSession("upper_reversed", 180.0, 0.0, CheckMode::kWindow);
    EXPECT_EQ(o.counters.calibrations_applied, 0u);
    EXPECT_GE(o.counters.checks_rejected, 1u);
    EXPECT_TRUE(o.check.upper_reversed);
    EXPECT_FALSE(o.check.forearm_reversed);
    EXPECT_EQ(o.valid, 0u);
  }
  {
    const Outcome o = RunSession("upper_off_axis_5deg", 5.0, 0.0, CheckMode::kWindow);
    EXPECT_EQ(o.counters.calibrations_applied, 0u);
    EXPECT_GE(o.counters.checks_rejected, 1u);
    EXPECT_FALSE(o.check.upper_reversed);
    EXPECT_GT(o.check.upper_axis_error_rad, 3.0 * kDeg);
    EXPECT_EQ(o.valid, 0u);
  }
  {
    const Outcome o = RunSession("forearm_reversed", 0.0, 180.0, CheckMode::kWindow);
    EXPECT_EQ(o.counters.calibrations_applied, 0u);
    EXPECT_EQ(o.valid, 0u);
  }
}

TEST(PostureCheckSession, ControlWithoutTheCheckTheReversedBandIsApplied) {
  const Outcome o = RunSession("upper_reversed_check_off", 180.0, 0.0, CheckMode::kOff);
  EXPECT_EQ(o.counters.calibrations_applied, 1u);
  EXPECT_GT(o.valid, 0u);
  EXPECT_GT(o.elbow_max_m, 0.1);  // m: the elevation mirrored at the check posture
}

}  // namespace
}  // namespace tonus::posture_service
