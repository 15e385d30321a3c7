// Unit tests of the posture node over InMemoryTransport: ImuSamples made by the armband forward
// model (arm::ArmbandOrientation, as the replay synthesiser makes them) from known postures,
// starting with a hold at q_init; the published postures must reproduce the known positions.
#include "services/posture/posture_node.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include "arm/kinematics.hpp"
#include "dds/in_memory_transport.hpp"
#include "posture/test_util.hpp"
#include "services/posture/live_pairing.hpp"

namespace tonus::posture_service {
namespace {

using posture::testing::Band;
using posture::testing::kDeg;
using posture::testing::RandomPosture;
using posture::testing::RobotFromPalm;

constexpr int64_t kStart = 1'700'000'000'000'000'000;  // ns
constexpr int64_t kImuPeriod = 20'000'000;             // ns, 50 Hz
constexpr int kRobotPerImu = 4;                        // robot at 200 Hz

struct World {
  arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  arm::ArmbandMounting upper{0.6, 0.2}, fore{-0.9, -0.3};  // the synthesiser's mountings
  Eigen::Quaterniond h2p_q{Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized())};
  Eigen::Vector3d h2p_t{0.01, -0.02, 0.03};  // m, palm in the EE frame
};

struct Tick {
  arm::JointVector q;                                               // the posture at this IMU tick
  Eigen::Quaterniond upper_extra = Eigen::Quaterniond::Identity();  // mounting error
  // Error of the upper armband's world frame (its fusion's "up" not up): applied to the reported
  // orientation only; the accelerometer keeps measuring the true gravity.
  Eigen::Quaterniond upper_world_tilt = Eigen::Quaterniond::Identity();
};

struct Harness {
  World world;
  dds::InMemoryTransport transport;
  std::unique_ptr<dds::Publisher<msg::ImuSample>> imu;
  std::unique_ptr<dds::Publisher<msg::RobotState>> robot;
  std::unique_ptr<dds::Subscriber<msg::ArmPosture>> out;
  std::unique_ptr<PostureNode> node;
  std::vector<msg::ArmPosture> got;
  uint32_t seq = 0;

