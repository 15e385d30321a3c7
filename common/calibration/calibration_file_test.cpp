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

}  // namespace
}  // namespace tonus::calibration
