#include "messages/cell.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "messages/topics.hpp"

namespace tonus::msg {
namespace {

TEST(Cell, DefaultCellKeepsTodaysNames) {
  for (const auto& info : kAllTopics) {
    EXPECT_EQ(CellTopic("", info.topic), info.topic);
    EXPECT_EQ(BaseTopic(info.topic), info.topic);
    EXPECT_EQ(CellOfTopic(info.topic), "");
  }
  EXPECT_EQ(CellTopic("", kTopicStatus), kTopicStatus);
}

TEST(Cell, NamespaceGoesBetweenRtAndTonus) {
  EXPECT_EQ(CellTopic("cell2", kTopicStiffness), "rt/cell2/tonus/arm/stiffness");
  EXPECT_EQ(CellTopic("a", kTopicAdmittance), "rt/a/tonus/controller/admittance");
  // Not a ROS 2 style name: left alone.
  EXPECT_EQ(CellTopic("a", "plain_topic"), "plain_topic");
}

TEST(Cell, BaseTopicAndCellOfTopicInvertCellTopic) {
  for (const char* cell : {"a", "cell2", "Line_3", "tonus", "_x"})
    for (const auto& info : kAllTopics) {
      const std::string in_cell = CellTopic(cell, info.topic);
      EXPECT_NE(in_cell, info.topic) << cell;
      EXPECT_EQ(BaseTopic(in_cell), info.topic) << in_cell;
      EXPECT_EQ(CellOfTopic(in_cell), cell) << in_cell;
    }
  // Only Tonus topics have a cell: another namespaced name is not touched.
  EXPECT_EQ(BaseTopic("rt/a/other/topic"), "rt/a/other/topic");
  EXPECT_EQ(CellOfTopic("rt/a/other/topic"), "");
  EXPECT_EQ(CellOfTopic("rt/9a/tonus/arm/posture"), "");  // not a cell id
}

TEST(Cell, CheckCellIdAcceptsRos2TokensOnly) {
  for (const char* ok : {"", "a", "cell2", "Cell_2", "_private", "a1_b2"})
    EXPECT_EQ(CheckCellId(ok), "") << ok;
  for (const char* bad : {"2cell", "cell-2", "a/b", "a__b", "a b", "é", "a.b"}) {
    const std::string why = CheckCellId(bad);
    EXPECT_NE(why, "") << bad;
    EXPECT_NE(why.find(std::string("'") + bad + "'"), std::string::npos) << why;
  }
  EXPECT_NE(CheckCellId(std::string(kMaxCellIdLength + 1, 'a')), "");
  EXPECT_EQ(CheckCellId(std::string(kMaxCellIdLength, 'a')), "");
}

TEST(Cell, ParseCellList) {
  EXPECT_EQ(ParseCellList("a,b,cell3"), (std::vector<std::string>{"a", "b", "cell3"}));
  EXPECT_EQ(ParseCellList("solo"), (std::vector<std::string>{"solo"}));
  EXPECT_THROW(ParseCellList(""), std::invalid_argument);
  EXPECT_THROW(ParseCellList("a,,b"), std::invalid_argument);
  EXPECT_THROW(ParseCellList("a,b,a"), std::invalid_argument);
  try {
    ParseCellList("a,b-2");
    FAIL() << "b-2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'b-2'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tonus::msg
