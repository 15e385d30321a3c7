// RetunerNode over InMemoryTransport, driven by Tick(now) at 1 kHz of synthetic steady time:
// startup -> adaptive; fallback with the reason on injected deadline-missed / liveliness-lost /
// unmatched events and when estimates stop or turn invalid; back to adaptive when they resume;
// every published set within the bounds; the interpolated segments passive.

#include "services/retuner/retuner_node.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "dds/in_memory_transport.hpp"

namespace tonus::retuner_service {
namespace {

constexpr int64_t kMs = 1'000'000;

Eigen::Matrix3d FromRow(const std::array<double, 9>& a) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = a[static_cast<std::size_t>(i)];
  return m;
}
Eigen::Vector3d Eigs(const Eigen::Matrix3d& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (a + a.transpose())).eigenvalues();
}

struct Harness {
  dds::InMemoryTransport transport;
  RetunerNodeConfig config;
  std::unique_ptr<RetunerNode> node;
  std::unique_ptr<dds::Publisher<msg::ArmImpedance>> pub;
  std::unique_ptr<dds::Subscriber<msg::AdmittanceCommand>> sub;
  std::vector<msg::AdmittanceCommand> commands;
  int64_t now = 1'000'000'000'000;  // steady ns (arbitrary origin)
  int64_t sensor = 5'000'000'000;   // sensor-time ns of the estimates (a replay's clock)
  double k_scale = 1.0;

  explicit Harness(RetunerNodeConfig c = {}) : config(c) {
    sub = transport.CreateSubscriber<msg::AdmittanceCommand>(
        {"", "", 100000, dds::Overflow::kDropNewest});
    node = std::make_unique<RetunerNode>(config, transport, dds::EndpointOptions{});
    pub = transport.CreatePublisher<msg::ArmImpedance>();
  }
  msg::ArmImpedance Estimate(bool valid = true) const {
    msg::ArmImpedance e;
    e.stamp_ns = sensor;
    e.source_stamp_ns = sensor - 7 * kMs;
    const Eigen::Matrix3d k = k_scale * Eigen::Vector3d(300, 400, 300).asDiagonal().toDenseMatrix();
    for (int i = 0; i < 9; ++i) {
      e.k[static_cast<std::size_t>(i)] = k(i / 3, i % 3);
      e.d[static_cast<std::size_t>(i)] = i % 4 == 0 ? 10.0 : 0.0;
      e.m[static_cast<std::size_t>(i)] = i % 4 == 0 ? 1.5 : 0.0;
    }
    e.valid = valid;
    return e;
  }
  std::vector<std::pair<int64_t, int64_t>> arrivals;  // live: (source stamp, arrival step ns)
  // Runs `ms` servo steps; an estimate every 10 ms when `estimates`. Live mode: the estimate
  // arrives 0.6 ms before the servo step and is stepped at once (the node's wake-up on arrival).
  void RunMs(int ms, bool estimates, bool valid = true) {
    const bool live = config.mode == service::PairingMode::kLive;
    for (int i = 0; i < ms; ++i) {
      now += kMs;
      sensor += kMs;
      if (estimates && now % (10 * kMs) == 0) {
        pub->Publish(Estimate(valid));
        if (live) {
          node->Tick(now - 600'000);
          arrivals.emplace_back(Estimate(valid).source_stamp_ns, now - 600'000);
        }
      }
      node->Tick(now);
    }
    sub->Drain([&](const msg::AdmittanceCommand& c) { commands.push_back(c); });
  }
  const msg::AdmittanceCommand& last() const { return commands.back(); }
};

bool Contains(const msg::AdmittanceCommand& c, const std::string& text) {
  return c.reason.View().find(text) != std::string_view::npos;
}

TEST(RetunerNode, StartsConservativeThenAdaptsAndPublishesEveryTenthStep) {
  Harness h;
  h.RunMs(50, false);
  ASSERT_EQ(h.commands.size(), 5u);  // the first step, then every 10th
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kFallback));
  EXPECT_TRUE(Contains(h.last(), "no_estimate_yet")) << h.last().reason.Str();
  EXPECT_NEAR(Eigs(FromRow(h.last().d_d)).minCoeff(), h.config.retuner.d_max, 1e-9);
  h.RunMs(600, true);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive))
      << h.last().reason.Str();
  EXPECT_EQ(h.last().source_stamp_ns % (10 * kMs), 10 * kMs - 7 * kMs);  // an estimate's source
  EXPECT_LE(h.last().stamp_ns, h.now);  // the steady time of the step that published it
  EXPECT_GT(h.last().stamp_ns, h.now - 10 * kMs);
  // Relaxed arm: damping well below the conservative set in the measured directions (the
  // unmeasured vertical one is designed for unmeasured_stiffness_floor, issue 12).
  EXPECT_LT(Eigs(FromRow(h.last().d_d)).minCoeff(), 0.5 * h.config.retuner.d_max);
  EXPECT_GT(h.last().stability_margin, 0.0);
}

