#pragma once
// What every Tonus service's main() shares: the standard flags, DDS configuration, logging,
// SIGINT/SIGTERM handling and error reporting. A service main is then:
//
//   int main(int argc, char** argv) {
//     MyConfig config; std::string calibration;                       // service-specific
//     return tonus::service::RunService(argc, argv, "stiffness", "what it does",
//         [&](CLI::App& app) { app.add_option("--calibration", calibration, "..."); },
//         [&](const tonus::service::ServiceContext& ctx) {
//           auto reader = ctx.OpenConfig();  // --config YAML, field-naming errors
//           ...; reader.Finish();
//           auto transport = ctx.MakeTransport();
//           MyNode node(config, *transport);
//           return node.Run(ctx.shutdown());   // returns when SIGINT/SIGTERM arrives
//         });
//   }
//
// Exit codes: 0 clean shutdown, 1 setup error (bad config, DDS failure: the message names the
// field or profile), 2 usage error (CLI11), 3 the node's loop ended with an error status, or
// under --lossless the middleware refused or dropped a sample (the counts are printed).

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/yaml_config.hpp"
#include "dds/config.hpp"
#include "dds/transport.hpp"
#include "services/common/status.hpp"

namespace tonus::service {

// Set by SIGINT/SIGTERM (async-signal-safe: a lock-free atomic only).
class ShutdownFlag {
 public:
  bool requested() const { return flag_->load(std::memory_order_relaxed); }
  void Request() { flag_->store(true, std::memory_order_relaxed); }
  explicit ShutdownFlag(std::atomic<bool>* flag) : flag_(flag) {}

 private:
  std::atomic<bool>* flag_;
};

struct ServiceFlags {
  std::string config_path;            // --config: the service's YAML (optional: defaults)
  int domain_id = -1;                 // --domain: overrides config/env; -1 = keep
  std::string profiles_xml;           // --profiles: Fast DDS QoS profiles XML
  std::string participant_profile;    // --participant-profile (default tonus_participant_shm)
  std::string transport = "profile";  // --transport profile|shm|udp|both
  std::string log_level = "info";     // --log-level
  std::string log_file;               // --log-file (default: stderr only)
  bool lossless = false;              // --lossless: every endpoint on tonus_replay_lossless with
                          // backpressure, for as-fast-as-possible replay without loss (spec §3)
  std::string ready_file;  // --ready-file: written (atomically) once the node runs and every
                           // reader of a pipeline topic has matched a writer (not the sensor
                           // inputs); only nodes that report node counts write it
  std::string secure_dir;  // --secure: DDS Security files (tonus-security init); "" = off
  std::string role;        // --role: whose files in secure_dir (default: the service's name)
  std::string cell;        // --cell: the cell whose topics this process uses (rt/<cell>/tonus/...);
                           // "" = the default names (docs/dds.md, "Cells")
  // --discovery-server ADDR[:PORT]: a client of that Fast DDS Discovery Server (overrides
  // TONUS_DISCOVERY_SERVER); "" = keep
  std::string discovery_server;
  double network_wait_s = -1.0;  // --network-wait S (dds.network_wait_s); < 0 = keep (10 s)
};

class ServiceContext {
 public:
  ServiceContext(std::string name, ServiceFlags flags, ShutdownFlag shutdown)
      : name_(std::move(name)), flags_(std::move(flags)), shutdown_(shutdown) {}
  const std::string& name() const { return name_; }
  const ServiceFlags& flags() const { return flags_; }
  ShutdownFlag shutdown() const { return shutdown_; }
  // The --config file, or an empty config (all defaults) when none was given.
  config::ConfigReader OpenConfig() const;
  // DDS configuration: defaults < environment (TONUS_DOMAIN_ID, ...) < flags.
  dds::DdsConfig MakeDdsConfig() const;
  // A live Fast DDS transport from MakeDdsConfig(). Throws naming domain, profile and file.
  // RunService prints its counters (published/failed/received/dropped/...) when run() returns.
  // The first one also carries the process' status topic (status.hpp): 1 Hz and on exit.
  std::unique_ptr<dds::Transport> MakeTransport() const;
  // Node-level counts for the status topic and the exit line: a node calls Set() as it works
  // (cheap: four relaxed stores). Stay "not reported" (-1) when nobody sets them.
  NodeCounts& node_counts() const { return *node_counts_; }
  StatusReporter* status() const { return status_->get(); }
  // State of the transports made so far (their counters outlive them).
  const std::vector<std::shared_ptr<dds::TransportState>>& transports() const {
    return *transports_;
  }
  // Endpoint options for a topic: the live default profile, or the lossless replay profile with
  // backpressure under --lossless, where a publisher also retries a refused write until
  // dds::kLosslessWriteDeadlineS after its first try (or SIGTERM) before giving it up (counted,
  // then exit 3). Every service creates its endpoints through this.
  template <class Msg>
  dds::EndpointOptions Endpoint(std::size_t queue_capacity = 256) const {
    dds::EndpointOptions options;
    options.queue_capacity = queue_capacity;
    if (flags_.lossless) {
      options.profile = dds::kProfileReplayLossless;
      options.overflow = dds::Overflow::kBackpressure;
      options.retry = LosslessRetry();
    }
    return options;
  }
  dds::RetryPolicy LosslessRetry() const;

