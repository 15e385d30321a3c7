#include "services/acquisition/emulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

#include "recording/myo_csv.hpp"
#include "services/acquisition/serial_link.hpp"

namespace tonus::acquisition {
namespace {

using bgapi::Payload;
constexpr double kPi = 3.14159265358979323846;

int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
int64_t SystemNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// One attribute of the emulated GATT table.
struct Attr {
  uint16_t handle;
  std::vector<uint8_t> uuid;  // 2 or 16 bytes, least significant first
};
std::vector<uint8_t> U16Uuid(uint16_t v) {
  return {static_cast<uint8_t>(v & 0xff), static_cast<uint8_t>(v >> 8)};
}
// wrong: the same short ids on another base UUID (fault "wronguuid": a device that is not a Myo,
// or a firmware with other UUIDs): tonus-myo must refuse it.
std::vector<uint8_t> MyoUuidBytes(myo::MyoId id, bool wrong = false) {
  auto u = myo::MyoUuid(id);
  if (wrong) u[0] ^= 0x5a;  // byte 0 of the LSB-first form: part of the base, not the short id
  return {u.begin(), u.end()};
}

// Handles of the table (same for every armband).
enum : uint16_t {
  kHName = 0x0003,
  kHCommand = 0x0012,
  kHBattery = 0x001a,
  kHBatteryCccd = 0x001b,
  kHImu = 0x0022,
  kHImuCccd = 0x0023,
  kHEmg0 = 0x002a,  // EMG i value at kHEmg0 + 3 i, its CCCD one above
};
std::vector<Attr> GattTable(bool wrong) {
  using myo::MyoId;
  std::vector<Attr> t = {
      {0x0001, U16Uuid(myo::kUuidPrimaryService)},
      {0x0002, U16Uuid(myo::kUuidCharacteristicDecl)},
      {kHName, U16Uuid(myo::kUuidDeviceName)},
      {0x0010, U16Uuid(myo::kUuidPrimaryService)},
      {0x0011, U16Uuid(myo::kUuidCharacteristicDecl)},
      {kHCommand, MyoUuidBytes(MyoId::kCommandCharacteristic, wrong)},
      {0x0018, U16Uuid(myo::kUuidPrimaryService)},
      {0x0019, U16Uuid(myo::kUuidCharacteristicDecl)},
      {kHBattery, U16Uuid(myo::kUuidBatteryLevel)},
      {kHBatteryCccd, U16Uuid(myo::kUuidClientConfig)},
      {0x0020, U16Uuid(myo::kUuidPrimaryService)},
      {0x0021, U16Uuid(myo::kUuidCharacteristicDecl)},
      {kHImu, MyoUuidBytes(MyoId::kImuDataCharacteristic, wrong)},
      {kHImuCccd, U16Uuid(myo::kUuidClientConfig)},
      {0x0028, U16Uuid(myo::kUuidPrimaryService)},
  };
  const MyoId emg[4] = {MyoId::kEmgData0Characteristic, MyoId::kEmgData1Characteristic,
                        MyoId::kEmgData2Characteristic, MyoId::kEmgData3Characteristic};
  for (uint16_t i = 0; i < 4; ++i) {
    const auto h = static_cast<uint16_t>(kHEmg0 + 3 * i);
    t.push_back({static_cast<uint16_t>(h - 1), U16Uuid(myo::kUuidCharacteristicDecl)});
    t.push_back({h, MyoUuidBytes(emg[i], wrong)});
    t.push_back({static_cast<uint16_t>(h + 1), U16Uuid(myo::kUuidClientConfig)});
  }
  return t;
}

struct Band {
  EmulatedArmband cfg;
  bgapi::Address address{};
  recording::MyoCsvData data;
  int64_t first_us = 0;  // set by the emulator (common origin)
  bool silent = false;
  bool wrong_uuid = false;  // fault "wronguuid": a GATT table on another base UUID
  std::vector<Attr> table;  // GATT table of this armband
  bool available = true;
  int conn = -1;  // connection handle while connected
  bool cccd_imu = false, cccd_emg[4] = {false, false, false, false};
  myo::EmgMode emg_mode = myo::EmgMode::kNone;
  myo::ImuMode imu_mode = myo::ImuMode::kNone;
  uint64_t emg_j = 0, imu_j = 0;       // next notification (over all loops)
  double emg_dt = 5e6, imu_dt = 20e6;  // ns, mean sample intervals of the recording
  bool pending = false;
  int64_t pending_deliver = 0;
  std::unique_ptr<myo::BurstModel> burst;
  void ResetGatt() {
    conn = -1;
    cccd_imu = false;
    for (bool& c : cccd_emg) c = false;
    emg_mode = myo::EmgMode::kNone;
    imu_mode = myo::ImuMode::kNone;
  }
};

class Emulator {
 public:
  Emulator(const EmulatorConfig& c, int master) : c_(c), master_(master) {
    if (c.armbands.empty() || c.armbands.size() > 2)
      throw std::invalid_argument("the emulator takes 1 or 2 armbands, not " +
                                  std::to_string(c.armbands.size()));
    int64_t first = INT64_MAX, last = INT64_MIN;
    for (std::size_t b = 0; b < c.armbands.size(); ++b) {
      Band band;
      band.cfg = c.armbands[b];
      if (!bgapi::ParseAddress(band.cfg.address, &band.address))
        throw std::invalid_argument("bad armband address " + band.cfg.address);
      band.data = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(band.cfg.csv_dir));
      if (band.data.emg.size() < 2)
        throw std::runtime_error(band.cfg.csv_dir + ": fewer than 2 EMG rows");
      for (const auto& r : band.data.emg)
        first = std::min(first, r.stamp_ns), last = std::max(last, r.stamp_ns);
      for (const auto& r : band.data.imu)
        first = std::min(first, r.stamp_ns), last = std::max(last, r.stamp_ns);
      for (const auto& f : c.faults) {
        if (f.band != static_cast<int>(b)) continue;
        if (f.kind == Fault::Kind::kSilent) band.silent = true;
        if (f.kind == Fault::Kind::kLowBattery) band.cfg.battery = 4;
        if (f.kind == Fault::Kind::kWrongUuid) band.wrong_uuid = true;
      }
      band.table = GattTable(band.wrong_uuid);
      myo::BurstPattern p = c.burst;
      p.seed = c.burst.seed + 1000 * b;
      band.burst = std::make_unique<myo::BurstModel>(p, 0);
      bands_.push_back(std::move(band));
    }
    first_ns_ = first;
    (void)last;
    // The sensor's clock runs on: in every loop sample g (counted over the loops) of a stream
    // is at its first stamp + g x its mean interval, so each stream stays evenly spaced
    // across loop boundaries (loop 0 reproduces an evenly stamped recording exactly).
    for (auto& b : bands_) {
      const auto& e = b.data.emg;
      b.emg_dt = static_cast<double>(e.back().stamp_ns - e.front().stamp_ns) /
                 static_cast<double>(e.size() - 1);
      const auto& i = b.data.imu;
      b.imu_dt = i.size() > 1 ? static_cast<double>(i.back().stamp_ns - i.front().stamp_ns) /
                                    static_cast<double>(i.size() - 1)
                              : 20e6;
    }
  }

