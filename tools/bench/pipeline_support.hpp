#pragma once
// What the pipeline benchmarks share: the services started on a private domain from the shipped
// binaries and configs, the replay's command line, the benchmark's own DDS configuration.

#include <sys/types.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "dds/config.hpp"
#include "dds/domain_lease.hpp"
#include "tools/launch/process.hpp"

namespace tonus::bench {

// The bundled recording (replay/data/session-p5p7, or its installed copy).
std::string BundledRecording();

struct PipelineArgs {
  int domain = -1;  // -1: TONUS_DOMAIN_ID, else a free id leased on this host
  std::string recording = BundledRecording();  // Myo CSV session directory
  std::string participant_profile = "tonus_participant_shm";
  double speed = 1.0;       // replay speed of the latency run
  int ping_samples = 2000;  // bare DDS round trips
  std::string cell;         // --cell of every process (docs/dds.md, "Cells"); "" = default cell
};

// --domain, --recording and --participant-profile of a pipeline benchmark, into `args`.
void AddPipelineOptions(CLI::App* app, PipelineArgs* args);
// The domain a benchmark runs on: `requested` when >= 0, else TONUS_DOMAIN_ID when set, else a
// free id leased on this host into `lease` (held by the caller while the benchmark runs).
int ResolveDomain(int requested, dds::DomainLease* lease);

// The Tonus binaries beside this one (build/bin, or <prefix>/bin when installed).
std::string ShippedBin(const std::string& name);

// calibration, posture, coactivation, stiffness, damping, retuner.
class Pipeline {
 public:
  // Starts every service (lossless: with --lossless) with --ready-file, and returns only when
  // every wired service has matched a writer on each of its pipeline readers (docs/dds.md,
  // "Wired before data"; 90 s at most, then throws naming the services still waiting), so no
  // first sample is lost between the services and runs in both modes start alike.
  // mode: "" = each service's config (shipped: replay), else replay|live for the services that
  // pair streams (posture, stiffness, damping, retuner: services/common/pairing_mode.hpp).
  Pipeline(const PipelineArgs& args, bool lossless, const std::string& dir,
           const std::string& mode = "");
  // Stops what is still running, downstream first.
  ~Pipeline();
  // Stops one service (SIGTERM); returns its exit code. Unknown name: throws.
  int Stop(const std::string& name);
  // Service names, upstream first.
  static const std::vector<std::string>& Names();
  // Process id of a running service (-1 when it is not running).
  pid_t Pid(const std::string& name);

 private:
  std::vector<std::pair<std::string, std::unique_ptr<launch::ChildProcess>>> processes_;
};

// CPU time and memory of a running process from /proc (Linux).
struct ProcStats {
  bool ok = false;       // false: the process is gone (or /proc unreadable)
  double cpu_s = 0.0;    // s, user + system CPU time so far (/proc/<pid>/stat utime + stime)
  double rss_mb = 0.0;   // MB (2^20 bytes), resident set now (VmRSS of /proc/<pid>/status)
  double peak_mb = 0.0;  // MB, the largest resident set so far (VmHWM)
};
ProcStats ReadProcStats(pid_t pid);
// s of CPU (user + system) a running process used so far; -1 when it is gone (/proc/PID/stat).
double CpuSeconds(pid_t pid);

// tonus-replay on the recording, domain, participant profile and cell of `args`.
std::vector<std::string> ReplayArgs(const PipelineArgs& args);
// The benchmark's own participant (an independent subscriber).
dds::DdsConfig BenchDdsConfig(const PipelineArgs& args);

}  // namespace tonus::bench
