#pragma once
// `mode: replay | live` of the services that pair topics by sensor time (posture, stiffness,
// damping) and of the retuner's publishing (issue 9 §2; docs/services-control.md "Replay and
// live mode"). replay (default): a sample waits until the other streams have passed its stamp,
// so the output does not depend on delivery timing (bit-identical at any replay speed). live: a
// sample is paired at once with the newest data there is (ages bounded and flagged), and the
// retuner publishes each new impedance as it arrives: lower latency, timing-dependent output.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "config/yaml_config.hpp"

namespace tonus::service {

enum class PairingMode : uint8_t { kReplay = 0, kLive = 1 };

inline const char* ToString(PairingMode m) { return m == PairingMode::kLive ? "live" : "replay"; }

// The service's `--mode replay|live` flag: overrides the config's `mode` when given.
inline void AddModeFlag(CLI::App& app, std::string* mode) {
  app.add_option("--mode", *mode,
                 "replay: deterministic pairing by sensor time (default) | live: newest data, "
                 "lowest latency (overrides the config's mode)")
      ->check(CLI::IsMember({"replay", "live"}));
}

// Reads the config's top-level `mode` (replay|live; another value is a ConfigError naming it);
// a non-empty `flag` (from AddModeFlag) wins.
inline PairingMode ReadPairingMode(config::ConfigReader& r, const std::string& flag) {
  std::string mode = "replay";
  r.Choice("mode", {"replay", "live"}, &mode);
  if (!flag.empty()) mode = flag;
  return mode == "live" ? PairingMode::kLive : PairingMode::kReplay;
}

}  // namespace tonus::service
