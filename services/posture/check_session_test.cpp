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

  // Every sample of the session in stamp order: robot states, then the two armbands.
  struct Item {
    int64_t stamp;
    int kind;  // 0 robot, 1 upper, 2 forearm
    std::size_t index;
  };
  const auto upper =
      recording::ReadMyoCsvSet(recording::FindMyoCsvSet((dir / "upper_arm").string()));
  const auto fore = recording::ReadMyoCsvSet(recording::FindMyoCsvSet((dir / "forearm").string()));
  const auto robot = recording::ReadRobotStateCsv((dir / "robot_state.csv").string());
  std::vector<Item> items;
  for (std::size_t i = 0; i < robot.states.size(); ++i)
    items.push_back({robot.states[i].stamp_ns, 0, i});
  for (std::size_t i = 0; i < upper.imu.size(); ++i) items.push_back({upper.imu[i].stamp_ns, 1, i});
  for (std::size_t i = 0; i < fore.imu.size(); ++i) items.push_back({fore.imu[i].stamp_ns, 2, i});
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.stamp != b.stamp ? a.stamp < b.stamp : a.kind < b.kind;
  });

  dds::InMemoryTransport transport;
  dds::EndpointOptions big;
  big.queue_capacity = 20000;
  auto imu_pub = transport.CreatePublisher<msg::ImuSample>();
  auto robot_pub = transport.CreatePublisher<msg::RobotState>();
  auto sub = transport.CreateSubscriber<msg::ArmPosture>(big);
  PostureNode node(config, transport, big);
  std::vector<msg::ArmPosture> got;
  uint32_t seq = 0;
  for (std::size_t k = 0; k < items.size(); ++k) {
    const Item& it = items[k];
    if (it.kind == 0) {
      const auto& r = robot.states[it.index];
      msg::RobotState m;
      m.stamp_ns = m.source_stamp_ns = r.stamp_ns;
      m.position = {r.position.x(), r.position.y(), r.position.z()};
      m.orientation = {r.orientation.x(), r.orientation.y(), r.orientation.z(), r.orientation.w()};
      robot_pub->Publish(m);
    } else {
      const auto& r = (it.kind == 1 ? upper : fore).imu[it.index];
      msg::ImuSample m;
      m.stamp_ns = m.source_stamp_ns = r.stamp_ns;
      m.armband = static_cast<uint8_t>(it.kind - 1);
      m.seq = seq++;
      m.orientation = {r.orientation.x(), r.orientation.y(), r.orientation.z(), r.orientation.w()};
      m.accel = {r.accel.x(), r.accel.y(), r.accel.z()};
      imu_pub->Publish(m);
    }
    if (k % 16 == 15) node.ProcessPending();
    sub->Drain([&](const msg::ArmPosture& m) { got.push_back(m); });
  }
  node.ProcessPending();
  node.Flush();
  sub->Drain([&](const msg::ArmPosture& m) { got.push_back(m); });

  Outcome out;
  out.counters = node.counters();
  out.check = node.last_check();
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
