// libFuzzer target: arbitrary bytes into the BGAPI frame parser (both directions) and every
// frame it yields into the message and GATT decoders; arbitrary arrivals into the stamp
// reconstructor. Nothing may crash, hang or read out of bounds (ASan, UBSan).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "myo/bgapi.hpp"
#include "myo/gatt.hpp"
#include "myo/stamps.hpp"

using namespace tonus;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  for (auto d : {bgapi::Direction::kFromDongle, bgapi::Direction::kToDongle}) {
    bgapi::FrameParser parser(d);
    parser.Feed(data, size, [](const bgapi::Frame& f) {
      bgapi::ScanResponse sr;
      bgapi::ConnectionStatus cs;
      bgapi::Disconnected dc;
      bgapi::ProcedureCompleted pc;
      bgapi::InformationFound inf;
      bgapi::AttributeValue av;
      bgapi::Result res;
      if (bgapi::Decode(f, &sr)) {
        std::string name;
        bgapi::AdvertisedName(sr.data.data(), sr.data_size, &name);
        bgapi::AdvertisesUuid(sr.data.data(), sr.data_size,
                              myo::MyoUuid(myo::MyoId::kControlService));
      }
      bgapi::Decode(f, &cs);
      bgapi::Decode(f, &dc);
      bgapi::Decode(f, &pc);
      if (bgapi::Decode(f, &inf)) myo::IsMyoUuid(inf.uuid, nullptr);
      bgapi::DecodeResult(f, &res);
      if (bgapi::Decode(f, &av)) {
        myo::EmgNotification e;
        myo::ImuNotification i;
        uint8_t b = 0;
        myo::DecodeEmg(av.value, av.size, &e);
        myo::DecodeImu(av.value, av.size, &i);
        myo::DecodeBattery(av.value, av.size, &b);
        myo::ParsedCommand c;
        myo::ParseCommand(av.value, av.size, &c);
      }
    });
  }
  // Raw payload decoders straight on the input.
  myo::EmgNotification e;
  myo::ImuNotification i;
  myo::DecodeEmg(data, size, &e);
  myo::DecodeImu(data, size, &i);
  myo::ParsedCommand c;
  myo::ParseCommand(data, size, &c);
  // Arrival times from the input (8 bytes each, plus a batch size byte).
  myo::StampConfig cfg;
  cfg.window = 16;
  cfg.min_fit_points = 4;
  cfg.hold = 4;
  myo::StampReconstructor rec(cfg);
  myo::StampedBatch out[myo::StampReconstructor::kMaxHold + 1];
  int count = 0;
  for (std::size_t k = 0; k + 9 <= size && k < 9 * 64; k += 9) {
    int64_t t = 0;
    std::memcpy(&t, data + k, 8);
    t &= (int64_t{1} << 52) - 1;  // arrivals within ~52 days: keeps the maths in range
    if (data[k + 8] & 0x80) rec.Discontinuity();
    rec.Add(t, 1 + (data[k + 8] & 3), (data[k + 8] >> 2) & 7, out, &count);
  }
  rec.Flush(out);
  return 0;
}
