#include "services/common/service.hpp"

#include <signal.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <thread>

#include "core/csv.hpp"
#include "core/layout.hpp"
#include "core/version.hpp"
#include "dds/fastdds_transport.hpp"
#include "dds/network_interfaces.hpp"
#include "messages/cell.hpp"

namespace tonus::service {
namespace {

std::atomic<bool> g_shutdown{false};
static_assert(std::atomic<bool>::is_always_lock_free, "signal handler needs a lock-free flag");

extern "C" void OnSignal(int) { g_shutdown.store(true, std::memory_order_relaxed); }

void InstallSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

}  // namespace

std::string ConfigDir() { return core::Shipped().config_dir; }

std::string DefaultProfilesPath() {
  if (const char* env = std::getenv("TONUS_DDS_PROFILES"); env && *env) return env;
  return core::Shipped().profiles_xml;
}

config::ConfigReader ServiceContext::OpenConfig() const {
  if (flags_.config_path.empty()) return config::ConfigReader::FromText("{}", name_ + " defaults");
  return config::ConfigReader::FromFile(flags_.config_path);
}

dds::DdsConfig ServiceContext::MakeDdsConfig() const {
  dds::DdsConfig config;
  config.profiles_xml = DefaultProfilesPath();
  config.participant_name = "tonus_" + name_;
  config.security_role = name_;
  dds::ApplyEnvironment(&config);  // TONUS_SECURITY_DIR too (systemd: deploy/systemd/tonus.env)
  if (!flags_.secure_dir.empty()) config.security_dir = flags_.secure_dir;
  if (!flags_.role.empty()) config.security_role = flags_.role;
  if (!flags_.discovery_server.empty()) config.discovery_server = flags_.discovery_server;
  if (flags_.network_wait_s >= 0.0) config.network_wait_s = flags_.network_wait_s;
  if (flags_.domain_id >= 0) config.domain_id = flags_.domain_id;
  if (!flags_.profiles_xml.empty()) config.profiles_xml = flags_.profiles_xml;
  if (!flags_.participant_profile.empty()) config.participant_profile = flags_.participant_profile;
  if (flags_.transport != "profile") config.transport = dds::ParseTransportKind(flags_.transport);
  if (!flags_.cell.empty()) {
    config.cell = flags_.cell;  // every endpoint's topic gets the namespace (dds/transport.hpp)
    config.participant_name += "_" + flags_.cell;
  }
  // The server is reached over UDP: the default shared-memory profile could never reach it.
  if (!config.discovery_server.empty() && config.transport == dds::TransportKind::kProfile)
    config.transport = dds::TransportKind::kUdp;
  // Lossless: a subscriber stalled for seconds must hold the writers back, not be dropped when
  // the 3 s discovery lease of the profiles expires, nor have its shared-memory ports given up
  // by Fast DDS's 1 s watchdog (docs/dds.md, "Stalled subscribers").
  if (flags_.lossless) dds::MakeLossless(&config);
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument("dds: " + why);
  return config;
}

std::unique_ptr<dds::Transport> ServiceContext::MakeTransport() const {
  const dds::DdsConfig config = MakeDdsConfig();
  spdlog::info("dds: domain {} participant profile '{}' from {}", config.domain_id,
               config.participant_profile, config.profiles_xml);
  if (!config.discovery_server.empty())
    spdlog::info("dds: discovery through the server at {} (client, server id {})",
                 config.discovery_server, config.discovery_server_id);
  if (!config.security_dir.empty())
    spdlog::info("dds: secured as role '{}' ({}/{}/)", config.security_role, config.security_dir,
                 config.security_role);
  auto transport = std::make_unique<dds::FastDdsTransport>(config);
  spdlog::info("dds: {}", transport->participant_id_note());
  // What Fast DDS announces to other hosts is read from these, once, at creation.
  if (config.transport != dds::TransportKind::kShm &&
      (!config.discovery_server.empty() || config.transport != dds::TransportKind::kProfile))
    spdlog::info(
        "dds: IPv4 interfaces at start: {}{}", dds::Describe(dds::Ipv4Interfaces()),
        transport->network_waited_s() > 0.0
            ? fmt::format(" (waited {:.2f} s for one to be up)", transport->network_waited_s())
            : std::string());
  transports_->push_back(transport->state());
  if (!*status_)
    *status_ = std::make_unique<StatusReporter>(name_, *transport, *transports_, node_counts_);
  return transport;
}

bool EveryReaderWired(const ServiceContext& ctx) {
  for (const auto& state : ctx.transports())
    if (state->readers_awaiting_writer.load() > 0) return false;
  return true;
}

dds::RetryPolicy ServiceContext::LosslessRetry() const {
  dds::RetryPolicy retry;
  retry.give_up_after =
      std::chrono::nanoseconds(static_cast<int64_t>(dds::kLosslessWriteDeadlineS * 1e9));
  retry.stop = [shutdown = shutdown_] { return shutdown.requested(); };
  return retry;
}

bool ReportTransportCounters(const ServiceContext& ctx) {
  return ReportTransportCounters(ctx.transports(), ctx.node_counts(), ctx.flags().lossless);
}

bool ReportTransportCounters(const std::vector<std::shared_ptr<dds::TransportState>>& states,
                             const NodeCounts& node, bool lossless) {
  bool clean = true;
  if (node.reported()) {
    msg::ProcessStatus s;
    node.CopyTo(&s);
    spdlog::info("node: inputs {}, outputs {} ({} invalid), failures {}", s.inputs, s.outputs,
                 s.invalid, s.failures);
  }
  for (const auto& state : states) {
    const dds::TransportCounters c = state->counters();
    const bool lost = c.publish_failed > 0 || c.dropped > 0 || c.listener_errors > 0;
    if (lost && lossless) {
      clean = false;
      spdlog::error("dds: {} -- samples LOST in a lossless run", c.ToString());
    } else if (lost || c.sample_lost > 0 || c.events_dropped > 0) {
      spdlog::warn("dds: {}", c.ToString());
    } else {
      spdlog::info("dds: {}", c.ToString());
    }
  }
  return clean;
}

namespace {
CLI::Validator NumberBound(double bound, bool inclusive) {
  const std::string rule = std::string(inclusive ? ">= " : "> ") + CLI::detail::to_string(bound);
  return CLI::Validator(
      [bound, inclusive, rule](std::string& text) -> std::string {
        double value = 0.0;
        try {
          std::size_t used = 0;
          value = std::stod(text, &used);
          if (used != text.size()) return text + " is not a number";
        } catch (const std::exception&) {
          return text + " is not a number";
        }
        if (inclusive ? value >= bound : value > bound) return "";
        return text + " must be " + rule;
      },
      rule);
}
}  // namespace

CLI::Validator NumberAtLeast(double bound) { return NumberBound(bound, true); }
CLI::Validator NumberAbove(double bound) { return NumberBound(bound, false); }

int RunService(int argc, char** argv, const std::string& name, const std::string& description,
               const AddFlags& add_flags, const Run& run) {
  CLI::App app{description, "tonus-" + name};
  app.set_version_flag("--version", core::VersionLine("tonus-" + name),
                       "print the version and the git revision built from, and exit");
  ServiceFlags flags;
  app.add_option("--config", flags.config_path, "service configuration YAML (default: built-in)")
      ->check(CLI::ExistingFile);
  app.add_option("--domain", flags.domain_id,
                 "DDS domain id 0..232 (overrides TONUS_DOMAIN_ID; default: that, else 0)")
      ->check(
          CLI::Validator([](std::string& text) { return dds::CheckDomainIdText(text); }, "0..232"));
  app.add_option("--profiles", flags.profiles_xml,
                 "Fast DDS QoS profiles XML (default: " + DefaultProfilesPath() + ")");
  app.add_option("--participant-profile", flags.participant_profile,
                 "participant profile (default: "
                 "tonus_participant_shm): tonus_participant_shm (one host), "
                 "tonus_participant_udp (across hosts), tonus_participant_udp_localhost (one "
                 "host over UDP loopback: Cyclone DDS / ROS 2 peers), tonus_participant_shm_udp");
  app.add_option("--transport", flags.transport, "override the profile's transports")
      ->check(CLI::IsMember({"profile", "shm", "udp", "both"}))
      ->capture_default_str();
  app.add_option("--log-level", flags.log_level, "trace|debug|info|warn|error|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  app.add_option("--log-file", flags.log_file, "also log to this file");
  app.add_option("--ready-file", flags.ready_file,
                 "write this file once the node runs and each of its readers of a pipeline "
                 "topic has matched a writer (tonus-pipeline waits for it under --lossless)");
  app.add_flag("--lossless", flags.lossless,
               "reliable keep-all endpoints with backpressure (as-fast-as-possible replay)");
  app.add_option("--secure", flags.secure_dir,
                 "DDS Security: authenticate, check permissions and encrypt with the files of "
                 "DIR/<role>/ written by tonus-security init (docs/security.md; overrides "
                 "TONUS_SECURITY_DIR; default: off)")
      ->type_name("DIR");  // a missing DIR/<role>/ file is a setup error naming it (exit 1)
  app.add_option("--role", flags.role,
                 "security role whose files --secure reads (default: " + name +
                     "; e.g. observer for a read-only monitor)")
      ->type_name("ROLE");
  app.add_option("--cell", flags.cell,
                 "operator/robot cell: every topic in the namespace rt/ID/tonus/... (ROS 2: "
                 "/ID/tonus/...), so several pipelines share one domain (docs/dds.md, Cells; "
                 "default: none, the names rt/tonus/...)")
      ->type_name("ID")
      ->check(CLI::Validator([](std::string& text) { return msg::CheckCellId(text); }, "ID"));
  app.add_option("--discovery-server", flags.discovery_server,
                 "discover peers through the Fast DDS Discovery Server at ADDR[:PORT] (IPv4, "
                 "port default 11811; `fastdds discovery -i 0 -l ADDR -p PORT`) instead of "
                 "multicast; the transport is then udp unless --transport says both (overrides "
                 "TONUS_DISCOVERY_SERVER; default: simple discovery)")
      ->type_name("ADDR[:PORT]")
      ->check(CLI::Validator(
          [](std::string& text) {
            const std::string error = dds::ParseDiscoveryServer(text, nullptr);
            return error.empty() ? error : "--discovery-server " + error;
          },
          "ADDR[:PORT]"));
  app.add_option("--network-wait", flags.network_wait_s,
                 "s, 0..600: with a --discovery-server on another host, how long to wait at start "
                 "for a network interface that is up before refusing to start (Fast DDS reads the "
                 "interfaces once; created on loopback alone, the participant would stay "
                 "unreachable) (default: 10)")
      ->type_name("S")
      ->check(CLI::Range(0.0, 600.0));
  if (add_flags) add_flags(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> file_sink;
  try {
    std::vector<spdlog::sink_ptr> sinks{std::make_shared<spdlog::sinks::stderr_color_sink_mt>()};
    if (!flags.log_file.empty()) {
      file_sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(flags.log_file);
      sinks.push_back(file_sink);
    }
    auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
    logger->set_level(spdlog::level::from_str(flags.log_level));
    logger->flush_on(spdlog::level::info);
    spdlog::set_default_logger(logger);
  } catch (const std::exception& e) {
    std::cerr << "tonus-" << name << ": error: cannot set up logging: " << e.what() << "\n";
    return 1;
  }
  InstallSignalHandlers();
  const ServiceContext context(name, flags, ShutdownFlag(&g_shutdown));
  // The last status carries the counts printed here (the node and its endpoints are gone: the
  // counts no longer move), with the exit code.
  auto final_status = [&context](int code) {
    StatusReporter* status = context.status();
    if (status == nullptr) return;
    if (!status->PublishFinal(status->Snapshot(), code))
      spdlog::debug("status: the last status was not acknowledged by every reader within 1 s");
  };
  // --ready-file: polled, not signalled (matching happens on Fast DDS threads); 20 ms is far
  // below the discovery time it waits for.
  std::atomic<bool> running{true};
  std::thread ready_watcher;
  if (!flags.ready_file.empty())
    ready_watcher = std::thread([&context, &running, path = flags.ready_file] {
      while (running.load() && !context.shutdown().requested()) {
        if (context.node_counts().reported() && EveryReaderWired(context)) {
          core::WriteFileAtomically(path, "ready\n");
          spdlog::info("ready: every reader of a pipeline topic has a writer (wrote {})", path);
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  struct JoinWatcher {
    std::atomic<bool>& running;
    std::thread& thread;
    ~JoinWatcher() {
      running.store(false);
      if (thread.joinable()) thread.join();
    }
  } join_watcher{running, ready_watcher};
  try {
    int code = run(context);
    if (StatusReporter* status = context.status()) status->Stop();
    if (!ReportTransportCounters(context) && code == 0) code = 3;
    final_status(code);
    spdlog::info("stopped (exit {})", code);
    return code;
  } catch (const std::exception& e) {
    // Once on stderr, in the same form as usage errors; the log file (if any) gets it too, but
    // not the stderr logger, which would print it a second time.
    std::cerr << "tonus-" << name << ": error: " << e.what() << "\n";
    if (file_sink) {
      file_sink->log(spdlog::details::log_msg(name, spdlog::level::err, e.what()));
      file_sink->flush();
    }
    try {
      final_status(1);
    } catch (const std::exception&) {
    }
    return 1;
  }
}

std::size_t LogStatusEvents(dds::Transport& transport, const char* who) {
  std::size_t n = 0;
  dds::StatusEvent event;
  while (transport.events().TryPop(&event)) {
    ++n;
    if (event.kind == dds::StatusKind::kIncompatibleQos ||
        event.kind == dds::StatusKind::kQueueOverflow)
      spdlog::warn("{}: {} on {} (count {})", who, dds::ToString(event.kind), event.topic.View(),
                   event.total_count);
    else
      spdlog::debug("{}: {} on {} (count {})", who, dds::ToString(event.kind), event.topic.View(),
                    event.total_count);
  }
  return n;
}

int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int64_t SystemNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace tonus::service
