#include "services/viz/view_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "arm/kinematics.hpp"

namespace tonus::viz_service {
namespace {

using nlohmann::json;
constexpr ChannelIds kIds{20, 21, 22, 23};

msg::ArmPosture Posture() {
  msg::ArmPosture p;
  p.q = {0.3, -0.2, 0.4, 1.2, 0.1, 0.05, -0.1};
  p.valid = true;
  return p;
}

msg::ArmStiffness Stiffness(double p) {
  msg::ArmStiffness k;
  k.stamp_ns = 1'700'000'000'123'456'789;
  k.k = {600, 80, 0, 120, 300, 0, 0, 0, 50};  // not symmetric: the ellipsoid uses (K + K^T)/2
  k.p = p;
  k.valid = true;
  return k;
}

const json* Find(const std::vector<Derived>& out, uint32_t channel, json* holder) {
  for (const auto& d : out)
    if (d.channel == channel) {
      *holder = json::parse(d.json);
      return holder;
    }
  return nullptr;
}

// The scene's skeleton is the forward kinematics of the posture with the calibration's arm,
// the stiffness ellipsoid sits at the palm with the symmetric part's eigenvalues as diameters.
TEST(VizViewModel, SceneSkeletonIsTheForwardKinematicsAndTheEllipsoidTheEigenpairs) {
  ViewConfig config;
  ViewModel vm(config, kIds);
  msg::Calibration cal;
  const auto arm = arm::ArmParameters::FromAnthropometry(1.9, 85.0);
  cal.upper_arm_length = arm.upper_arm_length;
  cal.forearm_length = arm.forearm_length;
  cal.hand_length = arm.hand_length;
  cal.upper_arm_mass = arm.upper_arm_mass;
  cal.upper_arm_com = arm.upper_arm_com;
  cal.forearm_mass = arm.forearm_mass;
  cal.forearm_com = arm.forearm_com;
  vm.OnCalibration(cal);
  vm.OnPosture(Posture());
  std::vector<Derived> out;
  vm.OnStiffness(Stiffness(0.5), 1000, &out);
  json scene;
  ASSERT_NE(Find(out, kIds.scene, &scene), nullptr);

  arm::JointVector q;
  const auto qa = Posture().q;
  for (int i = 0; i < 7; ++i) q(i) = qa[static_cast<std::size_t>(i)];
  arm::ArmFrames frames;
  arm::ForwardKinematics(arm, q, &frames);
  const json& entities = scene["entities"];
  ASSERT_GE(entities.size(), 2u);
  EXPECT_EQ(entities[0]["id"], "arm");
  EXPECT_EQ(entities[0]["frame_id"], "tonus_base");
  const json& pts = entities[0]["lines"][0]["points"];
  ASSERT_EQ(pts.size(), 4u);
  const int frame_of[4] = {0, 3, 5, 7};
  for (int i = 1; i < 4; ++i) {
    const Eigen::Vector3d o = frames.origin[static_cast<std::size_t>(frame_of[i])];
    EXPECT_NEAR(pts[i]["x"].get<double>(), o.x(), 1e-12) << i;
    EXPECT_NEAR(pts[i]["y"].get<double>(), o.y(), 1e-12) << i;
    EXPECT_NEAR(pts[i]["z"].get<double>(), o.z(), 1e-12) << i;
  }
  EXPECT_EQ(entities[0]["timestamp"]["sec"], 1'700'000'000);
  EXPECT_EQ(entities[0]["timestamp"]["nsec"], 123'456'789);

  const json& sphere = entities[1]["spheres"][0];
  EXPECT_NEAR(sphere["pose"]["position"]["x"].get<double>(), frames.palm().x(), 1e-12);
  Eigen::Matrix3d k;
  k << 600, 100, 0, 100, 300, 0, 0, 0, 50;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(k);
  const Eigen::Quaterniond rot(sphere["pose"]["orientation"]["w"].get<double>(),
                               sphere["pose"]["orientation"]["x"].get<double>(),
                               sphere["pose"]["orientation"]["y"].get<double>(),
                               sphere["pose"]["orientation"]["z"].get<double>());
  const char* axis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const double diameter = sphere["size"][axis[i]].get<double>();
    const double lambda = diameter / config.stiffness_scale;
    EXPECT_NEAR(lambda, es.eigenvalues()(i), 1e-9);
    const Eigen::Vector3d v = rot * Eigen::Vector3d::Unit(i);  // the pose's axis i
    EXPECT_NEAR((k * v - lambda * v).norm(), 0.0, 1e-6);
  }
  // Half way between p_relaxed 0 and p_stiff 1: red 0.6.
  EXPECT_NEAR(sphere["color"]["r"].get<double>(), 0.6, 1e-12);

  json dash;
  ASSERT_NE(Find(out, kIds.dashboard, &dash), nullptr);
  EXPECT_EQ(dash["stamp_ns"], "1700000000123456789");
  EXPECT_DOUBLE_EQ(dash["k"][0].get<double>(), 600.0);
  EXPECT_DOUBLE_EQ(dash["p"].get<double>(), 0.5);
  EXPECT_TRUE(dash["d_d"].is_null());  // no admittance yet
  EXPECT_EQ(vm.scenes(), 1u);
}

TEST(VizViewModel, DampingEllipsoidAppearsWithTheFirstCommand) {
  ViewModel vm(ViewConfig{}, kIds);
  std::vector<Derived> out;
  msg::AdmittanceCommand a;
  a.d_d = {120, 0, 0, 0, 40, 0, 0, 0, 200};
  vm.OnAdmittance(a, 0, &out);
  out.clear();
  vm.OnStiffness(Stiffness(0.1), 0, &out);
  json scene;
  ASSERT_NE(Find(out, kIds.scene, &scene), nullptr);
  ASSERT_EQ(scene["entities"].size(), 3u);
  EXPECT_EQ(scene["entities"][2]["id"], "damping");
  EXPECT_NEAR(scene["entities"][2]["spheres"][0]["size"]["x"].get<double>(), 40 * 2e-3, 1e-12);
}

// One log line per change of mode or reason, not per command.
TEST(VizViewModel, LogsRetunerModeChangesOnce) {
  ViewModel vm(ViewConfig{}, kIds);
  std::vector<Derived> out;
  msg::AdmittanceCommand a;
  a.mode = 1;
  a.reason.Set("impedance deadline missed");
  for (int i = 0; i < 5; ++i) vm.OnAdmittance(a, 0, &out);
  a.mode = 0;
  a.reason.Set("");
  for (int i = 0; i < 5; ++i) vm.OnAdmittance(a, 0, &out);
  ASSERT_EQ(out.size(), 2u);
  const json first = json::parse(out[0].json), second = json::parse(out[1].json);
  EXPECT_EQ(out[0].channel, kIds.log);
  EXPECT_EQ(first["level"], 3);
  EXPECT_EQ(first["message"], "retuner fallback: impedance deadline missed");
  EXPECT_EQ(second["level"], 2);
}

TEST(VizViewModel, LinkFromArrivalsAndFromMyoStatus) {
  ViewConfig config;
  ViewModel vm(config, kIds);
  for (int i = 0; i < 200; ++i) vm.OnSensor(0, true, int64_t{i} * 5'000'000);  // 200 Hz, 1 s
  std::vector<Derived> out;
  vm.OnStiffness(Stiffness(0.2), 1'000'000'000, &out);
  json dash;
  ASSERT_NE(Find(out, kIds.dashboard, &dash), nullptr);
  EXPECT_EQ(dash["armbands"][0]["link"], "streaming");
  EXPECT_NEAR(dash["armbands"][0]["emg_hz"].get<double>(), 200.0, 1.0);
  EXPECT_EQ(dash["armbands"][1]["link"], "none");
  out.clear();
  vm.OnStiffness(Stiffness(0.2), 5'000'000'000, &out);
  ASSERT_NE(Find(out, kIds.dashboard, &dash), nullptr);
  EXPECT_EQ(dash["armbands"][0]["link"], "silent");
  // tonus-myo's own status wins, and a change of link is logged once.
  out.clear();
  msg::MyoStatus s;
  s.armband = 1;
  s.link = static_cast<uint8_t>(msg::MyoLink::kConnecting);
  s.battery = 80;
  vm.OnMyoStatus(s, 5'000'000'000, 0, &out);
  vm.OnMyoStatus(s, 5'100'000'000, 0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NE(json::parse(out[0].json)["message"].get<std::string>().find("connecting"),
            std::string::npos);
  out.clear();
  vm.OnStiffness(Stiffness(0.2), 5'200'000'000, &out);
  ASSERT_NE(Find(out, kIds.dashboard, &dash), nullptr);
  EXPECT_EQ(dash["armbands"][1]["link"], "connecting");
  EXPECT_EQ(dash["armbands"][1]["battery"], 80);
}

TEST(VizViewModel, ConfigErrorsNameTheField) {
  ViewConfig c;
  std::string why;
  c.stiffness_scale = -1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("viz.stiffness_scale"), std::string::npos);
  c = ViewConfig{};
  c.p_stiff = 0.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("viz.p_stiff"), std::string::npos);
}

}  // namespace
}  // namespace tonus::viz_service
