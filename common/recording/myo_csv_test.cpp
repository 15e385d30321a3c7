#include "recording/myo_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "core/csv.hpp"
#include "recording/robot_state_csv.hpp"
#include "recording/test_util.hpp"

namespace tonus::recording {
namespace {

using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

constexpr double kPi = 3.14159265358979323846;

// A random recording with stamps on whole microseconds (the CSV's resolution).
void RandomRecording(std::mt19937_64& rng, std::vector<EmgRecord>* emg,
                     std::vector<ImuRecord>* imu) {
  std::uniform_int_distribution<int> counts(-128, 127);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int64_t t0 = 1457000000000000000;
  for (int k = 0; k < 400; ++k) {
    EmgRecord r;
    r.stamp_ns = t0 + k * 5000000;
    for (auto& v : r.emg) v = static_cast<int8_t>(counts(rng));
    emg->push_back(r);
  }
  for (int k = 0; k < 100; ++k) {
    ImuRecord r;
    r.stamp_ns = t0 + k * 20000000 + 1000;
    r.orientation =
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    r.accel = Eigen::Vector3d(normal(rng), normal(rng), normal(rng) + 9.8);
    r.gyro = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    r.has_accel = r.has_gyro = true;
    imu->push_back(r);
  }
}

TEST(MyoCsv, RoundTripKeepsEverySample) {
  TempDir dir("myo_roundtrip");
  std::mt19937_64 rng(12345);
  std::vector<EmgRecord> emg;
  std::vector<ImuRecord> imu;
  RandomRecording(rng, &emg, &imu);
  WriteMyoCsvSet(MyoCsvSetPaths(dir.path(), "upper-", "1457000000"), emg, imu);

  const MyoCsvPaths found = FindMyoCsvSet(dir.path(), "upper-");
  EXPECT_EQ(found.emg, dir / "upper-emg-1457000000.csv");
  const MyoCsvData data = ReadMyoCsvSet(found);
  EXPECT_TRUE(data.report.clean()) << data.report.Summary();
  EXPECT_TRUE(data.report.issues.empty());
  ASSERT_EQ(data.emg.size(), emg.size());
  for (std::size_t k = 0; k < emg.size(); ++k) {
    EXPECT_EQ(data.emg[k].stamp_ns, emg[k].stamp_ns);
    EXPECT_EQ(data.emg[k].emg, emg[k].emg);
  }
  ASSERT_EQ(data.imu.size(), imu.size());
  for (std::size_t k = 0; k < imu.size(); ++k) {
    EXPECT_EQ(data.imu[k].stamp_ns, imu[k].stamp_ns);
    EXPECT_TRUE(data.imu[k].has_accel && data.imu[k].has_gyro);
    EXPECT_NEAR((data.imu[k].orientation.coeffs() - imu[k].orientation.coeffs()).norm(), 0, 1e-15);
    EXPECT_NEAR((data.imu[k].accel - imu[k].accel).norm(), 0, 1e-12);
    EXPECT_NEAR((data.imu[k].gyro - imu[k].gyro).norm(), 0, 1e-12);
  }
  // Units in the file: g and deg/s (an independent look at the text).
  const std::string accel_text = ReadText(found.accelerometer);
  const auto line2 = accel_text.substr(accel_text.find('\n') + 1);
  const auto values = core::ParseNumericFields(line2.substr(0, line2.find('\n')), "a", 2);
  EXPECT_NEAR(values[3], imu[0].accel.z() / 9.80665, 1e-12);
  const std::string gyro_text = ReadText(found.gyro);
  const auto gline = gyro_text.substr(gyro_text.find('\n') + 1);
  const auto gvalues = core::ParseNumericFields(gline.substr(0, gline.find('\n')), "g", 2);
  EXPECT_NEAR(gvalues[1], imu[0].gyro.x() * 180.0 / kPi, 1e-9);
  EXPECT_EQ(static_cast<int64_t>(gvalues[0]), imu[0].stamp_ns / 1000);
}

TEST(MyoCsv, CorruptRowsAreReportedWithFileAndLineAndTheRestKept) {
  TempDir dir("myo_corrupt");
  WriteText(dir / "emg-1.csv",
            "timestamp,emg1,emg2,emg3,emg4,emg5,emg6,emg7,emg8\n"  // line 1
            "1000,1,2,3,4,5,6,7,8\n"                               // 2 good
            "6000,1,2,3,4,5,6,7\n"                                 // 3 too few fields
            "11000,1,2,3,x,5,6,7,8\n"                              // 4 emg4 not a number
            "16000,1,2,3,4,5,6,7,300\n"                            // 5 emg8 out of range
            "21000,1,2,3,4,5,6,7,8\n"                              // 6 good
            "\n"                                                   // 7 blank, ignored
            "19000,-1,-2,-3,-4,-5,-6,-7,-8\n"                      // 8 non-monotonic, kept
            "abc,1,2,3,4,5,6,7,8\n");                              // 9 bad timestamp
  WriteText(dir / "orientation-1.csv",
            "timestamp,x,y,z,w\n"
            "1000,0,0,0,1\n"
            "21000,0,0,0,nan\n"        // line 3: not finite
            "41000,0.5,0.5,0.5,0.9\n"  // line 4: norm 1.17
            "61000,0,0,0.70710678,0.70710678\n");
  WriteText(dir / "accelerometer-1.csv", "timestamp,x,y,z\n1000,0,0,1\n61000,1,0,0\n");
  // No gyro file: handled, noted.
  const MyoCsvData data = ReadMyoCsvSet(FindMyoCsvSet(dir.path()));
  const ReadReport& r = data.report;
  ASSERT_EQ(data.emg.size(), 3u);
  EXPECT_EQ(data.emg[0].stamp_ns, 1000000);
  EXPECT_EQ(data.emg[1].stamp_ns, 19000000);  // sorted into place
  EXPECT_EQ(data.emg[1].emg[7], -8);
  EXPECT_EQ(data.emg[2].stamp_ns, 21000000);
  EXPECT_EQ(r.non_monotonic, 1u);
  EXPECT_EQ(r.rows_skipped, 6u);
  ASSERT_EQ(r.issues.size(), 7u) << r.Summary();
  const std::string emg = dir / "emg-1.csv";
  const std::string ori = dir / "orientation-1.csv";
  const auto expect = [&](std::size_t i, const std::string& file, std::size_t line,
                          const std::string& field, bool skipped) {
    EXPECT_EQ(r.issues[i].file, file) << i;
    EXPECT_EQ(r.issues[i].line, line) << i;
    EXPECT_EQ(r.issues[i].field, field) << i;
    EXPECT_EQ(r.issues[i].row_skipped, skipped) << i;
  };
  expect(0, emg, 3, "", true);
  expect(1, emg, 4, "emg4", true);
  expect(2, emg, 5, "emg8", true);
  EXPECT_NE(r.issues[2].problem.find("300"), std::string::npos);
  expect(3, emg, 8, "timestamp", false);
  expect(4, emg, 9, "timestamp", true);
  expect(5, ori, 3, "w", true);
  expect(6, ori, 4, "w", true);
  ASSERT_EQ(data.imu.size(), 2u);
  EXPECT_TRUE(data.imu[0].has_accel);
  EXPECT_FALSE(data.imu[0].has_gyro);
  EXPECT_NEAR(data.imu[0].accel.z(), 9.80665, 1e-12);
  EXPECT_NEAR(data.imu[1].accel.x(), 9.80665, 1e-12);
  EXPECT_NEAR(data.imu[1].orientation.norm(), 1.0, 1e-7);  // as recorded (8 digits)
  bool noted = false;
  for (const auto& n : r.notes) noted |= n.find("gyro") != std::string::npos;
  EXPECT_TRUE(noted) << r.Summary();

  // Strict mode: the first problem throws, naming file, line and field.
  ReadOptions strict;
  strict.strict = true;
  try {
    ReadMyoCsvSet(FindMyoCsvSet(dir.path()), strict);
    FAIL() << "strict mode did not throw";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.file(), emg);
    EXPECT_EQ(e.line(), 3u);
  }
}

// Spec §2.4: one tolerance, 1e-3. A norm off by 5e-3 (inside the old reader's 1e-2) is rejected
// with file:line; one off by 5e-4 is kept exactly as recorded, not renormalised, so the posture
// estimator sees (and judges) the same number.
TEST(MyoCsv, QuaternionNormToleranceIsTheSpecs1e3AndNothingIsRenormalised) {
  TempDir dir("myo_norm");
  const double off = 1.005, near = 1.0005;
  std::ostringstream text;
  text.precision(17);
  text << "timestamp,x,y,z,w\n0,0,0,0,1\n20000,0,0,0," << off << "\n40000,0,0,0," << near << "\n";
  WriteText(dir / "orientation-3.csv", text.str());
  WriteText(dir / "emg-3.csv",
            "timestamp,emg1,emg2,emg3,emg4,emg5,emg6,emg7,emg8\n0,1,2,3,4,5,6,7,8\n");
  const MyoCsvData data = ReadMyoCsvSet(FindMyoCsvSet(dir.path()));
  ASSERT_EQ(data.imu.size(), 2u) << data.report.Summary();
  EXPECT_EQ(data.imu[1].stamp_ns, 40000000);
  EXPECT_EQ(data.imu[1].orientation.w(), near);  // bit-exact: no renormalisation
  ASSERT_EQ(data.report.issues.size(), 1u) << data.report.Summary();
  EXPECT_EQ(data.report.issues[0].line, 3u);
  EXPECT_EQ(data.report.issues[0].field, "w");
  EXPECT_NE(data.report.issues[0].problem.find("0.001"), std::string::npos)
      << data.report.issues[0].problem;
}

TEST(MyoCsv, AccelGyroJoinedByNearestStampWithinTolerance) {
  TempDir dir("myo_join");
  WriteText(dir / "orientation-7.csv",
            "timestamp,x,y,z,w\n0,0,0,0,1\n20000,0,0,0,1\n40000,0,0,0,1\n");
  WriteText(dir / "gyro-7.csv", "timestamp,x,y,z\n19990,90,0,0\n0,180,0,0\n");  // unsorted
  WriteText(dir / "accelerometer-7.csv", "timestamp,x,y,z\n100000,1,0,0\n");
  const MyoCsvData data = ReadMyoCsvSet(FindMyoCsvSet(dir.path(), "", "7"));
  ASSERT_EQ(data.imu.size(), 3u);
  EXPECT_NEAR(data.imu[0].gyro.x(), kPi, 1e-12);
  EXPECT_NEAR(data.imu[1].gyro.x(), kPi / 2, 1e-12);
  EXPECT_FALSE(data.imu[2].has_gyro);  // nearest gyro row is 20 ms away > 10 ms tolerance
  EXPECT_FALSE(data.imu[0].has_accel);
  EXPECT_EQ(data.report.non_monotonic, 1u);
  EXPECT_TRUE(data.emg.empty());
}

TEST(MyoCsv, FindRefusesAmbiguousSetsAndMissingDirectories) {
  TempDir dir("myo_find");
  WriteText(dir / "emg-1.csv", "timestamp,emg1,emg2,emg3,emg4,emg5,emg6,emg7,emg8\n");
  WriteText(dir / "emg-2.csv", "timestamp,emg1,emg2,emg3,emg4,emg5,emg6,emg7,emg8\n");
  EXPECT_THROW(FindMyoCsvSet(dir.path()), core::InputError);
  EXPECT_EQ(FindMyoCsvSet(dir.path(), "", "2").emg, dir / "emg-2.csv");
  EXPECT_TRUE(FindMyoCsvSet(dir.path(), "", "2").gyro.empty());
  EXPECT_THROW(FindMyoCsvSet(dir.path(), "forearm-"), core::InputError);
  EXPECT_THROW(FindMyoCsvSet(dir / "nope"), core::InputError);
  // A header without a required column is a file-level error.
  WriteText(dir / "emg-2.csv", "timestamp,emg1\n1,2\n");
  EXPECT_THROW(ReadMyoCsvSet(FindMyoCsvSet(dir.path(), "", "2")), core::InputError);
}

TEST(RobotStateCsv, RoundTripAndCorruptRows) {
  TempDir dir("robot");
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<RobotStateRecord> states(50);
  for (std::size_t k = 0; k < states.size(); ++k) {
    auto& s = states[k];
    s.stamp_ns = 1000000000 + static_cast<int64_t>(k) * 5000000 + 7;  // ns kept exactly
    s.position = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    s.orientation =
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    s.linear_velocity = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    s.force = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    s.torque = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  }
  const std::string path = dir / "robot_state.csv";
  WriteRobotStateCsv(path, states);
  EXPECT_EQ(ReadText(path).substr(0, ReadText(path).find('\n')),
            "t_ns,x,y,z,qx,qy,qz,qw,vx,vy,vz,fx,fy,fz,tx,ty,tz");
  const auto data = ReadRobotStateCsv(path);
  EXPECT_TRUE(data.report.clean());
  ASSERT_EQ(data.states.size(), states.size());
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_EQ(data.states[k].stamp_ns, states[k].stamp_ns);
    EXPECT_EQ(data.states[k].position, states[k].position);
    EXPECT_NEAR((data.states[k].orientation.coeffs() - states[k].orientation.coeffs()).norm(), 0,
                1e-15);
    EXPECT_EQ(data.states[k].linear_velocity, states[k].linear_velocity);
    EXPECT_EQ(data.states[k].force, states[k].force);
    EXPECT_EQ(data.states[k].torque, states[k].torque);
  }
  // Corrupt: append bad rows.
  std::string text = ReadText(path);
  text += "2000000000,1,2,3,0,0,0,1,0,0,0,0,0,0,0,0\n";      // 16 fields
  text += "2000000001,1,2,3,0,0,0,2,0,0,0,0,0,0,0,0,0\n";    // qw: norm 2
  text += "2000000002,1,2,3,0,0,0,1,0,0,0,inf,0,0,0,0,0\n";  // fx not finite
  text += "2000000003,1,2,3,0,0,0,1,0,0,0,0,0,0,0,0,0\n";    // good
  WriteText(path, text);
  const auto bad = ReadRobotStateCsv(path);
  EXPECT_EQ(bad.states.size(), states.size() + 1);
  ASSERT_EQ(bad.report.issues.size(), 3u);
  EXPECT_EQ(bad.report.issues[0].line, states.size() + 2);
  EXPECT_EQ(bad.report.issues[1].field, "qw");
  EXPECT_EQ(bad.report.issues[2].field, "fx");
  EXPECT_EQ(bad.report.issues[2].line, states.size() + 4);
  ReadOptions strict;
  strict.strict = true;
  EXPECT_THROW(ReadRobotStateCsv(path, strict), core::InputError);
}

}  // namespace
}  // namespace tonus::recording
