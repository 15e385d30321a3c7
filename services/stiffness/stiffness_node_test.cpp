// StiffnessNode over InMemoryTransport: published numbers equal a separate StiffnessEstimator on
// the same (q, p) bit for bit; the pairing rule is independent of how the topics interleave;
// nothing is published before a calibration; invalid inputs give valid = false.

#include "services/stiffness/stiffness_node.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <vector>

#include "arm/kinematics.hpp"
#include "dds/in_memory_transport.hpp"
#include "services/calibration/calibration_message.hpp"

namespace tonus::stiffness_service {
namespace {

const std::string kCalibration = std::string(TONUS_SOURCE_DIR) + "/deploy/config/calibration.yaml";

struct Stream {
  std::vector<msg::ArmPosture> postures;
  std::vector<msg::Coactivation> coactivations;
};

// 50 Hz postures around a reachable planar posture, 200 Hz coactivation with a drifting p.
// Stamps start at 1 s; the coactivation stream starts 3 ms after the postures' (so the first
// posture has none at or before it).
Stream MakeStream(int n_postures, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  Stream s;
  const arm::JointVector base =
      (arm::JointVector() << 3.14159, -1.5378, 0.0, -1.9273, -1.5708, 1.5708, 0.0).finished();
  for (int i = 0; i < n_postures; ++i) {
    msg::ArmPosture p;
    p.stamp_ns = 1'000'000'000LL + i * 20'000'000LL;
    p.source_stamp_ns = p.stamp_ns - 1'500'000;
    for (int j = 0; j < 7; ++j) p.q[static_cast<std::size_t>(j)] = base[j] + u(rng);
    p.valid = true;
    s.postures.push_back(p);
  }
  for (int i = 0; i < n_postures * 4 + 4; ++i) {
    msg::Coactivation c;
    c.stamp_ns = 1'003'000'000LL + i * 5'000'000LL;
    c.source_stamp_ns = c.stamp_ns;
    c.p = 0.5 + 0.4 * std::sin(0.05 * i) + 0.01 * u(rng);
    c.coc = 50.0 * c.p + u(rng);
    c.valid = true;
    s.coactivations.push_back(c);
  }
  return s;
}

// Independent statement of the pairing rule: largest coactivation stamp <= the posture's.
const msg::Coactivation* Pair(const Stream& s, int64_t t) {
  const msg::Coactivation* best = nullptr;
  for (const auto& c : s.coactivations)
    if (c.stamp_ns <= t && (best == nullptr || c.stamp_ns > best->stamp_ns)) best = &c;
  return best;
}

struct Harness {
  dds::InMemoryTransport transport;
  std::unique_ptr<StiffnessNode> node;
  std::unique_ptr<dds::Publisher<msg::ArmPosture>> posture_pub;
  std::unique_ptr<dds::Publisher<msg::Coactivation>> coact_pub;
  std::unique_ptr<dds::Publisher<msg::Calibration>> cal_pub;
  std::unique_ptr<dds::Subscriber<msg::ArmStiffness>> out;
  explicit Harness(const StiffnessNodeConfig& config,
                   std::optional<calibration::CalibrationFile> cal) {
    out = transport.CreateSubscriber<msg::ArmStiffness>({"", "", 4096, dds::Overflow::kDropNewest});
    dds::EndpointOptions e;
    e.queue_capacity = 4096;
    node = std::make_unique<StiffnessNode>(config, transport, e, std::move(cal));
    posture_pub = transport.CreatePublisher<msg::ArmPosture>();
    coact_pub = transport.CreatePublisher<msg::Coactivation>();
    cal_pub = transport.CreatePublisher<msg::Calibration>();
  }
  std::vector<msg::ArmStiffness> Outputs() {
    std::vector<msg::ArmStiffness> v;
    out->Drain([&](const msg::ArmStiffness& m) { v.push_back(m); });
    return v;
  }
};

// How the two topics interleave on arrival: by sensor time, or with one topic up to 150 ms of
// sensor time ahead of the other (within the 200 ms hold), or with a random skew per sample.
enum class Order { kBySensorTime, kPosturesAhead, kCoactivationsAhead, kRandomSkew };

// Feeds the stream in the given topic interleaving, calling ProcessPending between batches.
std::vector<msg::ArmStiffness> RunStream(const Stream& s, Order order, uint64_t seed) {
  Harness h(StiffnessNodeConfig{}, calibration::LoadCalibration(kCalibration));
  std::size_t ip = 0, ic = 0;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int64_t> skew(-150'000'000, 150'000'000);
  while (ip < s.postures.size() || ic < s.coactivations.size()) {
    int64_t offset = 0;  // ns: a posture is sent once the coactivations reach its stamp + offset
    switch (order) {
      case Order::kBySensorTime:
        offset = 0;
        break;
      case Order::kPosturesAhead:
        offset = -150'000'000;
        break;
      case Order::kCoactivationsAhead:
        offset = 150'000'000;
        break;
      case Order::kRandomSkew:
        offset = skew(rng);
        break;
    }
    const bool take_posture = ic >= s.coactivations.size() ||
                              (ip < s.postures.size() &&
                               s.postures[ip].stamp_ns + offset <= s.coactivations[ic].stamp_ns);
    if (take_posture) {
      h.posture_pub->Publish(s.postures[ip++]);
    } else {
      h.coact_pub->Publish(s.coactivations[ic++]);
    }
    if (rng() % 4 == 0) h.node->ProcessPending();
  }
  h.node->ProcessPending();
  return h.Outputs();
}

TEST(StiffnessNode, PublishesExactlyWhatTheEstimatorGivesForTheSameInput) {
  std::mt19937_64 rng(12345);
  const Stream s = MakeStream(60, rng);
  const std::vector<msg::ArmStiffness> out = RunStream(s, Order::kBySensorTime, 1);
  ASSERT_EQ(out.size(), s.postures.size());

  // A separate estimator built from the same file: what `tonus estimate` does for each row.
  const calibration::CalibrationFile cal = calibration::LoadCalibration(kCalibration);
  stiffness::StiffnessEstimator reference(cal.model, stiffness::Method::kProposed);
  int valid = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const msg::ArmStiffness& m = out[i];
    const msg::ArmPosture& p = s.postures[i];
    EXPECT_EQ(m.stamp_ns, p.stamp_ns);
    EXPECT_EQ(m.source_stamp_ns, p.source_stamp_ns);
    const msg::Coactivation* c = Pair(s, p.stamp_ns);
    if (c == nullptr) {  // the first posture: no coactivation at or before it ever arrives
      EXPECT_FALSE(m.valid);
      continue;
    }
    EXPECT_EQ(m.p, c->p) << i;
    // Rebuild the input from posture q + the published p, as the integration test does.
    stiffness::StiffnessInput in;
    for (int j = 0; j < 7; ++j) in.q[j] = p.q[static_cast<std::size_t>(j)];
    in.p = m.p;
    const stiffness::StiffnessEstimate& e = reference.Estimate(in);
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col)
        EXPECT_EQ(m.k[static_cast<std::size_t>(3 * r + col)], e.k(r, col)) << i;
    EXPECT_EQ(m.c, e.c);
    EXPECT_EQ(m.manipulability, e.manipulability);
    EXPECT_EQ(m.valid, stiffness::StiffnessEstimator::Trusted(e));
    EXPECT_EQ(m.degraded, e.degraded);
    EXPECT_EQ(m.method, 0);
    EXPECT_FALSE(m.has_6x6);
    valid += m.valid ? 1 : 0;
  }
  EXPECT_GT(valid, 50);  // the postures are reachable and well-conditioned
}

