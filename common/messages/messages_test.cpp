#include "messages/messages.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "messages/topics.hpp"

namespace tonus::msg {
namespace {

TEST(BoundedString, SetTruncatesAndReportsIt) {
  BoundedString<5> s;
  EXPECT_TRUE(s.Set("abc"));
  EXPECT_EQ(s.View(), "abc");
  EXPECT_FALSE(s.Set("abcdefgh"));
  EXPECT_EQ(s.View(), "abcde");
  EXPECT_EQ(s.data[5], '\0');
  // A shorter text clears the tail, so equality does not see stale characters.
  EXPECT_TRUE(s.Set("x"));
  EXPECT_EQ(s.View(), "x");
  BoundedString<5> t;
  t.Set("x");
  EXPECT_EQ(s, t);
}

TEST(Topics, NamesAreRos2FormAndUnique) {
  std::set<std::string> topics, types;
  for (const auto& t : kAllTopics) {
    EXPECT_EQ(t.topic.substr(0, 9), "rt/tonus/") << t.topic;
    EXPECT_EQ(t.dds_type.substr(0, 18), "tonus::msg::dds_::") << t.dds_type;
    EXPECT_EQ(t.dds_type.back(), '_');
    EXPECT_EQ(t.ros_type.substr(0, 10), "tonus/msg/");
    topics.insert(std::string(t.topic));
    types.insert(std::string(t.dds_type));
  }
  EXPECT_EQ(topics.size(), 9u);
  EXPECT_EQ(types.size(), 9u);
  EXPECT_EQ(MessageTraits<ArmStiffness>::kDdsType, "tonus::msg::dds_::ArmStiffness_");
  EXPECT_EQ(MessageTraits<ArmStiffness>::kTopic, "rt/tonus/arm/stiffness");
}

TEST(Equality, SeesEveryField) {
  ArmStiffness a, b;
  EXPECT_EQ(a, b);
  b.k6[35] = 1.0;
  EXPECT_NE(a, b);
  AdmittanceCommand c, d;
  d.reason.Set("fallback");
  EXPECT_NE(c, d);
  Calibration e, f;
  f.kbar_j[48] = 2.0;
  EXPECT_NE(e, f);
}

TEST(PostureFlags, NamesEveryBitAndUnknownOnes) {
  EXPECT_EQ(PostureFlagNames(0), "");
  EXPECT_EQ(PostureFlagNames(kPostureStaleUpperImu | kPostureNotCalibrated),
            "stale_upper_imu,not_calibrated");
  EXPECT_EQ(PostureFlagNames(1u << 31), "unknown_bits_0x80000000");
  EXPECT_TRUE(kPostureInvalidating & kPostureNotFinite);
  EXPECT_FALSE(kPostureInvalidating & kPostureWristAtReference);
}

}  // namespace
}  // namespace tonus::msg