  explicit Harness(const PostureNodeConfig& config, bool backpressure = false) {
    dds::EndpointOptions big;
    big.queue_capacity = 4096;
    if (backpressure) big.overflow = dds::Overflow::kBackpressure;
    imu = transport.CreatePublisher<msg::ImuSample>();
    robot = transport.CreatePublisher<msg::RobotState>();
    out = transport.CreateSubscriber<msg::ArmPosture>(big);
    node = std::make_unique<PostureNode>(config, transport, big);
  }
  msg::ImuSample Imu(const arm::ArmFrames& frames, arm::Segment segment, int64_t stamp,
                     const Eigen::Quaterniond& extra = Eigen::Quaterniond::Identity()) {
    const auto& mounting = segment == arm::Segment::kUpperArm ? world.upper : world.fore;
    const posture::ArmbandSample a =
        Band(frames, segment, mounting, stamp, Eigen::Quaterniond::Identity(), extra);
    msg::ImuSample s;
    s.stamp_ns = s.source_stamp_ns = stamp;
    s.armband = segment == arm::Segment::kUpperArm ? 0 : 1;
    s.seq = seq++;
    // At rest the accelerometer measures +g along the true up, in the sensor frame.
    const Eigen::Quaterniond q_true(a.orientation[3], a.orientation[0], a.orientation[1],
                                    a.orientation[2]);
    const Eigen::Vector3d accel = 9.81 * (q_true.conjugate() * Eigen::Vector3d::UnitZ());
    s.accel = {accel.x(), accel.y(), accel.z()};
    const Eigen::Quaterniond reported = world_tilt * q_true;
    s.orientation = {reported.x(), reported.y(), reported.z(), reported.w()};
    return s;
  }
  Eigen::Quaterniond world_tilt = Eigen::Quaterniond::Identity();  // set per tick by Feed
  // One IMU tick per entry: robot states (the same posture) at 200 Hz up to the tick, then the
  // two armbands (upper first unless forearm_first); the node runs every `every` ticks.
  void Feed(const std::vector<Tick>& ticks, std::size_t first_tick, bool forearm_first,
            bool with_robot, bool with_forearm = true, std::size_t every = 3) {
    for (std::size_t k = 0; k < ticks.size(); ++k) {
      const int64_t t = kStart + static_cast<int64_t>(first_tick + k) * kImuPeriod;
      arm::ArmFrames frames;
      arm::ForwardKinematics(world.arm, ticks[k].q, &frames);
      if (with_robot) {
        for (int j = kRobotPerImu - 1; j >= 0; --j) {
          const posture::RobotPose p =
              RobotFromPalm(frames, world.h2p_q, world.h2p_t, Eigen::Quaterniond::Identity(),
                            Eigen::Vector3d::Zero(), t - j * 5'000'000);
          msg::RobotState r;
          r.stamp_ns = r.source_stamp_ns = p.stamp_ns;
          r.position = p.position;
          r.orientation = p.orientation;
          robot->Publish(r);
        }
      }
      world_tilt = ticks[k].upper_world_tilt;
      const msg::ImuSample u = Imu(frames, arm::Segment::kUpperArm, t, ticks[k].upper_extra);
      world_tilt = Eigen::Quaterniond::Identity();
      const msg::ImuSample f = Imu(frames, arm::Segment::kForearm, t);
      if (forearm_first && with_forearm) imu->Publish(f);
      imu->Publish(u);
      if (!forearm_first && with_forearm) imu->Publish(f);
      if ((k + 1) % every == 0) Step();
    }
    Step();
  }
  void Step() {
    node->ProcessPending();
    out->Drain([this](const msg::ArmPosture& m) { got.push_back(m); });
  }
  void Flush() {
    node->Flush();
    out->Drain([this](const msg::ArmPosture& m) { got.push_back(m); });
  }
};

std::vector<Tick> Hold(std::size_t n, const arm::JointVector& q) {
  return std::vector<Tick>(n, Tick{q});
}

double Distance(const std::array<double, 3>& a, const Eigen::Vector3d& b) {
  return (Eigen::Vector3d(a[0], a[1], a[2]) - b).norm();
}

// Published q through FK reproduces the true elbow and wrist; the published positions too.
void ExpectReproduces(const msg::ArmPosture& m, const arm::ArmParameters& arm,
                      const arm::JointVector& q_true, double tol_m) {
  arm::ArmFrames truth, est;
  arm::ForwardKinematics(arm, q_true, &truth);
  arm::JointVector q;
  for (int i = 0; i < 7; ++i) q[i] = m.q[static_cast<std::size_t>(i)];
  arm::ForwardKinematics(arm, q, &est);
  EXPECT_LT((est.elbow() - truth.elbow()).norm(), tol_m);
  EXPECT_LT((est.wrist() - truth.wrist()).norm(), tol_m);
  EXPECT_LT((est.palm() - truth.palm()).norm(), tol_m);  // q6, q7 from the robot
  EXPECT_LT(Distance(m.elbow, truth.elbow()), tol_m);
  EXPECT_LT(Distance(m.wrist, truth.wrist()), tol_m);
}

TEST(PostureNode, HoldAtQinitCalibratesThenReproducesRandomPostures) {
  for (const bool forearm_first : {false, true}) {
    SCOPED_TRACE(forearm_first ? "forearm published first" : "upper published first");
    PostureNodeConfig config;  // hold mode, 2.5 s
    Harness h(config);
    const arm::JointVector q_init = arm::InitialConfiguration();
    h.Feed(Hold(150, q_init), 0, forearm_first, true);  // 3 s at q_init (synthesiser's hold)
    std::mt19937_64 rng(12345);
    std::vector<Tick> moves;
    for (int i = 0; i < 300; ++i) moves.push_back(Tick{RandomPosture(rng)});
    h.Feed(moves, 150, forearm_first, true);
    h.Flush();

    ASSERT_EQ(h.got.size(), 450u);  // one per upper-arm sample
    EXPECT_EQ(h.node->counters().calibrations_applied, 1u);
    const auto& cal = h.node->last_calibration();
    EXPECT_TRUE(cal.applied) << cal.message;
    EXPECT_LT(cal.upper.residual_rad, 1e-9);
    EXPECT_NEAR(cal.upper.heading, h.world.upper.heading, 1e-9);
    EXPECT_NEAR(cal.forearm.roll, h.world.fore.roll, 1e-9);
    ASSERT_TRUE(cal.handle_to_palm_calibrated);
    EXPECT_LT(cal.handle_to_palm_rotation.angularDistance(h.world.h2p_q), 1e-9);
    EXPECT_LT((cal.handle_to_palm_translation - h.world.h2p_t).norm(), 1e-9);
    EXPECT_EQ(h.node->counters().forced_pairings, 0u);

    for (std::size_t k = 0; k < h.got.size(); ++k) {
      const msg::ArmPosture& m = h.got[k];
      const int64_t t = kStart + static_cast<int64_t>(k) * kImuPeriod;
      ASSERT_EQ(m.stamp_ns, t) << k;
      ASSERT_EQ(m.source_stamp_ns, t) << k;
      if (k < 125) {  // t < 2.5 s: the hold window, not calibrated yet
        ASSERT_FALSE(m.valid) << k;
        ASSERT_TRUE(m.flags & msg::kPostureNotCalibrated) << k;
        continue;
      }
      ASSERT_TRUE(m.valid) << k << " " << msg::PostureFlagNames(m.flags);
      ASSERT_EQ(m.flags & (msg::kPostureWristAtReference | msg::kPostureStaleForearmImu), 0u);
      const arm::JointVector q_true = k < 150 ? q_init : moves[k - 150].q;
      ExpectReproduces(m, h.world.arm, q_true, 1e-6);
      if (k >= 150) {  // away from singular edges: the joint angles themselves
        for (int i = 0; i < 7; ++i)
          ASSERT_NEAR(posture::WrapAngle(m.q[static_cast<std::size_t>(i)] - q_true[i]), 0.0, 1e-6)
              << "sample " << k << " q" << i + 1;
      }
    }
  }
}

TEST(PostureNode, RejectedHoldIsRetriedOnTheNextWindow) {
  PostureNodeConfig config;
  Harness h(config);
  const arm::JointVector q_init = arm::InitialConfiguration();
  arm::ArmFrames ref;
  arm::ForwardKinematics(h.world.arm, q_init, &ref);
  // A 10 deg tilt of the upper armband out of the segment's inclination (residual 1:1, > 5 deg).
  const Eigen::Vector3d axis = ref.rotation[3].transpose() *
                               Eigen::Vector3d::UnitZ().cross(ref.rotation[3].col(1)).normalized();
  std::vector<Tick> bad = Hold(125, q_init);
  for (auto& t : bad) t.upper_extra = Eigen::Quaterniond(Eigen::AngleAxisd(10.0 * kDeg, axis));
  h.Feed(bad, 0, false, true);
  h.Feed(Hold(150, q_init), 125, false, true);  // a good hold 2.5..5.5 s
  std::mt19937_64 rng(7);
  std::vector<Tick> moves;
  for (int i = 0; i < 50; ++i) moves.push_back(Tick{RandomPosture(rng)});
  h.Feed(moves, 275, false, true);
  h.Flush();
  ASSERT_EQ(h.got.size(), 325u);
  EXPECT_EQ(h.node->counters().calibration_attempts, 2u);
  EXPECT_EQ(h.node->counters().calibrations_applied, 1u);
  // Second window: from the sample after the rejected window (2.52 s) for 2.5 s -> applied when
  // the 5.02 s samples arrive (index 251).
  for (std::size_t k = 0; k < 251; ++k) {
    ASSERT_FALSE(h.got[k].valid) << k;
    ASSERT_TRUE(h.got[k].flags & msg::kPostureNotCalibrated) << k;
  }
  for (std::size_t k = 251; k < h.got.size(); ++k) {
    ASSERT_TRUE(h.got[k].valid) << k;
    ExpectReproduces(h.got[k], h.world.arm, k < 275 ? q_init : moves[k - 275].q, 1e-6);
  }
}

// A 5 deg tilt of the upper armband's world frame fits the q_init hold within the 5 deg residual
// limit, but its accelerometer disagrees with its orientation by 5 deg: rejected (issue 13),
// and the next, untilted window calibrates.
TEST(PostureNode, HoldWithATiltedWorldFrameIsRejectedByGravity) {
  PostureNodeConfig config;
  Harness h(config);
  const arm::JointVector q_init = arm::InitialConfiguration();
  std::vector<Tick> tilted = Hold(125, q_init);
  for (auto& t : tilted)
    t.upper_world_tilt =
        Eigen::Quaterniond(Eigen::AngleAxisd(5.0 * kDeg, Eigen::Vector3d(1, 1, 0).normalized()));
  h.Feed(tilted, 0, false, true);
  EXPECT_EQ(h.node->counters().calibration_attempts, 0u);  // window not closed yet
  h.Feed(Hold(150, q_init), 125, false, true);
  h.Flush();
  EXPECT_EQ(h.node->counters().calibration_attempts, 2u);
  EXPECT_EQ(h.node->counters().calibrations_applied, 1u);
  for (std::size_t k = 0; k < 251; ++k) ASSERT_FALSE(h.got[k].valid) << k;
  for (std::size_t k = 251; k < h.got.size(); ++k) {
    ASSERT_TRUE(h.got[k].valid) << k;
    ExpectReproduces(h.got[k], h.world.arm, q_init, 1e-6);
  }
  // Control: with the gravity check opened up the tilted hold passes the residual check alone.
  PostureNodeConfig lax = config;
  lax.max_gravity_tilt_rad = 0.49;
  Harness control(lax);
  control.Feed(tilted, 0, false, true);
  control.Feed(Hold(150, q_init), 125, false, true);
  control.Flush();
  EXPECT_EQ(control.node->counters().calibration_attempts, 1u);
  EXPECT_EQ(control.node->counters().calibrations_applied, 1u);
}

// Issue 13 §1: a band worn the other way round (or 5 deg off the segment axis, about the axis
// that is vertical at q_init) fits the q_init hold exactly. With calibration.check.mode window the
// node observes the second reference posture after the hold and refuses such a calibration;
// a correctly worn band is applied; a check window in which the arm moves is not resolved and
// not applied. Control: with the check off the reversed band is applied (the old behaviour).
struct CheckRun {
  std::unique_ptr<Harness> h;
  std::vector<Tick> ticks;
};
CheckRun RunCheck(CheckMode mode, const Eigen::Quaterniond& upper_extra, bool move_in_check) {
  PostureNodeConfig config;
  config.check.mode = mode;
  config.check.start_s = 3.2;  // s after the hold window's start (0)
  config.check.end_s = 4.2;
  CheckRun run;
  run.h = std::make_unique<Harness>(config);
  const arm::JointVector q_init = arm::InitialConfiguration();
  run.ticks = Hold(150, q_init);                               // 0..3 s: hold at q_init
  const auto check = Hold(70, CheckConfig::DefaultPosture());  // 3..4.4 s: check posture
  run.ticks.insert(run.ticks.end(), check.begin(), check.end());
  std::mt19937_64 rng(99);
  if (move_in_check)
    for (std::size_t k = 160; k < 220; ++k) run.ticks[k].q = RandomPosture(rng);
  for (int i = 0; i < 50; ++i) run.ticks.push_back(Tick{RandomPosture(rng)});  // 4.4..5.4 s
  for (auto& t : run.ticks) t.upper_extra = upper_extra;
  run.h->Feed(run.ticks, 0, false, true);
  run.h->Flush();
  EXPECT_EQ(run.h->got.size(), run.ticks.size());
  return run;
}

TEST(PostureNode, CheckPostureRejectsAReversedOrOffAxisBandAndAcceptsAGoodOne) {
  const Eigen::Quaterniond good = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond reversed(Eigen::AngleAxisd(180.0 * kDeg, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond off_axis(Eigen::AngleAxisd(5.0 * kDeg, Eigen::Vector3d::UnitZ()));
  {
    SCOPED_TRACE("good band");
    const CheckRun r = RunCheck(CheckMode::kWindow, good, false);
    const PostureNode& node = *r.h->node;
    EXPECT_EQ(node.counters().calibrations_applied, 1u);
    EXPECT_TRUE(node.last_check().passed);
    EXPECT_LT(node.last_check().upper_axis_error_rad, 1e-6);
    EXPECT_LT(node.last_check().forearm_axis_error_rad, 1e-6);
    // Applied when the check window closes (4.2 s = sample 210): not calibrated before.
    for (std::size_t k = 0; k < 210; ++k) ASSERT_FALSE(r.h->got[k].valid) << k;
    for (std::size_t k = 210; k < r.h->got.size(); ++k) {
      ASSERT_TRUE(r.h->got[k].valid) << k;
      ExpectReproduces(r.h->got[k], r.h->world.arm, r.ticks[k].q, 1e-6);
    }
  }
  for (const auto& [name, extra, reversal] : {std::tuple{"reversed", reversed, true},
                                              std::tuple{"5 deg off the axis", off_axis, false}}) {
    SCOPED_TRACE(name);
    const CheckRun r = RunCheck(CheckMode::kWindow, extra, false);
    const PostureNode& node = *r.h->node;
    EXPECT_EQ(node.counters().calibrations_applied, 0u);
    EXPECT_EQ(node.counters().checks_rejected, 1u);
    EXPECT_TRUE(node.last_check().resolved);
    EXPECT_FALSE(node.last_check().passed);
    EXPECT_GT(node.last_check().upper_axis_error_rad, 3.0 * kDeg);
    EXPECT_LT(node.last_check().forearm_axis_error_rad, 1e-6);  // the forearm band is fine
    EXPECT_EQ(node.last_check().upper_reversed, reversal);
    EXPECT_FALSE(node.last_calibration().applied);
    for (const auto& m : r.h->got) {
      ASSERT_FALSE(m.valid);
      ASSERT_TRUE(m.flags & msg::kPostureNotCalibrated);
    }
  }
  {
    SCOPED_TRACE("arm moving in the check window");
    const CheckRun r = RunCheck(CheckMode::kWindow, good, true);
    EXPECT_EQ(r.h->node->counters().calibrations_applied, 0u);
    EXPECT_EQ(r.h->node->counters().checks_unresolved, 1u);
    EXPECT_FALSE(r.h->node->last_check().resolved);
    for (const auto& m : r.h->got) ASSERT_FALSE(m.valid);
  }
  {
    SCOPED_TRACE("control: check off, the reversed band is applied and mirrors the elevation");
    const CheckRun r = RunCheck(CheckMode::kOff, reversed, false);
    EXPECT_EQ(r.h->node->counters().calibrations_applied, 1u);
    double worst = 0.0;
    arm::ArmFrames truth;
    for (std::size_t k = 150; k < r.h->got.size(); ++k) {
      ASSERT_TRUE(r.h->got[k].valid) << k;
      arm::ForwardKinematics(r.h->world.arm, r.ticks[k].q, &truth);
      worst = std::max(worst, Distance(r.h->got[k].elbow, truth.elbow()));
    }
    EXPECT_GT(worst, 0.1);  // m: the elbow's elevation mirrored
  }
}

TEST(PostureNode, CheckConfigRefusesAPostureThatCannotShowAReversal) {
  PostureNodeConfig config;
  config.check.mode = CheckMode::kWindow;
  std::string why;
  EXPECT_TRUE(config.IsValid(&why)) << why;
  config.check.posture = arm::InitialConfiguration();  // both segments horizontal
  EXPECT_FALSE(config.IsValid(&why));
  EXPECT_NE(why.find("calibration.check.posture"), std::string::npos) << why;
  config.check.posture = CheckConfig::DefaultPosture();
  config.check.start_s = 1.0;  // inside the 2.5 s hold
  EXPECT_FALSE(config.IsValid(&why));
  EXPECT_NE(why.find("calibration.check.start_s"), std::string::npos) << why;
}

// Fixed calibration with the world's true mountings and handle-to-palm transform.
PostureNodeConfig FixedConfig(const World& world) {
  PostureNodeConfig config;
  config.calibration_mode = CalibrationMode::kFixed;
  config.fixed_upper.heading = world.upper.heading;
  config.fixed_upper.roll = world.upper.roll;
  config.fixed_forearm.heading = world.fore.heading;
  config.fixed_forearm.roll = world.fore.roll;
  config.estimator.handle_to_palm_rotation = world.h2p_q;
  config.estimator.handle_to_palm_translation = world.h2p_t;
  return config;
}

TEST(PostureNode, FixedCalibrationAndMissingInputs) {
  World world;
  Harness h(FixedConfig(world));
  std::mt19937_64 rng(3);
  std::vector<Tick> moves;
  for (int i = 0; i < 40; ++i) moves.push_back(Tick{RandomPosture(rng)});
  h.Feed(moves, 0, false, true);  // valid from the first sample
  ASSERT_EQ(h.got.size(), 40u);   // each released as soon as its forearm sample arrived
  for (std::size_t k = 0; k < h.got.size(); ++k) {
    ASSERT_TRUE(h.got[k].valid) << k;
    ExpectReproduces(h.got[k], world.arm, moves[k].q, 1e-6);
  }
  // No robot state for longer than max_robot_age: still valid, wrist held and flagged.
  h.Feed(moves, 140, false, false);
  ASSERT_EQ(h.got.size(), 80u);
  const msg::ArmPosture& held = h.got.back();
  EXPECT_TRUE(held.valid);
  EXPECT_TRUE(held.flags & msg::kPostureWristAtReference) << msg::PostureFlagNames(held.flags);
  EXPECT_TRUE(held.flags & msg::kPostureStaleRobotState) << msg::PostureFlagNames(held.flags);
  // The forearm armband stops: after 100 ms of SENSOR time the posture is invalid (the node is
  // driven far faster than real time here: the wall clock plays no part).
  h.Feed(moves, 180, false, false, /*with_forearm=*/false, 1);
  h.Flush();
  ASSERT_EQ(h.got.size(), 120u);
  int stale = 0;
  for (std::size_t k = 80; k < h.got.size(); ++k) {
    const int64_t age = h.got[k].stamp_ns - (kStart + 179 * kImuPeriod);  // last forearm: tick 179
    const bool expect_stale = age > 100'000'000;
    ASSERT_EQ(h.got[k].valid, !expect_stale) << k;
    ASSERT_EQ((h.got[k].flags & msg::kPostureStaleForearmImu) != 0, expect_stale) << k;
    stale += expect_stale;
  }
  EXPECT_EQ(stale, 35);  // ticks 180..184 are within 100 ms of tick 179
  EXPECT_EQ(h.node->counters().forced_pairings, 40u);  // released by the next upper / Flush
}

// The robot stream lags the IMU by 3 s (as in an as-fast-as-possible replay): with backpressure
// (--lossless) the node holds the IMU back and pairs every sample with the robot state of its own
// stamp, exactly as without lag; without backpressure it pairs with what there is (wrist held).
TEST(PostureNode, LosslessReplayWaitsForALaggingRobotStream) {
  std::mt19937_64 rng(11);
  std::vector<Tick> moves;
  for (int i = 0; i < 150; ++i) moves.push_back(Tick{RandomPosture(rng)});
  PostureNodeConfig config;
  config.calibration_mode = CalibrationMode::kFixed;
  const World world;
  config.fixed_upper = {world.upper.heading, world.upper.roll};
  config.fixed_forearm = {world.fore.heading, world.fore.roll};
  config.estimator.handle_to_palm_rotation = world.h2p_q;
  config.estimator.handle_to_palm_translation = world.h2p_t;

  Harness reference(config);  // no lag
  reference.Feed(moves, 0, false, true);
  reference.Flush();
  ASSERT_EQ(reference.got.size(), 150u);

  for (const bool backpressure : {true, false}) {
    SCOPED_TRACE(backpressure ? "backpressure" : "no backpressure");
    Harness h(config, backpressure);
    std::vector<msg::RobotState> robot;
    for (std::size_t k = 0; k < moves.size(); ++k) {  // IMU now, robot states kept for later
      const int64_t t = kStart + static_cast<int64_t>(k) * kImuPeriod;
      arm::ArmFrames frames;
      arm::ForwardKinematics(world.arm, moves[k].q, &frames);
      for (int j = kRobotPerImu - 1; j >= 0; --j) {
        const posture::RobotPose p =
            RobotFromPalm(frames, world.h2p_q, world.h2p_t, Eigen::Quaterniond::Identity(),
                          Eigen::Vector3d::Zero(), t - j * 5'000'000);
        msg::RobotState r;
        r.stamp_ns = r.source_stamp_ns = p.stamp_ns;
        r.position = p.position;
        r.orientation = p.orientation;
        robot.push_back(r);
      }
      h.imu->Publish(h.Imu(frames, arm::Segment::kUpperArm, t));
      h.imu->Publish(h.Imu(frames, arm::Segment::kForearm, t));
      if (k % 5 == 4) h.Step();
    }
    if (backpressure) {
      EXPECT_TRUE(h.got.empty());  // everything waits for the robot stream
    }
    for (std::size_t i = 0; i < robot.size(); ++i) {
      h.robot->Publish(robot[i]);
      if (i % 7 == 6) h.Step();
    }
    h.Step();
    h.Flush();
    ASSERT_EQ(h.got.size(), 150u);
    int wrist_held = 0;
    for (std::size_t k = 0; k < 150; ++k) {
      if (backpressure) {
        ASSERT_EQ(h.got[k], reference.got[k]) << k;  // identical messages
      }
      wrist_held += (h.got[k].flags & msg::kPostureWristAtReference) != 0;
    }
    if (backpressure) {
      EXPECT_EQ(wrist_held, 0);
    } else {
      EXPECT_GT(wrist_held, 100);  // paired without the lagging robot: wrist held
    }
  }
}

TEST(PostureNode, ConfigErrorsNameTheField) {
  std::string why;
  PostureNodeConfig c;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.hold_s = 0.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("calibration.hold_s = 0", 0), 0u) << why;
  c = PostureNodeConfig();
  c.arm.forearm_length = -1.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("arm.forearm_length", 0), 0u) << why;
  c = PostureNodeConfig();
  c.estimator.max_imu_age_ns = 0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("posture.max_imu_age_ns = 0", 0), 0u) << why;
}

