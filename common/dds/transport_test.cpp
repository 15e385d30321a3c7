// Bounded queue, configuration, the in-memory transport and the recorder tap; and the live
// Fast DDS transport in one process: every profile of the XML file loads, every type flows.
#include "dds/transport.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "dds/bounded_queue.hpp"
#include "dds/config.hpp"
#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "dds/fault_injection.hpp"
#include "dds/in_memory_transport.hpp"
#include "dds/participant_id.hpp"
#include "dds/test_messages.hpp"

namespace tonus::dds {
namespace {

const std::string kProfiles = std::string(TONUS_SOURCE_DIR) + "/deploy/qos/tonus_profiles.xml";

// A live transport's configuration on a domain leased for this test, with the shipped profiles.
DdsConfig LiveTestConfig(const std::string& participant_profile) {
  DdsConfig c;
  c.domain_id = TestDomain(0);
  c.profiles_xml = kProfiles;
  c.participant_profile = participant_profile;
  return c;
}

TEST(BoundedQueue, DropOldestKeepsNewestAndCounts) {
  BoundedQueue<int> q(3);
  for (int i = 0; i < 5; ++i) q.Push(i);
  EXPECT_EQ(q.dropped(), 2u);
  EXPECT_EQ(q.pushed(), 5u);
  int v = -1;
  std::vector<int> got;
  while (q.TryPop(&v)) got.push_back(v);
  EXPECT_EQ(got, (std::vector<int>{2, 3, 4}));
}

TEST(BoundedQueue, DropNewestKeepsQueued) {
  BoundedQueue<int> q(2, Overflow::kDropNewest);
  EXPECT_TRUE(q.Push(1));
  EXPECT_TRUE(q.Push(2));
  EXPECT_FALSE(q.Push(3));
  int v = 0;
  ASSERT_TRUE(q.TryPop(&v));
  EXPECT_EQ(v, 1);
  EXPECT_EQ(q.dropped(), 1u);
}

TEST(BoundedQueue, ProducersAndConsumerLoseNothingBelowCapacityOrCountTheRest) {
  BoundedQueue<uint64_t> q(64);
  constexpr int kPerThread = 20000;
  std::vector<std::thread> producers;
  for (int t = 0; t < 3; ++t)
    producers.emplace_back([&q, t] {
      for (int i = 0; i < kPerThread; ++i) q.Push(static_cast<uint64_t>(t) * kPerThread + i);
    });
  uint64_t popped = 0, v = 0;
  std::vector<int64_t> last(3, -1);
  bool ordered = true;
  auto pop_all = [&] {
    while (q.TryPop(&v)) {
      ++popped;
      const int t = static_cast<int>(v / kPerThread);
      const int64_t i = static_cast<int64_t>(v % kPerThread);
      if (i <= last[t]) ordered = false;  // per-producer FIFO order
      last[t] = i;
    }
  };
  for (auto& p : producers) {
    while (p.joinable()) {
      pop_all();
      p.join();
    }
  }
  pop_all();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(popped + q.dropped(), 3u * kPerThread);
}

TEST(BoundedQueue, ZeroCapacityThrows) {
  EXPECT_THROW(BoundedQueue<int>(0), std::invalid_argument);
}

TEST(DdsConfig, ValidatesEveryField) {
  DdsConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.domain_id = 233;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.domain_id = 233"), std::string::npos) << why;
  c = DdsConfig();
  c.interface_whitelist = {"10.0.0.300"};
  c.transport = TransportKind::kUdp;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("10.0.0.300"), std::string::npos) << why;
  c.interface_whitelist = {"10.0.0.3"};
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.transport = TransportKind::kShm;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("transport = shm"), std::string::npos) << why;
  c = DdsConfig();
  c.flow_period_ms = 0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("flow_period_ms"), std::string::npos);
  c = DdsConfig();
  c.shm_healthy_check_timeout_ms = 3600001;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.shm_healthy_check_timeout_ms = 3600001"), std::string::npos) << why;
  c = DdsConfig();
  c.shm_port_queue_capacity = 65537;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.shm_port_queue_capacity = 65537"), std::string::npos) << why;
  c = DdsConfig();
  c.shm_segment_size_bytes = 1000;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.shm_segment_size_bytes = 1000"), std::string::npos) << why;
}

