#pragma once
// The BLED112 backend of tonus-myo: drives the dongle over BGAPI (myo/bgapi.hpp) to find,
// connect and configure up to two Myo armbands and hands every notification to a sink, with
// its arrival time. Single-threaded: every call runs on the caller's (the node's worker)
// thread; while one armband is being connected, the other's notifications keep flowing to
// the sink (every wait pumps the serial line).
//
// Exchange per armband (docs/acquisition.md): gap_end_procedure; gap_connect_direct(address)
// and connection_status (or a timeout -> gap_end_procedure, retry with backoff);
// attclient_find_information(1..0xffff) -> the handles of the command, IMU, 4 EMG and battery
// characteristics and their CCCDs (a device without the Myo UUIDs is refused); CCCD writes
// 01 00 (IMU, EMG 0..3), set sleep mode never, set mode (EMG raw, IMU data, classifier off),
// vibrate short; read battery. A connection_disconnected event, or the port going away,
// makes the armband reconnect with exponential backoff.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "myo/bgapi.hpp"
#include "myo/gatt.hpp"

namespace tonus::acquisition {

enum class LinkState : uint8_t { kDisconnected = 0, kConnecting = 1, kStreaming = 2 };

class MyoSink {
 public:
  virtual ~MyoSink() = default;
  // EMG notification of armband `band` from EMG characteristic `characteristic` (0..3).
  virtual void OnEmg(int band, int characteristic, int64_t arrival_ns,
                     const myo::EmgNotification& n) = 0;
  virtual void OnImu(int band, int64_t arrival_ns, const myo::ImuNotification& n) = 0;
  virtual void OnBattery(int band, uint8_t percent) = 0;
  virtual void OnLink(int band, LinkState state) = 0;
  virtual void OnMalformed(int band) = 0;            // a payload that did not decode
  virtual void OnRssi(int /*band*/, int /*dbm*/) {}  // signal strength, about once a second
};

struct Bled112Config {
  std::string port;                    // serial device or the emulator's --link
  std::vector<std::string> addresses;  // armband i's address (i = 0 upper arm, 1 forearm)
  double connect_timeout_s = 3.0;      // s for connection_status after connect_direct
  double procedure_timeout_s = 2.0;    // s for a response or procedure_completed
  double backoff_initial_s = 0.25;     // s before the first retry; doubles each failure
  double backoff_max_s = 5.0;          // s, upper bound of the backoff
  double rssi_period_s = 1.0;          // s between RSSI reads of a streaming armband
  bool IsValid(std::string* why) const;
};

struct ScanEntry {
  std::string address, name;
  int rssi = 0;      // dBm, strongest seen
  bool myo = false;  // advertises the Myo control service
  int battery = -1;  // percent (read by connecting), -1 unknown
};

// Function returning the arrival clock: steady clock mapped to the system clock, ns.
using ArrivalClock = std::function<int64_t()>;

class Bled112Client {
 public:
  Bled112Client(Bled112Config config, MyoSink* sink, ArrivalClock clock);
  ~Bled112Client();
  Bled112Client(const Bled112Client&) = delete;
  Bled112Client& operator=(const Bled112Client&) = delete;

  // One step of the service loop, at most `budget_ns` long: opens the port when needed,
  // (re)connects armbands whose backoff expired, otherwise pumps notifications.
  void Step(int64_t budget_ns);
  // Scans for `seconds`, then connects to every Myo found to read its battery.
  std::vector<ScanEntry> Scan(double seconds);
  // Disconnects every armband (best effort) and closes the port.
  void Close();

  LinkState state(int band) const { return bands_.at(static_cast<std::size_t>(band)).state; }
  uint64_t reconnects(int band) const {
    return bands_.at(static_cast<std::size_t>(band)).reconnects;
  }
  uint64_t connect_failures(int band) const {
    return bands_.at(static_cast<std::size_t>(band)).connect_failures;
  }
  const bgapi::ParserStats& parser_stats() const { return parser_.stats(); }
  uint64_t port_failures() const { return port_failures_; }

 private:
  struct Band {
    bgapi::Address address{};
    std::string text;
    LinkState state = LinkState::kDisconnected;
    int conn = -1;
    uint16_t command = 0, imu = 0, battery = 0;
    std::array<uint16_t, 4> emg{};
    uint16_t imu_cccd = 0;
    std::array<uint16_t, 4> emg_cccd{};
    int64_t retry_at = 0;
    double backoff_s = 0;
    uint64_t reconnects = 0;
    uint64_t connect_failures = 0;
    int64_t rssi_at = 0;  // steady ns of the next RSSI read
    bool ever_streamed = false;
  };
  bool EnsurePort();
  void LosePort();
  void Connect(std::size_t b);
  void ReadRssi(std::size_t b);
  bool Discover(Band& band);
  bool Write(Band& band, uint16_t handle, const uint8_t* data, std::size_t n);
  int ReadBattery(Band& band);
  void Fail(Band& band, const std::string& why);
  // Sends a command and pumps until its response (same class/id); false on timeout / no port.
  bool Request(const std::vector<uint8_t>& frame, bgapi::Result* result);
  // Pumps until pred() or the timeout; false on timeout / no port.
  bool WaitFor(const std::function<bool()>& pred, double timeout_s);
  void Pump(int64_t timeout_ns);
  void Dispatch(const bgapi::Frame& f);
  int64_t Now() const;

  Bled112Config config_;
  MyoSink* sink_;
  ArrivalClock clock_;
  std::vector<Band> bands_;
  int fd_ = -1;
  int64_t port_retry_at_ = 0;
  double port_backoff_s_ = 0;
  uint64_t port_failures_ = 0;
  bgapi::FrameParser parser_{bgapi::Direction::kFromDongle};
  // What the waits look for.
  bool have_response_ = false;
  uint8_t want_cls_ = 0, want_id_ = 0;
  bgapi::Result response_;
  bgapi::Frame response_frame_;  // the response itself (for layouts other than a result)
  bool have_status_ = false;
  bgapi::ConnectionStatus status_;
  bool have_completed_ = false;
  bgapi::ProcedureCompleted completed_;
  int completed_conn_ = -1;
  std::vector<bgapi::InformationFound> found_;
  int found_conn_ = -1;
  int read_conn_ = -1;
  uint16_t read_handle_ = 0;
  int read_value_ = -1;
  std::vector<ScanEntry>* scan_ = nullptr;
};

}  // namespace tonus::acquisition