// mode: live (issue 9 §2) ----------------------------------------------------------------------

// An upper-arm sample whose forearm sample has not arrived: replay mode waits for it, live mode
// publishes it at once (paired with the newest forearm sample, one period older, still valid).
TEST(PostureNodeLive, NeverWaitsForTheOtherStreams) {
  for (const auto mode : {service::PairingMode::kReplay, service::PairingMode::kLive}) {
    SCOPED_TRACE(service::ToString(mode));
    World world;
    PostureNodeConfig config = FixedConfig(world);
    config.mode = mode;
    Harness h(config);
    std::mt19937_64 rng(7);
    std::vector<Tick> moves;
    for (int i = 0; i < 20; ++i) moves.push_back(Tick{RandomPosture(rng)});
    // Tick k: robot states up to t_k, upper sample of t_k, forearm sample of t_(k-1) (the forearm
    // stream lags one period), the node stepped after each sample.
    arm::ArmFrames prev;
    for (std::size_t k = 0; k < moves.size(); ++k) {
      const int64_t t = kStart + static_cast<int64_t>(k) * kImuPeriod;
      arm::ArmFrames frames;
      arm::ForwardKinematics(world.arm, moves[k].q, &frames);
      const posture::RobotPose p =
          RobotFromPalm(frames, world.h2p_q, world.h2p_t, Eigen::Quaterniond::Identity(),
                        Eigen::Vector3d::Zero(), t);
      msg::RobotState r;
      r.stamp_ns = r.source_stamp_ns = p.stamp_ns;
      r.position = p.position;
      r.orientation = p.orientation;
      h.robot->Publish(r);
      if (k > 0) h.imu->Publish(h.Imu(prev, arm::Segment::kForearm, t - kImuPeriod));
      const std::size_t before = h.got.size();
      h.imu->Publish(h.Imu(frames, arm::Segment::kUpperArm, t));
      h.Step();
      if (mode == service::PairingMode::kLive) {
        ASSERT_EQ(h.got.size(), before + 1) << k;  // published when it arrived
        ASSERT_EQ(h.got.back().stamp_ns, t);
      } else {
        ASSERT_EQ(h.got.size(), k) << k;  // each waits for its forearm sample: one behind
      }
      prev = frames;
    }
    if (mode == service::PairingMode::kLive) {
      EXPECT_FALSE(h.got[0].valid);  // no forearm sample at all yet
      EXPECT_TRUE(h.got[0].flags & msg::kPostureStaleForearmImu);
      for (std::size_t k = 1; k < h.got.size(); ++k)  // 20 ms old forearm: within 100 ms
        EXPECT_TRUE(h.got[k].valid) << k << " " << msg::PostureFlagNames(h.got[k].flags);
    } else {
      // Each one waited for its own forearm sample: the recorded postures exactly.
      for (std::size_t k = 0; k < h.got.size(); ++k)
        ExpectReproduces(h.got[k], world.arm, moves[k].q, 1e-6);
    }
    EXPECT_EQ(h.node->counters().forced_pairings, 0u);
  }
}

