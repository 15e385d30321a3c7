// Cells (docs/dds.md, "Cells"): the transport puts every Tonus topic of an endpoint in its cell,
// the default cell keeps today's names, and a cell's samples reach that cell's readers only,
// in memory and over Fast DDS on a leased domain.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "dds/config.hpp"
#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "dds/in_memory_transport.hpp"
#include "dds/test_messages.hpp"
#include "dds/transport.hpp"

namespace tonus::dds {
namespace {

const std::string kProfiles = std::string(TONUS_SOURCE_DIR) + "/deploy/qos/tonus_profiles.xml";

EndpointOptions InCell(const std::string& cell) {
  EndpointOptions o;
  o.cell = cell;
  return o;
}

TEST(Cell, TransportCellNamesEveryEndpointAndTheDefaultKeepsTodaysNames) {
  InMemoryTransport plain;
  EXPECT_EQ(plain.CreatePublisher<msg::ArmStiffness>()->topic(), msg::kTopicStiffness);
  InMemoryTransport t;
  t.set_cell("cell2");
  EXPECT_EQ(t.CreatePublisher<msg::ArmStiffness>()->topic(), "rt/cell2/tonus/arm/stiffness");
  EXPECT_EQ(t.CreateSubscriber<msg::ProcessStatus>()->topic(), "rt/cell2/tonus/status");
  // An explicit Tonus topic of another cell (a bag recorded in cell a) goes into this cell.
  EndpointOptions from_bag;
  from_bag.topic = "rt/a/tonus/myo/emg";
  EXPECT_EQ(t.CreatePublisher<msg::EmgSample>(from_bag)->topic(), "rt/cell2/tonus/myo/emg");
  // The endpoint's own cell wins; an empty one is the default cell.
  EXPECT_EQ(t.CreatePublisher<msg::ArmPosture>(InCell("b"))->topic(), "rt/b/tonus/arm/posture");
  EXPECT_EQ(t.CreatePublisher<msg::ArmPosture>(InCell(""))->topic(), msg::kTopicPosture);
  EXPECT_THROW(t.set_cell("bad-id"), std::invalid_argument);
  EXPECT_EQ(t.cell(), "cell2");
}

TEST(Cell, SensorTopicsAreSensorTopicsInEveryCell) {
  EXPECT_TRUE(IsSensorTopic("rt/a/tonus/myo/emg"));
  EXPECT_TRUE(IsSensorTopic("rt/a/tonus/robot/state"));
  EXPECT_FALSE(IsSensorTopic("rt/a/tonus/arm/posture"));
  // A sensor reader in a cell is not waited for by --ready-file, a pipeline reader is.
  InMemoryTransport t;
  t.set_cell("a");
  auto imu = t.CreateSubscriber<msg::ImuSample>();
  EXPECT_EQ(t.state()->readers_awaiting_writer.load(), 0);
  auto posture = t.CreateSubscriber<msg::ArmPosture>();
  EXPECT_EQ(t.state()->readers_awaiting_writer.load(), 1);
}

TEST(Cell, InMemorySamplesReachTheirCellOnly) {
  InMemoryTransport t;
  auto pub_a = t.CreatePublisher<msg::ArmStiffness>(InCell("a"));
  auto sub_a = t.CreateSubscriber<msg::ArmStiffness>(InCell("a"));
  auto sub_b = t.CreateSubscriber<msg::ArmStiffness>(InCell("b"));
  auto sub_default = t.CreateSubscriber<msg::ArmStiffness>();
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(pub_a->Publish(testing_msgs::StiffnessSample(i)));
  std::vector<msg::ArmStiffness> got;
  sub_a->Drain([&](const msg::ArmStiffness& m) { got.push_back(m); });
  ASSERT_EQ(got.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(got[i], testing_msgs::StiffnessSample(i));
  msg::ArmStiffness m;
  EXPECT_FALSE(sub_b->Take(&m));
  EXPECT_FALSE(sub_default->Take(&m));
}

TEST(Cell, DdsConfigRefusesABadCellAndACellWithSecurity) {
  DdsConfig c;
  c.cell = "a-b";
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("'a-b'"), std::string::npos) << why;
  c.cell = "cell2";
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.security_dir = "/nonexistent";
  c.security_role = "posture";
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.cell"), std::string::npos) << why;
}

// Three participants on one leased domain: cell a, cell b and the default cell each publish
// their own samples on the same topic; each reader gets its own cell's, and only those.
// Teardown: every endpoint of every participant first, then the participants. Deleting side by
// side (as this test first did) deleted participant a while b's reader was being deleted, so
// b's event thread could be removing the remote participant a while the test thread waited
// for that same thread in ResourceEvent::unregister_timer (DataReaderImpl::stop): it hung
// there once in session 9 (the pattern of Fast DDS issues #6502 and #4026). One participant
// per process, as the services run, never overlaps the two.
TEST(Cell, FastDdsCellsOnOneDomainDoNotSeeEachOther) {
  const int domain = TestDomain(0);
  struct Side {
    std::unique_ptr<FastDdsTransport> transport;
    std::unique_ptr<Publisher<msg::ArmStiffness>> pub;
    std::unique_ptr<Subscriber<msg::ArmStiffness>> sub;
  };
  const std::vector<std::string> cells = {"a", "b", ""};
  std::vector<Side> sides;
  // Destroyed before `sides`, also when an ASSERT returns early: every endpoint, then (sides)
  // the participants, once no endpoint is left in any of them.
  struct EndpointsFirst {
    std::vector<Side>& sides;
    ~EndpointsFirst() {
      for (auto& s : sides) {
        s.sub.reset();
        s.pub.reset();
      }
    }
  } endpoints_first{sides};
  for (const auto& cell : cells) {
    DdsConfig c;
    c.domain_id = domain;
    c.profiles_xml = kProfiles;
    c.participant_profile = kParticipantShm;
    c.cell = cell;
    Side s;
    s.transport = std::make_unique<FastDdsTransport>(c);
    s.sub = s.transport->CreateSubscriber<msg::ArmStiffness>();
    s.pub = s.transport->CreatePublisher<msg::ArmStiffness>();
    sides.push_back(std::move(s));
  }
  // Matched = discovery done; each writer must match exactly its own cell's reader.
  for (int i = 0; i < 500; ++i) {
    bool all = true;
    for (auto& s : sides) all = all && s.pub->matched() >= 1;
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // any wrong match would show
  for (auto& s : sides) EXPECT_EQ(s.pub->matched(), 1) << s.pub->topic();
  for (std::size_t k = 0; k < sides.size(); ++k)
    for (int i = 0; i < 5; ++i)
      ASSERT_TRUE(
          sides[k].pub->Publish(testing_msgs::StiffnessSample(static_cast<int>(k) * 100 + i)));
  for (std::size_t k = 0; k < sides.size(); ++k) {
    std::vector<msg::ArmStiffness> got;
    for (int i = 0; i < 300 && got.size() < 5; ++i) {
      sides[k].sub->Drain([&](const msg::ArmStiffness& m) { got.push_back(m); });
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // nothing more may come
    sides[k].sub->Drain([&](const msg::ArmStiffness& m) { got.push_back(m); });
    ASSERT_EQ(got.size(), 5u) << "cell '" << cells[k] << "'";
    for (int i = 0; i < 5; ++i)
      EXPECT_EQ(got[i], testing_msgs::StiffnessSample(static_cast<int>(k) * 100 + i))
          << "cell '" << cells[k] << "' sample " << i;
  }
}

}  // namespace
}  // namespace tonus::dds
