// tonus-bench pipeline: the live pipeline on the bundled recording.
//  1. Latency, once per mode (replay, then live: the services' --mode): every service started on
//     a private domain, the recording replayed in real time with its stamps moved to the present
//     (--restamp), so a sensor sample's stamp is the time it was sent. An independent subscriber
//     (this process) takes controller/admittance and measures arrival time - source_stamp_ns (the
//     upper-arm IMU sample the command derives from), and keeps arm/stiffness: the estimates of
//     both modes are compared at matched samples (pipeline_compare.hpp).
//  2. A bare one-hop DDS ping on the same transport and QoS profile, same run (tonus-dds-ping).
//  3. Counts: the pipeline restarted lossless, the recording replayed as fast as it takes it
//     (lossless_run.hpp); sent = what posture, coactivation, stiffness, damping and the retuner
//     say they published (their last status), received = what of those five topics arrived at
//     the independent subscriber, realtime_factor = recording length / (the replay's first
//     sample -> the chain's last replay-driven output at the subscriber).
// Last line: latency_p50_us=.. latency_p99_us=.. dds_hop_p50_us=.. sent=.. received=..
//            realtime_factor=.. (the latencies of the live mode)

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "admittance/retuner.hpp"
#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "dds/ping.hpp"
#include "tools/bench/bench.hpp"
#include "tools/bench/lossless_run.hpp"
#include "tools/bench/pipeline_compare.hpp"
#include "tools/bench/pipeline_support.hpp"
#include "tools/launch/process.hpp"

