#pragma once
// A whole Tonus pipeline on a private DDS domain for one test: the services, an independent
// subscriber (tonus-monitor, writing CSV), optionally a Cyclone DDS subscriber, and a replay.
// Domains come from the host-wide lease (dds/domain_lease.hpp) and the files go to a fresh
// directory under $TMPDIR, removed when the test passed. Synchronisation is by events: the run
// starts the replay only once the monitor (and the Cyclone tap) report a matched writer on
// every topic, and the replay itself waits for its subscribers. At teardown every process that
// the test did not kill on purpose must exit 0 (a non-zero exit, a crash or a hang fails it).

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/csv.hpp"
#include "dds/transport.hpp"
#include "messages/messages.hpp"
#include "tools/launch/process.hpp"

namespace tonus::testing {

struct PipelineOptions {
  int domain = -1;       // -1 = a domain leased for this run (dds::TestDomain)
  bool lossless = true;  // every endpoint reliable keep-all, replay at max speed
  std::string participant_profile = "tonus_participant_shm";
  std::vector<std::string> services = {"calibration", "posture", "coactivation",
                                       "stiffness",   "damping", "retuner"};
  std::string recording = std::string(TONUS_SOURCE_DIR) + "/replay/data/session-p5p7";
  bool with_cyclone = false;  // also start tests/cyclone_tap (needs a UDP participant profile)
  double replay_speed = 0.0;  // 0 = --max-speed
  // Readers each replayed topic must have matched before the replay sends (--wait-subscribers):
  // the service reading it, plus one per extra sensor reader the test starts (e.g. tonus-viz,
  // which reads every topic: waiting for one let the replay start before posture had matched).
  int wait_subscribers = 1;
  // replay|live: --mode of posture, stiffness, damping and the retuner; "" = their configs'.
  std::string mode;
  // Also without lossless: start the replay only once every service's readers have matched
  // (their --ready-file), so nothing is lost to discovery between the services.
  bool wait_wired = false;
  // DDS Security: a `tonus-security init` directory; every process (and the test's own status
  // subscriber, as role monitor) runs with --secure DIR in its own role. "" = unsecured.
  std::string secure_dir;
  // --cell of every process (and of the test's own status subscriber); "" = the default names.
  std::string cell;
  // Several hosts (multihost_test.cpp): the network namespace each process runs in ("replay",
  // "monitor" or a service name; missing = the test's own), and where the test's own status
  // subscriber is created ("" = the test's namespace).
  std::map<std::string, std::string> netns;
  std::string status_netns;
  std::string transport;         // --transport of every process ("" = the profile's)
  std::string discovery_server;  // --discovery-server ADDR[:PORT] of every process ("" = none)
};

class PipelineRun {
 public:
  PipelineRun(const std::string& name, const PipelineOptions& options);
  // Stops everything (if Finish() was not called) and removes dir() unless a test failed.
  ~PipelineRun();

  // Starts the replay and waits for it and for the subscribers to drain. Returns its exit code.
  int Replay(const std::vector<std::string>& extra_args = {});
  // Non-blocking form: StartReplay, then WaitReplay (exit code, -1 on timeout).
  void StartReplay(const std::vector<std::string>& extra_args = {});
  int WaitReplay(std::chrono::seconds timeout = std::chrono::seconds(240));
  // Stops the subscribers once they hold everything the pipeline published (the counts the
  // services print at exit are not needed: the monitor stops when nothing new arrived for
  // `quiet`), then writes its CSV. Returns the monitor's exit code.
  int StopSubscribers();
  // Stops every process still running and returns "name: exit code" of each one that did not
  // exit 0 (killed-on-purpose processes are skipped); empty = all clean.
  std::vector<std::string> Finish();
  bool finished() const { return finished_; }
  launch::ChildProcess* Service(const std::string& name);
  launch::ChildProcess* Monitor() { return monitor_.get(); }
  launch::ChildProcess* ReplayProcess() { return replay_.get(); }
  std::vector<std::string> ServiceArgs(const std::string& name) const;
  void StartService(const std::string& name);

  int domain() const { return options_.domain; }
  const std::string& dir() const { return dir_; }
  std::string MonitorCsv(const std::string& topic) const {
    return dir_ + "/monitor/" + topic + ".csv";
  }
  std::string ReplaySummary() const { return dir_ + "/replay_summary.yaml"; }
  std::string Logs() const;  // every process' log, for failure messages
  const PipelineOptions& options() const { return options_; }
  // rt/tonus/status as it arrived at the test's own subscriber (started before every process),
  // drained by Finish() and by this call. `exiting` only: the last status of each process.
  std::vector<msg::ProcessStatus> Statuses(bool exiting_only);
  // Exit code of a process stopped (or waited for) so far: "monitor", "replay", a service name.
  int ExitCode(const std::string& name) const {
    const auto it = exit_codes_.find(name);
    return it == exit_codes_.end() ? -1000 : it->second;
  }

 private:
  void WaitForFile(const std::string& path, const std::string& who);
  std::string dir_;
  PipelineOptions options_;
  std::vector<std::pair<std::string, std::unique_ptr<launch::ChildProcess>>> services_;
  std::unique_ptr<launch::ChildProcess> monitor_, cyclone_;
  std::unique_ptr<launch::ChildProcess> replay_;
  std::map<std::string, int> exit_codes_;  // processes stopped so far
  std::unique_ptr<dds::Transport> status_transport_;
  std::unique_ptr<dds::Subscriber<msg::ProcessStatus>> status_sub_;
  std::vector<msg::ProcessStatus> statuses_;
  bool finished_ = false;
};

std::vector<std::string> CommonArgs(const PipelineOptions& options);
// The data rows of a monitor CSV (docs/monitor.md) without its third column, the arrival time
// (this run's clock): what two runs of the same recording must agree on, in file order.
std::vector<std::string> MonitorRowsWithoutArrival(const std::string& csv);
// Lines in a file (a monitor CSV: the header and one line per sample).
std::size_t Lines(const std::string& path);
// argv run in the network namespace `netns` (`ip netns exec NETNS ...`: the pid stays the
// program's), unchanged when netns is "".
std::vector<std::string> InNetns(const std::string& netns, std::vector<std::string> argv);

}  // namespace tonus::testing
