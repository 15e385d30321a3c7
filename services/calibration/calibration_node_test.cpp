// Unit tests of the calibration service: the message conversion (exact round trip), and the
// node's publish / reload / keep-old-on-bad-file behaviour over InMemoryTransport.
#include "services/calibration/calibration_node.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "calibration/calibration_file.hpp"
#include "dds/in_memory_transport.hpp"
#include "services/calibration/calibration_message.hpp"

namespace tonus::calibration_service {
namespace {

namespace fs = std::filesystem;
using calibration::CalibrationFile;

const std::string kDefaultCalibration =
    std::string(TONUS_SOURCE_DIR) + "/deploy/config/calibration.yaml";

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Field-by-field, bit-exact comparison of what the message carries.
void ExpectSameModel(const CalibrationFile& a, const CalibrationFile& b) {
  const auto& x = a.model;
  const auto& y = b.model;
  EXPECT_TRUE(SameBits(x.arm.upper_arm_length, y.arm.upper_arm_length));
  EXPECT_TRUE(SameBits(x.arm.forearm_length, y.arm.forearm_length));
  EXPECT_TRUE(SameBits(x.arm.hand_length, y.arm.hand_length));
  EXPECT_TRUE(SameBits(x.arm.upper_arm_mass, y.arm.upper_arm_mass));
  EXPECT_TRUE(SameBits(x.arm.upper_arm_com, y.arm.upper_arm_com));
  EXPECT_TRUE(SameBits(x.arm.forearm_mass, y.arm.forearm_mass));
  EXPECT_TRUE(SameBits(x.arm.forearm_com, y.arm.forearm_com));
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      EXPECT_TRUE(SameBits(x.kbar_j(i, j), y.kbar_j(i, j))) << "kbar_j(" << i << "," << j << ")";
  EXPECT_TRUE(SameBits(x.size_index.c1, y.size_index.c1));
  EXPECT_TRUE(SameBits(x.size_index.c2, y.size_index.c2));
  EXPECT_TRUE(SameBits(x.size_index.p0, y.size_index.p0));
  EXPECT_EQ(x.options.endpoint, y.options.endpoint);
  EXPECT_EQ(a.label, b.label);
}

CalibrationFile RandomCalibration(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  CalibrationFile f;
  f.label = "random " + std::to_string(rng());
  auto& a = f.model.arm;
  a.upper_arm_length = 0.25 + 0.1 * u(rng);
  a.forearm_length = 0.2 + 0.1 * u(rng);
  a.hand_length = 0.05 + 0.05 * u(rng);
  a.upper_arm_mass = 1.0 + u(rng);
  a.upper_arm_com = a.upper_arm_length * (0.3 + 0.4 * u(rng));
  a.forearm_mass = 1.0 + u(rng);
  a.forearm_com = a.forearm_length * (0.3 + 0.4 * u(rng));
  // Symmetric positive definite Kbar_J with full-precision entries.
  Eigen::Matrix<double, 7, 7> m;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) m(i, j) = u(rng) - 0.5;
  f.model.kbar_j = 100.0 * (m * m.transpose() + Eigen::Matrix<double, 7, 7>::Identity());
  f.model.size_index.c1 = 2.0 * u(rng);
  f.model.size_index.c2 = u(rng);
  f.model.size_index.p0 = 0.1 * u(rng);
  return f;
}

TEST(CalibrationMessage, RoundTripOfTheShippedFileIsExact) {
  const CalibrationFile file = calibration::LoadCalibration(kDefaultCalibration);
  const msg::Calibration m = calibration::ToMessage(file, 123456789, 7);
  EXPECT_EQ(m.stamp_ns, 123456789);
  EXPECT_EQ(m.source_stamp_ns, 123456789);
  EXPECT_EQ(m.version, 7u);
  // Row-major Kbar_J, checked against the file's matrix entry by entry.
  EXPECT_TRUE(SameBits(m.kbar_j[1 * 7 + 3], file.model.kbar_j(1, 3)));
  EXPECT_TRUE(SameBits(m.kbar_j[3 * 7 + 1], file.model.kbar_j(3, 1)));
  EXPECT_FALSE(SameBits(file.model.kbar_j(1, 3), file.model.kbar_j(3, 1)));  // not symmetric
  const CalibrationFile back = calibration::FromMessage(m);
  ExpectSameModel(file, back);
  std::string why;
  EXPECT_TRUE(back.model.IsValid(&why)) << why;
  EXPECT_TRUE(back.trials.empty());  // informational parts do not travel
  EXPECT_TRUE(back.source.empty());
}

TEST(CalibrationMessage, RoundTripOfRandomCalibrationsIsExact) {
  std::mt19937_64 rng(12345);
  for (int k = 0; k < 50; ++k) {
    const CalibrationFile f = RandomCalibration(rng);
    std::string why;
    ASSERT_TRUE(f.model.IsValid(&why)) << why;
    const msg::Calibration m = calibration::ToMessage(f, k, static_cast<uint32_t>(k + 1));
    ExpectSameModel(f, calibration::FromMessage(m));
    EXPECT_EQ(calibration::ToMessage(calibration::FromMessage(m), k, static_cast<uint32_t>(k + 1)),
              m);
  }
}

TEST(CalibrationMessage, RefusesWhatTheMessageCannotCarry) {
  CalibrationFile f = calibration::LoadCalibration(kDefaultCalibration);
  f.model.options.endpoint = arm::Endpoint::kWrist;
  EXPECT_THROW(calibration::ToMessage(f, 0), calibration::CalibrationError);
  f.model.options.endpoint = arm::Endpoint::kPalm;
  f.model.arm.forearm_length = -1.0;
  EXPECT_THROW(calibration::ToMessage(f, 0), calibration::CalibrationError);
  // A long label is truncated (informational text), not refused.
  f = calibration::LoadCalibration(kDefaultCalibration);
  f.label = std::string(200, 'x');
  const msg::Calibration m = calibration::ToMessage(f, 0);
  EXPECT_EQ(m.label.Str(), std::string(127, 'x'));
}

class CalibrationNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tonus_calibration_node_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "calibration.yaml").string();
    fs::copy_file(kDefaultCalibration, path_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Replaces the file's content and moves its mtime forward (coarse file-system clocks).
  void Write(const std::string& text) {
    const auto before = fs::last_write_time(path_);
    {
      std::ofstream out(path_, std::ios::trunc);
      out << text;
    }
    fs::last_write_time(path_, before + std::chrono::seconds(2));
  }
  std::vector<msg::Calibration> Received(dds::Subscriber<msg::Calibration>& sub) {
    std::vector<msg::Calibration> out;
    sub.Drain([&](const msg::Calibration& m) { out.push_back(m); });
    return out;
  }

  fs::path dir_;
  std::string path_;
  dds::InMemoryTransport transport_;
  int64_t clock_ns_ = 1000;
};

