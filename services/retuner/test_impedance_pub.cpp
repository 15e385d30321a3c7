// Test helper for retuner_dds_test: publishes a valid, relaxed arm impedance on arm/impedance at
// --rate Hz until SIGINT/SIGTERM (or until SIGKILLed, which is the point of the test). Stamps:
// the steady clock (where this message originates).

#include <chrono>
#include <thread>

#include "services/common/service.hpp"

int main(int argc, char** argv) {
  using namespace tonus;
  double rate_hz = 100.0;
  return service::RunService(
      argc, argv, "retuner-test-pub", "test helper: publishes a relaxed arm impedance",
      [&](CLI::App& app) { app.add_option("--rate", rate_hz, "Hz")->capture_default_str(); },
      [&](const service::ServiceContext& ctx) {
        auto transport = ctx.MakeTransport();
        auto pub = transport->CreatePublisher<msg::ArmImpedance>();
        const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate_hz));
        auto next = std::chrono::steady_clock::now();
        const auto shutdown = ctx.shutdown();
        while (!shutdown.requested()) {
          msg::ArmImpedance m;
          m.stamp_ns = service::SteadyNowNs();
          m.source_stamp_ns = m.stamp_ns;
          m.k = {300, 0, 0, 0, 400, 0, 0, 0, 300};  // N/m
          m.d = {10, 0, 0, 0, 10, 0, 0, 0, 10};     // N s/m
          m.m = {1.5, 0, 0, 0, 1.5, 0, 0, 0, 1.5};  // kg
          m.valid = true;
          pub->Publish(m);
          next += period;
          std::this_thread::sleep_until(next);
        }
        return 0;
      });
}