// Issue 12 frames: the robot's wrench is in the robot base frame; f0 must be the same physical
// force in the shoulder frame. A non-identity robot_base_to_shoulder_rotation with the wrench
// expressed in the robot frame gives the same stiffness as the identity case with the wrench
// rotated by hand.
TEST(StiffnessNode, RobotWrenchIsRotatedIntoTheShoulderFrame) {
  std::mt19937_64 rng(606);
  const Stream s = MakeStream(20, rng);
  const Eigen::Quaterniond r = Eigen::Quaterniond(Eigen::AngleAxisd(
      0.9, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));  // v_shoulder = r v_robot
  const Eigen::Vector3d f_shoulder(12.0, -7.0, 25.0);       // N, the physical force
  const Eigen::Vector3d f_robot = r.conjugate() * f_shoulder;
  auto run = [&](const Eigen::Quaterniond& rot, const Eigen::Vector3d& f) {
    StiffnessNodeConfig config;
    config.use_robot_wrench = true;
    config.robot_base_to_shoulder_rotation = {rot.x(), rot.y(), rot.z(), rot.w()};
    Harness h(config, calibration::LoadCalibration(kCalibration));
    auto robot_pub = h.transport.CreatePublisher<msg::RobotState>();
    for (const auto& c : s.coactivations) h.coact_pub->Publish(c);
    for (const auto& p : s.postures) {
      msg::RobotState st;
      st.stamp_ns = st.source_stamp_ns = p.stamp_ns;
      st.wrench = {f.x(), f.y(), f.z(), 0, 0, 0};
      robot_pub->Publish(st);
      h.posture_pub->Publish(p);
      h.node->ProcessPending();
    }
    h.node->ProcessPending();
    return h.Outputs();
  };
  const auto rotated = run(r, f_robot);
  const auto identity = run(Eigen::Quaterniond::Identity(), f_shoulder);
  const auto no_force = run(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  ASSERT_EQ(rotated.size(), identity.size());
  ASSERT_EQ(rotated.size(), no_force.size());
  int valid = 0, differs = 0;
  for (std::size_t i = 0; i < rotated.size(); ++i) {
    ASSERT_EQ(rotated[i].valid, identity[i].valid) << i;
    if (!rotated[i].valid) continue;
    ++valid;
    double diff = 0.0;
    for (std::size_t j = 0; j < 9; ++j) {
      EXPECT_NEAR(rotated[i].k[j], identity[i].k[j], 1e-9 * (1 + std::abs(identity[i].k[j]))) << i;
      diff = std::max(diff, std::abs(identity[i].k[j] - no_force[i].k[j]));
    }
    if (diff > 1e-3) ++differs;  // the force matters (G(q) term), so the test can fail
  }
  EXPECT_GT(valid, 10);
  EXPECT_EQ(differs, valid);
}

TEST(StiffnessNode, PairingDoesNotDependOnTopicInterleaving) {
  std::mt19937_64 rng(777);
  const Stream s = MakeStream(40, rng);
  const auto a = RunStream(s, Order::kBySensorTime, 2);
  ASSERT_EQ(a.size(), s.postures.size());
  for (Order o : {Order::kPosturesAhead, Order::kCoactivationsAhead, Order::kRandomSkew}) {
    for (uint64_t seed : {3u, 4u, 5u}) {
      const auto b = RunStream(s, o, seed);
      ASSERT_EQ(b.size(), a.size()) << static_cast<int>(o);
      for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_TRUE(a[i] == b[i]) << "order " << static_cast<int>(o) << " sample " << i;
    }
  }
}

// A valid posture at 2 s (reachable, well-conditioned).
msg::ArmPosture PostureAt2s() {
  msg::ArmPosture p;
  p.stamp_ns = 2'000'000'000;
  p.q = {3.1, -1.5, 0.1, -1.9, -1.5, 1.5, 0.1};
  p.valid = true;
  return p;
}

TEST(StiffnessNode, HoldsAPostureUntilTheCoactivationStreamPassesItsStamp) {
  Harness h(StiffnessNodeConfig{}, calibration::LoadCalibration(kCalibration));
  msg::ArmPosture p = PostureAt2s();
  msg::Coactivation early;
  early.stamp_ns = p.stamp_ns - 4'000'000;
  early.p = 0.3;
  early.valid = true;
  h.coact_pub->Publish(early);
  h.posture_pub->Publish(p);
  EXPECT_EQ(h.node->ProcessPending(), 0u);  // a coactivation in (early, p] may still come
  msg::Coactivation mid = early;
  mid.stamp_ns = p.stamp_ns - 1'000'000;
  mid.p = 0.7;
  h.coact_pub->Publish(mid);
  EXPECT_EQ(h.node->ProcessPending(), 0u);
  msg::Coactivation after = early;
  after.stamp_ns = p.stamp_ns + 1'000'000;
  after.p = 1.5;
  h.coact_pub->Publish(after);
  EXPECT_EQ(h.node->ProcessPending(), 1u);
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].p, 0.7);  // latest at or before the posture, not the newest
}