  EmulatorReport Run(const volatile bool* stop) {
    const int64_t start = SteadyNs();
    int64_t done_at = 0;
    bgapi::FrameParser parser(bgapi::Direction::kToDongle);
    uint8_t buf[512];
    while (!*stop) {
      const int64_t now = SteadyNs();
      if (!started() && now - start > static_cast<int64_t>(c_.wait_timeout_s * 1e9)) break;
      int64_t wake = now + 5'000'000;
      Faults(now, &wake);
      Connects(now, &wake);
      Scan(now, &wake);
      bool all_done = started();
      for (std::size_t b = 0; b < bands_.size(); ++b) all_done = Step(b, now, &wake) && all_done;
      if (all_done) {
        if (done_at == 0) done_at = now;
        if (now - done_at > static_cast<int64_t>(c_.linger_s * 1e9)) break;
      }
      const long n = ReadSome(master_, buf, sizeof(buf), wake - SteadyNs());
      if (n > 0)
        parser.Feed(buf, static_cast<std::size_t>(n), [&](const bgapi::Frame& f) { Handle(f); });
    }
    WriteLog();
    return report_;
  }

 private:
  bool started() const { return s0_ != 0; }

  void Send(bool event, uint8_t cls, uint8_t id, const Payload& p) {
    const auto bytes = bgapi::EncodeFrame(event, cls, id, p);
    WriteAll(master_, bytes.data(), bytes.size(), 100);
  }
  Band* ByConn(uint8_t conn) {
    for (auto& b : bands_)
      if (b.conn == conn) return &b;
    return nullptr;
  }
  int FreeConn() const {
    for (int h = 0; h < 3; ++h) {
      bool used = pending_connect_ != -1 && pending_handle_ == h;
      for (const auto& b : bands_) used = used || b.conn == h;
      if (!used) return h;
    }
    return -1;
  }

