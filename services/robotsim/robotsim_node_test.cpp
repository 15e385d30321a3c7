// RobotsimNode over InMemoryTransport: it renders the commanded admittance exactly as
// robotsim::AdmittanceRobot does (interpolated over the command period), publishes robot/state
// and the true impedance at their rates with the step's stamps; and the closed loop with the
// RetunerNode (both nodes in one process, sped-up synthetic time) reproduces the claims of
// docs/admittance.md: retuning stays stable when the arm stiffens, fixed low damping does not,
// and retuning needs less operator force than fixed high damping.

#include "services/robotsim/robotsim_node.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "dds/in_memory_transport.hpp"
#include "services/retuner/retuner_node.hpp"

namespace tonus::robotsim_service {
namespace {

constexpr int64_t kMs = 1'000'000;

TEST(RobotsimNode, PublishesStateAndTrueImpedanceAtTheirRates) {
  dds::InMemoryTransport transport;
  auto states =
      transport.CreateSubscriber<msg::RobotState>({"", "", 10000, dds::Overflow::kDropNewest});
  auto imps =
      transport.CreateSubscriber<msg::ArmImpedance>({"", "", 10000, dds::Overflow::kDropNewest});
  RobotsimNodeConfig config;
  config.publish_true_impedance = true;
  config.controller = "fixed_high";
  RobotsimNode node(config, transport, {});
  const int64_t t0 = 77 * kMs;
  for (int i = 1; i <= 1000; ++i) node.Step(t0 + i * kMs);
  std::vector<msg::RobotState> s;
  states->Drain([&](const msg::RobotState& m) { s.push_back(m); });
  std::vector<msg::ArmImpedance> k;
  imps->Drain([&](const msg::ArmImpedance& m) { k.push_back(m); });
  ASSERT_EQ(s.size(), 500u);  // 500 Hz
  ASSERT_EQ(k.size(), 100u);  // 100 Hz
  EXPECT_EQ(s[0].stamp_ns, t0 + 2 * kMs);
  EXPECT_EQ(s[1].stamp_ns - s[0].stamp_ns, 2 * kMs);
  EXPECT_EQ(k[0].stamp_ns, t0 + kMs);
  // The true arm of the scenario (relaxed at t < 3 s).
  const robotsim::ArmAt arm = robotsim::EvaluateArm(config.scenario.arm, 0.5);
  EXPECT_EQ(k[50].k[0], arm.k(0, 0));
  EXPECT_EQ(k[50].k[1], arm.k(0, 1));
  EXPECT_TRUE(k[50].valid);
}

// Run takes the transport's status events as they come: twice the event queue's capacity posted
// while it runs, none dropped (before, robotsim never read them and the queue sat full).
TEST(RobotsimNode, RunTakesEveryTransportEvent) {
  dds::InMemoryTransport transport;
  RobotsimNodeConfig config;
  config.controller = "fixed_high";
  RobotsimNode node(config, transport, {});
  std::atomic<bool> stop{false};
  std::thread run([&] { node.Run(service::ShutdownFlag(&stop)); });
  const std::size_t burst = dds::Transport::kEventCapacity;
  for (int round = 0; round < 2; ++round) {
    for (std::size_t i = 0; i < burst; ++i)
      transport.PostEvent(dds::StatusKind::kUnmatched, msg::kTopicAdmittance, 1, 0);
    // Synchronised on the queue itself: the next burst only once Run took this one.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (transport.events().size() > 0 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  stop = true;
  run.join();
  EXPECT_EQ(node.counters().transport_events, 2 * burst);
  EXPECT_EQ(transport.counters().events_dropped, 0u);
  EXPECT_EQ(transport.counters().unmatched, 2 * burst);
}

TEST(RobotsimNode, RendersTheCommandedAdmittanceLikeTheLibraryRobot) {
  dds::InMemoryTransport transport;
  auto states =
      transport.CreateSubscriber<msg::RobotState>({"", "", 10000, dds::Overflow::kDropNewest});
  RobotsimNodeConfig config;
  config.command_interpolation_s = 0.01;
  RobotsimNode node(config, transport, {});
  auto pub = transport.CreatePublisher<msg::AdmittanceCommand>();
  // Reference: the library robot with the arm of the same scenario and the same interpolation.
  robotsim::AdmittanceRobot ref(config.scenario.robot);
  robotsim::RobotState st = ref.state();
  admittance::ParamSet set = robotsim::FixedHighSet(config.scenario), from = set, to = set;
  int left = 0;
  for (int i = 0; i < 2500; ++i) {
    if (i % 10 == 0) {
      msg::AdmittanceCommand c;
      const double d = 40.0 + 0.05 * i, m = 4.0 + 0.001 * i;
      for (int j = 0; j < 9; j += 4) {
        c.d_d[static_cast<std::size_t>(j)] = d + j;
        c.m_d[static_cast<std::size_t>(j)] = m;
      }
      pub->Publish(c);
      from = set;
      to.m = Eigen::Matrix3d::Zero();
      to.d = Eigen::Matrix3d::Zero();
      for (int j = 0; j < 3; ++j) {
        to.d(j, j) = d + 4 * j;
        to.m(j, j) = m;
      }
      left = 10;
    }
    --left;
    const double w = 1.0 - left / 10.0;
    set.m = from.m + w * (to.m - from.m);
    set.d = from.d + w * (to.d - from.d);
    const robotsim::ArmAt arm = robotsim::EvaluateArm(config.scenario.arm, i * 1e-3);
    const Eigen::Vector3d f = robotsim::HumanForce(arm, st.position, st.velocity, st.acceleration);
    st = ref.Step(f, set.m, set.d, Eigen::Matrix3d::Zero(), config.scenario.robot.x0);
    const robotsim::RobotState& got = node.Step((i + 1) * kMs);
    ASSERT_NEAR((got.position - st.position).norm(), 0.0, 1e-12) << i;
    if (i == 1999) {
      msg::RobotState last;
      while (states->Take(&last)) {
      }
      EXPECT_NEAR(last.position[0], st.position.x(), 1e-12);
      EXPECT_NEAR(last.wrench[0], -f.x(), 1e-12);  // handle on hand = -F_h
    }
  }
  EXPECT_GT((st.position - config.scenario.robot.x0).norm(), 0.1);  // the moves happened
}

// Both nodes in one process; synthetic steady time advances 1 ms per step.
robotsim::ScenarioResult ClosedLoop(const std::string& controller, RobotsimNodeCounters* counters) {
  dds::InMemoryTransport transport;
  RobotsimNodeConfig rc;
  rc.controller = controller;
  rc.publish_true_impedance = controller == "command";
  rc.start_on_adaptive = true;
  RobotsimNode sim(rc, transport, {});
  std::unique_ptr<retuner_service::RetunerNode> retuner;
  if (controller == "command") {
    retuner_service::RetunerNodeConfig c;
    c.retuner.stability.loop_delay_s = rc.scenario.robot.loop_delay_s;
    retuner = std::make_unique<retuner_service::RetunerNode>(c, transport, dds::EndpointOptions{});
  }
  int64_t now = 1'000 * kMs;
  for (int i = 0; i < 20000 && !sim.done(); ++i) {
    now += kMs;
    const robotsim::RobotState& s = sim.Step(now);
    if (retuner) retuner->Tick(now);
    if (s.diverged) break;
  }
  if (counters) *counters = sim.counters();
  return sim.Result();
}

// One directory per test process (two ctest runs on one build directory must not write the same
// files): <build>/closed_loop/<pid>, removed when the test passed.
std::string OutDir() {
  const std::string dir = std::string(TONUS_CLOSED_LOOP_DIR) + "/" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(ClosedLoop, RetuningStaysStableFixedLowDoesNotAndFixedHighNeedsMoreForce) {
  RobotsimNodeCounters counters;
  const robotsim::ScenarioResult retuned = ClosedLoop("command", &counters);
  const robotsim::ScenarioResult low = ClosedLoop("fixed_low", nullptr);
  const robotsim::ScenarioResult high = ClosedLoop("fixed_high", nullptr);
  robotsim::WriteScenarioCsv(OutDir() + "/retuned.csv", retuned);
  robotsim::WriteScenarioCsv(OutDir() + "/fixed_low.csv", low);
  robotsim::WriteScenarioCsv(OutDir() + "/fixed_high.csv", high);
  std::printf("closed loop (nodes, in-memory transport, T = 30 ms): CSV in %s\n", OutDir().c_str());
  for (const auto& [name, r] :
       {std::pair<const char*, const robotsim::ScenarioResult*>{"retuned", &retuned},
        {"fixed_low", &low},
        {"fixed_high", &high}})
    std::printf(
        "%-10s relaxed RMS %.2f N peak %.1f N work %.2f J | growth %.3g | min T* %.1f ms%s\n", name,
        r->relaxed_rms_force_n, r->relaxed_peak_force_n, r->relaxed_work_j, r->growth_ratio,
        1e3 * r->min_delay_margin_s, r->diverged ? " DIVERGED" : "");
  ASSERT_EQ(retuned.samples.size(), 7000u);
  EXPECT_FALSE(retuned.diverged);
  EXPECT_LT(retuned.growth_ratio, 0.01);
  EXPECT_GE(retuned.min_delay_margin_s, 1.5 * 0.03);
  EXPECT_EQ(retuned.fallback_steps, 0);
  EXPECT_EQ(counters.unstable_commands, 0u);
  EXPECT_TRUE(low.diverged || low.growth_ratio > 2.0) << low.growth_ratio;
  EXPECT_LT(low.min_delay_margin_s, 0.03);
  EXPECT_LT(retuned.relaxed_rms_force_n, 0.5 * high.relaxed_rms_force_n);
  EXPECT_LT(retuned.relaxed_peak_force_n, 0.5 * high.relaxed_peak_force_n);
  // 0.75, not 0.6: the sets are also designed for the stiffness reachable within the estimate's
  // lag (issue 12), which costs relaxed-phase work (measured 0.71 of the fixed high set).
  EXPECT_LT(retuned.relaxed_work_j, 0.75 * high.relaxed_work_j);
  // The node chain (10 ms commands, interpolated) stays close to the library's own closed loop,
  // which applies every 1 kHz step directly.
  const robotsim::ScenarioResult lib =
      robotsim::RunScenario(robotsim::DefaultScenario(robotsim::ControllerKind::kRetuned));
  EXPECT_NEAR(retuned.relaxed_rms_force_n, lib.relaxed_rms_force_n, 0.1 * lib.relaxed_rms_force_n);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(OutDir());
}

}  // namespace
}  // namespace tonus::robotsim_service
