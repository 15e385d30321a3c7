// Test peer for the multi-process ctests: one process publishes StiffnessSample(0..N-1) on
// rt/tonus/arm/stiffness, another subscribes and checks count and values, and optionally that a
// deadline-missed and a liveliness-lost event arrive when the publisher stops / dies.
//   dds_test_peer --role pub --domain 42 --profiles X.xml --count 50 [--then exit|hang|crash]
//   dds_test_peer --role sub --domain 42 --profiles X.xml --count 50 [--expect-deadline]
//                 [--expect-liveliness-lost] [--late]
// --late: a reader that joins a running stream: it may start at any sample k > 0, but from there
// on must get k, k+1, ..., count-1 with no hole (the lossless contract for late joiners).
// Exit code 0 = pass; a message on stderr says what failed.
#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#include "dds/fastdds_transport.hpp"
#include "dds/fault_injection.hpp"
#include "dds/test_messages.hpp"

using namespace tonus;
using Clock = std::chrono::steady_clock;

namespace {

void PrintEvent(const char* role, const dds::StatusEvent& e) {
  std::printf("%s: event %s on %s total %d current %d\n", role, dds::ToString(e.kind),
              e.topic.Str().c_str(), e.total_count, e.current_count);
}

int RunPub(dds::Transport& t, const dds::EndpointOptions& eo, int count, double period_ms,
           const std::string& then, double timeout_s) {
  auto pub = t.CreatePublisher<msg::ArmStiffness>(eo);
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (pub->matched() < 1) {
    if (Clock::now() > deadline) {
      std::fprintf(stderr, "pub: no subscriber matched within %.1f s\n", timeout_s);
      return 2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // A reader matched on our side may not yet have matched us: give discovery a moment so that
  // the first reliable samples are not written before the reader knows the writer.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::printf("pub: writing %d samples\n", count);
  std::fflush(stdout);
  for (int i = 0; i < count; ++i) {
    if (!pub->Publish(dds::testing_msgs::StiffnessSample(i))) {
      std::fprintf(stderr, "pub: Publish(%d) failed\n", i);
      return 3;
    }
    if (period_ms > 0)
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(period_ms));
  }
  const bool acked = pub->WaitForAcknowledgments(std::chrono::seconds(static_cast<int>(timeout_s)));
  // Which readers came and went while writing (a reader unmatched early is a loss cause).
  dds::StatusEvent e;
  while (t.events().TryPop(&e)) PrintEvent("pub", e);
  std::printf("pub: published %d, all acknowledged: %s, matched %d\n", count, acked ? "yes" : "no",
              pub->matched());
  std::fflush(stdout);
  if (then == "hang") {
    std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
  } else if (then == "crash") {
    // Stop publishing, stay alive long enough for the subscriber to see its deadline missed
    // (200 ms in tonus_estimate), then die without any cleanup, as a crashed process would.
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    std::printf("pub: SIGKILL\n");
    std::fflush(stdout);
    std::raise(SIGKILL);
  }
  return 0;
}

int RunSub(dds::Transport& t, const dds::EndpointOptions& eo, int count, double consume_us,
           bool expect_deadline, bool expect_liveliness_lost, bool late, double timeout_s) {
  auto sub = t.CreateSubscriber<msg::ArmStiffness>(eo);
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  int received = 0, wrong = 0;
  int first = -1, next = 0, holes = 0;  // --late: index of the first sample, the next expected
  bool deadline_missed = false, liveliness_lost = false, deadline_before_lost = false;
  auto done = [&] {
    return (late ? next >= count : received >= count) && (!expect_deadline || deadline_missed) &&
           (!expect_liveliness_lost || liveliness_lost);
  };
  std::printf("sub: ready\n");
  std::fflush(stdout);
  while (!done() && Clock::now() < deadline) {
    t.activity().WaitFor(std::chrono::milliseconds(50));
    sub->Drain([&](const msg::ArmStiffness& m) {
      // Reliable keep-last on one host: every sample, in order (a late reader: from its first).
      int index = received;
      if (late) {
        index = static_cast<int>(m.stamp_ns / 1000000LL) - 1;  // StiffnessSample(i) stamp
        if (first < 0) first = next = index;
        if (index != next) {
          ++holes;
          std::fprintf(stderr, "sub: hole: got sample %d after %d\n", index, next - 1);
        }
        next = index + 1;
      }
      const msg::ArmStiffness want = dds::testing_msgs::StiffnessSample(index);
      if (!(m == want)) {
        ++wrong;
        std::fprintf(stderr, "sub: sample %d differs (stamp %lld, want %lld)\n", received,
                     static_cast<long long>(m.stamp_ns), static_cast<long long>(want.stamp_ns));
      }
      ++received;
      // A slow consumer (replay test): the queue fills, the writer must be paced, not dropped.
      if (consume_us > 0)
        std::this_thread::sleep_for(std::chrono::duration<double, std::micro>(consume_us));
    });
    dds::StatusEvent e;
    while (t.events().TryPop(&e)) {
      PrintEvent("sub", e);
      // Only after all samples: missed deadlines during start-up are not the publisher stopping.
      if (e.kind == dds::StatusKind::kDeadlineMissed && received >= count) deadline_missed = true;
      if (e.kind == dds::StatusKind::kLivelinessLost) {
        liveliness_lost = true;
        deadline_before_lost = deadline_missed;
      }
    }
  }
  const auto st = sub->status();
  std::printf(
      "sub: received %d (want %d), wrong %d, dropped %llu, deadline_missed %d, "
      "liveliness_lost %d, alive_writers %d\n",
      received, count, wrong, static_cast<unsigned long long>(st.dropped), st.deadline_missed,
      st.liveliness_lost, st.alive_writers);
  int rc = 0;
  if (late) {
    std::printf("sub: late joiner: first sample %d, last %d, holes %d\n", first, next - 1, holes);
    if (first <= 0) std::fprintf(stderr, "sub: --late reader was not late (first %d)\n", first);
    if (first <= 0 || next != count || holes != 0 || wrong != 0 || st.dropped != 0) rc = 1;
  } else if (received != count || wrong != 0 || st.dropped != 0) {
    rc = 1;
  }
  if (expect_deadline && !deadline_missed) {
    std::fprintf(stderr, "sub: no deadline-missed event after the publisher stopped\n");
    rc = 1;
  }
  if (expect_liveliness_lost && !liveliness_lost) {
    std::fprintf(stderr, "sub: no liveliness-lost event after the publisher died\n");
    rc = 1;
  }
  if (expect_deadline && expect_liveliness_lost && !deadline_before_lost) {
    std::fprintf(stderr, "sub: liveliness lost came before the deadline-missed event\n");
    rc = 1;
  }
  if (st.alive_writers != 0 && expect_liveliness_lost) rc = 1;
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tonus_dds multi-process test peer"};
  std::string role, then = "exit", participant = tonus::dds::kParticipantShm;
  tonus::dds::DdsConfig config;
  int count = 50;
  double period_ms = 5.0, timeout_s = 120.0;
  bool expect_deadline = false, expect_lost = false, backpressure = false, late = false;
  double consume_us = 0;
  tonus::dds::EndpointOptions eo;
  app.add_option("--role", role, "pub or sub")->required()->check(CLI::IsMember({"pub", "sub"}));
  app.add_option("--domain", config.domain_id, "DDS domain id")->required();
  app.add_option("--profiles", config.profiles_xml, "QoS profiles XML")->required();
  app.add_option("--participant-profile", participant, "participant profile name");
  app.add_option("--count", count, "samples");
  app.add_option("--period-ms", period_ms, "ms between samples");
  app.add_option("--then", then, "after publishing: exit, hang, crash")
      ->check(CLI::IsMember({"exit", "hang", "crash"}));
  app.add_option("--timeout-s", timeout_s, "give up after this long, s");
  app.add_flag("--expect-deadline", expect_deadline, "require a deadline-missed event");
  app.add_flag("--expect-liveliness-lost", expect_lost, "require a liveliness-lost event");
  app.add_option("--profile", eo.profile, "endpoint QoS profile (default tonus_estimate)");
  app.add_option("--queue", eo.queue_capacity, "subscriber queue capacity, samples");
  app.add_flag("--backpressure", backpressure, "subscriber queue never drops (lossless replay)");
  app.add_flag("--late", late,
               "subscriber joins a running stream: from its first sample on, no hole");
  app.add_option("--consume-us", consume_us, "subscriber: us spent per sample");
  app.add_option("--flow-bytes", config.flow_max_bytes_per_period,
                 "writer: byte budget per 10 ms (a flow controller: asynchronous publishing)");
  std::vector<int> join_loss{2, 0};
  app.add_option("--join-loss", join_loss,
                 "UDP: lose every EVERY-th of the first WITHIN messages to each destination")
      ->expected(2);
  CLI11_PARSE(app, argc, argv);
  try {
    tonus::dds::testing::SetJoinLoss(join_loss[0], join_loss[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: --join-loss: %s\n", role.c_str(), e.what());
    return 2;
  }
  if (backpressure) eo.overflow = tonus::dds::Overflow::kBackpressure;
  config.participant_profile = participant;
  config.participant_name = "tonus_test_" + role;
  try {
    tonus::dds::FastDdsTransport t(config);
    return role == "pub"
               ? RunPub(t, eo, count, period_ms, then, timeout_s)
               : RunSub(t, eo, count, consume_us, expect_deadline, expect_lost, late, timeout_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", role.c_str(), e.what());
    return 4;
  }
}
