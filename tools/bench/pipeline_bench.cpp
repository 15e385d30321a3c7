// tonus-bench pipeline: the live pipeline on the bundled recording.
//  1. Latency: every service started on a private domain, the recording replayed in real time
//     with its stamps moved to the present (--restamp), so a sensor sample's stamp is the time it
//     was sent. An independent subscriber (this process) takes controller/admittance and measures
//     arrival time - source_stamp_ns (the upper-arm IMU sample the command derives from).
//  2. A bare one-hop DDS ping on the same transport and QoS profile, same run (tonus-dds-ping).
//  3. Counts: the pipeline restarted lossless, the recording replayed as fast as it takes it
//     (lossless_run.hpp); sent = what posture, coactivation, stiffness, damping and the retuner
//     say they published (their last status), received = what of those five topics arrived at
//     the independent subscriber, realtime_factor = recording length / (the replay's first
//     sample -> the chain's last replay-driven output at the subscriber).
// Last line: latency_p50_us=.. latency_p99_us=.. dds_hop_p50_us=.. sent=.. received=..
//            realtime_factor=..

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "dds/ping.hpp"
#include "tools/bench/bench.hpp"
#include "tools/bench/lossless_run.hpp"
#include "tools/bench/pipeline_support.hpp"
#include "tools/launch/process.hpp"

namespace tonus::bench {
namespace {

using Args = PipelineArgs;

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

// An integer figure, "nan" when it was not measured.
std::string Rounded(double v) { return std::isfinite(v) ? std::to_string(std::lround(v)) : "nan"; }

int Run(const Args& args, bool max_speed_only) {
  const std::string dir = launch::MakeTempDir("bench_pipeline");
  std::cout << "logs in " << dir << "\n";
  // 1. latency in real time
  std::vector<double> latency_us;
  if (!max_speed_only) {
    Pipeline pipeline(args, false, dir);
    dds::FastDdsTransport transport(BenchDdsConfig(args));
    auto admittance = transport.CreateSubscriber<msg::AdmittanceCommand>({});
    auto args_rt = ReplayArgs(args);
    args_rt.insert(args_rt.end(), {"--speed", std::to_string(args.speed), "--restamp"});
    launch::ChildProcess replay(args_rt, dir + "/replay_realtime.log");
    int64_t last_source = 0;
    while (replay.Running() || admittance->status().received == 0) {
      transport.activity().WaitFor(std::chrono::milliseconds(20));
      const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              std::chrono::system_clock::now().time_since_epoch())
                              .count();
      admittance->Drain([&](const msg::AdmittanceCommand& m) {
        // Count each sensor sample once: the first command that derives from it.
        if (m.source_stamp_ns > last_source) {
          latency_us.push_back(static_cast<double>(now - m.source_stamp_ns) / 1e3);
          last_source = m.source_stamp_ns;
        }
      });
      if (!replay.Running() && latency_us.empty()) break;
    }
    if (replay.Stop() != 0) throw std::runtime_error("replay failed:\n" + replay.Log());
  }
  std::cout << "latency: " << latency_us.size() << " commands, p50 " << Percentile(latency_us, 0.5)
            << " us, p99 " << Percentile(latency_us, 0.99)
            << " us (sensor stamp -> controller/admittance at an independent subscriber)\n";
  // 2. bare DDS hop, same transport and QoS profile as the estimates
  dds::PingResult hop;
  hop.p50_us = NAN;
  if (!max_speed_only) {
    dds::PingOptions ping;
    ping.dds = BenchDdsConfig(args);
    ping.samples = args.ping_samples;
    hop = dds::RunPingWithPongProcess(ping, ShippedBin("tonus-dds-ping"));
    std::cout << "dds hop: " << hop.Summary() << "\n";
  }
  // 3. lossless at maximum speed: every output counted at this independent subscriber
  const LosslessFigures lossless = RunLosslessMaxSpeed(args, dir);
  std::cout << lossless.Text();
  std::cout << "latency_p50_us=" << Rounded(Percentile(latency_us, 0.5))
            << " latency_p99_us=" << Rounded(Percentile(latency_us, 0.99))
            << " dds_hop_p50_us=" << Rounded(hop.p50_us / 2.0) << " sent=" << lossless.sent
            << " received=" << lossless.received
            << " realtime_factor=" << lossless.realtime_factor() << "\n";
  return 0;
}

const bool kRegistered = RegisterBench(
    "pipeline", "sensor-to-admittance latency vs a bare DDS hop; lossless counts at max speed",
    [](CLI::App* app) {
      auto args = std::make_shared<Args>();
      // The services' rule (dds::CheckDomainIdText): an explicit -1 is an error, not "unset".
      app->add_option("--domain", args->domain,
                      "private DDS domain id 0..232 (default: TONUS_DOMAIN_ID, else a free "
                      "leased id)")
          ->check(CLI::Validator([](std::string& text) { return dds::CheckDomainIdText(text); },
                                 "0..232"));
      app->add_option("--recording", args->recording, "Myo CSV session directory")
          ->capture_default_str();
      app->add_option("--participant-profile", args->participant_profile,
                      "transport: tonus_participant_shm or tonus_participant_udp_localhost")
          ->capture_default_str();
      app->add_option("--speed", args->speed, "replay speed of the latency run")
          ->capture_default_str();
      app->add_option("--ping-samples", args->ping_samples, "bare DDS round trips")
          ->capture_default_str();
      auto max_speed_only = std::make_shared<bool>(false);
      app->add_flag("--max-speed-only", *max_speed_only,
                    "only the lossless max-speed run (latency and hop print as nan)");
      return [args, max_speed_only] {
        dds::DomainLease lease;  // held while the benchmark runs
        Args resolved = *args;
        if (resolved.domain < 0) {
          const char* env = std::getenv("TONUS_DOMAIN_ID");
          if (env != nullptr && *env != '\0') {
            resolved.domain = std::atoi(env);
          } else {
            lease = dds::DomainLease::Acquire(1);
            resolved.domain = lease.base();
          }
        }
        return Run(resolved, *max_speed_only);
      };
    });

}  // namespace
}  // namespace tonus::bench