  // ---- commands ------------------------------------------------------------------------------
  void Handle(const bgapi::Frame& f) {
    const uint8_t* p = f.payload.data();
    using namespace bgapi;
    if (f.cls == kSystem && f.id == kSystemHello) return Send(false, kSystem, kSystemHello, {});
    if (f.cls == kSystem && f.id == kSystemReset) {
      for (auto& b : bands_) b.ResetGatt();
      scanning_ = false;
      pending_connect_ = -1;
      return Send(true, kSystem, kEvtSystemBoot,
                  Payload().U16(1).U16(3).U16(2).U16(122).U16(2).U8(1).U8(2));
    }
    if (f.cls == kConnection && f.id == kConnectionDisconnect) {
      Band* b = ByConn(p[0]);
      Send(false, kConnection, kConnectionDisconnect, Payload().U8(p[0]).U16(b ? 0 : 0x0186));
      if (b != nullptr) {
        b->ResetGatt();
        Send(true, kConnection, kEvtConnectionDisconnected, Payload().U8(p[0]).U16(0x0216));
      }
      return;
    }
    if (f.cls == kConnection && f.id == kConnectionGetRssi) {
      const Band* b = ByConn(p[0]);
      return Send(false, kConnection, kConnectionGetRssi,
                  Payload().U8(p[0]).U8(static_cast<uint8_t>(b ? b->cfg.rssi : 0)));
    }
    if (f.cls == kGap) {
      switch (f.id) {
        case kGapSetScanParameters:
          return Send(false, kGap, f.id, Payload().U16(0));
        case kGapDiscover:
          scanning_ = true;
          next_scan_ = 0;
          return Send(false, kGap, f.id, Payload().U16(0));
        case kGapEndProcedure:
          scanning_ = false;
          pending_connect_ = -1;
          return Send(false, kGap, f.id, Payload().U16(0));
        case kGapConnectDirect: {
          Address a;
          std::copy(p, p + 6, a.begin());
          const int h = FreeConn();
          if (pending_connect_ >= 0 || h < 0)
            return Send(false, kGap, f.id, Payload().U16(0x0181).U8(0));  // wrong state
          Send(false, kGap, f.id, Payload().U16(0).U8(static_cast<uint8_t>(h)));
          pending_connect_ = -2;  // an address nobody has: pending until end_procedure
          for (std::size_t b = 0; b < bands_.size(); ++b)
            if (bands_[b].address == a && bands_[b].conn < 0)
              pending_connect_ = static_cast<int>(b);
          pending_handle_ = h;
          connect_due_ = SteadyNs() + 20'000'000;  // 20 ms to establish the link
          return;
        }
        default:
          return;
      }
    }
    if (f.cls != kAttClient) return;
    Band* b = ByConn(p[0]);
    const uint8_t conn = p[0];
    if (f.id == kAttFindInformation || f.id == kAttReadByGroupType || f.id == kAttReadByHandle ||
        f.id == kAttAttributeWrite) {
      Send(false, kAttClient, f.id, Payload().U8(conn).U16(b ? 0 : 0x0186));
      if (b == nullptr) return;
    }
    const uint16_t h1 = static_cast<uint16_t>(p[1] | (p[2] << 8));
    switch (f.id) {
      case kAttFindInformation: {
        const uint16_t h2 = static_cast<uint16_t>(p[3] | (p[4] << 8));
        for (const auto& a : b->table)
          if (a.handle >= h1 && a.handle <= h2)
            Send(true, kAttClient, kEvtAttFindInformationFound,
                 Payload().U8(conn).U16(a.handle).Array(a.uuid.data(), a.uuid.size()));
        return Send(true, kAttClient, kEvtAttProcedureCompleted, Payload().U8(conn).U16(0).U16(h2));
      }
      case kAttReadByGroupType: {
        const auto& table = b->table;
        for (std::size_t i = 0; i < table.size(); ++i) {
          if (table[i].uuid != U16Uuid(myo::kUuidPrimaryService)) continue;
          std::size_t j = i + 1;
          while (j < table.size() && table[j].uuid != U16Uuid(myo::kUuidPrimaryService)) ++j;
          const uint16_t end = table[j - 1].handle;
          const auto& inner = i + 2 < table.size() ? table[i + 2].uuid : table[i].uuid;
          Send(true, kAttClient, kEvtAttGroupFound,
               Payload().U8(conn).U16(table[i].handle).U16(end).Array(inner.data(), inner.size()));
        }
        return Send(true, kAttClient, kEvtAttProcedureCompleted,
                    Payload().U8(conn).U16(0).U16(0xffff));
      }
      case kAttReadByHandle: {
        if (h1 == kHBattery) {
          const uint8_t v = b->cfg.battery;
          return Send(true, kAttClient, kEvtAttAttributeValue,
                      Payload().U8(conn).U16(h1).U8(kAttValueRead).Array(&v, 1));
        }
        if (h1 == kHName)
          return Send(
              true, kAttClient, kEvtAttAttributeValue,
              Payload()
                  .U8(conn)
                  .U16(h1)
                  .U8(kAttValueRead)
                  .Array(reinterpret_cast<const uint8_t*>(b->cfg.name.data()), b->cfg.name.size()));
        return Send(true, kAttClient, kEvtAttProcedureCompleted,
                    Payload().U8(conn).U16(0x0401).U16(h1));
      }
      case kAttAttributeWrite: {
        const uint8_t n = p[3];
        const uint8_t* v = p + 4;
        uint16_t result = 0;
        const bool notify = n == 2 && v[0] == 1 && v[1] == 0;
        if (h1 == kHImuCccd)
          b->cccd_imu = notify;
        else if (h1 >= kHEmg0 + 1 && h1 <= kHEmg0 + 10 && (h1 - kHEmg0 - 1) % 3 == 0)
          b->cccd_emg[(h1 - kHEmg0 - 1) / 3] = notify;
        else if (h1 == kHBatteryCccd) {
        } else if (h1 == kHCommand) {
          myo::ParsedCommand c;
          if (!myo::ParseCommand(v, n, &c))
            result = 0x0413;  // ATT: value not allowed
          else if (c.command == myo::Command::kSetMode) {
            b->emg_mode = static_cast<myo::EmgMode>(c.payload[0]);
            b->imu_mode = static_cast<myo::ImuMode>(c.payload[1]);
            if (b->emg_mode == myo::EmgMode::kRaw && !started()) {
              s0_ = SteadyNs();
              s0_sys_ = SystemNs();
              report_.streamed = true;
            }
          }
        } else {
          result = 0x0403;  // ATT: write not permitted
        }
        return Send(true, kAttClient, kEvtAttProcedureCompleted,
                    Payload().U8(conn).U16(result).U16(h1));
      }
      default:
        return;
    }
  }

