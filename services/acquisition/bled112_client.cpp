#include "services/acquisition/bled112_client.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <thread>

#include "services/acquisition/serial_link.hpp"

namespace tonus::acquisition {

using namespace bgapi;

bool Bled112Config::IsValid(std::string* why) const {
  std::ostringstream s;
  Address a;
  if (port.empty())
    s << "port = \"\" must name the dongle's serial device";
  else if (addresses.empty() || addresses.size() > 2)
    s << "addresses: " << addresses.size() << " armbands, must be 1 or 2";
  else if (!ParseAddress(addresses[0], &a))
    s << "upper_arm.address = \"" << addresses[0] << "\" is not AA:BB:CC:DD:EE:FF";
  else if (addresses.size() > 1 && !ParseAddress(addresses[1], &a))
    s << "forearm.address = \"" << addresses[1] << "\" is not AA:BB:CC:DD:EE:FF";
  else if (!(connect_timeout_s > 0))
    s << "bled112.connect_timeout_s = " << connect_timeout_s << " must be > 0";
  else if (!(procedure_timeout_s > 0))
    s << "bled112.procedure_timeout_s = " << procedure_timeout_s << " must be > 0";
  else if (!(backoff_initial_s > 0))
    s << "bled112.backoff_initial_s = " << backoff_initial_s << " must be > 0";
  else if (!(backoff_max_s >= backoff_initial_s))
    s << "bled112.backoff_max_s = " << backoff_max_s << " must be >= backoff_initial_s";
  else if (!(rssi_period_s > 0))
    s << "bled112.rssi_period_s = " << rssi_period_s << " must be > 0";
  if (why != nullptr) *why = s.str();
  return s.str().empty();
}

Bled112Client::Bled112Client(Bled112Config config, MyoSink* sink, ArrivalClock clock)
    : config_(std::move(config)), sink_(sink), clock_(std::move(clock)) {
  for (const auto& text : config_.addresses) {
    Band b;
    ParseAddress(text, &b.address);
    b.text = text;
    bands_.push_back(b);
  }
}

Bled112Client::~Bled112Client() {
  if (fd_ >= 0) ::close(fd_);
}

int64_t Bled112Client::Now() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool Bled112Client::EnsurePort() {
  if (fd_ >= 0) return true;
  if (Now() < port_retry_at_) return false;
  try {
    fd_ = OpenSerial(config_.port);
  } catch (const std::exception& e) {
    ++port_failures_;
    port_backoff_s_ =
        std::min(config_.backoff_max_s,
                 port_backoff_s_ == 0 ? config_.backoff_initial_s : 2 * port_backoff_s_);
    port_retry_at_ = Now() + static_cast<int64_t>(port_backoff_s_ * 1e9);
    spdlog::warn("myo: {} (retry in {:.2f} s)", e.what(), port_backoff_s_);
    return false;
  }
  parser_ = FrameParser(Direction::kFromDongle);
  Result r;
  if (!Request(CmdHello(), &r)) {
    spdlog::warn("myo: {} does not answer BGAPI hello", config_.port);
    LosePort();
    return false;
  }
  // Connections left over from a previous run would hold the armbands: drop them.
  for (uint8_t h = 0; h < 3 && fd_ >= 0; ++h) Request(CmdDisconnect(h), &r);
  if (fd_ < 0) return false;
  port_backoff_s_ = 0;
  spdlog::info("myo: BLED112 on {}", config_.port);
  return true;
}

void Bled112Client::LosePort() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ++port_failures_;
  port_backoff_s_ = std::min(config_.backoff_max_s, port_backoff_s_ == 0 ? config_.backoff_initial_s
                                                                         : 2 * port_backoff_s_);
  port_retry_at_ = Now() + static_cast<int64_t>(port_backoff_s_ * 1e9);
  for (std::size_t b = 0; b < bands_.size(); ++b) {
    Band& band = bands_[b];
    band.conn = -1;
    band.retry_at = 0;
    if (band.state != LinkState::kDisconnected) {
      band.state = LinkState::kDisconnected;
      sink_->OnLink(static_cast<int>(b), LinkState::kDisconnected);
    }
  }
  spdlog::warn("myo: lost the dongle on {} (retry in {:.2f} s)", config_.port, port_backoff_s_);
}

