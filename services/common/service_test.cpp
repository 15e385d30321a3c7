// What a service does with a lossless write it had to give up, over InMemoryTransport: the
// endpoints ServiceContext makes under --lossless retry a refusal (until the deadline or
// SIGTERM), and a sample given up is on the status topic and fails the run (exit 3); a retried
// one does not. Live endpoints never retry.
#include "services/common/service.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <vector>

#include "dds/in_memory_transport.hpp"
#include "services/common/status.hpp"

namespace tonus::service {
namespace {

using States = std::vector<std::shared_ptr<dds::TransportState>>;

TEST(ServiceContext, LosslessPublishersRetryUntilTheDeadlineOrShutdownLiveOnesNever) {
  std::atomic<bool> shutdown{false};
  ServiceFlags flags;
  EXPECT_EQ(ServiceContext("s", flags, ShutdownFlag(&shutdown))
                .Endpoint<msg::ArmStiffness>()
                .retry.give_up_after.count(),
            0);
  flags.lossless = true;
  const ServiceContext ctx("s", flags, ShutdownFlag(&shutdown));
  const dds::EndpointOptions o = ctx.Endpoint<msg::ArmStiffness>();
  EXPECT_EQ(o.retry.give_up_after,
            std::chrono::duration_cast<std::chrono::nanoseconds>(
                std::chrono::duration<double>(dds::kLosslessWriteDeadlineS)));
  ASSERT_TRUE(o.retry.stop);
  EXPECT_FALSE(o.retry.stop());
  shutdown = true;
  EXPECT_TRUE(o.retry.stop());
}

TEST(ReportTransportCounters, AGivenUpLosslessWriteFailsTheRunAndIsOnTheStatusTopic) {
  std::atomic<bool> shutdown{false};
  ServiceFlags flags;
  flags.lossless = true;
  const ServiceContext ctx("s", flags, ShutdownFlag(&shutdown));
  dds::InMemoryTransport t;
  auto node = std::make_shared<NodeCounts>();
  auto status_sub = t.CreateSubscriber<msg::ProcessStatus>();
  StatusReporter status("s", t, States{t.state()}, node, 3600.0);

  auto pub = t.CreatePublisher<msg::ArmStiffness>(ctx.Endpoint<msg::ArmStiffness>());
  t.RefuseWrites(msg::kTopicStiffness, 3);
  EXPECT_TRUE(pub->Publish(msg::ArmStiffness{}));  // retried: not lost
  EXPECT_TRUE(ReportTransportCounters(States{t.state()}, *node, true));

  t.RefuseWrites(msg::kTopicStiffness, 1'000'000'000);
  shutdown = true;  // a reader stalled and SIGTERM came: the sample is given up
  EXPECT_FALSE(pub->Publish(msg::ArmStiffness{}));
  EXPECT_FALSE(ReportTransportCounters(States{t.state()}, *node, true));  // exit 3
  EXPECT_TRUE(ReportTransportCounters(States{t.state()}, *node, false));  // live: a warning

  ASSERT_TRUE(status.PublishFinal(status.Snapshot(), 3));
  msg::ProcessStatus last, s;
  int n = 0;
  while (status_sub->Take(&s)) {
    last = s;
    ++n;
  }
  ASSERT_GE(n, 1);
  EXPECT_TRUE(last.exiting);
  EXPECT_EQ(last.exit_code, 3);
  EXPECT_EQ(last.publish_failed, 1u);
  EXPECT_EQ(last.published, 1u);
}

}  // namespace
}  // namespace tonus::service
