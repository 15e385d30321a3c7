#include "calibration/calibration_file.hpp"

#include <gtest/gtest.h>

#include <random>

namespace tonus::calibration {
namespace {

CalibrationFile Example() {
  CalibrationFile cal;
  cal.label = "test";
  cal.source = "unit test\nsecond line";
  cal.model.arm = arm::ArmParameters::ThesisSubject();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int i = 0; i < 49; ++i) cal.model.kbar_j(i) = u(rng);
  cal.model.size_index = {0.9, 3.5, 0.05};
  TrialRecord t;
  t.posture = 5;
  t.level = 0.25;
  t.p = 0.5;
  t.q = arm::InitialConfiguration();
  cal.trials.push_back(t);
  cal.fit_yaml = "kbar_residual: 12.5\nwarnings: [a, b]";
  return cal;
}

TEST(CalibrationFile, RoundTripIsExact) {
  const CalibrationFile cal = Example();
  const CalibrationFile back = ParseCalibration(EmitCalibration(cal), "round-trip");
  EXPECT_EQ(back.label, cal.label);
  EXPECT_EQ(back.source, cal.source);
  EXPECT_EQ(back.model.kbar_j, cal.model.kbar_j);  // %.17g: bit exact
  EXPECT_EQ(back.model.arm.forearm_com, cal.model.arm.forearm_com);
  EXPECT_EQ(back.model.size_index.c2, cal.model.size_index.c2);
  ASSERT_EQ(back.trials.size(), 1u);
  EXPECT_EQ(back.trials[0].q, cal.trials[0].q);
  EXPECT_NE(back.fit_yaml.find("kbar_residual"), std::string::npos);
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

void ExpectError(const std::string& yaml, const std::string& field) {
  try {
    ParseCalibration(yaml, "cal.yaml");
    FAIL() << "expected an error naming " << field;
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cal.yaml"), std::string::npos) << e.what();
  }
}

TEST(CalibrationFile, BadFieldsAreNamed) {
  const std::string good = EmitCalibration(Example());
  ExpectError(Replace(good, "c1: 0.9", "c1: abc"), "c1");
  ExpectError(Replace(good, "c1: 0.9", "c1: -0.9"), "c1");
  ExpectError(Replace(good, "c2: 3.5", "c2: .nan"), "c2");
  ExpectError(Replace(good, "endpoint: palm", "endpoint: elbow"), "endpoint");
  ExpectError(Replace(good, "  forearm_mass:", "  forearm_mas:"), "arm.forearm_mass");
  ExpectError("arm: [1, 2]\n", "arm");
  ExpectError("c1: [\n", "YAML syntax");
}

TEST(CalibrationFile, NegativeDiagonalOfKbarIsRejected) {
  CalibrationFile cal = Example();
  cal.model.kbar_j(3, 3) = -5.0;
  ExpectError(EmitCalibration(cal), "kbar_j[3][3]");
}

TEST(CalibrationFile, WrongShapeIsRejected) {
  ExpectError(Replace(EmitCalibration(Example()), "kbar_j:\n", "kbar_j:\n  - [1, 2]\n"), "kbar_j");
}

// Issue 14: the subject's record and EMG calibration survive a round trip; bad values are named.
TEST(CalibrationFile, SubjectAndEmgRoundTrip) {
  CalibrationFile cal = Example();
  EXPECT_EQ(EmitCalibration(cal).find("emg:"), std::string::npos);  // absent unless set
  cal.subject = SubjectRecord{1.82, 77.5, {"upper_arm_length"}};
  EmgCalibration e;
  e.biceps_channel = 2;
  e.triceps_channel = 3;
  e.mvc_biceps = 31.25;
  e.mvc_triceps = 18.5;
  e.rest_biceps = 2.5;
  e.rest_triceps = 1.75;
  e.recording = "session/upper_arm/emg-1.csv";
  e.quality_yaml = "contrast: [1, 2]\nwarnings: []";
  cal.emg = e;
  const CalibrationFile back = ParseCalibration(EmitCalibration(cal), "round-trip");
  ASSERT_TRUE(back.subject && back.emg);
  EXPECT_EQ(back.subject->height, 1.82);
  EXPECT_EQ(back.subject->body_mass, 77.5);
  EXPECT_EQ(back.subject->measured, std::vector<std::string>{"upper_arm_length"});
  EXPECT_EQ(back.emg->biceps_channel, 2);
  EXPECT_EQ(back.emg->triceps_channel, 3);
  EXPECT_EQ(back.emg->mvc_triceps, 18.5);
  EXPECT_EQ(back.emg->rest_biceps, 2.5);
  EXPECT_EQ(back.emg->recording, e.recording);
  EXPECT_NE(back.emg->quality_yaml.find("contrast"), std::string::npos);

  const std::string good = EmitCalibration(cal);
  ExpectError(Replace(good, "biceps_channel: 2", "biceps_channel: 9"), "emg.biceps_channel");
  ExpectError(Replace(good, "triceps_channel: 3", "triceps_channel: 2"), "emg.triceps_channel");
  ExpectError(Replace(good, "mvc_biceps: 31.25", "mvc_biceps: 0"), "emg.mvc_biceps");
  ExpectError(Replace(good, "rest_triceps: 1.75", "rest_triceps: 20"), "emg.rest_triceps");
  ExpectError(Replace(good, "rest_triceps: 1.75", "rest_tricep: 1.75"), "emg.rest_triceps");
  ExpectError(Replace(good, "height: 1.82", "height: 182"), "subject.height");
  ExpectError(Replace(good, "body_mass: 77.5", "body_mass: 7"), "subject.body_mass");
}

}  // namespace
}  // namespace tonus::calibration
