// DampingNode over InMemoryTransport: D_H and M_H equal an independent DampingLookup at the
// forward kinematics of the posture; K is the stiffness; level, extrapolated and valid flags;
// stamps from the stiffness; arm lengths from the calibration topic.

#include "services/damping/damping_node.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <vector>

#include "arm/planar_ik.hpp"
#include "damping/builder.hpp"
#include "dds/in_memory_transport.hpp"

namespace tonus::damping_service {
namespace {

// A 3 x 3 grid 10 cm apart in the horizontal plane through the shoulder, 3 levels, every D
// distinct so a wrong entry or level shows.
damping::DampingTable GridTable() {
  damping::DampingTable t;
  t.metadata["source"] = "unit test";
  t.m << 1.4, 0.2, 0.0, 0.2, 0.9, 0.0, 0.0, 0.0, 1.6;
  for (int level = 0; level < 3; ++level)
    for (int ix = 0; ix < 3; ++ix)
      for (int iy = 0; iy < 3; ++iy) {
        damping::DampingEntry e;
        e.hand_position_m = Eigen::Vector3d(-0.1 + 0.1 * ix, 0.2 + 0.1 * iy, 0.0);
        e.level = level;
        e.d << 10.0 + 3 * ix + 20 * level, 1.0 + iy, 0.0, 1.0 + iy, 7.0 + 2 * iy + 15 * level, 0.3,
            0.0, 0.3, 9.0 + level;
        t.entries.push_back(e);
      }
  return t;
}

struct Harness {
  dds::InMemoryTransport transport;
  std::unique_ptr<DampingNode> node;
  std::unique_ptr<dds::Publisher<msg::ArmStiffness>> stiffness_pub;
  std::unique_ptr<dds::Publisher<msg::ArmPosture>> posture_pub;
  std::unique_ptr<dds::Publisher<msg::Coactivation>> coact_pub;
  std::unique_ptr<dds::Publisher<msg::Calibration>> cal_pub;
  std::unique_ptr<dds::Subscriber<msg::ArmImpedance>> out;
  explicit Harness(const DampingNodeConfig& config,
                   const dds::EndpointOptions& endpoint = dds::EndpointOptions{}) {
    out = transport.CreateSubscriber<msg::ArmImpedance>({"", "", 4096, dds::Overflow::kDropNewest});
    node = std::make_unique<DampingNode>(config, GridTable(), transport, endpoint);
    stiffness_pub = transport.CreatePublisher<msg::ArmStiffness>();
    posture_pub = transport.CreatePublisher<msg::ArmPosture>();
    coact_pub = transport.CreatePublisher<msg::Coactivation>();
    cal_pub = transport.CreatePublisher<msg::Calibration>();
  }
  std::vector<msg::ArmImpedance> Outputs() {
    std::vector<msg::ArmImpedance> v;
    out->Drain([&](const msg::ArmImpedance& m) { v.push_back(m); });
    return v;
  }
  // A valid posture at q and a valid (zero) stiffness, both stamped t.
  void PostureAndStiffness(int64_t t, const arm::JointVector& q) {
    msg::ArmPosture p;
    p.stamp_ns = t;
    for (int j = 0; j < 7; ++j) p.q[static_cast<std::size_t>(j)] = q[j];
    p.valid = true;
    posture_pub->Publish(p);
    msg::ArmStiffness s;
    s.stamp_ns = t;
    s.valid = true;
    stiffness_pub->Publish(s);
  }
  // One posture + its stiffness at stamp t, and a coactivation just before and one after.
  void Sample(int64_t t, const arm::JointVector& q, uint8_t level, bool stiffness_valid = true) {
    msg::Coactivation c;
    c.stamp_ns = t - 2'000'000;
    c.level = level;
    c.p = 0.5 * level;
    c.valid = true;
    coact_pub->Publish(c);
    msg::ArmPosture p;
    p.stamp_ns = t;
    p.source_stamp_ns = t - 1000;
    for (int j = 0; j < 7; ++j) p.q[static_cast<std::size_t>(j)] = q[j];
    p.valid = true;
    posture_pub->Publish(p);
    msg::ArmStiffness s;
    s.stamp_ns = t;
    s.source_stamp_ns = t - 1000;
    for (int i = 0; i < 9; ++i) s.k[static_cast<std::size_t>(i)] = 100.0 * (i + 1) + level;
    s.valid = stiffness_valid;
    stiffness_pub->Publish(s);
    c.stamp_ns = t + 3'000'000;
    c.level = static_cast<uint8_t>((level + 1) % 3);  // a later level must not be used
    coact_pub->Publish(c);
  }
};

// Planar IK posture whose palm is at (x, y, 0).
arm::JointVector PostureAt(double x, double y) {
  const arm::ArmParameters a = arm::ArmParameters::ThesisSubject();
  const arm::PlanarIkResult r = arm::SolvePlanarIk(a, Eigen::Vector2d(x, y));
  EXPECT_TRUE(r.reachable) << r.reason;
  return r.q;
}

TEST(DampingNode, LookupEqualsTheTableAtTheForwardKinematicsOfThePosture) {
  Harness h(DampingNodeConfig{});
  const damping::DampingLookup reference(GridTable(), damping::LookupOptions{});
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> ux(-0.08, 0.18), uy(0.22, 0.38);
  std::vector<arm::JointVector> qs;
  std::vector<uint8_t> levels;
  for (int i = 0; i < 30; ++i) {
    qs.push_back(PostureAt(ux(rng), uy(rng)));
    levels.push_back(static_cast<uint8_t>(i % 3));
    h.Sample(1'000'000'000LL + i * 20'000'000LL, qs.back(), levels.back());
  }
  h.node->ProcessPending();
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 30u);
  arm::ArmFrames frames;
  for (std::size_t i = 0; i < out.size(); ++i) {
    arm::ForwardKinematics(arm::ArmParameters::ThesisSubject(), qs[i], &frames);
    damping::DampingLookupResult r;
    reference.LookupHand(frames.palm(), levels[i], &r);
    ASSERT_TRUE(r.valid);
    EXPECT_TRUE(out[i].valid);
    EXPECT_EQ(out[i].level, levels[i]);
    EXPECT_EQ(out[i].extrapolated, r.extrapolated);
    EXPECT_FALSE(out[i].extrapolated);
    EXPECT_EQ(out[i].stamp_ns, 1'000'000'000LL + static_cast<int64_t>(i) * 20'000'000LL);
    EXPECT_EQ(out[i].source_stamp_ns, out[i].stamp_ns - 1000);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        EXPECT_EQ(out[i].d[static_cast<std::size_t>(3 * a + b)], r.d(a, b));
        EXPECT_EQ(out[i].m[static_cast<std::size_t>(3 * a + b)], r.m(a, b));
        EXPECT_EQ(out[i].k[static_cast<std::size_t>(3 * a + b)],
                  100.0 * (3 * a + b + 1) + levels[i]);
      }
  }
  // Independent check of one value: a posture exactly at an entry returns that entry.
  Harness h2(DampingNodeConfig{});
  h2.Sample(5'000'000'000LL, PostureAt(0.1, 0.3), 2);
  h2.node->ProcessPending();
  const auto one = h2.Outputs();
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].d[0], 10.0 + 3 * 2 + 20 * 2, 1e-6);  // ix = 2, level 2
  EXPECT_NEAR(one[0].d[4], 7.0 + 2 * 1 + 15 * 2, 1e-6);   // iy = 1
}

// Lossless (backpressure endpoints): postures that ran far ahead of their stiffness stay in the
// middleware until no stiffness still to come can need them, so every impedance gets the
// posture of its own stamp however small the ring. A ring that drops (the live path, and the
// lossless one before) kept only the newest 4 of 12 here: 8 impedances without their posture,
// what a max-speed replay across hosts did to 66 impedances (integration_multihost_test).
TEST(DampingNode, LosslessKeepsEveryPostureAStiffnessStillToComeNeeds) {
  DampingNodeConfig config;
  config.posture_ring = 4;
  config.arm_from_calibration = false;
  dds::EndpointOptions lossless;
  lossless.overflow = dds::Overflow::kBackpressure;
  Harness h(config, lossless);
  const int64_t t0 = 1'000'000'000LL, dt = 20'000'000LL;
  const arm::JointVector q = PostureAt(0.0, 0.3);
  msg::Coactivation c;
  c.valid = true;
  c.level = 1;
  for (int i = 0; i < 14; ++i) {  // coactivation already past every stamp
    c.stamp_ns = t0 + i * dt - 1'000'000;
    h.coact_pub->Publish(c);
  }
  for (int i = 0; i < 12; ++i) {  // every posture before any stiffness
    msg::ArmPosture p;
    p.stamp_ns = t0 + i * dt;
    for (int j = 0; j < 7; ++j) p.q[static_cast<std::size_t>(j)] = q[j] + 1e-3 * i;
    p.valid = true;
    h.posture_pub->Publish(p);
  }
  h.node->ProcessPending();  // the ring fills; the rest waits in the subscriber's queue
  for (int i = 0; i < 12; ++i) {
    msg::ArmStiffness s;
    s.stamp_ns = t0 + i * dt;
    s.valid = true;
    h.stiffness_pub->Publish(s);
  }
  for (int round = 0; round < 4; ++round) h.node->ProcessPending();
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 12u);
  EXPECT_EQ(h.node->counters().no_posture, 0u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].stamp_ns, t0 + static_cast<int64_t>(i) * dt);
    EXPECT_TRUE(out[i].valid) << i;
  }
}

