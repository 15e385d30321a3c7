#include "services/acquisition/myo_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <thread>

#include "recording/myo_csv.hpp"

namespace tonus::acquisition {
namespace {
constexpr double kPi = 3.14159265358979323846;
const char* kBandNames[2] = {"upper_arm", "forearm"};
const char* LinkName(LinkState s) {
  return s == LinkState::kStreaming    ? "streaming"
         : s == LinkState::kConnecting ? "connecting"
                                       : "down";
}
}  // namespace

MyoNodeConfig::MyoNodeConfig() {
  emg_stamps.nominal_rate_hz = 200.0;
  emg_stamps.window = 2000;     // notifications: 20 s at 100 notifications/s
  emg_stamps.hold = 32;         // 320 ms of notifications to tell a backlog from a loss
  emg_stamps.loss_quantum = 8;  // smaller EMG losses show in the characteristic rotation
  imu_stamps.nominal_rate_hz = 50.0;
  imu_stamps.window = 1000;  // 20 s
  imu_stamps.min_fit_points = 100;
  imu_stamps.hold = 16;  // 320 ms
}

bool MyoNodeConfig::IsValid(std::string* why) const {
  std::string w;
  if (!bled112.IsValid(&w)) {
    *why = w;
    return false;
  }
  if (!emg_stamps.IsValid(&w)) {
    *why = "stamps.emg." + w;
    return false;
  }
  if (!imu_stamps.IsValid(&w)) {
    *why = "stamps.imu." + w;
    return false;
  }
  std::ostringstream s;
  if (!(status_period_s > 0))
    s << "status_period_s = " << status_period_s << " must be > 0";
  else if (!(duration_s >= 0))
    s << "duration_s = " << duration_s << " must be >= 0";
  *why = s.str();
  return why->empty();
}

MyoNode::MyoNode(const MyoNodeConfig& config, dds::Transport& transport,
                 const dds::EndpointOptions& emg_options, const dds::EndpointOptions& imu_options,
                 const dds::EndpointOptions& status_options)
    : config_(config), transport_(transport) {
  emg_pub_ = transport.CreatePublisher<msg::EmgSample>(emg_options);
  imu_pub_ = transport.CreatePublisher<msg::ImuSample>(imu_options);
  status_pub_ = transport.CreatePublisher<msg::MyoStatus>(status_options);
  for (std::size_t b = 0; b < config.bled112.addresses.size(); ++b) {
    emg_stamps_.emplace_back(config.emg_stamps);
    imu_stamps_.emplace_back(config.imu_stamps);
  }
  clock_offset_ns_ = service::SystemNowNs() - service::SteadyNowNs();
  const int64_t offset = clock_offset_ns_;
  client_ = std::make_unique<Bled112Client>(config.bled112, this,
                                            [offset] { return service::SteadyNowNs() + offset; });
}

void MyoNode::Push(const Event& e) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (events_.size() >= kMaxEvents) {
      ++events_dropped_;
      return;
    }
    events_.push_back(e);
  }
  cv_.notify_one();
}

void MyoNode::OnEmg(int band, int characteristic, int64_t arrival_ns,
                    const myo::EmgNotification& n) {
  Event e;
  e.kind = Event::Kind::kEmg;
  e.band = band;
  e.characteristic = characteristic;
  e.arrival_ns = arrival_ns;
  e.emg = n;
  Push(e);
}
void MyoNode::OnImu(int band, int64_t arrival_ns, const myo::ImuNotification& n) {
  Event e;
  e.kind = Event::Kind::kImu;
  e.band = band;
  e.arrival_ns = arrival_ns;
  e.imu = n;
  Push(e);
}
void MyoNode::OnBattery(int band, uint8_t percent) {
  Event e;
  e.kind = Event::Kind::kBattery;
  e.band = band;
  e.battery = percent;
  Push(e);
}
void MyoNode::OnLink(int band, LinkState state) {
  Event e;
  e.kind = Event::Kind::kLink;
  e.band = band;
  e.link = state;
  e.reconnects = client_->reconnects(band);  // reader thread: the client's own
  e.connect_failures = client_->connect_failures(band);
  Push(e);
}
void MyoNode::OnRssi(int band, int dbm) {
  Event e;
  e.kind = Event::Kind::kRssi;
  e.band = band;
  e.rssi = dbm;
  Push(e);
}
void MyoNode::OnMalformed(int band) {
  Event e;
  e.kind = Event::Kind::kMalformed;
  e.band = band;
  Push(e);
}

