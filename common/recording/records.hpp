#pragma once
// Plain sample records of the recording formats (spec §5) and the per-row error report every
// reader of this library fills.
//
// Error policy: a corrupt row never aborts a recording. The reader skips it, records where it was
// (file, 1-based line, field) and what was wrong, and keeps every good row, so the replay service
// can report the problems and replay the rest. ReadOptions::strict turns the first problem into a
// core::InputError instead (for tools that must not silently drop data).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tonus::recording {

constexpr std::size_t kEmgChannels = 8;
constexpr double kStandardGravity = 9.80665;  // m/s^2 per g (Myo accelerometer unit)

// One raw EMG sample of one armband.
struct EmgRecord {
  int64_t stamp_ns = 0;                        // ns, sensor time
  std::array<int8_t, kEmgChannels> emg{};      // raw ADC counts -128..127, channels emg1..emg8
};

// One IMU sample of one armband, in SI units (the Myo CSV holds g and deg/s).
struct ImuRecord {
  int64_t stamp_ns = 0;                                         // ns, sensor time
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unit, sensor -> armband
                                                                    // world frame
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s^2, sensor frame (specific force)
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, sensor frame
  bool has_accel = false;  // false: no accelerometer row at this stamp (accel left zero)
  bool has_gyro = false;   // false: no gyro row at this stamp (gyro left zero)
};

// One robot end-effector state (robot-state CSV, see robot_state_csv.hpp).
struct RobotStateRecord {
  int64_t stamp_ns = 0;                                             // ns, sensor time
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // m, robot base frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // end effector -> robot base
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();        // m/s, robot base frame
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N, handle on hand, robot base frame
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // N m, handle on hand, robot base frame
};

// One problem found in an input file.
struct RowIssue {
  std::string file;      // path as given to the reader
  std::size_t line = 0;  // 1-based line in the file (the header is line 1 unless comments precede)
  std::string field;     // column name ("" when the whole row is concerned)
  std::string problem;   // what was wrong, with the offending value
  bool row_skipped = true;  // true: the row was dropped; false: kept (e.g. non-monotonic stamp)

  std::string ToString() const;  // "<file>:<line>: field '<field>': <problem> (row skipped|kept)"
};

// What a reader did with its input.
struct ReadReport {
  std::vector<RowIssue> issues;      // at most ReadOptions::max_issues_kept; the rest only counted
  std::size_t rows_read = 0;         // data rows seen
  std::size_t rows_kept = 0;         // rows turned into records
  std::size_t rows_skipped = 0;      // corrupt rows dropped
  std::size_t non_monotonic = 0;     // rows whose stamp is before the previous row's (kept,
                                     // the output is stably sorted by stamp)
  std::size_t issues_dropped = 0;    // issues counted but not kept (list full)
  std::vector<std::string> notes;    // file-level remarks (e.g. "gyro file missing")

  bool clean() const { return rows_skipped == 0 && non_monotonic == 0; }
  void Merge(const ReadReport& other);
  // One line per kept issue plus the counts; for logs and tool output.
  std::string Summary() const;
};

struct ReadOptions {
  bool strict = false;                 // true: throw core::InputError at the first problem
  std::size_t max_issues_kept = 1000;  // issues listed in the report (all are counted) [count]
  // Orientation rows with | |q| - 1 | > core::kUnitQuaternionTolerance (1e-3, spec §2.4) are
  // rejected with file:line; the others are kept exactly as recorded (not renormalised).
  int64_t imu_join_tolerance_us = 10000;    // accel/gyro row matched to an orientation row when
                                            // within this of its stamp [us] (Myo: same stamps)

  bool IsValid(std::string* why) const;
};

}  // namespace tonus::recording
