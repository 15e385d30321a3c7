// Bare one-hop latency of the middleware layer: ping -> pong -> ping round trips between two
// processes on one host over the same transport and QoS profile as the pipeline, through the
// full tonus_dds path (listener -> bounded queue -> worker -> Publish). `tonus-bench pipeline`
// calls RunPingWithPongProcess(); tonus-dds-ping is the command-line form.
#pragma once

#include <atomic>
#include <string>

#include "dds/config.hpp"

namespace tonus::dds {

inline constexpr char kTopicPing[] = "rt/tonus/bench/ping";
inline constexpr char kTopicPong[] = "rt/tonus/bench/pong";

struct PingOptions {
  DdsConfig dds;                           // domain, profiles XML, participant profile (transport)
  std::string profile = "tonus_estimate";  // QoS profile of both topics
  int samples = 1000;                      // measured round trips, >= 1
  int warmup = 50;                         // round trips discarded first, >= 0
  double period_ms = 1.0;                  // ms between pings; 0 = next ping right after a pong
  double reply_timeout_s = 1.0;            // s; a ping unanswered this long counts as lost, > 0
  double match_timeout_s = 10.0;           // s to wait for the peer to match, > 0
  bool IsValid(std::string* why) const;
};

struct PingResult {
  int sent = 0;      // measured pings sent
  int received = 0;  // pongs received for them
  int lost = 0;      // pings without a pong within reply_timeout_s
  double min_us = 0, p50_us = 0, p90_us = 0, p99_us = 0, max_us = 0, mean_us = 0;  // round trip
  std::string Summary() const;  // one line: counts, p50/p99 round trip and one-way (RTT/2), us
};

// The ping side; needs a pong peer (RunPong) on the same domain. Throws std::runtime_error on
// setup errors and when no peer matches within match_timeout_s.
PingResult RunPing(const PingOptions& options);

// The pong side: echoes every ping until *stop becomes true.
void RunPong(const PingOptions& options, const std::atomic<bool>& stop);

// Starts `pong_executable --role pong ...` (tonus-dds-ping) as a child process with the same
// options, runs the ping side, then stops the child (SIGTERM).
PingResult RunPingWithPongProcess(const PingOptions& options, const std::string& pong_executable);

}  // namespace tonus::dds