// With every stream in step (forearm first, robot up to the stamp), live mode gives the recorded
// postures exactly, as replay mode does, calibration hold included.
TEST(PostureNodeLive, InStepStreamsGiveTheReplayResult) {
  PostureNodeConfig config;  // hold calibration
  config.mode = service::PairingMode::kLive;
  Harness h(config);
  const arm::JointVector q_init = arm::InitialConfiguration();
  h.Feed(Hold(150, q_init), 0, /*forearm_first=*/true, true, true, 1);
  std::mt19937_64 rng(12345);
  std::vector<Tick> moves;
  for (int i = 0; i < 100; ++i) moves.push_back(Tick{RandomPosture(rng)});
  h.Feed(moves, 150, true, true, true, 1);
  ASSERT_EQ(h.got.size(), 250u);
  EXPECT_EQ(h.node->counters().calibrations_applied, 1u);
  for (std::size_t k = 150; k < h.got.size(); ++k) {
    ASSERT_TRUE(h.got[k].valid) << k << " " << msg::PostureFlagNames(h.got[k].flags);
    ExpectReproduces(h.got[k], h.world.arm, moves[k - 150].q, 1e-6);
  }
}

// Live: the robot pose's age is bounded by pairing.live_max_robot_age_s (50 ms), below the
// estimator's 100 ms, and flagged: stale_robot_state, wrist held at the reference.
TEST(PostureNodeLive, RobotPoseAgeIsBoundedAndFlagged) {
  World world;
  PostureNodeConfig config = FixedConfig(world);
  config.mode = service::PairingMode::kLive;
  Harness h(config);
  arm::ArmFrames frames;
  arm::ForwardKinematics(world.arm, arm::InitialConfiguration(), &frames);
  const posture::RobotPose p =
      RobotFromPalm(frames, world.h2p_q, world.h2p_t, Eigen::Quaterniond::Identity(),
                    Eigen::Vector3d::Zero(), kStart);
  msg::RobotState r;
  r.stamp_ns = r.source_stamp_ns = kStart;
  r.position = p.position;
  r.orientation = p.orientation;
  h.robot->Publish(r);
  for (const int64_t age_ms : {40, 60}) {
    const int64_t t = kStart + age_ms * 1'000'000;
    h.imu->Publish(h.Imu(frames, arm::Segment::kForearm, t));
    h.imu->Publish(h.Imu(frames, arm::Segment::kUpperArm, t));
    h.Step();
  }
  ASSERT_EQ(h.got.size(), 2u);
  EXPECT_TRUE(h.got[0].valid);
  EXPECT_EQ(h.got[0].flags & msg::kPostureStaleRobotState, 0u)
      << msg::PostureFlagNames(h.got[0].flags);
  EXPECT_TRUE(h.got[1].valid);  // the wrist is held, the posture stays usable
  EXPECT_TRUE(h.got[1].flags & msg::kPostureStaleRobotState)
      << msg::PostureFlagNames(h.got[1].flags);
  EXPECT_TRUE(h.got[1].flags & msg::kPostureWristAtReference);
  // Replay mode keeps the estimator's own bound (100 ms): the same 60 ms is not stale there.
  EXPECT_EQ(EstimatorConfig(PostureNodeConfig{}).max_robot_age_ns, 100'000'000);
  EXPECT_EQ(EstimatorConfig(config).max_robot_age_ns, 50'000'000);
}

