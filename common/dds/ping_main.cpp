// tonus-dds-ping: one-hop round-trip latency of the middleware layer on one host.
//   tonus-dds-ping [--samples 2000] [--period-ms 1] [--participant-profile tonus_participant_shm]
// starts its own pong peer (this binary with --role pong) and prints p50/p99 in microseconds.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>

#include "core/layout.hpp"
#include "core/version.hpp"
#include "dds/config.hpp"
#include "dds/domain_lease.hpp"
#include "dds/ping.hpp"
#include "dds/transport.hpp"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

std::string SelfPath(const char* argv0) {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) return std::string(buf, static_cast<std::size_t>(n));
  return argv0;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tonus-dds-ping: one-hop DDS round-trip latency (p50/p99, microseconds)"};
  tonus::dds::PingOptions o;
  o.dds.domain_id = 0;  // see --domain below
  o.dds.profiles_xml = tonus::core::Shipped().profiles_xml;
  app.set_version_flag("--version", tonus::core::VersionLine("tonus-dds-ping"),
                       "print the version and the git revision built from, and exit");
  o.dds.participant_profile = tonus::dds::kParticipantShm;
  std::string role = "both", transport = "profile";
  app.add_option("--role", role, "both (spawn a pong child), ping or pong")
      ->check(CLI::IsMember({"both", "ping", "pong"}));
  // 0..232: Fast DDS' default port mapping has 233 domains; an explicit -1 must not silently
  // mean "not set" (issue 13 §2).
  app.add_option("--domain", o.dds.domain_id,
                 "DDS domain id 0..232 (default: TONUS_DOMAIN_ID, else a free id leased on this "
                 "host)")
      ->check(CLI::Validator([](std::string& text) { return tonus::dds::CheckDomainIdText(text); },
                             "0..232"));
  app.add_option("--profiles", o.dds.profiles_xml, "QoS profiles XML");
  app.add_option("--participant-profile", o.dds.participant_profile,
                 "participant profile (transport): tonus_participant_shm, "
                 "tonus_participant_udp_localhost, ...");
  app.add_option("--transport", transport, "override: profile, shm, udp, both");
  app.add_option("--discovery-server", o.dds.discovery_server,
                 "discover the peer through the Fast DDS Discovery Server at ADDR[:PORT] "
                 "(transport udp unless --transport says both)")
      ->type_name("ADDR[:PORT]")
      ->check(CLI::Validator(
          [](std::string& text) {
            const std::string error = tonus::dds::ParseDiscoveryServer(text, nullptr);
            return error.empty() ? error : "--discovery-server " + error;
          },
          "ADDR[:PORT]"));
  app.add_option("--profile", o.profile, "QoS profile of the ping/pong topics");
  app.add_option("--samples", o.samples, "measured round trips");
  app.add_option("--warmup", o.warmup, "discarded round trips first");
  app.add_option("--period-ms", o.period_ms, "ms between pings (0 = back to back)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;  // usage errors exit 2, as the services and the tonus tool do
  }
  tonus::dds::DomainLease lease;  // held while measuring: no other run shares the domain
  try {
    if (app.count("--domain") == 0) {
      const char* env = std::getenv("TONUS_DOMAIN_ID");
      if (env != nullptr && *env != '\0') {
        tonus::dds::ApplyEnvironment(&o.dds);
      } else {
        lease = tonus::dds::DomainLease::Acquire(1);
        o.dds.domain_id = lease.base();
      }
    }
    o.dds.transport = tonus::dds::ParseTransportKind(transport);
    if (!o.dds.discovery_server.empty() && o.dds.transport == tonus::dds::TransportKind::kProfile)
      o.dds.transport = tonus::dds::TransportKind::kUdp;  // the server is reached over UDP
    if (role == "pong") {
      std::signal(SIGTERM, OnSignal);
      std::signal(SIGINT, OnSignal);
      tonus::dds::RunPong(o, g_stop);
      return 0;
    }
    const tonus::dds::PingResult r = role == "ping"
                                         ? tonus::dds::RunPing(o)
                                         : tonus::dds::RunPingWithPongProcess(o, SelfPath(argv[0]));
    std::printf("tonus-dds-ping: participant %s, profile %s, %s\n",
                o.dds.participant_profile.c_str(), o.profile.c_str(), r.Summary().c_str());
    return r.received > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tonus-dds-ping: %s\n", e.what());
    return 2;
  }
}