// mode: live (issue 9 §2): the same situation as above is published at once, with the newest
// coactivation there is (stamped before or after the posture), bounded by max_coactivation_age_s
// either way; the numbers are the estimator's for that (q, p).
TEST(StiffnessNodeLive, PublishesEachPostureAtOnceWithTheNewestCoactivation) {
  StiffnessNodeConfig config;
  config.mode = service::PairingMode::kLive;
  Harness h(config, calibration::LoadCalibration(kCalibration));
  msg::ArmPosture p = PostureAt2s();
  msg::Coactivation c;
  c.stamp_ns = p.stamp_ns - 4'000'000;
  c.p = 0.3;
  c.valid = true;
  h.coact_pub->Publish(c);
  h.posture_pub->Publish(p);
  EXPECT_EQ(h.node->ProcessPending(), 1u);  // never waits for the coactivation stream
  c.stamp_ns = p.stamp_ns + 60'000'000;     // newer than the posture, within 0.1 s
  c.p = 0.9;
  h.coact_pub->Publish(c);
  p.stamp_ns += 20'000'000;
  h.posture_pub->Publish(p);
  EXPECT_EQ(h.node->ProcessPending(), 1u);
  p.stamp_ns += 200'000'000;  // the coactivation stream stopped: 0.16 s old
  h.posture_pub->Publish(p);
  EXPECT_EQ(h.node->ProcessPending(), 1u);
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].p, 0.3);
  EXPECT_EQ(out[1].p, 0.9);  // the newest, though stamped after the posture
  EXPECT_FALSE(out[2].valid);
  const calibration::CalibrationFile cal = calibration::LoadCalibration(kCalibration);
  stiffness::StiffnessEstimator reference(cal.model, stiffness::Method::kProposed);
  for (std::size_t i = 0; i < 2; ++i) {
    stiffness::StiffnessInput in;
    for (int j = 0; j < 7; ++j) in.q[j] = p.q[static_cast<std::size_t>(j)];
    in.p = out[i].p;
    const stiffness::StiffnessEstimate& e = reference.Estimate(in);
    EXPECT_EQ(out[i].valid, stiffness::StiffnessEstimator::Trusted(e)) << i;
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col)
        EXPECT_EQ(out[i].k[static_cast<std::size_t>(3 * r + col)], e.k(r, col)) << i;
  }
  EXPECT_EQ(h.node->counters().timed_out_pairs, 0u);
}