void Bled112Client::Pump(int64_t timeout_ns) {
  if (fd_ < 0) return;
  uint8_t buf[1024];
  const long n = ReadSome(fd_, buf, sizeof(buf), timeout_ns);
  if (n < 0) {
    LosePort();
    return;
  }
  if (n == 0) return;
  parser_.Feed(buf, static_cast<std::size_t>(n), [&](const Frame& f) { Dispatch(f); });
}

bool Bled112Client::WaitFor(const std::function<bool()>& pred, double timeout_s) {
  const int64_t end = Now() + static_cast<int64_t>(timeout_s * 1e9);
  while (!pred()) {
    if (fd_ < 0) return false;
    const int64_t left = end - Now();
    if (left <= 0) return false;
    Pump(std::min<int64_t>(left, 20'000'000));
  }
  return true;
}

bool Bled112Client::Request(const std::vector<uint8_t>& frame, Result* result) {
  if (fd_ < 0) return false;
  want_cls_ = frame[2];
  want_id_ = frame[3];
  have_response_ = false;
  if (!WriteAll(fd_, frame.data(), frame.size())) {
    LosePort();
    return false;
  }
  if (!WaitFor([&] { return have_response_; }, config_.procedure_timeout_s)) return false;
  *result = response_;
  return true;
}

void Bled112Client::Dispatch(const Frame& f) {
  if (!f.event) {
    if (f.cls == want_cls_ && f.id == want_id_ && DecodeResult(f, &response_)) {
      response_frame_ = f;
      have_response_ = true;
    }
    return;
  }
  const int64_t arrival = clock_();
  auto band_of = [&](int conn) -> int {
    for (std::size_t b = 0; b < bands_.size(); ++b)
      if (bands_[b].conn == conn && conn >= 0) return static_cast<int>(b);
    return -1;
  };
  AttributeValue av;
  if (Decode(f, &av)) {
    const int b = band_of(av.connection);
    if (av.type == kAttValueRead && av.connection == read_conn_ && av.handle == read_handle_) {
      uint8_t pct = 0;
      read_value_ =
          myo::DecodeBattery(av.value, av.size, &pct) == myo::DecodeError::kNone ? pct : 255;
      return;
    }
    if (b < 0 || av.type == kAttValueRead) return;
    const Band& band = bands_[static_cast<std::size_t>(b)];
    if (av.handle == band.imu) {
      myo::ImuNotification n;
      if (myo::DecodeImu(av.value, av.size, &n) == myo::DecodeError::kNone)
        sink_->OnImu(b, arrival, n);
      else
        sink_->OnMalformed(b);
      return;
    }
    for (int i = 0; i < 4; ++i) {
      if (av.handle != band.emg[static_cast<std::size_t>(i)]) continue;
      myo::EmgNotification n;
      if (myo::DecodeEmg(av.value, av.size, &n) == myo::DecodeError::kNone)
        sink_->OnEmg(b, i, arrival, n);
      else
        sink_->OnMalformed(b);
      return;
    }
    if (av.handle == band.battery) {
      uint8_t pct = 0;
      if (myo::DecodeBattery(av.value, av.size, &pct) == myo::DecodeError::kNone)
        sink_->OnBattery(b, pct);
      else
        sink_->OnMalformed(b);
    }
    return;
  }
  ConnectionStatus cs;
  if (Decode(f, &cs)) {
    status_ = cs;
    have_status_ = true;
    return;
  }
  Disconnected dc;
  if (Decode(f, &dc)) {
    const int b = band_of(dc.connection);
    if (b < 0) return;
    Band& band = bands_[static_cast<std::size_t>(b)];
    spdlog::warn("myo: armband {} ({}) disconnected, reason 0x{:04x}", b, band.text, dc.reason);
    band.conn = -1;
    band.state = LinkState::kDisconnected;
    band.backoff_s = config_.backoff_initial_s;
    band.retry_at = Now() + static_cast<int64_t>(band.backoff_s * 1e9);
    sink_->OnLink(b, LinkState::kDisconnected);
    return;
  }
  ProcedureCompleted pc;
  if (Decode(f, &pc)) {
    if (pc.connection == completed_conn_) {
      completed_ = pc;
      have_completed_ = true;
    }
    return;
  }
  InformationFound inf;
  if (Decode(f, &inf)) {
    if (inf.connection == found_conn_) found_.push_back(inf);
    return;
  }
  ScanResponse sr;
  if (Decode(f, &sr) && scan_ != nullptr) {
    const std::string addr = FormatAddress(sr.sender);
    auto it = std::find_if(scan_->begin(), scan_->end(),
                           [&](const ScanEntry& e) { return e.address == addr; });
    if (it == scan_->end()) {
      scan_->push_back({addr, "", sr.rssi, false, -1});
      it = scan_->end() - 1;
    }
    it->rssi = std::max(it->rssi, static_cast<int>(sr.rssi));
    std::string name;
    if (AdvertisedName(sr.data.data(), sr.data_size, &name)) it->name = name;
    if (AdvertisesUuid(sr.data.data(), sr.data_size, myo::MyoUuid(myo::MyoId::kControlService)))
      it->myo = true;
  }
}

