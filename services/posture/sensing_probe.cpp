// Measurement peer (not a service): subscribes arm/posture and arm/coactivation and writes them
// as CSV, to compare a replayed session with its truth.csv (docs/services-sensing.md). Exits
// after --idle-s seconds without a sample (once something arrived) or --timeout-s in all.
#include <CLI/CLI.hpp>
#include <chrono>
#include <fstream>
#include <iostream>

#include "dds/fastdds_transport.hpp"

int main(int argc, char** argv) {
  CLI::App app{"arm/posture + arm/coactivation -> CSV (measurement peer)"};
  tonus::dds::DdsConfig config;
  std::string posture_csv = "posture.csv", coactivation_csv = "coactivation.csv";
  double idle_s = 3.0, timeout_s = 120.0;
  bool lossless = false;
  app.add_option("--domain", config.domain_id, "DDS domain id")->required();
  app.add_option("--profiles", config.profiles_xml, "QoS profiles XML")->required();
  app.add_option("--posture-csv", posture_csv, "output");
  app.add_option("--coactivation-csv", coactivation_csv, "output");
  app.add_option("--idle-s", idle_s, "stop after this long without samples, s");
  app.add_option("--timeout-s", timeout_s, "stop after this long in all, s");
  app.add_flag("--lossless", lossless, "tonus_replay_lossless readers with backpressure");
  CLI11_PARSE(app, argc, argv);
  config.participant_name = "tonus_sensing_probe";
  tonus::dds::FastDdsTransport transport(config);
  tonus::dds::EndpointOptions options;
  options.queue_capacity = 8192;
  if (lossless) {
    options.profile = tonus::dds::kProfileReplayLossless;
    options.overflow = tonus::dds::Overflow::kBackpressure;
  }
  auto posture = transport.CreateSubscriber<tonus::msg::ArmPosture>(options);
  auto coactivation = transport.CreateSubscriber<tonus::msg::Coactivation>(options);
  std::ofstream p(posture_csv), c(coactivation_csv);
  p.precision(17);
  c.precision(17);
  p << "stamp_ns,source_stamp_ns,q1,q2,q3,q4,q5,q6,q7,ex,ey,ez,wx,wy,wz,alpha,flags,valid\n";
  c << "stamp_ns,source_stamp_ns,p,coc,env_b,env_t,level,valid\n";
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  std::size_t np = 0, nc = 0;
  while (true) {
    transport.activity().WaitFor(std::chrono::milliseconds(50));
    const auto now = std::chrono::steady_clock::now();
    std::size_t n = posture->Drain([&](const tonus::msg::ArmPosture& m) {
      p << m.stamp_ns << ',' << m.source_stamp_ns;
      for (double q : m.q) p << ',' << q;
      for (double v : m.elbow) p << ',' << v;
      for (double v : m.wrist) p << ',' << v;
      p << ',' << m.alpha << ',' << m.flags << ',' << int{m.valid} << '\n';
    });
    np += n;
    const std::size_t k = coactivation->Drain([&](const tonus::msg::Coactivation& m) {
      c << m.stamp_ns << ',' << m.source_stamp_ns << ',' << m.p << ',' << m.coc << ','
        << m.envelope_biceps << ',' << m.envelope_triceps << ',' << int{m.level} << ','
        << int{m.valid} << '\n';
    });
    nc += k;
    if (n + k > 0) last = now;
    if (np + nc > 0 && now - last > std::chrono::duration<double>(idle_s)) break;
    if (now - start > std::chrono::duration<double>(timeout_s)) break;
  }
  std::cout << "probe: " << np << " postures, " << nc << " coactivations\n";
  return np + nc > 0 ? 0 : 1;
}
