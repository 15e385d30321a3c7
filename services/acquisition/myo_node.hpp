#pragma once
// tonus-myo's node: the backend's notifications -> per-sample stamps (myo/stamps.hpp) ->
// rt/tonus/myo/emg and rt/tonus/myo/imu, exactly as tonus-replay publishes them (armband 0
// upper arm / 1 forearm, seq = per-armband sample index, which jumps over lost samples,
// stamp_ns = source_stamp_ns = reconstructed sensor time, IMU in SI units), and optionally the
// same samples as Myo Data Capture CSV sets (--csv DIR: DIR/upper_arm/, DIR/forearm/).
// Per armband, rt/tonus/myo/status every status period and once on exit (ReportStatus).
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dds/transport.hpp"
#include "myo/stamps.hpp"
#include "recording/records.hpp"
#include "services/acquisition/bled112_client.hpp"
#include "services/common/service.hpp"

namespace tonus::acquisition {

struct MyoNodeConfig {
  Bled112Config bled112;
  myo::StampConfig emg_stamps;   // nominal 200 Hz
  myo::StampConfig imu_stamps;   // nominal 50 Hz
  double status_period_s = 1.0;  // s between status log lines
  double duration_s = 0.0;       // s to run, 0 = until SIGINT/SIGTERM
  double hold_timeout_s = 0.5;   // s a suspect stretch may be held when no more data comes
  std::string csv_dir;           // "" = no CSV
  MyoNodeConfig();
  bool IsValid(std::string* why) const;
};

// Per-armband counters (what the status line and the end-of-run summary print).
struct ArmbandCounters {
  LinkState link = LinkState::kDisconnected;
  int battery = -1;                           // percent, -1 unknown
  uint64_t emg = 0, imu = 0;                  // samples published
  uint64_t emg_missing = 0, imu_missing = 0;  // samples known lost (seq jumps)
  uint64_t gaps = 0;                          // EMG + IMU gaps
  uint64_t malformed = 0;                     // payloads that did not decode
  uint64_t reconnects = 0;
  uint64_t connect_failures = 0;  // failed connection attempts
  int rssi = 0;                   // dBm, 0 unknown
  double emg_rate_hz = 0, imu_rate_hz = 0;
  double emg_jitter_ms = 0;
};

// Threads: a reader thread runs the BLED112 client (serial I/O, arrival stamps taken as the
// bytes are read) and queues what the sink receives; the worker (Run's thread) stamps,
// publishes and writes, so a publisher that blocks (a reliable writer waiting for
// acknowledgements) never delays the serial reads and so never distorts arrival times.
class MyoNode : public MyoSink {
 public:
  MyoNode(const MyoNodeConfig& config, dds::Transport& transport,
          const dds::EndpointOptions& emg_options, const dds::EndpointOptions& imu_options,
          const dds::EndpointOptions& status_options);
  // Runs until shutdown or the configured duration; returns the exit code (0).
  int Run(service::ShutdownFlag shutdown);
  const ArmbandCounters& counters(int band) const {
    return counters_[static_cast<std::size_t>(band)];
  }

  // MyoSink (reader thread): queue the event.
  void OnEmg(int band, int characteristic, int64_t arrival_ns,
             const myo::EmgNotification& n) override;
  void OnImu(int band, int64_t arrival_ns, const myo::ImuNotification& n) override;
  void OnBattery(int band, uint8_t percent) override;
  void OnLink(int band, LinkState state) override;
  void OnMalformed(int band) override;
  void OnRssi(int band, int dbm) override;

 private:
  struct Event {
    enum class Kind : uint8_t { kEmg, kImu, kBattery, kLink, kMalformed, kRssi } kind = Kind::kEmg;
    int band = 0;
    int characteristic = 0;
    int64_t arrival_ns = 0;
    myo::EmgNotification emg;
    myo::ImuNotification imu;
    uint8_t battery = 0;
    LinkState link = LinkState::kDisconnected;
    uint64_t reconnects = 0;
    uint64_t connect_failures = 0;
    int rssi = 0;
  };
  void Push(const Event& e);
  void Handle(const Event& e);  // worker thread
  void HandleEmg(int band, int characteristic, int64_t arrival_ns, const myo::EmgNotification& n);
  void HandleImu(int band, int64_t arrival_ns, const myo::ImuNotification& n);
  void HandleLink(int band, LinkState state, uint64_t reconnects);
  std::size_t DrainEvents();

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Event> events_;
  uint64_t events_dropped_ = 0;
  static constexpr std::size_t kMaxEvents = 1 << 16;  // ~100 s of two armbands
  std::atomic<bool> stop_reader_{false};
  // Updates the counters from the reconstructors, logs a line and publishes rt/tonus/myo/status
  // per armband.
  void ReportStatus(bool exiting);
  void WriteCsv() const;
  void PublishEmg(std::size_t band, const myo::StampedBatch* batches, int count);
  void PublishImu(std::size_t band, const myo::StampedBatch* batches, int count);
  // Decides held stretches: of every armband held longer than hold_timeout_s, or all of
  // armband `band` (-1: of every armband) now.
  void FlushHeld(int band);

  // Payloads of notifications the reconstructors may still hold, by id (ring, > kMaxHold).
  static constexpr std::size_t kRing = 128;
  std::array<std::array<myo::EmgNotification, kRing>, 2> emg_held_{};
  std::array<std::array<myo::ImuNotification, kRing>, 2> imu_held_{};
  std::array<myo::StampedBatch, myo::StampReconstructor::kMaxHold + 1> out_{};

  MyoNodeConfig config_;
  dds::Transport& transport_;  // its status events are logged by the worker (Run)
  std::unique_ptr<dds::Publisher<msg::EmgSample>> emg_pub_;
  std::unique_ptr<dds::Publisher<msg::ImuSample>> imu_pub_;
  std::unique_ptr<dds::Publisher<msg::MyoStatus>> status_pub_;
  std::array<uint32_t, 2> status_seq_{{0, 0}};
  std::unique_ptr<Bled112Client> client_;
  std::vector<myo::StampReconstructor> emg_stamps_, imu_stamps_;
  std::array<ArmbandCounters, 2> counters_{};
  std::array<int, 2> next_characteristic_{{-1, -1}};
  std::array<bool, 2> streamed_{{false, false}};
  std::array<std::vector<recording::EmgRecord>, 2> emg_rows_;
  std::array<std::vector<recording::ImuRecord>, 2> imu_rows_;
  int64_t clock_offset_ns_ = 0;  // system - steady at start: arrival = steady + offset
};

}  // namespace tonus::acquisition
