// Test peer of the multi-process test `calibration_late_joiner_dds`: joins the domain AFTER
// tonus-calibration published, and must still receive the calibration (transient local), with
// the values of the file. Exit 0 when a calibration of version >= --expect-version arrived and
// matched the file field for field (stamp and version aside); 1 otherwise.
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <thread>

#include "calibration/calibration_file.hpp"
#include "dds/fastdds_transport.hpp"
#include "services/calibration/calibration_message.hpp"
#include "services/calibration/calibration_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"late-joining subscriber of rt/tonus/calibration (test peer)"};
  tonus::dds::DdsConfig config;
  std::string file;
  unsigned expect_version = 1;
  double timeout_s = 10.0;
  app.add_option("--domain", config.domain_id, "DDS domain id")->required();
  app.add_option("--profiles", config.profiles_xml, "QoS profiles XML")->required();
  app.add_option("--calibration", file, "the file the publisher serves")->required();
  app.add_option("--expect-version", expect_version, "wait for this version or a later one");
  app.add_option("--timeout-s", timeout_s, "give up after this long, s");
  CLI11_PARSE(app, argc, argv);
  try {
    config.participant_name = "tonus_calibration_late_joiner";
    tonus::dds::FastDdsTransport transport(config);
    auto sub = transport.CreateSubscriber<tonus::msg::Calibration>();
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(timeout_s));
    int received = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      transport.activity().WaitFor(std::chrono::milliseconds(50));
      tonus::msg::Calibration m;
      while (sub->Take(&m)) {
        ++received;
        std::cout << "joiner: received version " << m.version << " label '" << m.label.Str()
                  << "' c1 " << m.c1 << "\n";
        if (m.version < expect_version) continue;
        const tonus::msg::Calibration expected =
            tonus::calibration::ToMessage(tonus::calibration::LoadCalibration(file), 0);
        if (!tonus::calibration_service::SameCalibration(m, expected)) {
          std::cout << "joiner: FAIL: version " << m.version << " differs from " << file << " (c1 "
                    << m.c1 << " vs " << expected.c1 << ")\n";
          return 1;
        }
        if (m.stamp_ns <= 0 || m.source_stamp_ns != m.stamp_ns) {
          std::cout << "joiner: FAIL: stamps " << m.stamp_ns << " / " << m.source_stamp_ns << "\n";
          return 1;
        }
        std::cout << "joiner: OK: version " << m.version << " matches " << file << "\n";
        return 0;
      }
    }
    std::cout << "joiner: FAIL: no calibration of version >= " << expect_version << " within "
              << timeout_s << " s (" << received << " received)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cout << "joiner: FAIL: " << e.what() << "\n";
    return 1;
  }
}
