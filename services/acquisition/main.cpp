// tonus-myo: live acquisition from one or two Myo armbands (docs/acquisition.md). Publishes
// rt/tonus/myo/emg and rt/tonus/myo/imu exactly as tonus-replay does, and rt/tonus/myo/status
// per armband.
//
//   tonus-myo (--backend bled112 --port PATH | --backend bluez [--bus-address ADDR])
//             [--upper ADDR] [--forearm ADDR] [--csv DIR] [--duration S] [--domain N]
//             [--config FILE] [--scan [--scan-seconds S]]
//
// Without addresses it uses its default config's (the emulator's C0:FF:EE:00:00:01 upper arm and
// C0:FF:EE:00:00:02 forearm). --forearm none: one armband only.
#include <spdlog/spdlog.h>

#include <cstdio>

#include "services/acquisition/bled112_client.hpp"
#include "services/acquisition/emulator.hpp"
#include "services/acquisition/myo_node.hpp"
#include "services/common/service.hpp"

namespace {
class NullSink : public tonus::acquisition::MyoSink {
 public:
  void OnEmg(int, int, int64_t, const tonus::myo::EmgNotification&) override {}
  void OnImu(int, int64_t, const tonus::myo::ImuNotification&) override {}
  void OnBattery(int, uint8_t) override {}
  void OnLink(int, tonus::acquisition::LinkState) override {}
  void OnMalformed(int) override {}
};
}  // namespace

int main(int argc, char** argv) {
  using namespace tonus;
  std::string backend, port, upper, forearm, csv, bus_address;
  double duration_s = -1.0, scan_s = 3.0;
  bool scan = false;
  return service::RunService(
      argc, argv, "myo",
      "Live Myo acquisition (BLED112 dongle): publishes rt/tonus/myo/emg, rt/tonus/myo/imu and "
      "rt/tonus/myo/status.",
      [&](CLI::App& app) {
        app.add_option("--backend", backend, "bled112 | bluez (default: config 'backend', bled112)")
            ->check(CLI::IsMember({"bled112", "bluez"}));
        app.add_option("--port", port,
                       "BLED112 serial device or the emulator's --link (default: config 'port', "
                       "/dev/ttyACM0)");
        app.add_option("--bus-address", bus_address, "bluez: D-Bus address (not in this version)");
        app.add_option("--upper", upper, "upper-arm armband address AA:BB:CC:DD:EE:FF");
        app.add_option("--forearm", forearm, "forearm armband address, or 'none'");
        app.add_option("--csv", csv,
                       "also write Myo Data Capture CSV sets to DIR/upper_arm, DIR/forearm");
        app.add_option("--duration", duration_s, "stop cleanly after S > 0 seconds")
            ->check(service::NumberAbove(0.0));
        app.add_flag("--scan", scan,
                     "list the armbands in range (address, name, battery, RSSI), exit");
        app.add_option("--scan-seconds", scan_s, "how long --scan listens (default 3)")
            ->check(service::NumberAbove(0.0));
      },
      [&](const service::ServiceContext& ctx) {
        acquisition::MyoNodeConfig config;
        std::string cfg_backend = "bled112", up = acquisition::kEmulatorUpperAddress,
                    fore = acquisition::kEmulatorForearmAddress;
        config.bled112.port = "/dev/ttyACM0";
        auto reader = ctx.OpenConfig();
        reader.Choice("backend", {"bled112", "bluez"}, &cfg_backend);
        reader.String("port", &config.bled112.port);
        reader.String("upper_arm.address", &up);
        reader.String("forearm.address", &fore);
        reader.Number("bled112.connect_timeout_s", &config.bled112.connect_timeout_s);
        reader.Number("bled112.procedure_timeout_s", &config.bled112.procedure_timeout_s);
        reader.Number("bled112.backoff_initial_s", &config.bled112.backoff_initial_s);
        reader.Number("bled112.backoff_max_s", &config.bled112.backoff_max_s);
        reader.Number("bled112.rssi_period_s", &config.bled112.rssi_period_s);
        for (auto [name, s] : {std::pair<const char*, myo::StampConfig*>{"emg", &config.emg_stamps},
                               {"imu", &config.imu_stamps}}) {
          const std::string p = std::string("stamps.") + name + ".";
          reader.Integer(p + "window", &s->window);
          reader.Integer(p + "min_fit_points", &s->min_fit_points);
          reader.Number(p + "max_rate_error", &s->max_rate_error);
          reader.Number(p + "gap_periods", &s->gap_periods);
          reader.Number(p + "slew", &s->slew);
          reader.Integer(p + "hold", &s->hold);
          reader.Integer(p + "loss_quantum", &s->loss_quantum);
        }
        reader.Number("status_period_s", &config.status_period_s);
        reader.Number("duration_s", &config.duration_s);
        reader.Number("hold_timeout_s", &config.hold_timeout_s);
        reader.Finish();
        if (!backend.empty()) cfg_backend = backend;
        if (cfg_backend == "bluez") {
          spdlog::error("myo: the bluez backend is not implemented in this version (use bled112)");
          return 1;
        }
        if (!port.empty()) config.bled112.port = port;
        if (!upper.empty()) up = upper;
        if (!forearm.empty()) fore = forearm;
        config.bled112.addresses = {up};
        if (fore != "none" && !fore.empty()) config.bled112.addresses.push_back(fore);
        if (duration_s > 0) config.duration_s = duration_s;
        config.csv_dir = csv;
        reader.Validate(config);
        if (scan) {
          NullSink sink;
          acquisition::Bled112Client client(config.bled112, &sink,
                                            [] { return service::SystemNowNs(); });
          const auto entries = client.Scan(scan_s);
          std::printf("%-17s  %-20s  %7s  %5s  %s\n", "address", "name", "battery", "rssi", "myo");
          for (const auto& e : entries)
            std::printf("%-17s  %-20s  %7s  %5d  %s\n", e.address.c_str(), e.name.c_str(),
                        e.battery >= 0 ? (std::to_string(e.battery) + " %").c_str() : "?", e.rssi,
                        e.myo ? "yes" : "no");
          client.Close();
          return 0;
        }
        auto transport = ctx.MakeTransport();
        dds::EndpointOptions status;  // tonus_myo_status, even under --lossless (diagnostics)
        status.counted = false;       // as rt/tonus/status: not in the transport's totals
        acquisition::MyoNode node(config, *transport, ctx.Endpoint<msg::EmgSample>(),
                                  ctx.Endpoint<msg::ImuSample>(), status);
        return node.Run(ctx.shutdown());
      });
}