void MyoNode::Handle(const Event& e) {
  const auto b = static_cast<std::size_t>(e.band);
  switch (e.kind) {
    case Event::Kind::kEmg:
      return HandleEmg(e.band, e.characteristic, e.arrival_ns, e.emg);
    case Event::Kind::kImu:
      return HandleImu(e.band, e.arrival_ns, e.imu);
    case Event::Kind::kBattery:
      counters_[b].battery = e.battery;
      if (e.battery < 10) spdlog::warn("myo: armband {} battery at {} %", e.band, e.battery);
      return;
    case Event::Kind::kLink:
      counters_[b].connect_failures = e.connect_failures;
      return HandleLink(e.band, e.link, e.reconnects);
    case Event::Kind::kRssi:
      counters_[b].rssi = e.rssi;
      return;
    case Event::Kind::kMalformed:
      ++counters_[b].malformed;
      return;
  }
}

std::size_t MyoNode::DrainEvents() {
  std::deque<Event> batch;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    batch.swap(events_);
  }
  for (const auto& e : batch) Handle(e);
  return batch.size();
}

void MyoNode::HandleEmg(int band, int characteristic, int64_t arrival_ns,
                        const myo::EmgNotification& n) {
  const auto b = static_cast<std::size_t>(band);
  // The Myo sends its EMG notifications on characteristics 0, 1, 2, 3, 0, ... in turn: a skip
  // is a lost (or malformed) notification of 2 samples.
  uint64_t known_lost = 0;
  if (next_characteristic_[b] >= 0 && characteristic != next_characteristic_[b])
    known_lost = 2 * static_cast<uint64_t>((characteristic - next_characteristic_[b] + 4) % 4);
  next_characteristic_[b] = (characteristic + 1) % 4;
  streamed_[b] = true;
  int count = 0;
  const uint64_t id = emg_stamps_[b].Add(arrival_ns, 2, known_lost, out_.data(), &count);
  emg_held_[b][id % kRing] = n;
  PublishEmg(b, out_.data(), count);
}

void MyoNode::PublishEmg(std::size_t b, const myo::StampedBatch* batches, int count) {
  for (int c = 0; c < count; ++c) {
    const myo::StampedBatch& batch = batches[c];
    const myo::EmgNotification& n = emg_held_[b][batch.id % kRing];
    for (int i = 0; i < batch.n; ++i) {
      msg::EmgSample m;
      m.stamp_ns = batch.stamps[static_cast<std::size_t>(i)];
      m.source_stamp_ns = m.stamp_ns;
      m.armband = static_cast<uint8_t>(b);
      m.seq = static_cast<uint32_t>(batch.first_index + static_cast<uint64_t>(i));  // wraps
      m.emg = n.samples[static_cast<std::size_t>(i)];
      emg_pub_->Publish(m);
      if (!config_.csv_dir.empty()) emg_rows_[b].push_back({m.stamp_ns, m.emg});
    }
    counters_[b].emg += static_cast<uint64_t>(batch.n);
  }
  counters_[b].emg_missing = emg_stamps_[b].stats().missing;
}

void MyoNode::HandleImu(int band, int64_t arrival_ns, const myo::ImuNotification& n) {
  const auto b = static_cast<std::size_t>(band);
  streamed_[b] = true;
  int count = 0;
  const uint64_t id = imu_stamps_[b].Add(arrival_ns, 1, 0, out_.data(), &count);
  imu_held_[b][id % kRing] = n;
  PublishImu(b, out_.data(), count);
}