TEST(RetunerNode, StifferArmGetsMoreDampingAlongItsStiffAxis) {
  Harness h;
  h.RunMs(800, true);
  const double d_relaxed = FromRow(h.last().d_d)(1, 1);
  h.k_scale = 6.0;
  h.RunMs(1500, true);
  ASSERT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive));
  const Eigen::Matrix3d d = FromRow(h.last().d_d);
  EXPECT_GT(d(1, 1), 2.0 * d_relaxed);
  // The law's own target for the stiff axis (y: 2400 N/m, designed for 2400 N/m plus the
  // stiffening reachable within the estimate's lag), reached after the smoothing.
  const admittance::RetunerConfig& rc = h.config.retuner;
  const admittance::AxisTarget t =
      admittance::LawForAxis(rc, 2400.0 + rc.k_h_rate_max * rc.estimate_lag_s, 10.0, 1.5);
  EXPECT_NEAR(d(1, 1), t.d_d, 0.02 * t.d_d);
}

TEST(RetunerNode, RobotFrameCommandIsTheShoulderCommandRotatedByHand) {
  // Same estimates (shoulder frame), identity vs a non-identity robot_base_to_shoulder.
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()));
  RetunerNodeConfig rotated_cfg;
  rotated_cfg.robot_base_to_shoulder_rotation = {q.x(), q.y(), q.z(), q.w()};
  Harness id, rot(rotated_cfg);
  id.RunMs(1200, true);
  rot.RunMs(1200, true);
  ASSERT_EQ(id.commands.size(), rot.commands.size());
  ASSERT_GT(id.commands.size(), 100u);
  const Eigen::Matrix3d r = q.toRotationMatrix();
  for (std::size_t i = 0; i < id.commands.size(); i += 7) {
    const msg::AdmittanceCommand &a = id.commands[i], &b = rot.commands[i];
    // Identity: robot frame == shoulder frame; the shoulder-frame set does not depend on R.
    EXPECT_EQ(a.d_d_robot, a.d_d);
    EXPECT_EQ(a.m_d_robot, a.m_d);
    EXPECT_EQ(a.d_d, b.d_d);
    // Physically the same command: a robot-frame velocity v_r is v_s = R v_r at the shoulder,
    // meets F_s = D v_s there, which is F_r = R' F_s in the robot frame.
    const Eigen::Vector3d v_r(0.1, -0.2, 0.05), a_r(-0.3, 0.4, 1.0);
    const Eigen::Vector3d f_r = r.transpose() * (FromRow(a.d_d) * (r * v_r));
    const Eigen::Vector3d g_r = r.transpose() * (FromRow(a.m_d) * (r * a_r));
    EXPECT_LT((FromRow(b.d_d_robot) * v_r - f_r).norm(), 1e-9 * (1 + f_r.norm())) << i;
    EXPECT_LT((FromRow(b.m_d_robot) * a_r - g_r).norm(), 1e-9 * (1 + g_r.norm())) << i;
  }
  // Not the identity: the rotated robot-frame damping differs from the shoulder-frame one.
  EXPECT_GT((FromRow(rot.last().d_d_robot) - FromRow(rot.last().d_d)).norm(), 1.0);
  RetunerNodeConfig bad;
  bad.robot_base_to_shoulder_rotation = {0, 0, 0, 2};
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("robot_base_to_shoulder_rotation norm = 2"), std::string::npos) << why;
}

