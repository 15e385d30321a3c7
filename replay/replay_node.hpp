#pragma once
// tonus-replay's node: publishes a loaded Recording on its topics with the recorded stamps, in
// stamp order across files, paced in real time (x speed) or as fast as the subscribers take it,
// over a window and a number of loops (replay_plan.hpp). Spec §1, §5; docs/replay.md.
//
// Endpoints: one publisher per recorded topic, with the live profile of the topic or, when the
// endpoint options name tonus_replay_lossless (--lossless, forced by --max-speed), the reliable
// keep-all lossless profile: a full reader history then blocks Publish() (backpressure) and the
// node retries until the sample is taken, so nothing is dropped.

#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dds/transport.hpp"
#include "replay/recording_source.hpp"
#include "replay/replay_plan.hpp"
#include "services/common/service.hpp"

namespace tonus::replay {

struct TopicCounts {
  std::string topic;          // DDS topic name
  std::string type;           // ROS 2 type name
  std::string profile;        // QoS profile of the publisher
  std::size_t loaded = 0;     // samples in the recording
  std::size_t in_window = 0;  // samples per loop in the window
  std::size_t skipped = 0;    // corrupt rows / undecodable messages of the recording
  uint64_t sent = 0;          // samples published
  std::array<uint64_t, 2> sent_by_armband{};  // EMG/IMU: published of armband 0 (upper arm)
                                              // and 1 (forearm)
  uint64_t failed = 0;      // samples the middleware refused (not lossless: not retried)
  uint64_t retries = 0;     // refused publishes retried (lossless: a reader stalled > 60 s)
  int32_t matched = 0;      // matched readers at the end
  int32_t max_matched = 0;  // most matched readers seen while sending
};

struct ReplaySummary {
  std::string source;
  std::string mode;              // "real_time" or "max_speed"
  double speed = 1.0;            // [1], real time only
  double window_start_s = 0.0;   // s after the first stamp
  double window_end_s = 0.0;     // s after the first stamp (exclusive)
  double period_s = 0.0;         // s, stamp shift per loop
  int64_t loops_started = 0;     // passes begun (the last may be partial when interrupted)
  bool interrupted = false;      // SIGINT/SIGTERM before the end
  bool all_acknowledged = true;  // every reliable reader acknowledged everything at the end
  double wall_s = 0.0;           // s from the first sample to the last
  int64_t start_steady_ns = 0;   // ns, steady clock (CLOCK_MONOTONIC, host-wide) when the first
                                 // sample went out: other processes on the host time against it
  double recording_s = 0.0;      // s of recording time replayed: the last sent sample's stamp
                                 // (loop shift included) - window start
  uint64_t sent = 0;             // all topics
  std::size_t skipped = 0;       // all topics
  std::vector<TopicCounts> topics;
  std::vector<std::string> issues;  // "<file>:<line>: field ...: problem" (first 100)
  std::size_t issue_count = 0;      // all issues (kept + dropped)
};

// Small YAML of the summary (the tests read it): see docs/replay.md.
std::string SummaryToYaml(const ReplaySummary& summary);
// One line per topic, for the end of a run.
std::string SummaryToText(const ReplaySummary& summary);

// A one-line progress bar on a terminal (stderr); silent when disabled.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled, std::FILE* out = stderr) : enabled_(enabled), out_(out) {}
  // fraction of the current loop in [0, 1]; at most 10 redraws per second.
  void Update(double fraction, int64_t loop, int loops, double recording_s, uint64_t sent);
  void Finish();

 private:
  bool enabled_;
  std::FILE* out_;
  int64_t last_draw_ns_ = 0;
  bool drawn_ = false;
};

class ReplayNode {
 public:
  // `endpoint`: options from ServiceContext::Endpoint (profile "" = the topic's live profile,
  // or tonus_replay_lossless); the topic of each publisher comes from the recording. Throws
  // (invalid config, DDS errors naming topic and profile).
  ReplayNode(const ReplayConfig& config, const Recording& recording, dds::Transport& transport,
             const dds::EndpointOptions& endpoint);
  ~ReplayNode();

  // The worker: waits for subscribers (config.wait_subscribers), publishes the plan paced by the
  // mode, waits for acknowledgements. Returns 0 when something was replayed to a subscriber, 1
  // when the subscribers did not match in time or no topic ever had one (sent into nothing),
  // 3 when the window holds no sample or a sample was refused. Never throws.
  int Run(service::ShutdownFlag shutdown);

  // Synchronous, for tests (InMemoryTransport): publishes up to `max` samples of the plan back to
  // back, no pacing, no waiting; returns how many. Call repeatedly until it returns 0.
  std::size_t PublishPending(std::size_t max = static_cast<std::size_t>(-1));

  // Each topic has at least n matched readers.
  bool AllMatched(int n, std::string* missing) const;

  void set_progress(bool enabled) { progress_enabled_ = enabled; }
  const ReplayPlan& plan() const { return plan_; }
  ReplaySummary summary() const;

  class StreamPublisher;

 private:
  bool PublishStep(const ReplayPlan::Step& step, const service::ShutdownFlag* shutdown);
  void PollEvents();

  ReplayConfig config_;
  const Recording& recording_;
  dds::Transport& transport_;
  ReplayPlan plan_;
  bool lossless_ = false;
  bool progress_enabled_ = false;
  std::vector<std::unique_ptr<StreamPublisher>> publishers_;  // index = stream
  std::vector<TopicCounts> counts_;
  uint64_t next_ = 0;              // next step of the plan
  int64_t restamp_offset_ns_ = 0;  // ns added to every stamp (ReplayConfig::restamp)
  int64_t loops_started_ = 0;
  bool interrupted_ = false;
  bool all_acknowledged_ = true;
  double wall_s_ = 0.0;
  int64_t start_steady_ns_ = 0;
  int64_t last_offset_ns_ = -1;  // offset of the last sample sent
  int64_t last_warn_ns_ = 0;
};

}  // namespace tonus::replay