TEST_F(CalibrationNodeTest, PublishesReloadsAndKeepsTheOldOnABadFile) {
  auto sub = transport_.CreateSubscriber<msg::Calibration>();
  CalibrationNodeConfig config;
  config.calibration_file = path_;
  CalibrationNode node(config, transport_, {}, [this] { return clock_ns_ += 1000; });

  const CalibrationFile original = calibration::LoadCalibration(path_);
  auto got = Received(*sub);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].version, 1u);
  EXPECT_EQ(got[0], calibration::ToMessage(original, got[0].stamp_ns, 1));
  EXPECT_FALSE(node.CheckFile());  // unchanged: nothing new

  // A broken file: logged, old calibration kept, nothing published.
  Write("format: tonus-calibration/1\narm: {upper_arm_length: [oops\n");
  EXPECT_FALSE(node.CheckFile());
  EXPECT_EQ(node.counters().reload_failures, 1u);
  EXPECT_TRUE(Received(*sub).empty());
  EXPECT_EQ(node.current(), got[0]);
  // A file that parses but is invalid (negative length): the same.
  CalibrationFile bad = original;
  bad.model.arm.forearm_length = -0.2;
  Write(calibration::EmitCalibration(bad));
  EXPECT_FALSE(node.CheckFile());
  EXPECT_EQ(node.counters().reload_failures, 2u);
  EXPECT_TRUE(Received(*sub).empty());
  EXPECT_EQ(node.current().version, 1u);

  // A good new file: version 2 with the new values.
  CalibrationFile changed = original;
  changed.model.size_index.c1 = 2.5;
  changed.label = "changed";
  Write(calibration::EmitCalibration(changed));
  EXPECT_TRUE(node.CheckFile());
  got = Received(*sub);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].version, 2u);
  EXPECT_EQ(got[0].c1, 2.5);
  EXPECT_EQ(got[0].label.Str(), "changed");
  ExpectSameModel(calibration::LoadCalibration(path_), calibration::FromMessage(got[0]));

  // Touched with the same content: not re-published.
  Write(calibration::EmitCalibration(changed));
  EXPECT_FALSE(node.CheckFile());
  EXPECT_EQ(node.counters().unchanged, 1u);
  EXPECT_TRUE(Received(*sub).empty());

  // The file disappears: the current calibration stays.
  fs::remove(path_);
  EXPECT_FALSE(node.CheckFile());
  EXPECT_EQ(node.current().version, 2u);
}

TEST_F(CalibrationNodeTest, BadInitialFileIsASetupError) {
  Write("kbar_j: 3\n");
  CalibrationNodeConfig config;
  config.calibration_file = path_;
  auto sub = transport_.CreateSubscriber<msg::Calibration>();
  try {
    CalibrationNode node(config, transport_, {});
    FAIL() << "expected CalibrationError";
  } catch (const calibration::CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find(path_), std::string::npos) << e.what();
  }
  EXPECT_TRUE(Received(*sub).empty());
  config.poll_s = 0.0;
  std::string why;
  EXPECT_FALSE(config.IsValid(&why));
  EXPECT_NE(why.find("poll_s = 0"), std::string::npos) << why;
}

}  // namespace
}  // namespace tonus::calibration_service

namespace tonus::calibration_service {
namespace {

TEST(CalibrationServiceConfig, ShippedFileIsTheDefaultsAndTheFlagWins) {
  auto r = config::ConfigReader::FromFile(std::string(TONUS_SOURCE_DIR) +
                                          "/deploy/config/calibration_service.yaml");
  const CalibrationNodeConfig c = ReadConfig(r, "");
  EXPECT_EQ(c.calibration_file, kDefaultCalibration);
  EXPECT_EQ(c.poll_s, CalibrationNodeConfig().poll_s);
  auto r2 = config::ConfigReader::FromText("poll_s: 2\n", "t.yaml");
  EXPECT_EQ(ReadConfig(r2, "/x.yaml").calibration_file, "/x.yaml");
  auto bad = config::ConfigReader::FromText("poll_s: -1\n", "t.yaml");
  try {
    ReadConfig(bad, "");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t.yaml:1: field 'poll_s'"), std::string::npos)
        << e.what();
  }
  auto typo = config::ConfigReader::FromText("pol_s: 2\n", "t.yaml");
  EXPECT_THROW(ReadConfig(typo, ""), config::ConfigError);
}

}  // namespace
}  // namespace tonus::calibration_service