struct PoseRing {  // the node's ring as LiveRobotPose reads it (arrival order, 0 oldest)
  std::vector<posture::RobotPose> items;
  std::size_t count = 0;
  const posture::RobotPose& At(std::size_t i) const { return items[i]; }
};

TEST(PostureNodeLive, RobotPoseInterpolatedBetweenStatesAroundTheStamp) {
  posture::RobotPose a, b;
  a.stamp_ns = 1'000;
  a.position = {0.1, 0.2, 0.3};
  a.orientation = {0, 0, 0, 1};
  b.stamp_ns = 11'000;
  b.position = {0.2, 0.0, 0.3};
  const Eigen::Quaterniond qb(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  b.orientation = {qb.x(), qb.y(), qb.z(), qb.w()};
  PoseRing ring{{a, b}, 2};
  posture::RobotPose out;
  ASSERT_TRUE(LiveRobotPose(ring, 3'500, &out));  // 1/4 of the way from a to b
  EXPECT_EQ(out.stamp_ns, 3'500);
  EXPECT_NEAR(out.position[0], 0.125, 1e-12);
  EXPECT_NEAR(out.position[1], 0.15, 1e-12);
  const Eigen::Quaterniond q(out.orientation[3], out.orientation[0], out.orientation[1],
                             out.orientation[2]);
  EXPECT_NEAR(q.angularDistance(Eigen::Quaterniond::Identity()), 0.125, 1e-12);
  ASSERT_TRUE(LiveRobotPose(ring, 20'000, &out));  // the stream has not reached t: the newest
  EXPECT_EQ(out.stamp_ns, b.stamp_ns);
  EXPECT_EQ(out.position, b.position);
  ASSERT_TRUE(LiveRobotPose(ring, 500, &out));  // every state newer: the oldest
  EXPECT_EQ(out.stamp_ns, a.stamp_ns);
  ASSERT_TRUE(LiveRobotPose(ring, 11'000, &out));  // exactly the newest
  EXPECT_EQ(out.stamp_ns, b.stamp_ns);
  EXPECT_FALSE(LiveRobotPose(PoseRing{}, 0, &out));
}

TEST(PostureNodeLive, ModeAndRobotAgeFromConfigAndFlag) {
  auto r = config::ConfigReader::FromText("mode: live\npairing:\n  live_max_robot_age_s: 0.02\n",
                                          "t.yaml");
  const PostureNodeConfig c = ReadConfig(r);
  EXPECT_EQ(c.mode, service::PairingMode::kLive);
  EXPECT_EQ(c.live_max_robot_age_s, 0.02);
  auto r2 = config::ConfigReader::FromText("mode: live\n", "t.yaml");
  EXPECT_EQ(ReadConfig(r2, "replay").mode, service::PairingMode::kReplay);  // --mode wins
  auto bad = config::ConfigReader::FromText("mode: fast\n", "t.yaml");
  EXPECT_THROW(ReadConfig(bad), config::ConfigError);
  auto bad_age = config::ConfigReader::FromText("pairing:\n  live_max_robot_age_s: 0\n", "t.yaml");
  try {
    ReadConfig(bad_age);
    FAIL();
  } catch (const config::ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("pairing.live_max_robot_age_s"), std::string::npos)
        << err.what();
  }
}

TEST(PostureNode, LibraryBitsWithoutAMessageBitAreNotPublished) {
  posture::PostureResult r;
  r.flags = posture::kWristResidualHigh | posture::kRobotPoseInvalid | posture::kWristAtReference;
  r.valid = true;
  msg::ImuSample u;
  u.stamp_ns = 5;
  u.source_stamp_ns = 4;
  const msg::ArmPosture m = ToMessage(r, u);
  EXPECT_EQ(m.flags, uint32_t{msg::kPostureWristAtReference});
  EXPECT_EQ(m.stamp_ns, 5);
  EXPECT_EQ(m.source_stamp_ns, 4);
}

}  // namespace
}  // namespace tonus::posture_service

namespace tonus::posture_service {
namespace {

TEST(PostureServiceConfig, ShippedFileIsTheDefaults) {
  auto r =
      config::ConfigReader::FromFile(std::string(TONUS_SOURCE_DIR) + "/deploy/config/posture.yaml");
  const PostureNodeConfig c = ReadConfig(r);
  const PostureNodeConfig d;
  EXPECT_EQ(c.arm.upper_arm_length, d.arm.upper_arm_length);
  EXPECT_EQ(c.arm.forearm_length, d.arm.forearm_length);
  EXPECT_EQ(c.arm.hand_length, d.arm.hand_length);
  EXPECT_EQ(c.arm.upper_arm_mass, d.arm.upper_arm_mass);
  EXPECT_EQ(c.arm.upper_arm_com, d.arm.upper_arm_com);
  EXPECT_EQ(c.arm.forearm_mass, d.arm.forearm_mass);
  EXPECT_EQ(c.arm.forearm_com, d.arm.forearm_com);
  const auto& e = c.estimator;
  const auto& f = d.estimator;
  EXPECT_EQ(e.reference_posture, f.reference_posture);
  EXPECT_EQ(e.max_imu_age_ns, f.max_imu_age_ns);
  EXPECT_EQ(e.max_robot_age_ns, f.max_robot_age_ns);
  EXPECT_EQ(e.max_wrist_residual_rad, f.max_wrist_residual_rad);
  EXPECT_EQ(e.max_calibration_residual_rad, f.max_calibration_residual_rad);
  EXPECT_EQ(e.longitude_min_radius, f.longitude_min_radius);
  EXPECT_EQ(e.shoulder_near_singular_radius, f.shoulder_near_singular_radius);
  EXPECT_EQ(e.straight_arm_min_sine, f.straight_arm_min_sine);
  EXPECT_EQ(e.straight_arm_plane_from_upper_twist, f.straight_arm_plane_from_upper_twist);
  EXPECT_EQ(e.handle_to_palm_rotation.coeffs(), f.handle_to_palm_rotation.coeffs());
  EXPECT_EQ(e.handle_to_palm_translation, f.handle_to_palm_translation);
  EXPECT_EQ(e.robot_base_to_shoulder_rotation.coeffs(), f.robot_base_to_shoulder_rotation.coeffs());
  EXPECT_EQ(e.robot_base_to_shoulder_translation, f.robot_base_to_shoulder_translation);
  EXPECT_EQ(c.calibration_mode, d.calibration_mode);
  EXPECT_EQ(c.hold_s, d.hold_s);
  EXPECT_EQ(c.min_hold_samples, d.min_hold_samples);
  EXPECT_EQ(c.max_gravity_tilt_rad, d.max_gravity_tilt_rad);
  EXPECT_EQ(c.handle_to_palm_from_hold, d.handle_to_palm_from_hold);
  EXPECT_EQ(c.fixed_upper.heading, d.fixed_upper.heading);
  EXPECT_EQ(c.fixed_forearm.roll, d.fixed_forearm.roll);
  EXPECT_EQ(c.check.mode, d.check.mode);
  EXPECT_EQ(c.check.posture, d.check.posture);
  EXPECT_EQ(c.check.start_s, d.check.start_s);
  EXPECT_EQ(c.check.end_s, d.check.end_s);
  EXPECT_EQ(c.check.min_samples, d.check.min_samples);
  EXPECT_EQ(c.check.max_axis_error_rad, d.check.max_axis_error_rad);
  EXPECT_EQ(c.check.min_inclination_rad, d.check.min_inclination_rad);
  EXPECT_EQ(c.check.max_spread_rad, d.check.max_spread_rad);
  EXPECT_EQ(c.imu_rate_hz, d.imu_rate_hz);
  EXPECT_EQ(c.robot_rate_hz, d.robot_rate_hz);
  EXPECT_EQ(c.mode, d.mode);  // replay
  EXPECT_EQ(c.live_max_robot_age_s, d.live_max_robot_age_s);
  // Quaternions are (x, y, z, w) in the YAML, as in every message.
  auto q = config::ConfigReader::FromText(
      "posture:\n  handle_to_palm_rotation: [0, 0, 0.6, 0.8]\ncalibration:\n  mode: fixed\n",
      "t.yaml");
  const PostureNodeConfig c2 = ReadConfig(q);
  EXPECT_EQ(c2.estimator.handle_to_palm_rotation.z(), 0.6);
  EXPECT_EQ(c2.estimator.handle_to_palm_rotation.w(), 0.8);
  EXPECT_EQ(c2.calibration_mode, CalibrationMode::kFixed);
  auto bad = config::ConfigReader::FromText("calibration:\n  hold_s: -1\n", "t.yaml");
  try {
    ReadConfig(bad);
    FAIL();
  } catch (const config::ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("t.yaml:2: field 'calibration.hold_s'"),
              std::string::npos)
        << err.what();
  }
}

}  // namespace
}  // namespace tonus::posture_service