  // ---- time-driven behaviour ---------------------------------------------------------------
  void Connects(int64_t now, int64_t* wake) {
    if (pending_connect_ < 0) return;
    Band& b = bands_[static_cast<std::size_t>(pending_connect_)];
    if (b.silent || !b.available) return;
    if (now < connect_due_) {
      *wake = std::min(*wake, connect_due_);
      return;
    }
    b.ResetGatt();
    b.conn = pending_handle_;
    pending_connect_ = -1;
    ++report_.connections;
    Send(true, bgapi::kConnection, bgapi::kEvtConnectionStatus,
         Payload()
             .U8(static_cast<uint8_t>(b.conn))
             .U8(0x05)
             .Bytes(b.address.data(), 6)
             .U8(0)
             .U16(6)
             .U16(100)
             .U16(0)
             .U8(0xff));
  }

  void Scan(int64_t now, int64_t* wake) {
    if (!scanning_) return;
    if (now < next_scan_) {
      *wake = std::min(*wake, next_scan_);
      return;
    }
    next_scan_ = now + 100'000'000;
    for (const auto& b : bands_) {
      if (b.conn >= 0 || !b.available) continue;
      const auto uuid = MyoUuidBytes(myo::MyoId::kControlService, b.wrong_uuid);
      Payload adv;
      adv.U8(2).U8(0x01).U8(0x06).U8(17).U8(0x07).Bytes(uuid.data(), uuid.size());
      Send(true, bgapi::kGap, bgapi::kEvtGapScanResponse,
           Payload()
               .U8(static_cast<uint8_t>(b.cfg.rssi))
               .U8(0)
               .Bytes(b.address.data(), 6)
               .U8(0)
               .U8(0xff)
               .Array(adv.bytes().data(), adv.bytes().size()));
      Payload sr;
      sr.U8(static_cast<uint8_t>(b.cfg.name.size() + 1))
          .U8(0x09)
          .Bytes(reinterpret_cast<const uint8_t*>(b.cfg.name.data()), b.cfg.name.size());
      Send(true, bgapi::kGap, bgapi::kEvtGapScanResponse,
           Payload()
               .U8(static_cast<uint8_t>(b.cfg.rssi))
               .U8(4)
               .Bytes(b.address.data(), 6)
               .U8(0)
               .U8(0xff)
               .Array(sr.bytes().data(), sr.bytes().size()));
    }
  }