// The stream of the determinism test above, in any interleaving: live mode publishes one
// stiffness per posture as each is taken (none held), each with a coactivation within the bound.
TEST(StiffnessNodeLive, OnePerPostureWithoutHolding) {
  std::mt19937_64 rng(4242);
  const Stream s = MakeStream(60, rng);
  StiffnessNodeConfig config;
  config.mode = service::PairingMode::kLive;
  Harness h(config, calibration::LoadCalibration(kCalibration));
  std::size_t ic = 0;
  std::vector<double> newest_p;  // p of the newest coactivation sent before each posture
  for (const auto& p : s.postures) {
    // The coactivation stream 30 ms behind the postures: replay mode would hold each posture.
    while (ic < s.coactivations.size() && s.coactivations[ic].stamp_ns <= p.stamp_ns - 30'000'000)
      h.coact_pub->Publish(s.coactivations[ic++]);
    newest_p.push_back(ic == 0 ? 0.0 : s.coactivations[ic - 1].p);
    h.posture_pub->Publish(p);
    ASSERT_EQ(h.node->ProcessPending(), 1u);
  }
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), s.postures.size());
  int valid = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].stamp_ns, s.postures[i].stamp_ns);
    EXPECT_EQ(out[i].p, newest_p[i]) << i;
    valid += out[i].valid;
  }
  EXPECT_FALSE(out[0].valid);  // no coactivation yet
  EXPECT_GT(valid, 50);
  EXPECT_EQ(h.node->counters().timed_out_pairs, 0u);
}

