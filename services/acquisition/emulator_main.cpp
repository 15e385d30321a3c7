// tonus-myo-emulator: a BLED112 dongle with one or two Myo armbands on a pseudo-terminal, for
// demos and tests without hardware (docs/acquisition.md, "Emulator").
//
//   tonus-myo-emulator --bled112 --link PATH --myo-upper DIR [--myo-forearm DIR] [--loops N]
//                      [--faults SPEC] [--seed N] [--sent-log FILE] [--wait-timeout S]
//
// PATH becomes a symlink to the emulated dongle's pseudo-terminal (removed at exit). The
// armbands have the fixed addresses C0:FF:EE:00:00:01 (upper arm) and C0:FF:EE:00:00:02
// (forearm). Exits 0 after streaming N loops, 1 on bad input or when nobody started streaming
// within --wait-timeout, 2 on usage errors.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/version.hpp"
#include "services/acquisition/emulator.hpp"
#include "services/acquisition/serial_link.hpp"

namespace {
volatile bool g_stop = false;
void OnSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  using namespace tonus::acquisition;
  CLI::App app{"Emulated BLED112 dongle + Myo armbands streaming Myo Data Capture CSV sets"};
  bool bled112 = false, bluez = false;
  std::string link, upper, forearm, faults, bus_address;
  EmulatorConfig config;
  uint64_t seed = config.burst.seed;
  app.set_version_flag("--version", tonus::core::VersionLine("tonus-myo-emulator"),
                       "print the version and the git revision built from, and exit");
  app.add_flag("--bled112", bled112, "emulate a BLED112 dongle (BGAPI) on a pseudo-terminal");
  app.add_flag("--bluez", bluez, "emulate BlueZ on a D-Bus bus (not in this version)");
  app.add_option("--bus-address", bus_address, "with --bluez: the private bus address");
  app.add_option("--link", link, "with --bled112: PATH becomes a symlink to the pseudo-terminal");
  app.add_option("--myo-upper", upper, "Myo CSV set streamed by the upper-arm armband")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--myo-forearm", forearm, "Myo CSV set streamed by the forearm armband")
      ->check(CLI::ExistingDirectory);
  app.add_option("--loops", config.loops, "passes over the recordings (default 1)")
      ->check(CLI::Range(1, 1000000));
  app.add_option(
      "--faults", faults,
      "comma-separated kind@T[+D][:upper|forearm], T and D in s after streaming "
      "starts: drop@T+D, stall@T+D, malformed@T, garbage@T, silent, lowbattery, wronguuid");
  app.add_option("--seed", seed, "seed of the burst pattern (default 1)");
  app.add_option("--sent-log", config.sent_log,
                 "write kind,band,row,loop,sensor_ns,sent_ns of every sample sent here (CSV)");
  app.add_option("--wait-timeout", config.wait_timeout_s,
                 "exit 1 when no client started streaming within S seconds (default 60)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (bluez) {
    std::cerr << "tonus-myo-emulator: --bluez is not implemented in this version (use --bled112)\n";
    return 1;
  }
  if (!bled112 || link.empty()) {
    std::cerr << "tonus-myo-emulator: --bled112 --link PATH is required\n";
    return 2;
  }
  config.burst.seed = seed;
  try {
    config.faults = ParseFaults(faults);
  } catch (const std::exception& e) {
    std::cerr << "tonus-myo-emulator: --faults: " << e.what() << "\n";
    return 1;
  }
  config.armbands.push_back({upper, kEmulatorUpperAddress, "Myo upper arm", -52, 87});
  if (!forearm.empty())
    config.armbands.push_back({forearm, kEmulatorForearmAddress, "Myo forearm", -61, 64});

  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(link)) && !fs::is_symlink(fs::symlink_status(link))) {
    std::cerr << "tonus-myo-emulator: --link " << link << " exists and is not a symlink\n";
    return 1;
  }
  int master = -1;
  std::string slave;
  try {
    OpenPseudoTerminal(&master, &slave);
  } catch (const std::exception& e) {
    std::cerr << "tonus-myo-emulator: " << e.what() << "\n";
    return 1;
  }
  fs::remove(link, ec);
  const std::string tmp = link + ".tmp" + std::to_string(::getpid());
  fs::create_symlink(slave, tmp, ec);
  if (!ec) fs::rename(tmp, link, ec);  // appears atomically: a client never sees a partial one
  if (ec) {
    std::cerr << "tonus-myo-emulator: cannot create symlink " << link << ": " << ec.message()
              << "\n";
    return 1;
  }
  ::signal(SIGINT, OnSignal);
  ::signal(SIGTERM, OnSignal);
  ::signal(SIGPIPE, SIG_IGN);
  std::printf("emulator: %s -> %s, upper arm %s%s%s\n", link.c_str(), slave.c_str(),
              kEmulatorUpperAddress, forearm.empty() ? "" : ", forearm ",
              forearm.empty() ? "" : kEmulatorForearmAddress);
  std::fflush(stdout);
  int code = 0;
  try {
    const EmulatorReport r = RunEmulator(config, master, &g_stop);
    for (std::size_t b = 0; b < config.armbands.size(); ++b)
      std::printf("emulator: armband %zu emg sent %llu lost %llu, imu sent %llu lost %llu\n", b,
                  static_cast<unsigned long long>(r.emg_sent[b]),
                  static_cast<unsigned long long>(r.emg_lost[b]),
                  static_cast<unsigned long long>(r.imu_sent[b]),
                  static_cast<unsigned long long>(r.imu_lost[b]));
    std::printf("emulator: %d connection(s)\n", r.connections);
    if (!r.streamed && !g_stop) {
      std::cerr << "tonus-myo-emulator: no client started streaming within "
                << config.wait_timeout_s << " s\n";
      code = 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "tonus-myo-emulator: " << e.what() << "\n";
    code = 1;
  }
  fs::remove(link, ec);
  return code;
}