void Bled112Client::Fail(Band& band, const std::string& why) {
  Result r;
  if (band.conn >= 0 && fd_ >= 0) Request(CmdDisconnect(static_cast<uint8_t>(band.conn)), &r);
  band.conn = -1;
  ++band.connect_failures;
  band.backoff_s = std::min(config_.backoff_max_s,
                            band.backoff_s == 0 ? config_.backoff_initial_s : 2 * band.backoff_s);
  band.retry_at = Now() + static_cast<int64_t>(band.backoff_s * 1e9);
  const int b = static_cast<int>(&band - bands_.data());
  spdlog::warn("myo: armband {} ({}): {} (retry in {:.2f} s)", b, band.text, why, band.backoff_s);
  if (band.state != LinkState::kDisconnected) {
    band.state = LinkState::kDisconnected;
    sink_->OnLink(b, LinkState::kDisconnected);
  }
}

bool Bled112Client::Discover(Band& band) {
  found_.clear();
  found_conn_ = band.conn;
  have_completed_ = false;
  completed_conn_ = band.conn;
  Result r;
  if (!Request(CmdFindInformation(static_cast<uint8_t>(band.conn), 1, 0xffff), &r) || r.result != 0)
    return false;
  if (!WaitFor([&] { return have_completed_; }, config_.procedure_timeout_s)) return false;
  found_conn_ = -1;
  std::sort(found_.begin(), found_.end(), [](const InformationFound& a, const InformationFound& b) {
    return a.handle < b.handle;
  });
  band.command = band.imu = band.battery = band.imu_cccd = 0;
  band.emg = {};
  band.emg_cccd = {};
  int last = -1;  // characteristic the next CCCD belongs to: 0 IMU, 1..4 EMG i-1
  for (const auto& e : found_) {
    if (e.uuid_size == 16) {
      uint16_t id = 0;
      last = -1;
      if (!myo::IsMyoUuid(e.uuid, &id)) continue;
      const int emg = myo::EmgCharacteristicIndex(id);
      if (id == static_cast<uint16_t>(myo::MyoId::kCommandCharacteristic)) band.command = e.handle;
      if (id == static_cast<uint16_t>(myo::MyoId::kImuDataCharacteristic)) {
        band.imu = e.handle;
        last = 0;
      }
      if (emg >= 0) {
        band.emg[static_cast<std::size_t>(emg)] = e.handle;
        last = 1 + emg;
      }
      continue;
    }
    const uint16_t v = static_cast<uint16_t>(e.uuid[0] | (e.uuid[1] << 8));
    if (v == myo::kUuidBatteryLevel) {
      band.battery = e.handle;
      last = -1;
    } else if (v == myo::kUuidClientConfig && last >= 0) {
      if (last == 0)
        band.imu_cccd = e.handle;
      else
        band.emg_cccd[static_cast<std::size_t>(last - 1)] = e.handle;
      last = -1;
    } else if (v != myo::kUuidClientConfig) {
      last = -1;
    }
  }
  bool ok = band.command != 0 && band.imu != 0 && band.imu_cccd != 0;
  for (int i = 0; i < 4; ++i)
    ok = ok && band.emg[static_cast<std::size_t>(i)] != 0 &&
         band.emg_cccd[static_cast<std::size_t>(i)] != 0;
  return ok;
}

