#pragma once
// tonus-myo-emulator --bled112: a BLED112 dongle with one or two Myo armbands behind it, on a
// pseudo-terminal (docs/acquisition.md, "Emulator"). It answers the BGAPI exchange of
// tonus-myo (hello, disconnect, scan, connect direct, find information, attribute write, read
// by handle), serves a GATT table with the Myo UUIDs, and streams a Myo Data Capture CSV set
// per armband at the recording's pace with the BLE-like burst pattern of myo/burst_model.hpp.
//
// Sensor time: the recording's clock starts (S0, system clock) when the first armband is set
// to stream; a row with CSV stamp t is sampled at S0 + (t - t_first) (+ k x loop period in loop
// k), whether or not anything receives it. A notification is ready when its last sample is,
// and leaves at the burst model's next connection event. Samples of an armband that is not
// streaming (not yet configured, link dropped, stalled) are lost, and so recorded.
#include <cstdint>
#include <string>
#include <vector>

#include "myo/bgapi.hpp"
#include "myo/burst_model.hpp"
#include "myo/gatt.hpp"

namespace tonus::acquisition {

// Fixed addresses of the emulated armbands (documented; tonus-myo's defaults).
inline constexpr char kEmulatorUpperAddress[] = "C0:FF:EE:00:00:01";
inline constexpr char kEmulatorForearmAddress[] = "C0:FF:EE:00:00:02";

// One fault (--faults "kind@T[+D][:band]", comma separated; T, D in s after S0).
struct Fault {
  enum class Kind {
    kDrop,        // link lost at T, the armband back (connectable) after D
    kStall,       // no notifications from T for D (link up; the samples are lost)
    kMalformed,   // the EMG notification due at T is sent 15 bytes long (its 2 samples lost)
    kGarbage,     // 9 bytes of noise on the serial line at T
    kSilent,      // the armband never answers a connection (T, D unused)
    kLowBattery,  // battery reads 4 %
    kWrongUuid,   // the GATT table (and the advertisement) on another base UUID: not a Myo
  };
  Kind kind = Kind::kDrop;
  double at_s = 0.0;
  double duration_s = 0.0;
  int band = 0;  // 0 upper, 1 forearm
};
// Parses a fault list; throws std::invalid_argument naming the item.
std::vector<Fault> ParseFaults(const std::string& spec);

struct EmulatedArmband {
  std::string csv_dir;   // Myo Data Capture CSV set
  std::string address;   // "AA:BB:CC:DD:EE:FF"
  std::string name;      // advertised name
  int8_t rssi = -55;     // dBm in scan responses
  uint8_t battery = 87;  // percent
};

struct EmulatorConfig {
  std::vector<EmulatedArmband> armbands;  // 1 or 2: index 0 upper arm, 1 forearm
  int loops = 1;                          // passes over the recording, >= 1
  std::vector<Fault> faults;
  myo::BurstPattern burst;
  double wait_timeout_s = 60.0;  // exit 1 when no armband was set to stream by then
  double linger_s = 1.0;         // s the dongle stays after the last notification (the
                                 // client reads what is buffered: a closed pty drops it)
  std::string sent_log;          // CSV of every sample sent ("" = none)
};

// What the emulator did (also written to sent_log: kind,band,row,loop,sensor_ns,sent_ns per
// sample; sent_ns = system time when its notification was written to the pty).
struct EmulatorReport {
  uint64_t emg_sent[2] = {0, 0}, imu_sent[2] = {0, 0};
  uint64_t emg_lost[2] = {0, 0}, imu_lost[2] = {0, 0};
  int connections = 0;
  bool streamed = false;
};

// Runs on `master` (the pty master) until the last loop is streamed (or `stop` becomes true);
// returns the report. Throws std::runtime_error on unreadable CSV sets.
EmulatorReport RunEmulator(const EmulatorConfig& config, int master, const volatile bool* stop);

}  // namespace tonus::acquisition
