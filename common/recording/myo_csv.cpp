#include "recording/myo_csv.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "core/csv.hpp"
#include "core/quaternion.hpp"
#include "recording/row_reader.hpp"

namespace tonus::recording {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
constexpr int64_t kMaxStampUs = std::numeric_limits<int64_t>::max() / 1000;  // ns must fit int64
const char* const kKinds[4] = {"emg", "orientation", "accelerometer", "gyro"};

struct StampedVector {
  int64_t stamp_us;
  Eigen::Vector3d value;
};

// Reads the timestamp column (index 0) of the current row: integer us, >= 0, ns fit int64.
bool ReadStamp(detail::RowReader* row, int64_t* stamp_us) {
  if (!row->Int64(0, stamp_us)) return false;
  if (*stamp_us < 0 || *stamp_us > kMaxStampUs) {
    row->Skip("timestamp", "value " + std::to_string(*stamp_us) + " us is outside [0, " +
                               std::to_string(kMaxStampUs) + "]");
    return false;
  }
  return true;
}

// Notes a stamp that goes backwards (the row is kept; callers sort afterwards).
void CheckMonotonic(detail::RowReader* row, int64_t stamp_us, int64_t* last_us,
                    ReadReport* report) {
  if (*last_us != std::numeric_limits<int64_t>::min() && stamp_us < *last_us) {
    ++report->non_monotonic;
    row->Warn("timestamp", "stamp " + std::to_string(stamp_us) +
                               " us is before the previous row's " + std::to_string(*last_us) +
                               " us (sorted into place)");
  }
  *last_us = std::max(*last_us, stamp_us);
}

template <class T, class Key>
void SortByStamp(std::vector<T>* v, Key key) {
  std::stable_sort(v->begin(), v->end(), [&](const T& a, const T& b) { return key(a) < key(b); });
}

std::vector<StampedVector> ReadVectorCsv(const std::string& path, double scale,
                                         const ReadOptions& options, ReadReport* report) {
  detail::RowReader row(path, {"timestamp", "x", "y", "z"}, options, report);
  std::vector<StampedVector> out;
  int64_t last = std::numeric_limits<int64_t>::min();
  bool sorted = true;
  while (row.Next()) {
    StampedVector s;
    if (!ReadStamp(&row, &s.stamp_us)) continue;
    if (!row.Double(1, &s.value.x()) || !row.Double(2, &s.value.y()) ||
        !row.Double(3, &s.value.z()))
      continue;
    if (s.stamp_us < last) sorted = false;
    CheckMonotonic(&row, s.stamp_us, &last, report);
    s.value *= scale;
    out.push_back(s);
    row.Keep();
  }
  if (!sorted) SortByStamp(&out, [](const StampedVector& s) { return s.stamp_us; });
  return out;
}

// Index of the entry of `v` (sorted) nearest to `stamp_us` within `tolerance`, or -1. `hint`
// advances monotonically because the orientation rows are visited in time order.
long Nearest(const std::vector<StampedVector>& v, int64_t stamp_us, int64_t tolerance,
             std::size_t* hint) {
  while (*hint + 1 < v.size() && v[*hint + 1].stamp_us <= stamp_us) ++*hint;
  long best = -1;
  int64_t best_gap = tolerance + 1;
  for (std::size_t i = *hint; i < v.size() && i <= *hint + 1; ++i) {
    const int64_t gap = std::llabs(v[i].stamp_us - stamp_us);
    if (gap < best_gap) {
      best_gap = gap;
      best = static_cast<long>(i);
    }
  }
  return best;
}

std::string Csv(double v) { return core::FormatDouble(v); }

}  // namespace

MyoCsvPaths MyoCsvSetPaths(const std::string& directory, const std::string& prefix,
                           const std::string& tag) {
  const auto name = [&](const char* kind) {
    return (fs::path(directory) / (prefix + kind + "-" + tag + ".csv")).string();
  };
  return MyoCsvPaths{name(kKinds[0]), name(kKinds[1]), name(kKinds[2]), name(kKinds[3])};
}