TEST(DdsConfig, DiscoveryServerIsAnIpv4AddressWithAnOptionalPort) {
  DiscoveryServerAddress a;
  EXPECT_EQ(ParseDiscoveryServer("10.9.0.2", &a), "");
  EXPECT_EQ(a.ip, "10.9.0.2");
  EXPECT_EQ(a.port, kDefaultDiscoveryServerPort);
  EXPECT_EQ(ParseDiscoveryServer("10.9.0.2:7412", &a), "");
  EXPECT_EQ(a.ip, "10.9.0.2");
  EXPECT_EQ(a.port, 7412);
  for (const char* bad : {"", "10.9.0", "10.9.0.256", "host.example", "10.9.0.2:", "10.9.0.2:0",
                          "10.9.0.2:65536", "10.9.0.2:+5", "10.9.0.2:12x", ":11811"}) {
    const std::string error = ParseDiscoveryServer(bad, &a);
    EXPECT_NE(error.find(std::string("'") + bad + "'"), std::string::npos) << bad << ": " << error;
  }
  DdsConfig c;
  std::string why;
  c.discovery_server = "10.9.0.2:99999";
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.discovery_server = '10.9.0.2:99999'"), std::string::npos) << why;
  c.discovery_server = "10.9.0.2:11811";
  c.transport = TransportKind::kShm;  // shared memory never reaches the server
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("transport = shm"), std::string::npos) << why;
  c.transport = TransportKind::kUdp;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.discovery_server_id = 256;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.discovery_server_id = 256"), std::string::npos) << why;
}

TEST(DdsConfig, DiscoveryServerFromTheEnvironmentIsChecked) {
  DdsConfig c;
  ::setenv("TONUS_DISCOVERY_SERVER", "10.9.0.2:7412", 1);
  ApplyEnvironment(&c);
  EXPECT_EQ(c.discovery_server, "10.9.0.2:7412");
  ::setenv("TONUS_DISCOVERY_SERVER", "10.9.0.2:x", 1);
  try {
    ApplyEnvironment(&c);
    ADD_FAILURE() << "a malformed TONUS_DISCOVERY_SERVER was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TONUS_DISCOVERY_SERVER = '10.9.0.2:x'"),
              std::string::npos)
        << e.what();
  }
  ::unsetenv("TONUS_DISCOVERY_SERVER");
}

TEST(DdsConfig, LosslessOutlastsTheStallItPromisesToSurvive) {
  DdsConfig c;
  MakeLossless(&c);
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  // A lossless writer blocks for up to 60 s (the lossless writer profiles' max_blocking_time):
  // neither the lease nor the shared-memory watchdog may give the stalled reader up before.
  EXPECT_GT(c.lease_duration_s, 60.0);
  EXPECT_GT(c.shm_healthy_check_timeout_ms, 60000u);
  // Max speed: a port holds as many messages as a lossless history (4096, the profile's
  // max_samples) and the segment holds their buffers (~0.5 kB each) for a few ports at once.
  EXPECT_GE(c.shm_port_queue_capacity, 4096u);
  EXPECT_GE(c.shm_segment_size_bytes, 4u * 4096u * 512u);
}

TEST(DdsConfig, SecurityNeedsARoleAndNamesTheMissingFile) {
  DdsConfig c;
  c.security_dir = "/nonexistent/security";
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.security_role is empty"), std::string::npos) << why;
  c.security_role = "Posture/../x";
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("'Posture/../x'"), std::string::npos) << why;
  c.security_role = "posture";
  EXPECT_TRUE(c.IsValid(&why)) << why;
  // The first missing file is named, and a participant is refused before Fast DDS sees it.
  EXPECT_EQ(MissingSecurityFile(c.security_dir, "posture"),
            "/nonexistent/security/posture/identity_ca.pem");
  try {
    FastDdsTransport t(c);
    ADD_FAILURE() << "a participant was created without its security files";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/security/posture/identity_ca.pem"),
              std::string::npos)
        << e.what();
  }
}

TEST(DomainLease, RemovesLeftoverShmPortsOfTheGivenDomainOnly) {
  const DomainLease lease = DomainLease::Acquire(2);
  auto port_file = [](int domain, const char* suffix) {
    return "/dev/shm/fastrtps_port" + std::to_string(7400 + 250 * domain + 17) + suffix;
  };
  for (const std::string& path :
       {port_file(lease.at(0), ""), port_file(lease.at(0), "_el"), port_file(lease.at(1), "")})
    std::ofstream(path) << "left over by a killed process";
  EXPECT_EQ(RemoveShmPortsOfDomain(lease.at(0)), 2);
  EXPECT_FALSE(std::ifstream(port_file(lease.at(0), "")).good());
  EXPECT_FALSE(std::ifstream(port_file(lease.at(0), "_el")).good());
  EXPECT_TRUE(std::ifstream(port_file(lease.at(1), "")).good());  // the other domain's stays
  EXPECT_EQ(RemoveShmPortsOfDomain(lease.at(1)), 1);
}

