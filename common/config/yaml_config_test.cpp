#include "config/yaml_config.hpp"

#include <gtest/gtest.h>

namespace tonus::config {
namespace {

const char* kText =
    "rate_hz: 200\n"
    "emg:\n"
    "  lowpass_hz: 3.5\n"
    "  channels: [3, 7]\n"
    "  method: proposed\n"
    "  enabled: true\n";

TEST(ConfigReader, ReadsFieldsAndKeepsDefaults) {
  auto r = ConfigReader::FromText(kText, "svc.yaml");
  double rate = 0, lowpass = 0, missing = 42;
  int64_t unused = 0;
  std::array<double, 2> channels{};
  std::string method;
  bool enabled = false;
  EXPECT_TRUE(r.Number("rate_hz", &rate));
  EXPECT_TRUE(r.Number("emg.lowpass_hz", &lowpass));
  EXPECT_FALSE(r.Number("emg.highpass_hz", &missing));
  EXPECT_FALSE(r.Integer("nothing", &unused));
  EXPECT_TRUE(r.Numbers("emg.channels", &channels));
  EXPECT_TRUE(r.Choice("emg.method", {"proposed", "previous"}, &method));
  EXPECT_TRUE(r.Bool("emg.enabled", &enabled));
  r.Finish();
  EXPECT_EQ(rate, 200);
  EXPECT_EQ(lowpass, 3.5);
  EXPECT_EQ(missing, 42);
  EXPECT_EQ(channels[1], 7);
  EXPECT_EQ(method, "proposed");
  EXPECT_TRUE(enabled);
}

void ExpectMessage(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    FAIL() << "expected ConfigError with " << part;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(ConfigReader, ErrorsNameFileLineAndField) {
  ExpectMessage([] {
    auto r = ConfigReader::FromText("a:\n  b: nope\n", "x.yaml");
    double v;
    r.Number("a.b", &v);
  }, "x.yaml:2: field 'a.b': expected a number, got 'nope'");
  ExpectMessage([] {
    auto r = ConfigReader::FromText("m: fast\n", "x.yaml");
    std::string v;
    r.Choice("m", {"proposed", "previous"}, &v);
  }, "'fast' is not one of proposed, previous");
  ExpectMessage([] {
    auto r = ConfigReader::FromText("a: 1\ntypo: 2\n", "x.yaml");
    double v;
    r.Number("a", &v);
    r.Finish();
  }, "field 'typo': unknown field");
  ExpectMessage([] {
    auto r = ConfigReader::FromText("", "x.yaml");
    double v;
    r.Number("need", &v, true);
  }, "field 'need': missing");
  ExpectMessage([] { ConfigReader::FromFile("/nonexistent.yaml"); }, "cannot open");
  ExpectMessage([] { ConfigReader::FromText("a: [1,\n", "x.yaml"); }, "YAML syntax");
  ExpectMessage([] {
    auto r = ConfigReader::FromText("v: [1, 2]\n", "x.yaml");
    std::array<double, 3> a;
    r.Numbers("v", &a);
  }, "expected 3 numbers, got 2");
}

// No --config: an empty mapping, whatever is looked up first, has no unknown field.
TEST(ConfigReader, EmptyConfigFinishesCleanly) {
  for (const char* text : {"{}", ""}) {
    auto r = ConfigReader::FromText(text, "empty");
    double v = 7;
    EXPECT_FALSE(r.Number("nested.path", &v));
    EXPECT_NO_THROW(r.Finish()) << "text '" << text << "'";
    EXPECT_EQ(v, 7);
  }
}

struct Positive {
  double gain = 1.0;
  bool IsValid(std::string* why) const {
    if (gain > 0) return true;
    *why = "control.gain = " + std::to_string(gain) + " must be > 0";
    return false;
  }
};

TEST(ConfigReader, ValidateNamesFieldAndLine) {
  auto r = ConfigReader::FromText("control:\n  gain: -2\n", "v.yaml");
  Positive p;
  r.Number("control.gain", &p.gain);
  ExpectMessage([&] { r.Validate(p); }, "v.yaml:2: field 'control.gain': control.gain = -2");
  p.gain = 3;
  EXPECT_NO_THROW(r.Validate(p));
}

}  // namespace
}  // namespace tonus::config