  void Faults(int64_t now, int64_t* wake) {
    if (!started()) return;
    for (std::size_t i = 0; i < c_.faults.size(); ++i) {
      const Fault& f = c_.faults[i];
      if (f.band >= static_cast<int>(bands_.size())) continue;
      Band& b = bands_[static_cast<std::size_t>(f.band)];
      const int64_t t = s0_ + static_cast<int64_t>(f.at_s * 1e9);
      const int64_t t_end = t + static_cast<int64_t>(f.duration_s * 1e9);
      if (fired_.size() < c_.faults.size()) fired_.resize(c_.faults.size(), 0);
      if (f.kind == Fault::Kind::kDrop) {
        if (fired_[i] == 0 && now >= t) {
          fired_[i] = 1;
          b.available = false;
          if (b.conn >= 0) {
            const auto conn = static_cast<uint8_t>(b.conn);
            b.ResetGatt();
            Send(true, bgapi::kConnection, bgapi::kEvtConnectionDisconnected,
                 Payload().U8(conn).U16(0x0208));  // supervision timeout
          }
        }
        if (fired_[i] == 1 && now >= t_end) {
          fired_[i] = 2;
          b.available = true;
        }
        if (fired_[i] < 2) *wake = std::min(*wake, fired_[i] == 0 ? t : t_end);
      } else if (f.kind == Fault::Kind::kGarbage && fired_[i] == 0) {
        if (now >= t) {
          fired_[i] = 1;
          const uint8_t noise[9] = {0x80, 0x41, 0x99, 0x00, 0x3c, 0x06, 0xff, 0x80, 0x07};
          WriteAll(master_, noise, sizeof(noise), 100);
        } else {
          *wake = std::min(*wake, t);
        }
      }
    }
  }

  bool Stalled(std::size_t band, int64_t ready) const {
    for (const auto& f : c_.faults)
      if (f.kind == Fault::Kind::kStall && f.band == static_cast<int>(band)) {
        const int64_t t = s0_ + static_cast<int64_t>(f.at_s * 1e9);
        if (ready >= t && ready < t + static_cast<int64_t>(f.duration_s * 1e9)) return true;
      }
    return false;
  }
  bool MalformedDue(std::size_t band, int64_t ready) {
    if (fired_.size() < c_.faults.size()) fired_.resize(c_.faults.size(), 0);
    for (std::size_t i = 0; i < c_.faults.size(); ++i) {
      const Fault& f = c_.faults[i];
      if (f.kind != Fault::Kind::kMalformed || f.band != static_cast<int>(band) || fired_[i])
        continue;
      if (ready >= s0_ + static_cast<int64_t>(f.at_s * 1e9)) {
        fired_[i] = 1;
        return true;
      }
    }
    return false;
  }

  // Sensor time (relative to S0) of sample `g` (counted over all loops) of a stream.
  int64_t Rel(const Band& b, bool emg, uint64_t g) const {
    const double first = static_cast<double>(
        (emg ? b.data.emg.front().stamp_ns : b.data.imu.front().stamp_ns) - first_ns_);
    return static_cast<int64_t>(
        std::llround(first + static_cast<double>(g) * (emg ? b.emg_dt : b.imu_dt)));
  }

