#pragma once
// Myo Data Capture CSV sets (spec §5): the export Myo users have, one set per armband.
//
//   <prefix>emg-<t>.csv            timestamp,emg1,emg2,emg3,emg4,emg5,emg6,emg7,emg8
//   <prefix>orientation-<t>.csv    timestamp,x,y,z,w      unit quaternion, sensor -> world
//   <prefix>accelerometer-<t>.csv  timestamp,x,y,z        g, sensor frame
//   <prefix>gyro-<t>.csv           timestamp,x,y,z        deg/s, sensor frame
//
// timestamp: integer microseconds (Myo: since the Unix epoch); <t> is the capture's tag (Myo Data
// Capture: the capture start in Unix seconds). A set lives in its own directory (prefix "") or
// shares one with other sets under a prefix (e.g. "upper-"). EMG rows ~200 Hz, orientation
// ~50 Hz; accelerometer and gyro rows carry the orientation rows' stamps in Myo exports and are
// joined to them by stamp (nearest within ReadOptions::imu_join_tolerance_us).
//
// Errors follow records.hpp: corrupt rows are skipped and reported, the rest is kept.

#include <string>
#include <vector>

#include "recording/records.hpp"

namespace tonus::recording {

struct MyoCsvPaths {
  std::string emg;            // "" when the set has no such file
  std::string orientation;
  std::string accelerometer;
  std::string gyro;
};

// The paths of a set for writing: <directory>/<prefix><kind>-<tag>.csv.
MyoCsvPaths MyoCsvSetPaths(const std::string& directory, const std::string& prefix,
                           const std::string& tag);

// Finds an existing set in `directory`. With `tag` empty, the files <prefix><kind>-*.csv must
// share one tag (throws core::InputError listing the tags found otherwise, or when no file of the
// set exists). Kinds without a file get "".
MyoCsvPaths FindMyoCsvSet(const std::string& directory, const std::string& prefix = "",
                          const std::string& tag = "");

struct MyoCsvData {
  std::vector<EmgRecord> emg;  // time ordered (stable sort by stamp)
  std::vector<ImuRecord> imu;  // one per orientation row, time ordered
  ReadReport report;           // per-row problems of all four files, notes on missing files
};

// Reads a set. Missing files are noted in the report (no accel/gyro: has_accel/has_gyro false;
// no orientation: no IMU records). Throws core::InputError for an unreadable header, and in
// strict mode for the first corrupt row.
MyoCsvData ReadMyoCsvSet(const MyoCsvPaths& paths, const ReadOptions& options = {});

// The single files (appending their problems to `report`).
std::vector<EmgRecord> ReadMyoEmgCsv(const std::string& path, const ReadOptions& options,
                                     ReadReport* report);

// Writes a set (each file atomically, see core::WriteFileAtomically). Stamps are rounded to whole
// microseconds; accel is written in g (/ 9.80665), gyro in deg/s. Accelerometer and gyro files
// are written only when `imu` is non-empty; records without accel/gyro write zeros.
void WriteMyoCsvSet(const MyoCsvPaths& paths, const std::vector<EmgRecord>& emg,
                    const std::vector<ImuRecord>& imu);

}  // namespace tonus::recording
