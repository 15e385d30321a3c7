#pragma once
// The lossless max-speed part of `tonus-bench pipeline`: the pipeline started --lossless, the
// recording replayed --max-speed, and this process as an independent lossless subscriber of the
// five pipeline outputs (posture, coactivation, stiffness, impedance, admittance).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "tools/bench/pipeline_support.hpp"

namespace tonus::bench {

struct LosslessTopic {
  std::string topic;      // e.g. "rt/tonus/arm/posture"
  std::string producer;   // the service that publishes it
  uint64_t sent = 0;      // what the producer published (its last rt/tonus/status, on exit)
  uint64_t received = 0;  // what arrived here
};

struct LosslessFigures {
  std::vector<LosslessTopic> topics;  // the five outputs, upstream first
  uint64_t sent = 0, received = 0;    // totals over them
  uint64_t sensor_samples = 0;        // samples the replay sent (every sensor topic)
  double recording_s = 0.0;           // s of recording replayed
  double replay_s = 0.0;              // s, the replay's first sample -> its last one
  // s, the replay's first sample -> the last posture/coactivation/stiffness/impedance here (the
  // whole chain done; admittance runs on the retuner's clock and never stops)
  double chain_s = 0.0;
  // s of CPU each process used from the replay's start to the chain's end ("replay" and the
  // services), and their sum: what the run costs, whatever else the host was doing.
  std::vector<std::pair<std::string, double>> cpu_s;
  double cpu_total_s = 0.0;
  std::string load_average;  // /proc/loadavg when the chain was done (a shared host's load)
  double realtime_factor() const { return chain_s > 0 ? recording_s / chain_s : 0.0; }
  std::string Text() const;  // one line per topic and a total
};

// Runs it with the services' logs and the replay's summary in `dir`. Throws when a process fails
// (the message has its log).
LosslessFigures RunLosslessMaxSpeed(const PipelineArgs& args, const std::string& dir);

}  // namespace tonus::bench