  // Streams what is due for one armband; returns true when its recording is finished.
  bool Step(std::size_t bi, int64_t now, int64_t* wake) {
    if (!started()) return false;
    Band& b = bands_[bi];
    const uint64_t ne = b.data.emg.size() / 2, ni = b.data.imu.size();
    const uint64_t loops = static_cast<uint64_t>(c_.loops);
    for (;;) {
      const bool has_e = b.emg_j < ne * loops, has_i = b.imu_j < ni * loops;
      if (!has_e && !has_i) return true;
      int64_t re = INT64_MAX, ri = INT64_MAX;
      if (has_e) re = s0_ + Rel(b, true, b.emg_j * 2 + 1);
      if (has_i) ri = s0_ + Rel(b, false, b.imu_j);
      const bool emg = re <= ri;
      const int64_t ready = emg ? re : ri;
      if (ready > now) {
        *wake = std::min(*wake, ready);
        return false;
      }
      if (!b.pending) {
        b.pending = true;
        b.pending_deliver = s0_ + b.burst->Delivery(ready - s0_);
      }
      if (b.pending_deliver > now) {
        *wake = std::min(*wake, b.pending_deliver);
        return false;
      }
      b.pending = false;
      if (emg)
        SendEmg(bi, ne, ready);
      else
        SendImu(bi, ni, ready);
    }
  }

  void SendEmg(std::size_t bi, uint64_t ne, int64_t ready) {
    Band& b = bands_[bi];
    const uint64_t j = b.emg_j++;
    const uint64_t row = (j % ne) * 2, loop = j / ne;
    const int ch = static_cast<int>(j % 4);  // the Myo rotates over its 4 EMG characteristics
    const bool up =
        b.conn >= 0 && b.emg_mode == myo::EmgMode::kRaw && b.cccd_emg[ch] && !Stalled(bi, ready);
    if (!up) {
      report_.emg_lost[bi] += 2;
      return;
    }
    myo::EmgNotification n;
    n.samples[0] = b.data.emg[row].emg;
    n.samples[1] = b.data.emg[row + 1].emg;
    const auto bytes = myo::EncodeEmg(n);
    const bool bad = MalformedDue(bi, ready);
    const auto h = static_cast<uint16_t>(kHEmg0 + 3 * ch);
    Send(true, bgapi::kAttClient, bgapi::kEvtAttAttributeValue,
         Payload()
             .U8(static_cast<uint8_t>(b.conn))
             .U16(h)
             .U8(bgapi::kAttValueNotify)
             .Array(bytes.data(), bad ? bytes.size() - 1 : bytes.size()));
    if (bad) {
      report_.emg_lost[bi] += 2;
      return;
    }
    report_.emg_sent[bi] += 2;
    for (uint64_t k = 0; k < 2; ++k)
      Log("emg", bi, row + k, loop, s0_sys_ + Rel(b, true, j * 2 + k));
  }

  void SendImu(std::size_t bi, uint64_t ni, int64_t ready) {
    Band& b = bands_[bi];
    const uint64_t j = b.imu_j++;
    const uint64_t row = j % ni, loop = j / ni;
    const bool up =
        b.conn >= 0 && b.imu_mode != myo::ImuMode::kNone && b.cccd_imu && !Stalled(bi, ready);
    if (!up) {
      ++report_.imu_lost[bi];
      return;
    }
    const auto& r = b.data.imu[row];
    myo::ImuNotification n;
    n.orientation = {r.orientation.x(), r.orientation.y(), r.orientation.z(), r.orientation.w()};
    for (int k = 0; k < 3; ++k) {
      n.accel[k] = r.accel[k] / recording::kStandardGravity;  // m/s^2 -> g
      n.gyro[k] = r.gyro[k] * 180.0 / kPi;                    // rad/s -> deg/s
    }
    const auto bytes = myo::EncodeImu(n);
    Send(true, bgapi::kAttClient, bgapi::kEvtAttAttributeValue,
         Payload()
             .U8(static_cast<uint8_t>(b.conn))
             .U16(kHImu)
             .U8(bgapi::kAttValueNotify)
             .Array(bytes.data(), bytes.size()));
    ++report_.imu_sent[bi];
    Log("imu", bi, row, loop, s0_sys_ + Rel(b, false, j));
  }