void MyoNode::PublishImu(std::size_t b, const myo::StampedBatch* batches, int count) {
  for (int c = 0; c < count; ++c) {
    const myo::StampedBatch& batch = batches[c];
    const myo::ImuNotification& n = imu_held_[b][batch.id % kRing];
    msg::ImuSample m;
    m.stamp_ns = batch.stamps[0];
    m.source_stamp_ns = m.stamp_ns;
    m.armband = static_cast<uint8_t>(b);
    m.seq = static_cast<uint32_t>(batch.first_index);
    m.orientation = n.orientation;
    for (int k = 0; k < 3; ++k) {
      m.accel[k] = n.accel[k] * recording::kStandardGravity;  // g -> m/s^2
      m.gyro[k] = n.gyro[k] * kPi / 180.0;                    // deg/s -> rad/s
    }
    imu_pub_->Publish(m);
    if (!config_.csv_dir.empty()) {
      recording::ImuRecord r;
      r.stamp_ns = m.stamp_ns;
      r.orientation = Eigen::Quaterniond(m.orientation[3], m.orientation[0], m.orientation[1],
                                         m.orientation[2]);
      r.accel = Eigen::Vector3d(m.accel[0], m.accel[1], m.accel[2]);
      r.gyro = Eigen::Vector3d(m.gyro[0], m.gyro[1], m.gyro[2]);
      r.has_accel = r.has_gyro = true;
      imu_rows_[b].push_back(r);
    }
    ++counters_[b].imu;
  }
  counters_[b].imu_missing = imu_stamps_[b].stats().missing;
}

// Suspect stretches are decided when enough notifications followed; when none follow (the
// stream stopped, the link dropped) they are decided after hold_timeout_s, or at the end.
void MyoNode::FlushHeld(int band) {
  const int64_t now = service::SteadyNowNs() + clock_offset_ns_;
  const auto timeout = static_cast<int64_t>(config_.hold_timeout_s * 1e9);
  for (std::size_t b = 0; b < emg_stamps_.size(); ++b) {
    const bool all = band == -1 || band == static_cast<int>(b);
    auto& e = emg_stamps_[b];
    if (e.held() > 0 && (all || now - e.held_since_ns() > timeout))
      PublishEmg(b, out_.data(), e.Flush(out_.data()));
    auto& i = imu_stamps_[b];
    if (i.held() > 0 && (all || now - i.held_since_ns() > timeout))
      PublishImu(b, out_.data(), i.Flush(out_.data()));
  }
}

void MyoNode::HandleLink(int band, LinkState state, uint64_t reconnects) {
  const auto b = static_cast<std::size_t>(band);
  counters_[b].link = state;
  counters_[b].reconnects = reconnects;
  if (state != LinkState::kStreaming) FlushHeld(band);  // what came before the link went
  if (state == LinkState::kConnecting) {
    // Notifications may flow before the configuration finished (after set mode).
    next_characteristic_[b] = -1;
    if (streamed_[b]) {  // a reconnect: the samples in between are lost
      emg_stamps_[b].Discontinuity();
      imu_stamps_[b].Discontinuity();
    }
  }
}

void MyoNode::ReportStatus(bool exiting) {
  for (std::size_t b = 0; b < emg_stamps_.size(); ++b) {
    auto& c = counters_[b];
    const auto& e = emg_stamps_[b].stats();
    const auto& i = imu_stamps_[b].stats();
    c.gaps = e.gaps + i.gaps;
    c.emg_rate_hz = e.rate_hz;
    c.imu_rate_hz = i.rate_hz;
    c.emg_jitter_ms = e.jitter_ns * 1e-6;
    spdlog::info(
        "myo: {} {} battery {} % rssi {} dBm emg {} ({:.2f} Hz, jitter {:.2f} ms) imu {} ({:.2f} "
        "Hz) gaps {} missing {}+{} malformed {} reconnects {} connect failures {}",
        kBandNames[b], LinkName(c.link), c.battery, c.rssi, c.emg, c.emg_rate_hz, c.emg_jitter_ms,
        c.imu, c.imu_rate_hz, c.gaps, c.emg_missing, c.imu_missing, c.malformed, c.reconnects,
        c.connect_failures);
    msg::MyoStatus m;
    m.stamp_ns = service::SystemNowNs();
    m.source_stamp_ns = m.stamp_ns;
    m.armband = static_cast<uint8_t>(b);
    m.address.Set(config_.bled112.addresses[b]);
    m.link = static_cast<uint8_t>(c.link == LinkState::kStreaming    ? msg::MyoLink::kStreaming
                                  : c.link == LinkState::kConnecting ? msg::MyoLink::kConnecting
                                                                     : msg::MyoLink::kDown);
    m.battery = c.battery;
    m.rssi = c.rssi;
    m.seq = status_seq_[b]++;
    m.exiting = exiting;
    m.emg_rate_hz = c.emg_rate_hz;
    m.imu_rate_hz = c.imu_rate_hz;
    m.emg_jitter_ms = c.emg_jitter_ms;
    m.emg_samples = c.emg;
    m.imu_samples = c.imu;
    m.emg_missing = c.emg_missing;
    m.imu_missing = c.imu_missing;
    m.gaps = c.gaps;
    m.malformed = c.malformed;
    m.reconnects = c.reconnects;
    m.connect_failures = c.connect_failures;
    if (!status_pub_->Publish(m)) spdlog::warn("myo: status of {} not published", kBandNames[b]);
  }
}