class Injected : public ::testing::TestWithParam<std::pair<dds::StatusKind, std::string>> {};

TEST_P(Injected, FallsBackWithTheReasonAndResumesWhenEstimatesReturn) {
  const auto [kind, reason] = GetParam();
  Harness h;
  h.RunMs(800, true);
  ASSERT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive));
  h.transport.InjectStatus(msg::kTopicImpedance, kind);
  h.RunMs(1, false);
  h.RunMs(10, false);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kFallback));
  EXPECT_TRUE(Contains(h.last(), reason)) << h.last().reason.Str();
  EXPECT_NE(h.node->link(), admittance::LinkStatus::kOk);
  // The link flag holds while nothing arrives (the retuner's own staleness joins after 100 ms).
  h.RunMs(300, false);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kFallback));
  EXPECT_TRUE(Contains(h.last(), reason)) << h.last().reason.Str();
  // Ramping to the conservative set (D_max).
  EXPECT_GT(Eigs(FromRow(h.last().d_d)).minCoeff(), 0.9 * h.config.retuner.d_max);
  // Estimates return: fallback for resume_hold_s, then adaptive again.
  h.RunMs(100, true);
  EXPECT_EQ(h.node->link(), admittance::LinkStatus::kOk);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kFallback));
  EXPECT_TRUE(Contains(h.last(), "resume_hold")) << h.last().reason.Str();
  h.RunMs(400, true);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive))
      << h.last().reason.Str();
}

INSTANTIATE_TEST_SUITE_P(Events, Injected,
                         ::testing::Values(std::make_pair(dds::StatusKind::kDeadlineMissed,
                                                          std::string("deadline_missed")),
                                           std::make_pair(dds::StatusKind::kLivelinessLost,
                                                          std::string("publisher_lost")),
                                           std::make_pair(dds::StatusKind::kUnmatched,
                                                          std::string("publisher_lost"))));

TEST(RetunerNode, EventsOnOtherTopicsDoNotTrigger) {
  Harness h;
  h.RunMs(800, true);
  h.transport.InjectStatus(msg::kTopicRobotState, dds::StatusKind::kDeadlineMissed);
  h.transport.InjectStatus(msg::kTopicStiffness, dds::StatusKind::kLivelinessLost);
  h.RunMs(20, true);
  EXPECT_EQ(h.node->link(), admittance::LinkStatus::kOk);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive));
}

TEST(RetunerNode, StaleOnTheArrivalClockWhenEstimatesStop) {
  Harness h;
  h.RunMs(800, true);
  h.RunMs(90, false);  // < stale_deadline_s = 100 ms since the last arrival (<= 10 ms before)
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive));
  h.RunMs(30, false);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kFallback));
  EXPECT_TRUE(Contains(h.last(), "stale")) << h.last().reason.Str();
  h.RunMs(600, true);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive));
}

TEST(RetunerNode, InvalidEstimatesFallBack) {
  Harness h;
  h.RunMs(800, true);
  h.RunMs(30, true, /*valid=*/false);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kFallback));
  EXPECT_TRUE(Contains(h.last(), "invalid_estimate")) << h.last().reason.Str();
}

TEST(RetunerNode, ReplayedSensorStampsFarFromTheSteadyClockAreAccepted) {
  Harness h;
  h.sensor = 42;  // a recording's time, nowhere near the steady clock
  h.RunMs(800, true);
  EXPECT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive))
      << h.last().reason.Str();
}