 private:
  std::string name_;
  ServiceFlags flags_;
  ShutdownFlag shutdown_;
  std::shared_ptr<std::vector<std::shared_ptr<dds::TransportState>>> transports_ =
      std::make_shared<std::vector<std::shared_ptr<dds::TransportState>>>();
  std::shared_ptr<NodeCounts> node_counts_ = std::make_shared<NodeCounts>();
  std::shared_ptr<std::unique_ptr<StatusReporter>> status_ =
      std::make_shared<std::unique_ptr<StatusReporter>>();
};

// "dds: published N (failed F), received ..." of every transport ctx made; under --lossless
// a failed publish or a dropped sample is an error (the run lost data): returns false then.
bool ReportTransportCounters(const ServiceContext& ctx);
// The same for given transport states and node counts (RunService prints ctx's on exit).
bool ReportTransportCounters(const std::vector<std::shared_ptr<dds::TransportState>>& states,
                             const NodeCounts& node, bool lossless);
// True when no transport of `ctx` has a reader of a pipeline topic still without a writer.
bool EveryReaderWired(const ServiceContext& ctx);

// The QoS profiles file: $TONUS_DDS_PROFILES, else the shipped one (core/layout.hpp: the source
// tree's deploy/qos/ for a build-tree binary, <prefix>/etc/tonus/ for an installed one).
std::string DefaultProfilesPath();
// The directory of the shipped configs, calibration.yaml and damping_table.yaml (core/layout.hpp:
// deploy/config of the source tree, or <prefix>/etc/tonus when installed).
std::string ConfigDir();

// CLI11 checks for flags whose default is a "not set" sentinel (-1, 0): an explicit value
// outside the range is refused naming it and the bound ("--speed: 0 must be > 0"), instead of
// silently meaning "not set". Inclusive: value >= bound; otherwise value > bound.
CLI::Validator NumberAtLeast(double bound);
CLI::Validator NumberAbove(double bound);

using AddFlags = std::function<void(CLI::App&)>;
using Run = std::function<int(const ServiceContext&)>;
int RunService(int argc, char** argv, const std::string& name, const std::string& description,
               const AddFlags& add_flags, const Run& run);

// Logs the transport's pending middleware status events: incompatible QoS and queue overflow
// as warnings (they mean lost or unmatched data), everything else at debug. `who` prefixes the
// line. Never throws; returns how many events were drained.
std::size_t LogStatusEvents(dds::Transport& transport, const char* who);

// Monotonic and wall clocks as int64 ns (services stamp with the sensor's time, not these,
// except where a message originates: acquisition, the robot simulator).
int64_t SteadyNowNs();
int64_t SystemNowNs();

}  // namespace tonus::service
