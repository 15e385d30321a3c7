// tonus-bench pipeline: the live pipeline on the bundled recording.
//  1. Latency: every service started on a private domain, the recording replayed in real time
//     with its stamps moved to the present (--restamp), so a sensor sample's stamp is the time it
//     was sent. An independent subscriber (this process) takes controller/admittance and measures
//     arrival time - source_stamp_ns (the upper-arm IMU sample the command derives from).
//  2. A bare one-hop DDS ping on the same transport and QoS profile, same run (tonus-dds-ping).
//  3. Counts: the pipeline restarted lossless, the recording replayed as fast as it takes it;
//     sent = upper-arm IMU + EMG samples replayed, received = arm/posture + arm/coactivation
//     messages at the independent subscriber (one each per such sample), realtime_factor =
//     recording length / replay wall time.
// Last line: latency_p50_us=.. latency_p99_us=.. dds_hop_p50_us=.. sent=.. received=..
//            realtime_factor=..

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "core/layout.hpp"
#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "dds/ping.hpp"
#include "tools/bench/bench.hpp"
#include "tools/launch/process.hpp"

namespace tonus::bench {
namespace {

// The Tonus binaries beside this one (build/bin, or <prefix>/bin when installed).
std::string ShippedBin(const std::string& name) { return core::Shipped().bin_dir + "/" + name; }

struct Args {
  int domain = -1;  // -1: TONUS_DOMAIN_ID, else a free id leased on this host (Run)
  std::string recording = core::Shipped().recordings_dir + "/session-p5p7";
  std::string participant_profile = "tonus_participant_shm";
  double speed = 1.0;
  int ping_samples = 2000;
};

const char* const kServices[] = {"calibration", "posture", "coactivation",
                                 "stiffness",   "damping", "retuner"};

class Pipeline {
 public:
  Pipeline(const Args& args, bool lossless, const std::string& dir) {
    const std::string config_dir = core::Shipped().config_dir;
    for (const char* name : kServices) {
      std::vector<std::string> argv = {ShippedBin(std::string("tonus-") + name),
                                       "--domain",
                                       std::to_string(args.domain),
                                       "--participant-profile",
                                       args.participant_profile,
                                       "--log-level",
                                       "warn"};
      // calibration.yaml is the calibration itself; the service's settings have another name.
      const std::string config =
          config_dir + "/" + (std::string(name) == "calibration" ? "calibration_service" : name) +
          ".yaml";
      if (std::ifstream(config).good()) argv.insert(argv.end(), {"--config", config});
      if (std::string(name) == "calibration")
        argv.insert(argv.end(), {"--calibration", config_dir + "/calibration.yaml"});
      if (std::string(name) == "damping")
        argv.insert(argv.end(), {"--table", config_dir + "/damping_table.yaml"});
      if (lossless) argv.push_back("--lossless");
      processes_.push_back(std::make_unique<launch::ChildProcess>(argv, dir + "/" + name + ".log"));
      if (std::string(name) == "calibration")
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    for (auto& p : processes_)
      if (!p->Running())
        throw std::runtime_error(p->CommandLine() + " exited at start:\n" + p->Log());
  }
  ~Pipeline() {
    for (auto& p : processes_) p->Stop(std::chrono::seconds(3));
  }

 private:
  std::vector<std::unique_ptr<launch::ChildProcess>> processes_;
};

std::vector<std::string> ReplayArgs(const Args& args) {
  return {ShippedBin("tonus-replay"),
          "--domain",
          std::to_string(args.domain),
          "--participant-profile",
          args.participant_profile,
          "--myo-upper",
          args.recording + "/upper_arm",
          "--myo-forearm",
          args.recording + "/forearm",
          "--robot",
          args.recording + "/robot_state.csv",
          "--log-level",
          "warn"};
}

dds::DdsConfig Config(const Args& args) {
  dds::DdsConfig config;
  config.domain_id = args.domain;
  config.profiles_xml = core::Shipped().profiles_xml;
  config.participant_profile = args.participant_profile;
  config.participant_name = "tonus_bench";
  return config;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

int Run(const Args& args) {
  const std::string dir = launch::MakeTempDir("bench_pipeline");
  std::cout << "logs in " << dir << "\n";
  // 1. latency in real time
  std::vector<double> latency_us;
  {
    Pipeline pipeline(args, false, dir);
    dds::FastDdsTransport transport(Config(args));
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
  dds::PingOptions ping;
  ping.dds = Config(args);
  ping.samples = args.ping_samples;
  const dds::PingResult hop = dds::RunPingWithPongProcess(ping, ShippedBin("tonus-dds-ping"));
  std::cout << "dds hop: " << hop.Summary() << "\n";
  // 3. lossless counts at maximum speed
  uint64_t sent = 0, received = 0;
  double wall_s = 0, recording_s = 0;
  {
    Pipeline pipeline(args, true, dir);
    dds::FastDdsTransport transport(Config(args));
    dds::EndpointOptions lossless;
    lossless.profile = dds::kProfileReplayLossless;
    lossless.overflow = dds::Overflow::kBackpressure;
    lossless.queue_capacity = 4096;
    auto posture = transport.CreateSubscriber<msg::ArmPosture>(lossless);
    auto coactivation = transport.CreateSubscriber<msg::Coactivation>(lossless);
    auto args_max = ReplayArgs(args);
    const std::string summary = dir + "/replay_max.yaml";
    args_max.insert(args_max.end(),
                    {"--max-speed", "--lossless", "--wait-subscribers", "1", "--summary", summary});
    const double t0 = NowNs();
    launch::ChildProcess replay(args_max, dir + "/replay_max.log");
    double idle_since = 0;
    while (true) {
      transport.activity().WaitFor(std::chrono::milliseconds(20));
      uint64_t got = 0;
      posture->Drain([&](const msg::ArmPosture&) { ++got; });
      coactivation->Drain([&](const msg::Coactivation&) { ++got; });
      received += got;
      if (replay.Running()) {
        wall_s = (NowNs() - t0) / 1e9;
        continue;
      }
      if (got) idle_since = NowNs();
      if (idle_since == 0) idle_since = NowNs();
      if (NowNs() - idle_since > 2e9) break;  // 2 s with nothing more: the chain has drained
    }
    if (replay.Stop() != 0) throw std::runtime_error("replay failed:\n" + replay.Log());
    const YAML::Node s = YAML::LoadFile(summary);
    for (const char* topic : {"rt/tonus/myo/emg/upper_arm", "rt/tonus/myo/imu/upper_arm"})
      if (s["sent"] && s["sent"][topic]) sent += s["sent"][topic].as<uint64_t>();
    if (s["recording_duration_s"]) recording_s = s["recording_duration_s"].as<double>();
  }
  std::cout << "max speed: sent " << sent << " upper-arm samples, received " << received
            << " posture + coactivation messages, " << recording_s << " s replayed in " << wall_s
            << " s\n";
  std::cout << "latency_p50_us=" << std::lround(Percentile(latency_us, 0.5))
            << " latency_p99_us=" << std::lround(Percentile(latency_us, 0.99))
            << " dds_hop_p50_us=" << std::lround(hop.p50_us / 2.0) << " sent=" << sent
            << " received=" << received << " realtime_factor=" << recording_s / wall_s << "\n";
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
      return [args] {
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
        return Run(resolved);
      };
    });

}  // namespace
}  // namespace tonus::bench