void ExpectBoundedAndPassive(service::PairingMode mode) {
  RetunerNodeConfig config;
  config.mode = mode;
  Harness h(config);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> scale(0.5, 10.0);
  h.RunMs(500, true);
  for (int phase = 0; phase < 12; ++phase) {
    // Physiological ramps of the arm's stiffness, interrupted by link faults.
    const double from = h.k_scale, to = scale(rng);
    for (int i = 0; i < 20; ++i) {
      h.k_scale = from + (to - from) * (i + 1) / 20.0;
      h.RunMs(10, true);
    }
    if (phase % 4 == 1)
      h.transport.InjectStatus(msg::kTopicImpedance, dds::StatusKind::kDeadlineMissed);
    if (phase % 4 == 3) h.RunMs(150, false);
    h.RunMs(200, true);
  }
  const admittance::RetunerConfig& c = h.config.retuner;
  ASSERT_GT(h.commands.size(), 500u);
  int adaptive = 0, fallback = 0;
  for (std::size_t i = 0; i < h.commands.size(); ++i) {
    const msg::AdmittanceCommand& cmd = h.commands[i];
    const Eigen::Matrix3d m = FromRow(cmd.m_d), d = FromRow(cmd.d_d);
    const Eigen::Vector3d em = Eigs(m), ed = Eigs(d);
    EXPECT_GE(ed.minCoeff(), c.d_min - 1e-9) << i;
    EXPECT_LE(ed.maxCoeff(), c.d_max + 1e-9) << i;
    EXPECT_GE(em.minCoeff(), c.m_min - 1e-9) << i;
    EXPECT_LE(em.maxCoeff(), c.m_max + 1e-9) << i;
    EXPECT_GE(Eigs(m - c.tau_min * d).minCoeff(), -1e-9) << i;
    EXPECT_GE(Eigs(c.tau_max * d - m).minCoeff(), -1e-9) << i;
    EXPECT_GE(cmd.passivity_margin, 0.0)
        << i << " " << cmd.reason.Str() << " D " << ed.transpose() << " M " << em.transpose();
    if (i > 0) {  // independent recomputation of the segment passivity
      const double t = static_cast<double>(cmd.stamp_ns - h.commands[i - 1].stamp_ns) * 1e-9;
      const Eigen::Matrix3d half = (m - FromRow(h.commands[i - 1].m_d)) / (2 * t);
      const double seg = std::min(Eigs(FromRow(h.commands[i - 1].d_d) - half).minCoeff(),
                                  Eigs(d - half).minCoeff());
      EXPECT_NEAR(cmd.passivity_margin, seg, 1e-9) << i;
    }
    (cmd.mode == 0 ? adaptive : fallback)++;
  }
  EXPECT_GT(adaptive, 100);
  EXPECT_GT(fallback, 20);
  EXPECT_EQ(h.node->counters().unstable_published, 0u);
  EXPECT_GT(h.node->counters().segment_limited, 0u);  // the fallback ramps needed it
  // Every published set ran the exact check, whatever made it publish.
  EXPECT_EQ(h.node->counters().checked_steps, h.node->counters().published);
}

TEST(RetunerNode, PublishedSetsRespectTheBoundsAndArePassiveBetweenSamples) {
  ExpectBoundedAndPassive(service::PairingMode::kReplay);
}

// mode: live (issue 9 §2): more published sets, at arrival times between the servo steps; the
// same guarantees on every one of them.
TEST(RetunerNodeLive, PublishedSetsRespectTheBoundsAndArePassiveBetweenSamples) {
  ExpectBoundedAndPassive(service::PairingMode::kLive);
}

// Live: the step that takes a new impedance publishes it (stamped with that step's time);
// replay: it waits for the next 10th step.
TEST(RetunerNodeLive, PublishesEachNewImpedanceWhenItArrives) {
  RetunerNodeConfig config;
  config.mode = service::PairingMode::kLive;
  Harness h(config);
  h.RunMs(800, true);
  ASSERT_EQ(h.last().mode, static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive))
      << h.last().reason.Str();
  ASSERT_EQ(h.arrivals.size(), 80u);
  std::size_t at_arrival = 0;
  for (const auto& [source, arrival] : h.arrivals)
    for (const auto& c : h.commands)
      if (c.source_stamp_ns == source) {  // the first command of this estimate
        EXPECT_EQ(c.stamp_ns, arrival);
        at_arrival += c.stamp_ns == arrival;
        break;
      }
  EXPECT_EQ(at_arrival, h.arrivals.size());
  EXPECT_EQ(h.node->counters().live_published, 80u);
  // The 100 Hz command stream goes on besides: 800 steps + 80 arrival steps.
  EXPECT_GE(h.commands.size(), 80u + 1u);
  EXPECT_EQ(h.node->counters().steps, 880u);

  Harness replay;  // the same estimates in replay mode: published at the 10th steps only
  replay.RunMs(800, true);
  for (const auto& c : replay.commands)
    EXPECT_EQ((c.stamp_ns - replay.commands[0].stamp_ns) % (10 * kMs), 0);
}