// A publisher whose middleware refuses the first `refusals` writes.
class RefusingPublisher final : public Publisher<msg::ArmStiffness> {
 public:
  RefusingPublisher(std::shared_ptr<TransportState> state, int refusals)
      : Publisher<msg::ArmStiffness>("t", "p", std::move(state)), refusals_(refusals) {}
  int32_t matched() const override { return 1; }
  bool WaitForAcknowledgments(std::chrono::nanoseconds) override { return true; }

 private:
  bool DoPublish(const msg::ArmStiffness&) noexcept override { return refusals_-- <= 0; }
  int refusals_;
};

TEST(Publisher, ARetriedRefusalIsNotALossAGivenUpOneIs) {
  auto state = std::make_shared<TransportState>();
  RefusingPublisher retried(state, 2);
  msg::ArmStiffness m;
  EXPECT_FALSE(retried.TryPublish(m));
  EXPECT_FALSE(retried.TryPublish(m));
  EXPECT_TRUE(retried.TryPublish(m));  // the same sample, accepted on the third try
  EXPECT_EQ(state->counters().published, 1u);
  EXPECT_EQ(state->counters().publish_failed, 0u);
  RefusingPublisher given_up(state, 1);
  EXPECT_FALSE(given_up.TryPublish(m));
  given_up.CountRefused();  // the caller gave the sample up: now it is lost
  EXPECT_EQ(state->counters().publish_failed, 1u);
  EXPECT_EQ(given_up.failed(), 1u);
  RefusingPublisher plain(state, 1);
  EXPECT_FALSE(plain.Publish(m));  // Publish counts its own refusals
  EXPECT_EQ(state->counters().publish_failed, 2u);
  EXPECT_EQ(plain.failed(), 1u);
}

TEST(DdsConfig, EnvironmentOverrides) {
  DdsConfig c;
  setenv("TONUS_DOMAIN_ID", "17", 1);
  setenv("TONUS_DDS_TRANSPORT", "udp", 1);
  ApplyEnvironment(&c);
  EXPECT_EQ(c.domain_id, 17);
  EXPECT_EQ(c.transport, TransportKind::kUdp);
  setenv("TONUS_DOMAIN_ID", "17x", 1);
  EXPECT_THROW(ApplyEnvironment(&c), std::invalid_argument);
  unsetenv("TONUS_DOMAIN_ID");
  unsetenv("TONUS_DDS_TRANSPORT");
  EXPECT_THROW(ParseTransportKind("tcp"), std::invalid_argument);
}

class CollectingRecorder : public Recorder {
 public:
  void Record(const RecordedSample& s) noexcept override {
    topics.emplace_back(s.topic);
    types.emplace_back(s.dds_type);
    bytes.emplace_back(s.cdr, s.cdr + s.cdr_size);
    stamps.push_back(s.stamp_ns);
    directions.push_back(s.direction);
  }
  std::vector<std::string> topics, types;
  std::vector<std::vector<uint8_t>> bytes;
  std::vector<int64_t> stamps;
  std::vector<RecordedSample::Direction> directions;
};