TEST(StiffnessNode, ReleasesAfterMaxHoldWhenCoactivationStops) {
  StiffnessNodeConfig config;
  config.max_hold_s = 0.1;
  Harness h(config, calibration::LoadCalibration(kCalibration));
  msg::Coactivation c;
  c.stamp_ns = 990'000'000;
  c.p = 0.4;
  c.valid = true;
  h.coact_pub->Publish(c);
  for (int i = 0; i < 10; ++i) {
    msg::ArmPosture p;
    p.stamp_ns = 1'000'000'000LL + i * 20'000'000LL;
    p.q = {3.1, -1.5, 0.1, -1.9, -1.5, 1.5, 0.1};
    p.valid = true;
    h.posture_pub->Publish(p);
  }
  h.node->ProcessPending();
  auto out = h.Outputs();
  // Newest posture 1.18 s: those more than 0.1 s older (1.00 ... 1.06 s) are released.
  ASSERT_EQ(out.size(), 4u);
  for (const auto& m : out) {
    EXPECT_TRUE(m.valid);  // coactivation 10 ... 70 ms old: within max_coactivation_age_s
    EXPECT_EQ(m.p, 0.4);
  }
  msg::ArmPosture late;
  late.stamp_ns = 1'300'000'000;
  late.q = {3.1, -1.5, 0.1, -1.9, -1.5, 1.5, 0.1};
  late.valid = true;
  h.posture_pub->Publish(late);
  h.node->ProcessPending();
  out = h.Outputs();
  ASSERT_EQ(out.size(), 6u);   // 1.08 ... 1.18 s
  EXPECT_TRUE(out[0].valid);   // coactivation 90 ms old
  EXPECT_FALSE(out[1].valid);  // 110 ms old: stale
  EXPECT_EQ(h.node->counters().timed_out_pairs, 10u);
}

TEST(StiffnessNode, InvalidPostureGivesInvalidStiffnessWithItsStamps) {
  Harness h(StiffnessNodeConfig{}, calibration::LoadCalibration(kCalibration));
  msg::ArmPosture p;
  p.stamp_ns = 5'000'000'000;
  p.source_stamp_ns = 4'999'000'000;
  p.q = {3.1, -1.5, 0.1, -1.9, -1.5, 1.5, 0.1};
  p.valid = false;
  p.flags = msg::kPostureStaleUpperImu;
  msg::Coactivation c;
  c.stamp_ns = p.stamp_ns;
  c.p = 0.4;
  c.valid = true;
  h.coact_pub->Publish(c);
  h.posture_pub->Publish(p);
  h.node->ProcessPending();
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out[0].valid);
  EXPECT_EQ(out[0].stamp_ns, p.stamp_ns);
  EXPECT_EQ(out[0].source_stamp_ns, p.source_stamp_ns);
  for (double k : out[0].k) EXPECT_EQ(k, 0.0);
}

