// libFuzzer target: CDR deserialisation of every message type (what rosbag2 rows and the record
// tool hand to dds::Deserialize; the live transport leaves decoding to Fast DDS' generated types,
// the same code), and rosbag2 storage rows read back by BagReader. First byte: bit 7 set = a bag
// whose messages table is built from the input, else the type index for one CDR sample.
// A sample that decodes must re-encode to bytes that decode to the same re-encoding.
#include <sqlite3.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "dds/cdr.hpp"
#include "fuzz_files.hpp"
#include "messages/messages.hpp"
#include "recording/bag.hpp"

using namespace tonus;

namespace {

template <class Msg>
void RoundTrip(const uint8_t* data, std::size_t size) {
  Msg m{};
  std::string why;
  if (!dds::Deserialize(data, size, &m, &why)) {
    if (why.empty()) std::abort();  // a refusal always says why
    return;
  }
  const std::vector<uint8_t> once = dds::Serialize(m);
  if (once.empty()) std::abort();  // what decoded must encode
  Msg again{};
  if (!dds::Deserialize(once.data(), once.size(), &again, &why)) std::abort();
  if (dds::Serialize(again) != once) std::abort();
}

using Decoder = void (*)(const uint8_t*, std::size_t);
#define TONUS_FUZZ_DECODER(T) &RoundTrip<msg::T>,
const Decoder kDecoders[] = {TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_FUZZ_DECODER)};
#undef TONUS_FUZZ_DECODER
constexpr std::size_t kTypes = sizeof(kDecoders) / sizeof(kDecoders[0]);

// rosbag2 storage from the input: rows of [topic id byte][8-byte stamp][length byte][data].
void BagRows(const uint8_t* data, std::size_t size) {
  auto& dir = fuzz::FuzzDir::Get();
  const std::string db_path = dir.path() + "/bag_0.db3";
  std::remove(db_path.c_str());
  std::remove((dir.path() + "/metadata.yaml").c_str());
  sqlite3* db = nullptr;
  if (sqlite3_open(db_path.c_str(), &db) != SQLITE_OK) std::abort();
  sqlite3_exec(db,
               "PRAGMA journal_mode=MEMORY; PRAGMA synchronous=OFF;"
               "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT "
               "NULL, serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
               "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
               "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
               "INSERT INTO topics VALUES (1, '/tonus/myo/emg', 'tonus/msg/EmgSample', 'cdr', '');"
               "INSERT INTO topics VALUES (2, '/tonus/robot/state', 'tonus/msg/RobotState', "
               "'cdr', '');"
               "BEGIN;",
               nullptr, nullptr, nullptr);
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?);", -1,
                     &insert, nullptr);
  std::size_t at = 0;
  while (at + 10 <= size) {
    const int64_t topic = data[at] % 4;  // 0 and 3: ids the topics table does not have
    int64_t stamp = 0;
    std::memcpy(&stamp, data + at + 1, 8);
    const std::size_t len = std::min<std::size_t>(data[at + 9], size - at - 10);
    sqlite3_bind_int64(insert, 1, topic);
    sqlite3_bind_int64(insert, 2, stamp);
    sqlite3_bind_blob(insert, 3, data + at + 10, static_cast<int>(len), SQLITE_TRANSIENT);
    sqlite3_step(insert);
    sqlite3_reset(insert);
    at += 10 + len;
  }
  sqlite3_finalize(insert);
  sqlite3_exec(db, "COMMIT;", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  try {
    recording::BagReader reader(dir.path());  // no metadata.yaml: rebuilt from the storage
    recording::BagMessage m;
    while (reader.Next(&m)) {
      msg::EmgSample e;
      msg::RobotState r;
      if (m.topic == "/tonus/myo/emg") dds::Deserialize(m.data.data(), m.data.size(), &e, nullptr);
      if (m.topic == "/tonus/robot/state")
        dds::Deserialize(m.data.data(), m.data.size(), &r, nullptr);
    }
  } catch (const std::exception&) {
    // Refused storage.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  if (data[0] & 0x80) {
    BagRows(data + 1, size - 1);
    return 0;
  }
  kDecoders[data[0] % kTypes](data + 1, size - 1);
  return 0;
}
