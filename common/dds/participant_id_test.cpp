// Participant-id choice under shared memory (dds/participant_id.hpp): the choice over a fake
// probe, and the probe and the lock over real files in a private directory (no DDS).
#include "dds/participant_id.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace tonus::dds {
namespace {

using State = ShmPortState;

ShmPortProbe FakeProbe(const std::map<int, State>& ports) {
  return [ports](int port) {
    const auto it = ports.find(port);
    return it == ports.end() ? State::kAbsent : it->second;
  };
}

TEST(ParticipantPorts, FollowTheRtpsDefaultMapping) {
  EXPECT_EQ(MetatrafficUnicastPort(0, 0), 7410);
  EXPECT_EQ(UserUnicastPort(0, 0), 7411);
  // Domain 100, id 7: the ports of the failover test's zombie (32424, 32425).
  EXPECT_EQ(MetatrafficUnicastPort(100, 7), 32424);
  EXPECT_EQ(UserUnicastPort(100, 7), 32425);
  EXPECT_EQ(UserUnicastPort(3, kMaxParticipantId), 7400 + 250 * 3 + 249);  // last of the range
}

TEST(ChooseParticipantId, TakesTheLowestIdWithBothPortsFree) {
  const ParticipantIdChoice c = ChooseParticipantId(5, FakeProbe({}));
  EXPECT_EQ(c.id, 0);
  EXPECT_EQ(c.skipped, "");
}

TEST(ChooseParticipantId, SkipsLiveIdsAndIdsADeadParticipantLeft) {
  const int d = 100;
  const ParticipantIdChoice c =
      ChooseParticipantId(d, FakeProbe({{MetatrafficUnicastPort(d, 0), State::kLive},
                                        {UserUnicastPort(d, 0), State::kLive},
                                        {UserUnicastPort(d, 1), State::kLeft},  // only one port
                                        {MetatrafficUnicastPort(d, 2), State::kLeft},
                                        {UserUnicastPort(d, 2), State::kLeft}}));
  EXPECT_EQ(c.id, 3);
  EXPECT_EQ(c.skipped,
            "0 (port 32410 live), 1 (port 32413 left by a dead participant), "
            "2 (port 32414 left by a dead participant)");
}

TEST(ChooseParticipantId, ReusesAnIdOnlyOnceItsFilesAreGone) {
  std::map<int, State> ports = {{MetatrafficUnicastPort(0, 0), State::kLeft}};
  EXPECT_EQ(ChooseParticipantId(0, FakeProbe(ports)).id, 1);
  ports.clear();  // removed (a reboot, or DomainLease on a test domain)
  EXPECT_EQ(ChooseParticipantId(0, FakeProbe(ports)).id, 0);
}

TEST(ChooseParticipantId, ReturnsMinusOneWhenEveryIdIsTaken) {
  const ParticipantIdChoice c = ChooseParticipantId(
      0, [](int) { return State::kLive; }, 2);
  EXPECT_EQ(c.id, -1);
  EXPECT_EQ(c.skipped, "0 (port 7410 live), 1 (port 7412 live), 2 (port 7414 live)");
}

TEST(AnyLiveParticipant, OnlyALivePortCounts) {
  EXPECT_FALSE(AnyLiveParticipant(2, FakeProbe({})));
  EXPECT_FALSE(AnyLiveParticipant(2, FakeProbe({{MetatrafficUnicastPort(2, 0), State::kLeft}})));
  EXPECT_TRUE(AnyLiveParticipant(2, FakeProbe({{MetatrafficUnicastPort(2, 0), State::kLeft},
                                               {UserUnicastPort(2, 40), State::kLive}})));
}

class ShmDir : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/tonus_participant_id_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Touch(const std::string& name) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path).put('x');
    return path;
  }
  std::string dir_;
};

TEST_F(ShmDir, ProbeTellsAbsentLiveAndLeftPorts) {
  EXPECT_EQ(ProbeShmPort(7410, dir_), State::kAbsent);
  // A killed participant: segment and lock file remain, nobody holds the lock.
  Touch("fastrtps_port7410");
  const std::string lock = Touch("fastrtps_port7410_el");
  EXPECT_EQ(ProbeShmPort(7410, dir_), State::kLeft);
  // A live one holds flock on the lock file (another open file, as in another process).
  const int fd = ::open(lock.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(ProbeShmPort(7410, dir_), State::kLive);
  ::close(fd);
  EXPECT_EQ(ProbeShmPort(7410, dir_), State::kLeft);
  // A segment no reader holds (a writer re-created a dead participant's port).
  Touch("fastrtps_port7412");
  EXPECT_EQ(ProbeShmPort(7412, dir_), State::kLeft);
  // The probe creates nothing: a port it found absent stays absent.
  EXPECT_EQ(ProbeShmPort(7414, dir_), State::kAbsent);
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/fastrtps_port7414_el"));
}

TEST_F(ShmDir, LockIsExclusiveAndGivesUpAfterItsTimeout) {
  {
    ParticipantIdLock first(42, 1.0, dir_);
    ASSERT_TRUE(first.held()) << first.why();
    ParticipantIdLock second(42, 0.05, dir_);  // the same file, another open: must wait
    EXPECT_FALSE(second.held());
    EXPECT_NE(second.why().find("still locked"), std::string::npos) << second.why();
    ParticipantIdLock other_domain(43, 0.05, dir_);
    EXPECT_TRUE(other_domain.held()) << other_domain.why();
  }
  ParticipantIdLock after(42, 0.05, dir_);  // released by the destructor
  EXPECT_TRUE(after.held()) << after.why();
}

TEST_F(ShmDir, SharedPortHoldKeepsTheDiscoveryPortFromLookingLeft) {
  EXPECT_EQ(DiscoveryMulticastPort(100), 32400);
  {
    SharedPortHold none(7400, dir_);  // no file: nothing to hold, nothing created
    EXPECT_FALSE(none.held());
    EXPECT_FALSE(std::filesystem::exists(dir_ + "/fastrtps_port7400_sl"));
  }
  const std::string lock = Touch("fastrtps_port7400_sl");
  auto exclusive_free = [&lock] {  // what Fast DDS's zombie test tries
    const int fd = ::open(lock.c_str(), O_RDONLY);
    const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    ::close(fd);
    return free;
  };
  EXPECT_TRUE(exclusive_free());
  {
    SharedPortHold hold(7400, dir_);
    ASSERT_TRUE(hold.held());
    EXPECT_FALSE(exclusive_free());
    const int reader = ::open(lock.c_str(), O_RDONLY);  // another reader may still share it
    EXPECT_EQ(::flock(reader, LOCK_SH | LOCK_NB), 0);
    ::close(reader);
  }
  EXPECT_TRUE(exclusive_free());
  EXPECT_TRUE(std::filesystem::exists(lock));  // released, never removed
}

TEST(ParticipantIdLock, SaysWhyWhenTheDirectoryIsMissing) {
  ParticipantIdLock lock(1, 0.01, "/nonexistent/tonus");
  EXPECT_FALSE(lock.held());
  EXPECT_NE(lock.why().find("cannot open"), std::string::npos) << lock.why();
}

}  // namespace
}  // namespace tonus::dds