TEST(StiffnessNode, WaitsForTheCalibrationTopicThenUsesIt) {
  Harness h(StiffnessNodeConfig{}, std::nullopt);
  EXPECT_FALSE(h.node->has_calibration());
  std::mt19937_64 rng(99);
  const Stream s = MakeStream(20, rng);
  for (int i = 0; i < 10; ++i) h.posture_pub->Publish(s.postures[static_cast<std::size_t>(i)]);
  for (const auto& c : s.coactivations) h.coact_pub->Publish(c);
  h.node->ProcessPending();
  EXPECT_TRUE(h.Outputs().empty());
  EXPECT_EQ(h.node->counters().dropped_no_calibration, 10u);

  const calibration::CalibrationFile file = calibration::LoadCalibration(kCalibration);
  h.cal_pub->Publish(calibration::ToMessage(file, 1, 7));
  for (int i = 10; i < 20; ++i) h.posture_pub->Publish(s.postures[static_cast<std::size_t>(i)]);
  h.node->ProcessPending();
  ASSERT_TRUE(h.node->has_calibration());
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 10u);
  stiffness::StiffnessEstimator reference(file.model, stiffness::Method::kProposed);
  for (std::size_t i = 0; i < out.size(); ++i) {
    stiffness::StiffnessInput in;
    for (int j = 0; j < 7; ++j) in.q[j] = s.postures[10 + i].q[static_cast<std::size_t>(j)];
    in.p = out[i].p;
    const auto& e = reference.Estimate(in);
    EXPECT_EQ(out[i].k[0], e.k(0, 0));
    EXPECT_EQ(out[i].k[4], e.k(1, 1));
    EXPECT_EQ(out[i].k[1], e.k(0, 1));
  }
}

// The posture service's postures carry its arm: elbow and wrist by its forward kinematics.
void WithPositions(const arm::ArmParameters& arm, std::vector<msg::ArmPosture>* postures) {
  for (auto& p : *postures) {
    arm::JointVector q;
    for (int j = 0; j < 7; ++j) q[j] = p.q[static_cast<std::size_t>(j)];
    arm::ArmFrames f;
    arm::ForwardKinematics(arm, q, &f);
    for (int i = 0; i < 3; ++i) {
      p.elbow[static_cast<std::size_t>(i)] = f.elbow()[i];
      p.wrist[static_cast<std::size_t>(i)] = f.wrist()[i];
    }
  }
}

// Issue 13 §2: a calibration re-published later on the topic used to be applied whatever its
// arm; it is now checked against the arm the postures are computed with (their elbow and wrist)
// and refused, the previous calibration kept. A calibration of the same arm is still applied.
TEST(StiffnessNode, RepublishedCalibrationOfAnotherArmIsRefusedAndTheOldOneKept) {
  Harness h(StiffnessNodeConfig{}, std::nullopt);
  std::mt19937_64 rng(5);
  Stream s = MakeStream(30, rng);
  const calibration::CalibrationFile file = calibration::LoadCalibration(kCalibration);
  WithPositions(file.model.arm, &s.postures);
  for (const auto& c : s.coactivations) h.coact_pub->Publish(c);
  h.cal_pub->Publish(calibration::ToMessage(file, 1, 1));
  for (int i = 0; i < 10; ++i) h.posture_pub->Publish(s.postures[static_cast<std::size_t>(i)]);
  h.node->ProcessPending();
  ASSERT_EQ(h.node->counters().calibrations, 1u);

  calibration::CalibrationFile other = file;
  other.model.arm.upper_arm_length += 0.05;  // m: another person's upper arm
  std::string why;
  ASSERT_TRUE(other.model.IsValid(&why)) << why;
  h.cal_pub->Publish(calibration::ToMessage(other, 2, 2));
  for (int i = 10; i < 20; ++i) h.posture_pub->Publish(s.postures[static_cast<std::size_t>(i)]);
  h.node->ProcessPending();
  EXPECT_EQ(h.node->counters().calibrations, 1u);
  EXPECT_EQ(h.node->counters().rejected_calibrations, 1u);
  // The old calibration is in use: the numbers are the first file's.
  stiffness::StiffnessEstimator reference(file.model, stiffness::Method::kProposed);
  auto out = h.Outputs();
  ASSERT_EQ(out.size(), 20u);
  for (std::size_t i = 10; i < out.size(); ++i) {
    stiffness::StiffnessInput in;
    for (int j = 0; j < 7; ++j) in.q[j] = s.postures[i].q[static_cast<std::size_t>(j)];
    in.p = out[i].p;
    const auto& e = reference.Estimate(in);
    EXPECT_EQ(out[i].k[0], e.k(0, 0)) << i;
    EXPECT_EQ(out[i].k[4], e.k(1, 1)) << i;
  }
  // A calibration of the same arm (another label) is applied.
  calibration::CalibrationFile same = file;
  same.label = "recalibrated";
  h.cal_pub->Publish(calibration::ToMessage(same, 3, 3));
  for (int i = 20; i < 30; ++i) h.posture_pub->Publish(s.postures[static_cast<std::size_t>(i)]);
  h.node->ProcessPending();
  EXPECT_EQ(h.node->counters().calibrations, 2u);
  EXPECT_EQ(h.node->counters().rejected_calibrations, 1u);
}