MyoCsvPaths FindMyoCsvSet(const std::string& directory, const std::string& prefix,
                          const std::string& tag) {
  std::error_code ec;
  if (!fs::is_directory(directory, ec))
    throw core::InputError(directory, 0, "", "not a directory (Myo CSV set expected)");
  std::set<std::string> tags;
  if (tag.empty()) {
    for (const auto& entry : fs::directory_iterator(directory)) {
      const std::string file = entry.path().filename().string();
      if (file.size() < 4 || file.compare(file.size() - 4, 4, ".csv") != 0) continue;
      for (const char* kind : kKinds) {
        const std::string head = prefix + kind + "-";
        if (file.compare(0, head.size(), head) == 0)
          tags.insert(file.substr(head.size(), file.size() - 4 - head.size()));
      }
    }
    if (tags.empty())
      throw core::InputError(directory, 0, "", "no Myo CSV file '" + prefix +
                                                   "{emg,orientation,accelerometer,gyro}-<t>.csv'");
    if (tags.size() > 1) {
      std::string list;
      for (const auto& t : tags) list += (list.empty() ? "" : ", ") + t;
      throw core::InputError(directory, 0, "",
                             "several Myo CSV sets with prefix '" + prefix + "' (tags " + list +
                                 "): name the tag");
    }
  }
  MyoCsvPaths paths = MyoCsvSetPaths(directory, prefix, tag.empty() ? *tags.begin() : tag);
  for (std::string* p : {&paths.emg, &paths.orientation, &paths.accelerometer, &paths.gyro})
    if (!fs::exists(*p, ec)) p->clear();
  if (paths.emg.empty() && paths.orientation.empty() && paths.accelerometer.empty() &&
      paths.gyro.empty())
    throw core::InputError(directory, 0, "", "no file of the Myo CSV set with tag '" + tag + "'");
  return paths;
}

std::vector<EmgRecord> ReadMyoEmgCsv(const std::string& path, const ReadOptions& options,
                                     ReadReport* report) {
  std::vector<std::string> columns = {"timestamp"};
  for (std::size_t c = 1; c <= kEmgChannels; ++c) columns.push_back("emg" + std::to_string(c));
  detail::RowReader row(path, columns, options, report);
  std::vector<EmgRecord> out;
  int64_t last = std::numeric_limits<int64_t>::min();
  bool sorted = true;
  while (row.Next()) {
    int64_t stamp_us = 0;
    if (!ReadStamp(&row, &stamp_us)) continue;
    EmgRecord record;
    record.stamp_ns = stamp_us * 1000;
    bool good = true;
    for (std::size_t c = 0; c < kEmgChannels && good; ++c) {
      int64_t value = 0;
      good = row.Int64(c + 1, &value);
      if (good && (value < -128 || value > 127)) {
        row.Skip(row.column_name(c + 1),
                 "value " + std::to_string(value) + " is outside the int8 range -128..127");
        good = false;
      }
      if (good) record.emg[c] = static_cast<int8_t>(value);
    }
    if (!good) continue;
    if (stamp_us < last) sorted = false;
    CheckMonotonic(&row, stamp_us, &last, report);
    out.push_back(record);
    row.Keep();
  }
  if (!sorted) SortByStamp(&out, [](const EmgRecord& r) { return r.stamp_ns; });
  return out;
}