TEST(DampingNode, FlagsExtrapolatedAndInvalid) {
  Harness h(DampingNodeConfig{});
  h.Sample(1'000'000'000LL, PostureAt(0.1, 0.55), 1);        // 15 cm beyond the grid
  h.Sample(1'020'000'000LL, PostureAt(0.0, 0.3), 0, false);  // stiffness invalid
  h.Sample(1'040'000'000LL, PostureAt(0.0, 0.3), 0);
  h.node->ProcessPending();
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out[0].extrapolated);
  EXPECT_TRUE(out[0].valid);  // flagged, nearest entry used
  EXPECT_FALSE(out[1].valid);
  EXPECT_TRUE(out[2].valid);
  EXPECT_FALSE(out[2].extrapolated);
}

TEST(DampingNode, WithoutCoactivationTheImpedanceIsInvalidAfterTheHold) {
  Harness h(DampingNodeConfig{});
  for (int i = 0; i < 15; ++i)
    h.PostureAndStiffness(1'000'000'000LL + i * 20'000'000LL, PostureAt(0.0, 0.3));
  h.node->ProcessPending();
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 4u);  // 1.00 ... 1.06 s are more than 0.2 s older than 1.28 s
  for (const auto& m : out) EXPECT_FALSE(m.valid);
  EXPECT_EQ(h.node->counters().timed_out_pairs, 4u);
}

// mode: live (issue 9 §2): without the coactivation stream passing its stamp, replay mode holds
// the stiffness; live mode publishes it at once with the newest coactivation's level (here the
// one 3 ms after it, which replay mode never uses) and the posture of its stamp.
TEST(DampingNodeLive, PublishesEachStiffnessAtOnceWithTheNewestLevel) {
  for (const auto mode : {service::PairingMode::kReplay, service::PairingMode::kLive}) {
    SCOPED_TRACE(service::ToString(mode));
    DampingNodeConfig config;
    config.mode = mode;
    Harness h(config);
    const arm::JointVector q = PostureAt(0.0, 0.3);
    h.Sample(1'000'000'000, q, 1);
    EXPECT_EQ(h.node->ProcessPending(), 1u);  // the coactivation after it completes the pair
    const int64_t t = 1'020'000'000;
    h.PostureAndStiffness(t, q);
    const bool live = mode == service::PairingMode::kLive;
    EXPECT_EQ(h.node->ProcessPending(), live ? 1u : 0u);  // replay: waits for the coactivation
    const auto out = h.Outputs();
    ASSERT_EQ(out.size(), live ? 2u : 1u);
    EXPECT_EQ(out[0].level, live ? 2 : 1);  // live: the newest (t + 3 ms) level
    EXPECT_TRUE(out[0].valid);
    if (live) {
      EXPECT_EQ(out[1].level, 2);  // 17 ms old newest coactivation: within 0.1 s
      EXPECT_TRUE(out[1].valid);
      EXPECT_EQ(out[1].stamp_ns, t);
    }
    EXPECT_EQ(h.node->counters().no_posture, 0u);
  }
}

TEST(DampingNode, JointSpaceLookup) {
  damping::DampingTable t = GridTable();
  for (auto& e : t.entries) {
    e.has_q = true;
    e.q_rad = PostureAt(e.hand_position_m.x(), e.hand_position_m.y());
  }
  DampingNodeConfig config;
  config.lookup.space = damping::LookupSpace::kJoint;
  config.lookup.radius = 0.3;
  dds::InMemoryTransport transport;
  auto out = transport.CreateSubscriber<msg::ArmImpedance>();
  DampingNode node(config, t, transport, {});
  auto sp = transport.CreatePublisher<msg::ArmStiffness>();
  auto pp = transport.CreatePublisher<msg::ArmPosture>();
  auto cp = transport.CreatePublisher<msg::Coactivation>();
  const damping::DampingLookup reference(t, config.lookup);
  const arm::JointVector q = PostureAt(0.03, 0.27);
  msg::Coactivation c;
  c.stamp_ns = 10;
  c.level = 1;
  c.valid = true;
  cp->Publish(c);
  msg::ArmPosture p;
  p.stamp_ns = 10;
  for (int j = 0; j < 7; ++j) p.q[static_cast<std::size_t>(j)] = q[j];
  p.valid = true;
  pp->Publish(p);
  msg::ArmStiffness s;
  s.stamp_ns = 10;
  s.valid = true;
  sp->Publish(s);
  node.ProcessPending();
  msg::ArmImpedance m;
  ASSERT_TRUE(out->Take(&m));
  damping::DampingLookupResult r;
  reference.LookupJoints(q, 1, &r);
  ASSERT_TRUE(r.valid);
  EXPECT_TRUE(m.valid);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(m.d[static_cast<std::size_t>(i)], r.d(i / 3, i % 3));
}

TEST(DampingNode, ArmLengthsFromTheCalibrationTopic) {
  Harness h(DampingNodeConfig{});
  msg::Calibration c;
  const arm::ArmParameters a = arm::ArmParameters::FromAnthropometry(1.85, 80.0);
  c.upper_arm_length = a.upper_arm_length;
  c.forearm_length = a.forearm_length;
  c.hand_length = a.hand_length;
  c.upper_arm_mass = a.upper_arm_mass;
  c.upper_arm_com = a.upper_arm_com;
  c.forearm_mass = a.forearm_mass;
  c.forearm_com = a.forearm_com;
  c.version = 3;
  h.cal_pub->Publish(c);
  const arm::JointVector q = PostureAt(0.05, 0.25);
  h.Sample(1'000'000'000LL, q, 0);
  h.node->ProcessPending();
  EXPECT_EQ(h.node->arm().upper_arm_length, a.upper_arm_length);
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 1u);
  arm::ArmFrames frames;
  arm::ForwardKinematics(a, q, &frames);  // the longer arm puts the palm elsewhere
  damping::DampingLookupResult r;
  damping::DampingLookup(GridTable(), {}).LookupHand(frames.palm(), 0, &r);
  EXPECT_EQ(out[0].d[0], r.d(0, 0));
}

TEST(DampingNode, DefaultTableFromTheIdentificationRunLoads) {
  // The shipped table when the lead has put it in place; else one generated here (spec §2.8).
  std::string path = std::string(TONUS_SOURCE_DIR) + "/deploy/config/damping_table.yaml";
  if (!std::ifstream(path).good()) {
    path = ::testing::TempDir() + "damping_node_default_table.yaml";
    damping::DefaultTableOptions o;
    o.synthetic.duration_s = 10.0;  // faster; accuracy is the damping library's test
    damping::WriteDefaultDampingTable(path, o);
  }
  const damping::DampingTable t = damping::ReadDampingTable(path);
  dds::InMemoryTransport transport;
  auto out = transport.CreateSubscriber<msg::ArmImpedance>();
  DampingNode node(DampingNodeConfig{}, t, transport, {});
  EXPECT_FALSE(t.metadata.at("source").empty());
}

TEST(DampingNodeConfig, IsValidNamesTheField) {
  DampingNodeConfig c;
  c.lookup.k = 0;
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("lookup.k = 0"), std::string::npos) << why;
}

}  // namespace
}  // namespace tonus::damping_service