  void Log(const char* kind, std::size_t band, uint64_t row, uint64_t loop, int64_t sensor_ns) {
    if (c_.sent_log.empty()) return;
    log_ << kind << ',' << band << ',' << row << ',' << loop << ',' << sensor_ns << ','
         << SystemNs() << '\n';
  }
  void WriteLog() {
    if (c_.sent_log.empty()) return;
    const std::string tmp = c_.sent_log + ".partial";
    {
      std::ofstream out(tmp, std::ios::trunc);
      out << "kind,band,row,loop,sensor_ns,sent_ns\n" << log_.str();
    }
    std::rename(tmp.c_str(), c_.sent_log.c_str());
  }

  EmulatorConfig c_;
  int master_;
  std::vector<Band> bands_;
  int64_t first_ns_ = 0;
  int64_t s0_ = 0, s0_sys_ = 0;
  bool scanning_ = false;
  int64_t next_scan_ = 0;
  int pending_connect_ = -1;  // band index, -2 unknown address, -1 none
  int pending_handle_ = 0;
  int64_t connect_due_ = 0;
  std::vector<int> fired_;
  std::ostringstream log_;
  EmulatorReport report_;
};

}  // namespace

std::vector<Fault> ParseFaults(const std::string& spec) {
  std::vector<Fault> out;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    Fault f;
    std::string rest = item;
    const auto colon = rest.find(':');
    if (colon != std::string::npos) {
      const std::string band = rest.substr(colon + 1);
      if (band == "upper")
        f.band = 0;
      else if (band == "forearm")
        f.band = 1;
      else
        throw std::invalid_argument("fault '" + item + "': band '" + band +
                                    "' is not upper or forearm");
      rest = rest.substr(0, colon);
    }
    const auto at = rest.find('@');
    const std::string kind = rest.substr(0, at);
    if (kind == "drop")
      f.kind = Fault::Kind::kDrop;
    else if (kind == "stall")
      f.kind = Fault::Kind::kStall;
    else if (kind == "malformed")
      f.kind = Fault::Kind::kMalformed;
    else if (kind == "garbage")
      f.kind = Fault::Kind::kGarbage;
    else if (kind == "silent")
      f.kind = Fault::Kind::kSilent;
    else if (kind == "lowbattery")
      f.kind = Fault::Kind::kLowBattery;
    else if (kind == "wronguuid")
      f.kind = Fault::Kind::kWrongUuid;
    else
      throw std::invalid_argument("fault '" + item + "': kind '" + kind +
                                  "' is not drop, stall, malformed, garbage, silent, lowbattery "
                                  "or wronguuid");
    const bool timed = f.kind != Fault::Kind::kSilent && f.kind != Fault::Kind::kLowBattery &&
                       f.kind != Fault::Kind::kWrongUuid;
    if (timed) {
      if (at == std::string::npos)
        throw std::invalid_argument("fault '" + item + "': needs @T (s after streaming starts)");
      std::string t = rest.substr(at + 1);
      const auto plus = t.find('+');
      try {
        std::size_t used = 0;
        f.at_s = std::stod(t.substr(0, plus), &used);
        if (used != t.substr(0, plus).size()) throw std::invalid_argument("x");
        if (plus != std::string::npos) f.duration_s = std::stod(t.substr(plus + 1));
      } catch (const std::exception&) {
        throw std::invalid_argument("fault '" + item + "': '" + t + "' is not T or T+D in seconds");
      }
      if (f.at_s < 0 || f.duration_s < 0)
        throw std::invalid_argument("fault '" + item + "': times must be >= 0");
      if ((f.kind == Fault::Kind::kDrop || f.kind == Fault::Kind::kStall) &&
          plus == std::string::npos)
        throw std::invalid_argument("fault '" + item + "': " + kind + " needs @T+D");
    }
    out.push_back(f);
  }
  return out;
}

EmulatorReport RunEmulator(const EmulatorConfig& config, int master, const volatile bool* stop) {
  Emulator e(config, master);
  return e.Run(stop);
}

}  // namespace tonus::acquisition