// A calibration applied before any posture (the file) whose arm then differs from the postures'
// gives invalid stiffness, not another person's numbers marked valid.
TEST(StiffnessNode, CalibrationInUseOfAnotherArmMakesTheStiffnessInvalid) {
  const calibration::CalibrationFile file = calibration::LoadCalibration(kCalibration);
  calibration::CalibrationFile other = file;
  other.model.arm.forearm_length -= 0.03;  // m
  for (const bool mismatch : {false, true}) {
    SCOPED_TRACE(mismatch ? "other arm" : "same arm (control)");
    Harness h(StiffnessNodeConfig{}, mismatch ? other : file);
    std::mt19937_64 rng(6);
    Stream s = MakeStream(10, rng);
    WithPositions(file.model.arm, &s.postures);
    for (const auto& c : s.coactivations) h.coact_pub->Publish(c);
    for (const auto& p : s.postures) h.posture_pub->Publish(p);
    h.node->ProcessPending();
    h.node->Flush();
    const auto out = h.Outputs();
    ASSERT_EQ(out.size(), 10u);
    std::size_t valid = 0;
    for (const auto& m : out) valid += m.valid ? 1 : 0;
    EXPECT_EQ(h.node->counters().arm_mismatch_postures, mismatch ? 10u : 0u);
    if (mismatch)
      EXPECT_EQ(valid, 0u);
    else
      EXPECT_GT(valid, 5u);
  }
}

TEST(StiffnessNode, PreviousMethodUsesTheMessagesCoc) {
  StiffnessNodeConfig config;
  config.method = stiffness::Method::kPrevious;
  const calibration::CalibrationFile file = calibration::LoadCalibration(kCalibration);
  Harness h(config, file);
  std::mt19937_64 rng(5);
  const Stream s = MakeStream(10, rng);
  for (const auto& c : s.coactivations) h.coact_pub->Publish(c);
  for (const auto& p : s.postures) h.posture_pub->Publish(p);
  h.node->ProcessPending();
  const auto out = h.Outputs();
  ASSERT_EQ(out.size(), 10u);
  stiffness::StiffnessEstimator reference(file.model, stiffness::Method::kPrevious);
  for (std::size_t i = 1; i < out.size(); ++i) {
    const msg::Coactivation* c = Pair(s, s.postures[i].stamp_ns);
    ASSERT_NE(c, nullptr);
    stiffness::StiffnessInput in;
    for (int j = 0; j < 7; ++j) in.q[j] = s.postures[i].q[static_cast<std::size_t>(j)];
    in.p = c->p;
    const auto& e = reference.Estimate(in, c->coc);
    EXPECT_EQ(out[i].method, 1);
    EXPECT_EQ(out[i].k[0], e.k(0, 0));
    EXPECT_EQ(out[i].k[4], e.k(1, 1));
    EXPECT_EQ(out[i].k[8], 0.0);  // the previous method knows nothing of z
  }
}

TEST(StiffnessNodeConfig, IsValidNamesTheField) {
  StiffnessNodeConfig c;
  c.max_hold_s = -1;
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("pairing.max_hold_s = -1"), std::string::npos) << why;
}

}  // namespace
}  // namespace tonus::stiffness_service