// Live: impedances at 1 kHz are published at most live_max_publish_hz, the newest one winning.
TEST(RetunerNodeLive, RateLimitedToLiveMaxPublishHz) {
  RetunerNodeConfig config;
  config.mode = service::PairingMode::kLive;
  config.live_max_publish_hz = 50.0;
  config.publish_every = 100;  // the periodic command at 10 Hz
  Harness h(config);
  for (int i = 0; i < 1000; ++i) {
    h.now += kMs;
    h.sensor += kMs;
    h.pub->Publish(h.Estimate());
    h.node->Tick(h.now);
  }
  h.RunMs(0, false);  // drain
  ASSERT_GE(h.commands.size(), 49u);
  EXPECT_LE(h.commands.size(), 52u);  // 1 s at 50 Hz (+ the first)
  for (std::size_t i = 1; i < h.commands.size(); ++i)
    EXPECT_GE(h.commands[i].stamp_ns - h.commands[i - 1].stamp_ns, 20 * kMs) << i;
  // The newest estimate of the step that published: its own source stamp.
  EXPECT_EQ(h.commands.back().source_stamp_ns,
            h.sensor - 7 * kMs - (h.now - h.commands.back().stamp_ns));
}

TEST(RetunerNodeConfig, IsValidNamesTheField) {
  RetunerNodeConfig c;
  c.publish_every = 0;
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("publish_every = 0"), std::string::npos) << why;
  c = RetunerNodeConfig{};
  c.retuner.d_min = -1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("retuner.d_min"), std::string::npos) << why;
  c = RetunerNodeConfig{};
  c.live_max_publish_hz = 2000;  // above the 1 kHz servo rate
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("live_max_publish_hz = 2000"), std::string::npos) << why;
}

}  // namespace
}  // namespace tonus::retuner_service

namespace tonus::retuner_service {
namespace {

// The robot state's age at arrival (system clock - stamp) is the link delay the check adds: a
// state stamped 6 ms ago makes the startup command's margin the one for 30 + 6 ms; a replay's
// recorded stamps (years old) are not a delay.
TEST(RetunerNode, RobotStateAgeIsTheMeasuredLinkDelayOfTheCheck) {
  Harness h;
  auto robot = h.transport.CreatePublisher<msg::RobotState>();
  h.RunMs(20, false);
  const double configured = h.config.retuner.stability.loop_delay_s;
  const double margin0 = h.last().stability_margin;
  EXPECT_EQ(h.node->counters().link_delay_s, 0.0);
  msg::RobotState recorded;
  recorded.stamp_ns = 1'700'000'000'000'000'000;  // a recording's stamp (November 2023)
  robot->Publish(recorded);
  h.RunMs(20, false);
  EXPECT_EQ(h.node->counters().link_delay_s, 0.0) << "a recorded stamp is not a link delay";
  EXPECT_EQ(h.last().stability_margin, margin0);
  msg::RobotState live;
  live.stamp_ns = service::SystemNowNs() - 6 * kMs;
  robot->Publish(live);
  h.RunMs(20, false);
  const double link = h.node->counters().link_delay_s;
  EXPECT_GE(link, 0.006);
  EXPECT_LT(link, 0.1) << "6 ms plus this test's scheduling";
  // Same set, same T*: margin + factor scales with 1/T.
  const double factor = h.config.retuner.stability.delay_margin_factor;
  EXPECT_NEAR((margin0 + factor) / (h.last().stability_margin + factor),
              (configured + link) / configured, 1e-9);
}

}  // namespace
}  // namespace tonus::retuner_service