TEST(InMemoryTransport, DeliversByTopicAndTypeThroughTheQueue) {
  InMemoryTransport t;
  auto pub = t.CreatePublisher<msg::ArmStiffness>();
  auto sub = t.CreateSubscriber<msg::ArmStiffness>();
  EndpointOptions other;
  other.topic = "rt/tonus/other";
  auto sub_other = t.CreateSubscriber<msg::ArmStiffness>(other);
  auto sub_wrong_type = t.CreateSubscriber<msg::ArmImpedance>(
      EndpointOptions{std::string(msg::kTopicStiffness), "", 8, Overflow::kDropOldest});
  EXPECT_EQ(pub->topic(), "rt/tonus/arm/stiffness");
  EXPECT_EQ(pub->profile(), kProfileEstimate);
  EXPECT_EQ(pub->matched(), 1);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(pub->Publish(testing_msgs::StiffnessSample(i)));
  EXPECT_TRUE(t.activity().WaitFor(std::chrono::milliseconds(0)));
  std::vector<msg::ArmStiffness> got;
  EXPECT_EQ(sub->Drain([&](const msg::ArmStiffness& m) { got.push_back(m); }), 3u);
  ASSERT_EQ(got.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(got[i], testing_msgs::StiffnessSample(i));
  msg::ArmStiffness s;
  EXPECT_FALSE(sub_other->Take(&s));
  msg::ArmImpedance imp;
  EXPECT_FALSE(sub_wrong_type->Take(&imp));
}

TEST(InMemoryTransport, OverflowIsCountedAndSignalled) {
  InMemoryTransport t;
  EndpointOptions o;
  o.queue_capacity = 4;
  auto sub = t.CreateSubscriber<msg::EmgSample>(o);
  auto pub = t.CreatePublisher<msg::EmgSample>();
  msg::EmgSample e;
  for (uint32_t i = 0; i < 10; ++i) {
    e.seq = i;
    pub->Publish(e);
  }
  EXPECT_EQ(sub->status().dropped, 6u);
  EXPECT_EQ(sub->status().received, 10u);
  ASSERT_TRUE(sub->Take(&e));
  EXPECT_EQ(e.seq, 6u);  // oldest kept
  StatusEvent ev;
  ASSERT_TRUE(t.events().TryPop(&ev));
  EXPECT_EQ(ev.kind, StatusKind::kQueueOverflow);
  EXPECT_FALSE(t.events().TryPop(&ev));  // one event per subscriber, not one per drop
}

TEST(InMemoryTransport, InjectedStatusReachesSubscriberAndEvents) {
  InMemoryTransport t;
  auto sub = t.CreateSubscriber<msg::ArmImpedance>();
  t.InjectStatus(msg::kTopicImpedance, StatusKind::kLivelinessRegained);
  t.InjectStatus(msg::kTopicImpedance, StatusKind::kDeadlineMissed);
  t.InjectStatus(msg::kTopicImpedance, StatusKind::kLivelinessLost);
  EXPECT_EQ(sub->status().deadline_missed, 1);
  EXPECT_EQ(sub->status().liveliness_lost, 1);
  EXPECT_EQ(sub->status().alive_writers, 0);
  std::vector<StatusKind> kinds;
  StatusEvent ev;
  while (t.events().TryPop(&ev)) {
    EXPECT_EQ(ev.topic.View(), msg::kTopicImpedance);
    kinds.push_back(ev.kind);
  }
  EXPECT_EQ(kinds,
            (std::vector<StatusKind>{StatusKind::kLivelinessRegained, StatusKind::kDeadlineMissed,
                                     StatusKind::kLivelinessLost}));
}

// Endpoints share the transport's state: destroying the transport first is safe and they keep
// working (the live transport has the same rule; FastDdsTransport.EndpointsMayOutliveTransport,
// run under valgrind by dds_transport_destroy_order_valgrind).
// A lossless write the middleware refuses at once (a full history, recycled shared-memory
// buffers) is retried until its deadline: delivered once, not lost. Still refused at the
// deadline (or when the policy's stop says so) it is given up and counted in publish_failed.
// Without a policy (live) a refusal is final at once: the write never waits.
TEST(InMemoryTransport, RefusedWritesAreRetriedUntilTheirDeadlineThenCountedLost) {
  InMemoryTransport t;
  auto sub = t.CreateSubscriber<msg::ArmStiffness>();
  std::vector<msg::ArmStiffness> got;
  const auto take = [&] { sub->Drain([&](const msg::ArmStiffness& m) { got.push_back(m); }); };

  EndpointOptions lossless;
  lossless.retry.give_up_after = std::chrono::seconds(60);
  lossless.retry.pause = std::chrono::microseconds(100);
  auto pub = t.CreatePublisher<msg::ArmStiffness>(lossless);
  t.RefuseWrites(msg::kTopicStiffness, 7);
  EXPECT_TRUE(pub->Publish(testing_msgs::StiffnessSample(1)));
  EXPECT_EQ(t.writes_refused(), 7u);
  take();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], testing_msgs::StiffnessSample(1));
  EXPECT_EQ(t.counters().published, 1u);
  EXPECT_EQ(t.counters().publish_failed, 0u);
  EXPECT_EQ(t.counters().publish_retried, 1u);
  EXPECT_EQ(pub->retried(), 1u);

  EndpointOptions short_deadline;
  short_deadline.retry.give_up_after = std::chrono::milliseconds(30);
  auto late = t.CreatePublisher<msg::ArmStiffness>(short_deadline);
  t.RefuseWrites(msg::kTopicStiffness, 1'000'000'000);
  EXPECT_FALSE(late->Publish(testing_msgs::StiffnessSample(2)));
  EXPECT_GT(t.writes_refused(), 7u + 1u);  // retried before giving up
  EXPECT_EQ(t.counters().publish_failed, 1u);
  EXPECT_EQ(late->failed(), 1u);

  EndpointOptions stopped = lossless;
  stopped.retry.stop = [] { return true; };  // e.g. SIGTERM while a reader stalls
  auto stopping = t.CreatePublisher<msg::ArmStiffness>(stopped);
  uint64_t before = t.writes_refused();
  EXPECT_FALSE(stopping->Publish(testing_msgs::StiffnessSample(3)));
  EXPECT_EQ(t.writes_refused(), before + 1);  // one try, no retry
  EXPECT_EQ(t.counters().publish_failed, 2u);

  auto live = t.CreatePublisher<msg::ArmStiffness>();
  before = t.writes_refused();
  EXPECT_FALSE(live->Publish(testing_msgs::StiffnessSample(4)));
  EXPECT_EQ(t.writes_refused(), before + 1);
  EXPECT_EQ(t.counters().publish_failed, 3u);

  t.RefuseWrites(msg::kTopicStiffness, 0);
  EXPECT_TRUE(live->Publish(testing_msgs::StiffnessSample(5)));
  take();
  ASSERT_EQ(got.size(), 2u);  // what was given up never arrived
  EXPECT_EQ(got[1], testing_msgs::StiffnessSample(5));
  EXPECT_EQ(t.counters().published, 2u);
  EXPECT_EQ(t.counters().publish_retried, 1u);
}

