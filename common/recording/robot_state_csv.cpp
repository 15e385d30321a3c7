#include "recording/robot_state_csv.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/csv.hpp"
#include "core/quaternion.hpp"
#include "recording/row_reader.hpp"

namespace tonus::recording {

RobotStateCsvData ReadRobotStateCsv(const std::string& path, const ReadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ReadOptions: " + why);
  RobotStateCsvData data;
  std::vector<std::string> columns;
  detail::SplitCsvLine(kRobotStateHeader, &columns);
  detail::RowReader row(path, columns, options, &data.report);
  int64_t last = std::numeric_limits<int64_t>::min();
  bool sorted = true;
  double v[16];
  while (row.Next()) {
    RobotStateRecord s;
    if (!row.Int64(0, &s.stamp_ns)) continue;
    bool good = true;
    for (std::size_t i = 0; i < 16 && good; ++i) good = row.Double(i + 1, &v[i]);
    if (!good) continue;
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (!core::IsUnitQuaternionNorm(q.norm())) {
      row.Skip("qw", "quaternion norm " + core::FormatDouble(q.norm()) +
                         " differs from 1 by more than " +
                         core::FormatDouble(core::kUnitQuaternionTolerance));
      continue;
    }
    if (last != std::numeric_limits<int64_t>::min() && s.stamp_ns < last) {
      sorted = false;
      ++data.report.non_monotonic;
      row.Warn("t_ns", "stamp " + std::to_string(s.stamp_ns) + " ns is before the previous row's " +
                           std::to_string(last) + " ns (sorted into place)");
    }
    last = std::max(last, s.stamp_ns);
    s.position = Eigen::Vector3d(v[0], v[1], v[2]);
    s.orientation = q;  // as recorded
    s.linear_velocity = Eigen::Vector3d(v[7], v[8], v[9]);
    s.force = Eigen::Vector3d(v[10], v[11], v[12]);
    s.torque = Eigen::Vector3d(v[13], v[14], v[15]);
    data.states.push_back(s);
    row.Keep();
  }
  if (!sorted)
    std::stable_sort(data.states.begin(), data.states.end(),
                     [](const RobotStateRecord& a, const RobotStateRecord& b) {
                       return a.stamp_ns < b.stamp_ns;
                     });
  return data;
}

void WriteRobotStateCsv(const std::string& path, const std::vector<RobotStateRecord>& states) {
  std::string out = std::string(kRobotStateHeader) + "\n";
  out.reserve(out.size() + states.size() * 200);
  const auto put = [&out](double x) {
    out += ',';
    out += core::FormatDouble(x);
  };
  for (const auto& s : states) {
    out += std::to_string(s.stamp_ns);
    for (int i = 0; i < 3; ++i) put(s.position[i]);
    put(s.orientation.x());
    put(s.orientation.y());
    put(s.orientation.z());
    put(s.orientation.w());
    for (int i = 0; i < 3; ++i) put(s.linear_velocity[i]);
    for (int i = 0; i < 3; ++i) put(s.force[i]);
    for (int i = 0; i < 3; ++i) put(s.torque[i]);
    out += '\n';
  }
  core::WriteFileAtomically(path, out);
}

}  // namespace tonus::recording
