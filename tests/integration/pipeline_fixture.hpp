#pragma once
// A whole Tonus pipeline on a private DDS domain for one test: the services, an independent
// subscriber (tonus-monitor, writing CSV), optionally a Cyclone DDS subscriber, and a replay.

#include <memory>
#include <string>
#include <vector>

#include "core/csv.hpp"
#include "tools/launch/process.hpp"

namespace tonus::testing {

struct PipelineOptions {
  int domain = 80;
  bool lossless = true;                  // every endpoint reliable keep-all, replay at max speed
  std::string participant_profile = "tonus_participant_shm";
  std::vector<std::string> services = {"calibration", "posture", "coactivation",
                                       "stiffness",   "damping", "retuner"};
  std::string recording = std::string(TONUS_SOURCE_DIR) + "/replay/data/session-p5p7";
  bool with_cyclone = false;  // also start tests/cyclone_tap (needs a UDP participant profile)
  double replay_speed = 0.0;  // 0 = --max-speed
};

class PipelineRun {
 public:
  PipelineRun(const std::string& name, const PipelineOptions& options);
  ~PipelineRun();

  // Starts the replay and waits for it and for the subscribers to drain. Returns its exit code.
  int Replay(const std::vector<std::string>& extra_args = {});
  // Non-blocking form: StartReplay, then WaitReplay (exit code, -1 on timeout).
  void StartReplay(const std::vector<std::string>& extra_args = {});
  int WaitReplay(std::chrono::seconds timeout = std::chrono::seconds(240));
  // Stops the subscribers (the monitor writes its CSV on exit).
  void StopSubscribers();
  launch::ChildProcess* Service(const std::string& name);
  std::vector<std::string> ServiceArgs(const std::string& name) const;
  void StartService(const std::string& name);

  const std::string& dir() const { return dir_; }
  std::string MonitorCsv(const std::string& topic) const { return dir_ + "/monitor/" + topic + ".csv"; }
  std::string ReplaySummary() const { return dir_ + "/replay_summary.yaml"; }
  std::string Logs() const;  // every process' log, for failure messages
  const PipelineOptions& options() const { return options_; }

 private:
  std::string dir_;
  PipelineOptions options_;
  std::vector<std::pair<std::string, std::unique_ptr<launch::ChildProcess>>> services_;
  std::unique_ptr<launch::ChildProcess> monitor_, cyclone_;
  std::unique_ptr<launch::ChildProcess> replay_;
};

std::vector<std::string> CommonArgs(const PipelineOptions& options);

}  // namespace tonus::testing