void MyoNode::WriteCsv() const {
  if (config_.csv_dir.empty()) return;
  for (std::size_t b = 0; b < emg_stamps_.size(); ++b) {
    const std::string dir = config_.csv_dir + "/" + kBandNames[b];
    std::filesystem::create_directories(dir);
    int64_t first = 0;
    if (!emg_rows_[b].empty()) first = emg_rows_[b].front().stamp_ns;
    if (!imu_rows_[b].empty() && (first == 0 || imu_rows_[b].front().stamp_ns < first))
      first = imu_rows_[b].front().stamp_ns;
    const std::string tag = std::to_string(first / 1'000'000'000);
    recording::WriteMyoCsvSet(recording::MyoCsvSetPaths(dir, "", tag), emg_rows_[b], imu_rows_[b]);
    spdlog::info("myo: wrote {} EMG and {} IMU rows to {}", emg_rows_[b].size(),
                 imu_rows_[b].size(), dir);
  }
}

int MyoNode::Run(service::ShutdownFlag shutdown) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto next_status = start + std::chrono::duration<double>(config_.status_period_s);
  std::thread reader([this] {
    while (!stop_reader_.load(std::memory_order_relaxed)) client_->Step(20'000'000);
    client_->Close();
  });
  while (!shutdown.requested()) {
    if (config_.duration_s > 0 &&
        Clock::now() - start >= std::chrono::duration<double>(config_.duration_s))
      break;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(20), [this] { return !events_.empty(); });
    }
    DrainEvents();
    service::LogStatusEvents(transport_, "myo");  // matches, incompatible QoS, overflows
    FlushHeld(-2);
    if (Clock::now() >= next_status) {
      ReportStatus(false);
      next_status += std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(config_.status_period_s));
    }
  }
  stop_reader_.store(true);
  reader.join();
  DrainEvents();
  FlushHeld(-1);
  ReportStatus(true);
  // The exiting status is the one subscribers read the session's totals from: give the reliable
  // writers time to deliver it (and the last samples) before the participant goes away; an
  // unacknowledged status was lost at exit under load (CI, stop 9).
  status_pub_->WaitForAcknowledgments(std::chrono::milliseconds(500));
  emg_pub_->WaitForAcknowledgments(std::chrono::milliseconds(200));
  imu_pub_->WaitForAcknowledgments(std::chrono::milliseconds(200));
  WriteCsv();
  if (events_dropped_ > 0)
    spdlog::warn("myo: {} events dropped (the worker fell behind by {} events)", events_dropped_,
                 kMaxEvents);
  for (std::size_t b = 0; b < emg_stamps_.size(); ++b) {
    const auto& c = counters_[b];
    std::printf(
        "myo: %s emg %llu missing %llu imu %llu missing %llu gaps %llu malformed %llu "
        "reconnects %llu\n",
        kBandNames[b], static_cast<unsigned long long>(c.emg),
        static_cast<unsigned long long>(c.emg_missing), static_cast<unsigned long long>(c.imu),
        static_cast<unsigned long long>(c.imu_missing), static_cast<unsigned long long>(c.gaps),
        static_cast<unsigned long long>(c.malformed),
        static_cast<unsigned long long>(c.reconnects));
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace tonus::acquisition