TEST(InMemoryTransport, EndpointsMayOutliveTransport) {
  std::unique_ptr<Subscriber<msg::Coactivation>> sub;
  std::unique_ptr<Publisher<msg::Coactivation>> pub;
  std::shared_ptr<TransportState> state;
  {
    InMemoryTransport t;
    sub = t.CreateSubscriber<msg::Coactivation>();
    pub = t.CreatePublisher<msg::Coactivation>();
    state = t.state();
  }
  msg::Coactivation c;
  EXPECT_FALSE(sub->Take(&c));
  c.p = 1.25;
  EXPECT_TRUE(pub->Publish(c));
  msg::Coactivation out;
  ASSERT_TRUE(sub->Take(&out));
  EXPECT_EQ(out.p, 1.25);
  EXPECT_TRUE(state->activity().WaitFor(std::chrono::milliseconds(0)));
  EXPECT_EQ(state->counters().published, 1u);
  EXPECT_EQ(state->counters().received, 1u);
  pub.reset();
  sub.reset();
}

// The status topic's endpoints (EndpointOptions::counted = false) stay out of the totals they
// report; every other endpoint is counted.
TEST(InMemoryTransport, UncountedEndpointsStayOutOfTheTotals) {
  InMemoryTransport t;
  EndpointOptions quiet;
  quiet.counted = false;
  auto status_sub = t.CreateSubscriber<msg::ProcessStatus>(quiet);
  auto status_pub = t.CreatePublisher<msg::ProcessStatus>(quiet);
  auto data_sub = t.CreateSubscriber<msg::Coactivation>();
  auto data_pub = t.CreatePublisher<msg::Coactivation>();
  msg::ProcessStatus s;
  s.process.Set("unit");
  ASSERT_TRUE(status_pub->Publish(s));
  ASSERT_TRUE(data_pub->Publish(msg::Coactivation{}));
  msg::ProcessStatus got;
  ASSERT_TRUE(status_sub->Take(&got));
  EXPECT_EQ(got.process.Str(), "unit");
  EXPECT_EQ(status_pub->published(), 1u);  // the endpoint's own count still moves
  EXPECT_EQ(t.counters().published, 1u);   // only the Coactivation
  EXPECT_EQ(t.counters().received, 1u);
}