namespace tonus::bench {
namespace {

using Args = PipelineArgs;

// An integer figure, "nan" when it was not measured.
std::string Rounded(double v) { return std::isfinite(v) ? std::to_string(std::lround(v)) : "nan"; }

// What one published retuner step costs with its exact stability check against one without
// (admittance::Retuner::Step, the retuner's law on a new arm each step, as at every new
// impedance): the part of the live latency the retuner itself adds.
std::string RetunerCheckCost() {
  admittance::Retuner retuner{admittance::RetunerConfig{}};
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> k(200.0, 1500.0);
  std::vector<double> checked_us, unchecked_us;
  int64_t now = 1'000'000'000;
  for (int i = 0; i < 400; ++i) {
    admittance::ArmImpedance a;
    a.stamp_ns = a.source_stamp_ns = now;
    a.k = Eigen::Vector3d(k(rng), k(rng), 300.0).asDiagonal();
    a.d = Eigen::Vector3d(10.0, 10.0, 10.0).asDiagonal();
    a.m = Eigen::Vector3d(1.5, 1.5, 1.5).asDiagonal();
    a.valid = true;
    now += 1'000'000;
    const bool check = i % 2 == 0;
    const double t0 = NowNs();
    retuner.Step(now, a, admittance::LinkStatus::kOk, check);
    (check ? checked_us : unchecked_us).push_back((NowNs() - t0) / 1e3);
  }
  std::ostringstream s;
  s << "retuner step with a new arm: p50 " << Median(checked_us) << " us with the exact check, "
    << Median(unchecked_us) << " us without";
  return s.str();
}

struct RealtimeRun {
  std::vector<double> latency_us;        // sensor stamp -> first command deriving from it
  std::vector<EstimatePoint> stiffness;  // every estimate keyed by its upper IMU sample's seq
  std::size_t stiffness_unkeyed = 0;     // ... whose IMU sample this subscriber did not see
  // us, arrival at this subscriber - source_stamp_ns, per stage: where the latency builds up.
  std::vector<double> imu_us, posture_us, stiffness_us, impedance_us;
};

// The pipeline in `mode`, the recording replayed in real time, restamped.
RealtimeRun MeasureRealtime(const Args& args, const std::string& mode, const std::string& dir) {
  RealtimeRun run;
  Pipeline pipeline(args, false, dir, mode);  // returns when every service is wired
  dds::FastDdsTransport transport(BenchDdsConfig(args));
  auto admittance = transport.CreateSubscriber<msg::AdmittanceCommand>({});
  dds::EndpointOptions big;  // our queue must not be what loses an estimate
  big.queue_capacity = 4096;
  auto stiffness = transport.CreateSubscriber<msg::ArmStiffness>(big);
  auto posture = transport.CreateSubscriber<msg::ArmPosture>(big);
  auto impedance = transport.CreateSubscriber<msg::ArmImpedance>(big);
  auto imu = transport.CreateSubscriber<msg::ImuSample>(big);
  std::unordered_map<int64_t, uint32_t> seq_of_stamp;  // upper-arm IMU samples seen
  auto args_rt = ReplayArgs(args);
  args_rt.insert(args_rt.end(),
                 {"--speed", std::to_string(args.speed), "--restamp", "--wait-subscribers", "1"});
  launch::ChildProcess replay(args_rt, dir + "/replay_realtime_" + mode + ".log");
  int64_t last_source = 0;
  std::vector<msg::ArmStiffness> stiffness_msgs;
  while (replay.Running() || admittance->status().received == 0) {
    transport.activity().WaitFor(std::chrono::milliseconds(20));
    const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    admittance->Drain([&](const msg::AdmittanceCommand& m) {
      // Count each sensor sample once: the first command that derives from it.
      if (m.source_stamp_ns > last_source) {
        run.latency_us.push_back(static_cast<double>(now - m.source_stamp_ns) / 1e3);
        last_source = m.source_stamp_ns;
      }
    });
    const auto age_us = [now](int64_t source) { return static_cast<double>(now - source) / 1e3; };
    imu->Drain([&](const msg::ImuSample& m) {
      if (m.armband != static_cast<uint8_t>(msg::Armband::kUpperArm)) return;
      seq_of_stamp[m.stamp_ns] = m.seq;
      run.imu_us.push_back(age_us(m.source_stamp_ns));
    });
    posture->Drain(
        [&](const msg::ArmPosture& m) { run.posture_us.push_back(age_us(m.source_stamp_ns)); });
    stiffness->Drain([&](const msg::ArmStiffness& s) {
      stiffness_msgs.push_back(s);
      run.stiffness_us.push_back(age_us(s.source_stamp_ns));
    });
    impedance->Drain(
        [&](const msg::ArmImpedance& m) { run.impedance_us.push_back(age_us(m.source_stamp_ns)); });
    if (!replay.Running() && run.latency_us.empty()) break;
  }
  if (replay.Stop() != 0) throw std::runtime_error("replay failed:\n" + replay.Log());
  // The last estimates of the recording are still on their way.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stiffness->Drain([&](const msg::ArmStiffness& s) { stiffness_msgs.push_back(s); });
  imu->Drain([&](const msg::ImuSample& m) {
    if (m.armband == static_cast<uint8_t>(msg::Armband::kUpperArm))
      seq_of_stamp[m.stamp_ns] = m.seq;
  });
  for (const auto& s : stiffness_msgs) {
    const auto it = seq_of_stamp.find(s.stamp_ns);
    if (it == seq_of_stamp.end()) {
      ++run.stiffness_unkeyed;
      continue;
    }
    EstimatePoint e = ToPoint(s);
    e.stamp_ns = it->second;
    run.stiffness.push_back(e);
  }
  std::cout << "latency " << mode << " mode: " << run.latency_us.size() << " commands, p50 "
            << Percentile(run.latency_us, 0.5) << " us, p99 " << Percentile(run.latency_us, 0.99)
            << " us (sensor stamp -> controller/admittance at an independent subscriber); "
            << "p50 by stage: upper-arm IMU " << Percentile(run.imu_us, 0.5) << " us, posture "
            << Percentile(run.posture_us, 0.5) << " us, stiffness "
            << Percentile(run.stiffness_us, 0.5) << " us, impedance "
            << Percentile(run.impedance_us, 0.5) << " us\n";
  return run;
}

int Run(const Args& args, bool max_speed_only) {
  const std::string dir = launch::MakeTempDir("bench_pipeline");
  std::cout << "logs in " << dir << "\n";
  // 1. latency in real time, both modes in the same run; 2. bare DDS hop, same transport and QoS
  // profile as the estimates
  std::vector<double> latency_us;  // live mode's: the last line's figures
  dds::PingResult hop;
  hop.p50_us = NAN;
  if (!max_speed_only) {
    const RealtimeRun replay_mode = MeasureRealtime(args, "replay", dir);
    const RealtimeRun live_mode = MeasureRealtime(args, "live", dir);
    latency_us = live_mode.latency_us;
    std::cout << CompareEstimates(replay_mode.stiffness, live_mode.stiffness).Summary() << " ("
              << replay_mode.stiffness_unkeyed << " / " << live_mode.stiffness_unkeyed
              << " without their IMU sample at this subscriber)\n";
    std::cout << RetunerCheckCost() << "\n";
    dds::PingOptions ping;
    ping.dds = BenchDdsConfig(args);
    ping.samples = args.ping_samples;
    hop = dds::RunPingWithPongProcess(ping, ShippedBin("tonus-dds-ping"));
    std::cout << "dds hop: " << hop.Summary() << "\n";
    std::cout << "sensor -> admittance p50: replay mode " << Percentile(replay_mode.latency_us, 0.5)
              << " us, live mode " << Percentile(latency_us, 0.5)
              << " us = " << Percentile(latency_us, 0.5) / (hop.p50_us / 2.0)
              << " one-way DDS hops of " << hop.p50_us / 2.0 << " us\n";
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
      AddPipelineOptions(app, args.get());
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
        resolved.domain = ResolveDomain(resolved.domain, &lease);
        return Run(resolved, *max_speed_only);
      };
    });

}  // namespace
}  // namespace tonus::bench