bool Bled112Client::Write(Band& band, uint16_t handle, const uint8_t* data, std::size_t n) {
  if (band.conn < 0) return false;
  have_completed_ = false;
  completed_conn_ = band.conn;
  Result r;
  if (!Request(CmdAttributeWrite(static_cast<uint8_t>(band.conn), handle, data, n), &r) ||
      r.result != 0)
    return false;
  if (!WaitFor([&] { return have_completed_ || band.conn < 0; }, config_.procedure_timeout_s))
    return false;
  return band.conn >= 0 && completed_.result == 0;
}

int Bled112Client::ReadBattery(Band& band) {
  if (band.battery == 0 || band.conn < 0) return -1;
  read_conn_ = band.conn;
  read_handle_ = band.battery;
  read_value_ = -1;
  Result r;
  int v = -1;
  if (Request(CmdReadByHandle(static_cast<uint8_t>(band.conn), band.battery), &r) &&
      r.result == 0 &&
      WaitFor([&] { return read_value_ >= 0 || band.conn < 0; }, config_.procedure_timeout_s))
    v = read_value_ <= 100 ? read_value_ : -1;
  read_conn_ = -1;
  return v;
}

void Bled112Client::Connect(std::size_t b) {
  Band& band = bands_[b];
  band.state = LinkState::kConnecting;
  sink_->OnLink(static_cast<int>(b), LinkState::kConnecting);
  Result r;
  Request(CmdEndProcedure(), &r);  // no scan or connection attempt may be running
  have_status_ = false;
  // 7.5 ms connection interval (6 x 1.25 ms: 200 Hz EMG needs it), 1 s supervision timeout.
  if (!Request(CmdConnectDirect(band.address, 0, 6, 6, 100, 0), &r) || r.result != 0)
    return Fail(band, "connect_direct refused (result 0x" + std::to_string(r.result) + ")");
  if (!WaitFor(
          [&] {
            return have_status_ && status_.address == band.address &&
                   (status_.flags & kConnectionConnected) != 0;
          },
          config_.connect_timeout_s)) {
    Request(CmdEndProcedure(), &r);
    return Fail(band, "no connection within " + std::to_string(config_.connect_timeout_s) + " s");
  }
  band.conn = status_.connection;
  if (!Discover(band)) return Fail(band, "no Myo command/IMU/EMG characteristics (wrong UUIDs?)");
  bool ok = Write(band, band.imu_cccd, myo::kEnableNotify.data(), 2);
  for (int i = 0; i < 4 && ok; ++i)
    ok = Write(band, band.emg_cccd[static_cast<std::size_t>(i)], myo::kEnableNotify.data(), 2);
  const auto sleep = myo::SleepModeCommand(myo::SleepMode::kNeverSleep);
  const auto mode =
      myo::SetModeCommand(myo::EmgMode::kRaw, myo::ImuMode::kData, myo::ClassifierMode::kDisabled);
  const auto vibrate = myo::VibrateCommand(myo::Vibration::kShort);
  ok = ok && Write(band, band.command, sleep.bytes.data(), sleep.size);
  ok = ok && Write(band, band.command, mode.bytes.data(), mode.size);
  ok = ok && Write(band, band.command, vibrate.bytes.data(), vibrate.size);
  if (!ok) return Fail(band, "configuration writes failed");
  const int battery = ReadBattery(band);
  if (battery >= 0) sink_->OnBattery(static_cast<int>(b), static_cast<uint8_t>(battery));
  if (band.conn < 0) return Fail(band, "lost while configuring");
  if (band.ever_streamed) ++band.reconnects;
  band.ever_streamed = true;
  band.backoff_s = 0;
  band.state = LinkState::kStreaming;
  spdlog::info("myo: armband {} ({}) streaming, connection {}, battery {} %", b, band.text,
               band.conn, battery);
  sink_->OnLink(static_cast<int>(b), LinkState::kStreaming);
}

