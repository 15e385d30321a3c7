// tonus-coactivation at live QoS (no --lossless; the shipped config, MVC window [3, 5] s): real
// EMG sent at 200 Hz in real time for 6.5 s must come out as one coactivation message per sample,
// every one arriving at an independent live-profile subscriber. Before issue 8 the service held
// the window's 1000 samples and released them at once, which the reliable keep-last-10 estimate
// profile could not carry (demo: 3974 of 4701 arrived).
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <thread>
#include <vector>

#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "emg/myo_readings.hpp"
#include "messages/messages.hpp"
#include "tools/launch/process.hpp"

namespace tonus {
namespace {

constexpr int64_t kPeriodNs = 5'000'000;  // 200 Hz
constexpr std::size_t kSamples = 1300;    // 6.5 s: the window, then 1.5 s of valid output

TEST(LiveBurst, CoactivationLosesNothingAfterTheMvcWindow) {
  const std::string src = TONUS_SOURCE_DIR;
  const emg::MyoRecording rec =
      emg::ReadMyoReadings(src + "/deploy/data/myo-readings/right-10000-1/7.txt");
  ASSERT_GE(rec.samples.size(), kSamples + 368);
  const int domain = dds::TestDomain(0);
  const std::string dir = launch::MakeTempDir("live_burst");
  dds::DdsConfig config;
  config.domain_id = domain;
  config.profiles_xml = src + "/deploy/qos/tonus_profiles.xml";
  config.participant_profile = "tonus_participant_shm";
  config.participant_name = "tonus_test_live_burst";
  dds::FastDdsTransport transport(config);
  dds::EndpointOptions big;  // live profiles (the defaults); our queue is not the question
  big.queue_capacity = 8192;
  auto out = transport.CreateSubscriber<msg::Coactivation>(big);
  auto status = transport.CreateSubscriber<msg::ProcessStatus>(big);
  auto emg = transport.CreatePublisher<msg::EmgSample>();

  launch::ChildProcess service(
      {launch::Bin("tonus-coactivation"), "--domain", std::to_string(domain),
       "--participant-profile", "tonus_participant_shm", "--config",
       src + "/deploy/config/coactivation.yaml"},
      dir + "/coactivation.log");
  ASSERT_TRUE(launch::WaitUntil(
      [&] {
        return !service.Running() || (emg->matched() > 0 && out->status().matched_writers > 0);
      },
      std::chrono::seconds(60)))
      << service.Log();
  ASSERT_TRUE(service.Running()) << service.Log();

  // Real time: the sensor's own pace (not a synchronisation).
  const int64_t start_ns = 1'700'000'000'000'000'000;
  auto next = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < kSamples; ++i) {
    msg::EmgSample s;
    s.stamp_ns = s.source_stamp_ns = start_ns + static_cast<int64_t>(i) * kPeriodNs;
    s.seq = static_cast<uint32_t>(i);
    s.emg = rec.samples[368 + i];  // rest, then a fist from 3 s (as the unit test)
    ASSERT_TRUE(emg->Publish(s));
    next += std::chrono::nanoseconds(kPeriodNs);
    std::this_thread::sleep_until(next);
  }
  std::vector<msg::Coactivation> got;
  auto drain = [&] { out->Drain([&](const msg::Coactivation& m) { got.push_back(m); }); };
  // The event awaited is the messages themselves (bounded: a lossy run never gets them all).
  launch::WaitUntil(
      [&] {
        drain();
        return got.size() >= kSamples;
      },
      std::chrono::seconds(20));
  EXPECT_EQ(service.Stop(), 0) << service.Log();
  drain();
  // The service's last status: what it received and published (transport counts).
  msg::ProcessStatus last{};
  bool have_last = false;
  launch::WaitUntil(
      [&] {
        status->Drain([&](const msg::ProcessStatus& st) {
          if (st.exiting && st.process.Str() == "coactivation") {
            last = st;
            have_last = true;
          }
        });
        return have_last;
      },
      std::chrono::seconds(10));
  ASSERT_TRUE(have_last);
  // EMG is best effort (tonus_sensor_emg): on a heavily loaded host the service may miss some
  // (seen once at load 20 on 2 cores); the claim under test is the reliable output.
  EXPECT_GE(last.received, kSamples * 9 / 10);
  EXPECT_EQ(last.published, last.received);
  EXPECT_EQ(last.publish_failed, 0u);
  ASSERT_EQ(got.size(), last.published);  // the point: nothing lost between the processes
  std::size_t valid = 0;
  const int64_t window_end_ns = start_ns + 1000 * kPeriodNs;  // mvc.end_s = 5 s
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ((got[i].stamp_ns - start_ns) % kPeriodNs, 0) << i;
    if (i > 0) {
      ASSERT_GT(got[i].stamp_ns, got[i - 1].stamp_ns) << i;  // each stamp once, in order
    }
    if (got[i].stamp_ns <= window_end_ns) {
      ASSERT_FALSE(got[i].valid) << i;  // uncalibrated
    }
    valid += got[i].valid ? 1 : 0;
  }
  // Warm filters: valid from the first sample after the window (when nothing was missed).
  if (last.received == kSamples) {
    EXPECT_EQ(valid, kSamples - 1001);
  }
  EXPECT_GT(valid, 0u);
  if (!::testing::Test::HasFailure()) launch::RemoveTree(dir);
}

}  // namespace
}  // namespace tonus