TEST(InMemoryTransport, CountersTotalEveryEndpoint) {
  InMemoryTransport t;
  EndpointOptions small;
  small.queue_capacity = 2;
  small.overflow = Overflow::kDropNewest;
  auto a = t.CreateSubscriber<msg::EmgSample>(small);
  auto b = t.CreateSubscriber<msg::EmgSample>();
  auto pub = t.CreatePublisher<msg::EmgSample>();
  msg::EmgSample e;
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(pub->Publish(e));
  const TransportCounters c = t.counters();
  EXPECT_EQ(c.published, 5u);
  EXPECT_EQ(pub->published(), 5u);
  EXPECT_EQ(pub->failed(), 0u);
  EXPECT_EQ(c.received, 2u + 5u);  // a keeps 2 (drops the newest 3), b keeps all 5
  EXPECT_EQ(c.dropped, 3u);
  EXPECT_NE(c.ToString().find("dropped 3"), std::string::npos) << c.ToString();
}

TEST(Recorder, TapsPublishedAndTakenSamplesAsCdr) {
  InMemoryTransport t;
  CollectingRecorder rec;
  t.set_recorder(&rec);
  auto pub = t.CreatePublisher<msg::Calibration>();
  auto sub = t.CreateSubscriber<msg::Calibration>();
  std::mt19937_64 rng(12345);
  msg::Calibration cal;
  testing_msgs::Randomize(&cal, rng);
  pub->Publish(cal);
  msg::Calibration got;
  ASSERT_TRUE(sub->Take(&got));
  ASSERT_EQ(rec.bytes.size(), 2u);
  EXPECT_EQ(rec.directions[0], RecordedSample::Direction::kPublished);
  EXPECT_EQ(rec.directions[1], RecordedSample::Direction::kTaken);
  EXPECT_EQ(rec.topics[0], "rt/tonus/calibration");
  EXPECT_EQ(rec.types[0], "tonus::msg::dds_::Calibration_");
  EXPECT_EQ(rec.stamps[0], cal.stamp_ns);
  EXPECT_EQ(rec.bytes[0], rec.bytes[1]);
  EXPECT_EQ(rec.bytes[0], Serialize(cal));
  msg::Calibration back;
  std::string why;
  ASSERT_TRUE(Deserialize(rec.bytes[0].data(), rec.bytes[0].size(), &back, &why)) << why;
  EXPECT_EQ(back, cal);
}