// connection_get_rssi: the dongle's view of the link's signal strength.
void Bled112Client::ReadRssi(std::size_t b) {
  Band& band = bands_[b];
  band.rssi_at = Now() + static_cast<int64_t>(config_.rssi_period_s * 1e9);
  Result r;
  uint8_t conn = 0;
  int8_t rssi = 0;
  if (band.conn >= 0 && Request(CmdGetRssi(static_cast<uint8_t>(band.conn)), &r) &&
      DecodeRssi(response_frame_, &conn, &rssi) && conn == band.conn && rssi < 0)
    sink_->OnRssi(static_cast<int>(b), rssi);
}

void Bled112Client::Step(int64_t budget_ns) {
  if (!EnsurePort()) {
    std::this_thread::sleep_for(std::chrono::nanoseconds(
        std::clamp<int64_t>(port_retry_at_ - Now(), 1'000'000, budget_ns)));
    return;
  }
  for (std::size_t b = 0; b < bands_.size(); ++b) {
    if (bands_[b].state == LinkState::kDisconnected && Now() >= bands_[b].retry_at) {
      Connect(b);
      return;
    }
  }
  for (std::size_t b = 0; b < bands_.size(); ++b) {
    if (bands_[b].state == LinkState::kStreaming && Now() >= bands_[b].rssi_at) {
      ReadRssi(b);
      return;
    }
  }
  Pump(budget_ns);
}

std::vector<ScanEntry> Bled112Client::Scan(double seconds) {
  std::vector<ScanEntry> entries;
  const int64_t give_up = Now() + 5'000'000'000;
  while (!EnsurePort()) {
    if (Now() > give_up) throw std::runtime_error("no BLED112 answers on " + config_.port);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  Result r;
  Request(CmdEndProcedure(), &r);
  scan_ = &entries;
  Request(CmdSetScanParameters(0x4b, 0x32, true), &r);  // 46.9 ms interval, 31.3 ms window
  if (!Request(CmdDiscover(kDiscoverGeneric), &r) || r.result != 0)
    throw std::runtime_error("gap_discover refused by the dongle");
  WaitFor([] { return false; }, seconds);
  Request(CmdEndProcedure(), &r);
  scan_ = nullptr;
  for (auto& e : entries) {
    if (!e.myo) continue;
    Band band;
    ParseAddress(e.address, &band.address);
    band.text = e.address;
    have_status_ = false;
    if (!Request(CmdConnectDirect(band.address, 0, 6, 6, 100, 0), &r) || r.result != 0) continue;
    if (!WaitFor([&] { return have_status_ && status_.address == band.address; },
                 config_.connect_timeout_s)) {
      Request(CmdEndProcedure(), &r);
      continue;
    }
    band.conn = status_.connection;
    if (Discover(band)) e.battery = ReadBattery(band);
    Request(CmdDisconnect(static_cast<uint8_t>(band.conn)), &r);
  }
  return entries;
}

void Bled112Client::Close() {
  Result r;
  for (auto& band : bands_) {
    if (band.conn >= 0 && fd_ >= 0) Request(CmdDisconnect(static_cast<uint8_t>(band.conn)), &r);
    band.conn = -1;
  }
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace tonus::acquisition