MyoCsvData ReadMyoCsvSet(const MyoCsvPaths& paths, const ReadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ReadOptions: " + why);
  MyoCsvData data;
  ReadReport& report = data.report;
  if (paths.emg.empty())
    report.notes.push_back("no EMG file in the set");
  else
    data.emg = ReadMyoEmgCsv(paths.emg, options, &report);

  if (paths.orientation.empty()) {
    report.notes.push_back("no orientation file in the set: no IMU samples");
    return data;
  }
  {
    detail::RowReader row(paths.orientation, {"timestamp", "x", "y", "z", "w"}, options, &report);
    int64_t last = std::numeric_limits<int64_t>::min();
    bool sorted = true;
    while (row.Next()) {
      int64_t stamp_us = 0;
      if (!ReadStamp(&row, &stamp_us)) continue;
      double x, y, z, w;
      if (!row.Double(1, &x) || !row.Double(2, &y) || !row.Double(3, &z) || !row.Double(4, &w))
        continue;
      Eigen::Quaterniond q(w, x, y, z);
      const double norm = q.norm();
      if (!core::IsUnitQuaternionNorm(norm)) {
        row.Skip("w", "quaternion norm " + core::FormatDouble(norm) + " differs from 1 by more than " +
                          core::FormatDouble(core::kUnitQuaternionTolerance));
        continue;
      }
      if (stamp_us < last) sorted = false;
      CheckMonotonic(&row, stamp_us, &last, &report);
      ImuRecord record;
      record.stamp_ns = stamp_us * 1000;
      record.orientation = q;  // as recorded: the consumer judges and normalises
      data.imu.push_back(record);
      row.Keep();
    }
    if (!sorted) SortByStamp(&data.imu, [](const ImuRecord& r) { return r.stamp_ns; });
  }

  // Join accelerometer and gyro rows to the orientation rows by stamp.
  const auto join = [&](const std::string& path, const char* what, double scale, bool accel) {
    if (path.empty()) {
      report.notes.push_back(std::string("no ") + what + " file in the set: " + what +
                             " left zero (has_" + (accel ? "accel" : "gyro") + " = false)");
      return;
    }
    const auto rows = ReadVectorCsv(path, scale, options, &report);
    std::size_t hint = 0, matched = 0;
    for (auto& record : data.imu) {
      const long i = Nearest(rows, record.stamp_ns / 1000, options.imu_join_tolerance_us, &hint);
      if (i < 0) continue;
      ++matched;
      (accel ? record.accel : record.gyro) = rows[static_cast<std::size_t>(i)].value;
      (accel ? record.has_accel : record.has_gyro) = true;
    }
    if (matched < data.imu.size())
      report.notes.push_back(path + ": " + std::to_string(data.imu.size() - matched) + " of " +
                             std::to_string(data.imu.size()) +
                             " orientation rows have no row within " +
                             std::to_string(options.imu_join_tolerance_us) + " us");
  };
  join(paths.accelerometer, "accelerometer", kStandardGravity, true);
  join(paths.gyro, "gyro", kRadPerDeg, false);
  return data;
}

void WriteMyoCsvSet(const MyoCsvPaths& paths, const std::vector<EmgRecord>& emg,
                    const std::vector<ImuRecord>& imu) {
  const auto us = [](int64_t ns) {
    // Round half away from zero to whole microseconds.
    return std::to_string(ns >= 0 ? (ns + 500) / 1000 : (ns - 500) / 1000);
  };
  if (!paths.emg.empty()) {
    std::string out = "timestamp,emg1,emg2,emg3,emg4,emg5,emg6,emg7,emg8\n";
    out.reserve(out.size() + emg.size() * 48);
    for (const auto& r : emg) {
      out += us(r.stamp_ns);
      for (int8_t v : r.emg) {
        out += ',';
        out += std::to_string(static_cast<int>(v));
      }
      out += '\n';
    }
    core::WriteFileAtomically(paths.emg, out);
  }
  if (imu.empty()) return;
  std::string orientation = "timestamp,x,y,z,w\n";
  std::string accel = "timestamp,x,y,z\n";
  std::string gyro = "timestamp,x,y,z\n";
  for (const auto& r : imu) {
    const std::string t = us(r.stamp_ns);
    const auto& q = r.orientation;
    orientation += t + "," + Csv(q.x()) + "," + Csv(q.y()) + "," + Csv(q.z()) + "," + Csv(q.w()) +
                   "\n";
    const Eigen::Vector3d a = r.accel / kStandardGravity;
    accel += t + "," + Csv(a.x()) + "," + Csv(a.y()) + "," + Csv(a.z()) + "\n";
    const Eigen::Vector3d g = r.gyro / kRadPerDeg;
    gyro += t + "," + Csv(g.x()) + "," + Csv(g.y()) + "," + Csv(g.z()) + "\n";
  }
  if (!paths.orientation.empty()) core::WriteFileAtomically(paths.orientation, orientation);
  if (!paths.accelerometer.empty()) core::WriteFileAtomically(paths.accelerometer, accel);
  if (!paths.gyro.empty()) core::WriteFileAtomically(paths.gyro, gyro);
}

}  // namespace tonus::recording