// One process, one participant: Fast DDS delivers intra-process. This checks that every profile
// of the XML file loads (writer and reader), every generated type registers and converts.
template <class Msg>
void ExpectLiveRoundTrip(FastDdsTransport& t, std::mt19937_64& rng, const std::string& profile) {
  EndpointOptions o;
  o.profile = profile;
  o.topic = std::string(msg::MessageTraits<Msg>::kTopic) + "_" + profile;
  auto sub = t.CreateSubscriber<Msg>(o);
  auto pub = t.CreatePublisher<Msg>(o);
  for (int i = 0; i < 200 && pub->matched() < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(pub->matched(), 1) << o.topic;
  Msg in, out;
  testing_msgs::Randomize(&in, rng);
  bool got = false;
  // Best-effort profiles may drop the very first sample during matching: resend until seen.
  for (int attempt = 0; attempt < 50 && !got; ++attempt) {
    ASSERT_TRUE(pub->Publish(in)) << o.topic;
    for (int i = 0; i < 20 && !got; ++i) {
      got = sub->Take(&out);
      if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ASSERT_TRUE(got) << o.topic << " profile " << profile;
  EXPECT_TRUE(in == out) << o.topic;
}

TEST(FastDdsTransport, EveryProfileAndTypeInOneProcess) {
  DdsConfig c = LiveTestConfig(kParticipantShm);
  FastDdsTransport t(c);
  std::mt19937_64 rng(12345);
#define TONUS_LIVE(T) ExpectLiveRoundTrip<msg::T>(t, rng, DefaultProfile<msg::T>());
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_LIVE)
#undef TONUS_LIVE
  ExpectLiveRoundTrip<msg::ArmStiffness>(t, rng, kProfileReplayLossless);
}

TEST(FastDdsTransport, EveryParticipantProfileCreates) {
  for (const char* p :
       {kParticipantShm, kParticipantUdp, kParticipantUdpLocalhost, kParticipantBoth}) {
    DdsConfig c = LiveTestConfig(p);
    EXPECT_NO_THROW(FastDdsTransport t(c)) << p;
  }
}

// Under shared memory the transport chooses the participant id (dds/participant_id.hpp): two
// participants of one process get distinct ids whose ports they hold; a UDP-only participant
// keeps Fast DDS's choice (-1); an explicit id in the profile is kept.
TEST(FastDdsTransport, ChoosesParticipantIdsUnderSharedMemoryOnly) {
  DdsConfig c = LiveTestConfig(kParticipantShm);
  FastDdsTransport a(c), b(c);
  ASSERT_GE(a.participant_id(), 0) << a.participant_id_note();
  ASSERT_GE(b.participant_id(), 0) << b.participant_id_note();
  EXPECT_NE(a.participant_id(), b.participant_id());
  for (const FastDdsTransport* t : {&a, &b})
    EXPECT_EQ(ProbeShmPort(UserUnicastPort(c.domain_id, t->participant_id())), ShmPortState::kLive)
        << t->participant_id_note();
  EXPECT_NE(b.participant_id_note().find("ids skipped: " + std::to_string(a.participant_id())),
            std::string::npos)
      << b.participant_id_note();

  c.participant_profile = kParticipantUdpLocalhost;
  FastDdsTransport udp(c);
  EXPECT_EQ(udp.participant_id(), -1) << udp.participant_id_note();

  char path[] = "/tmp/tonus_explicit_id_XXXXXX.xml";
  const int fd = ::mkstemps(path, 4);
  ASSERT_GE(fd, 0);
  ::close(fd);
  std::ofstream(path) << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
                         "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
                         "<profiles><participant profile_name=\"tonus_test_explicit_id\"><rtps>"
                         "<participantID>17</participantID></rtps></participant></profiles>"
                         "</dds>\n";
  c.profiles_xml = path;
  c.participant_profile = "tonus_test_explicit_id";
  c.transport = TransportKind::kShm;
  {
    FastDdsTransport explicit_id(c);
    EXPECT_EQ(explicit_id.participant_id(), 17) << explicit_id.participant_id_note();
    EXPECT_NE(explicit_id.participant_id_note().find("from the participant profile"),
              std::string::npos);
  }
  std::remove(path);
}

// Fast DDS refuses a second participant of one process with an id already used on any domain,
// and each domain's shared-memory files show only that domain's ids: the choice must skip the
// ids of the process' other participants (integration_cells_test failed at once without it).
TEST(FastDdsTransport, ParticipantsOfOneProcessOnSeveralDomainsGetDistinctIds) {
  DdsConfig shm_a = LiveTestConfig(kParticipantShm);
  DdsConfig shm_b = LiveTestConfig(kParticipantShm);
  shm_b.domain_id = TestDomain(1);
  DdsConfig udp_b = LiveTestConfig(kParticipantUdpLocalhost);
  udp_b.domain_id = TestDomain(2);
  {
    FastDdsTransport a(shm_a);
    std::unique_ptr<FastDdsTransport> b;
    ASSERT_NO_THROW(b = std::make_unique<FastDdsTransport>(shm_b)) << a.participant_id_note();
    EXPECT_NE(a.participant_id(), b->participant_id()) << b->participant_id_note();
  }
  {
    FastDdsTransport udp(udp_b);  // Fast DDS's own id (0 for a process' first participant)
    std::unique_ptr<FastDdsTransport> a;
    ASSERT_NO_THROW(a = std::make_unique<FastDdsTransport>(shm_a));
    EXPECT_NE(a->participant_id_note().find("ids skipped"), std::string::npos)
        << a->participant_id_note();
  }
}

TEST(FastDdsTransport, LosslessParticipantOfEveryProfileCreatesAndDelivers) {
  std::mt19937_64 rng(2024);
  for (const char* p : {kParticipantShm, kParticipantBoth}) {
    DdsConfig c = LiveTestConfig(p);
    MakeLossless(&c);  // replaces the profile's shared-memory descriptor by a copy
    FastDdsTransport t(c);
    ExpectLiveRoundTrip<msg::ArmStiffness>(t, rng, kProfileReplayLossless);
  }
}

// --ready-file's condition: a counted reader of a pipeline topic waits until it matched a
// writer; sensor inputs and uncounted readers are not waited for; a destroyed reader no longer.
TEST(FastDdsTransport, ReadersAwaitingAWriterAreCountedUntilTheyMatch) {
  DdsConfig c = LiveTestConfig(kParticipantShm);
  FastDdsTransport t(c);
  std::atomic<int32_t>& awaiting = t.state()->readers_awaiting_writer;
  EndpointOptions o;
  o.topic = "rt/tonus/arm/posture_ready_test";
  auto posture = t.CreateSubscriber<msg::ArmPosture>(o);
  EXPECT_EQ(awaiting.load(), 1);
  EndpointOptions sensor;
  sensor.topic = msg::kTopicImu;  // a sensor input: its writer waits for its readers itself
  auto imu = t.CreateSubscriber<msg::ImuSample>(sensor);
  EndpointOptions uncounted = o;
  uncounted.topic = "rt/tonus/arm/posture_ready_test_uncounted";
  uncounted.counted = false;
  auto quiet = t.CreateSubscriber<msg::ArmPosture>(uncounted);
  EXPECT_EQ(awaiting.load(), 1);
  {
    EndpointOptions other = o;
    other.topic = "rt/tonus/arm/stiffness_ready_test";
    auto never_matched = t.CreateSubscriber<msg::ArmStiffness>(other);
    EXPECT_EQ(awaiting.load(), 2);
  }
  EXPECT_EQ(awaiting.load(), 1);  // destroyed before it matched: not waited for any more
  auto pub = t.CreatePublisher<msg::ArmPosture>(o);
  for (int i = 0; i < 300 && awaiting.load() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(awaiting.load(), 0);
  pub.reset();  // unmatched again later: still wired once (the count never goes back up)
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(awaiting.load(), 0);
}

TEST(FastDdsTransport, SetupErrorsNameTheCulprit) {
  DdsConfig c = LiveTestConfig("no_such_participant");
  try {
    FastDdsTransport t(c);
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_participant"), std::string::npos) << e.what();
  }
  c.participant_profile = kParticipantShm;
  FastDdsTransport t(c);
  EndpointOptions o;
  o.profile = "no_such_profile";
  try {
    auto p = t.CreatePublisher<msg::EmgSample>(o);
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
  c.profiles_xml = "/nonexistent/profiles.xml";
  EXPECT_THROW(FastDdsTransport t2(c), std::runtime_error);
}

TEST(FastDdsTransport, EndpointsMayOutliveTransport) {
  DdsConfig c;
  c.domain_id = TestDomain(1);
  c.profiles_xml = kProfiles;
  c.participant_profile = kParticipantShm;
  std::unique_ptr<Subscriber<msg::ArmStiffness>> sub;
  std::unique_ptr<Publisher<msg::ArmStiffness>> pub;
  std::shared_ptr<TransportState> state;
  {
    FastDdsTransport t(c);
    sub = t.CreateSubscriber<msg::ArmStiffness>();
    pub = t.CreatePublisher<msg::ArmStiffness>();
    state = t.state();
  }  // the transport goes first: its participant stays until the endpoints are gone
  for (int i = 0; i < 500 && pub->matched() < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(pub->matched(), 1);
  const msg::ArmStiffness in = testing_msgs::StiffnessSample(7);
  ASSERT_TRUE(pub->Publish(in));
  msg::ArmStiffness out;
  bool got = false;
  for (int i = 0; i < 500 && !got; ++i) {
    got = sub->Take(&out);
    if (!got) state->activity().WaitFor(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(got);
  EXPECT_TRUE(in == out);
  sub.reset();  // reader first, then the writer: the participant goes with the last one
  pub.reset();
  EXPECT_EQ(state->counters().published, 1u);
}

// The fault injection of the late-joiner tests (fault_injection.hpp): bad values are named, a
// participant without UDP refuses the loss it cannot apply, and one with UDP creates and
// delivers (intra-process here: the loss itself is exercised by dds_lossless_late_joiners_lossy).
TEST(FaultInjection, JoinLossNamesBadValuesAndNeedsUdp) {
  try {
    testing::SetJoinLoss(1, 10);
    FAIL() << "every = 1 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("every = 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(testing::SetJoinLoss(10, -1), std::invalid_argument);
  EXPECT_EQ(testing::GetJoinLoss().within, 0);  // refused values change nothing

  testing::SetJoinLoss(2, 40);
  {
    DdsConfig c = LiveTestConfig(kParticipantShm);
    try {
      FastDdsTransport t(c);
      ADD_FAILURE() << "a join loss over shared memory only was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("needs a UDPv4 transport"), std::string::npos)
          << e.what();
    }
  }
  {
    DdsConfig c = LiveTestConfig(kParticipantUdpLocalhost);
    FastDdsTransport t(c);
    std::mt19937_64 rng(77);
    ExpectLiveRoundTrip<msg::ArmStiffness>(t, rng, kProfileReplayLossless);
  }
  testing::SetJoinLoss(2, 0);
}

}  // namespace
}  // namespace tonus::dds
