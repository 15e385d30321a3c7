#pragma once
// Robot-state CSV: the robot end-effector state stream of a recording, one row per sample.
//
//   t_ns,x,y,z,qx,qy,qz,qw,vx,vy,vz,fx,fy,fz,tx,ty,tz
//
//   t_ns        integer ns, sensor time (same clock as the Myo stamps x 1000)
//   x,y,z       m, end-effector (handle) position in the robot base frame
//   qx..qw      unit quaternion, end-effector orientation (end effector -> robot base)
//   vx,vy,vz    m/s, end-effector linear velocity in the robot base frame
//   fx,fy,fz    N, F/T force the handle applies on the hand, robot base frame
//   tx,ty,tz    N m, F/T torque, same convention
//
// Errors follow records.hpp (corrupt rows skipped and reported; strict mode throws).

#include <string>
#include <vector>

#include "recording/records.hpp"

namespace tonus::recording {

inline constexpr char kRobotStateHeader[] =
    "t_ns,x,y,z,qx,qy,qz,qw,vx,vy,vz,fx,fy,fz,tx,ty,tz";

struct RobotStateCsvData {
  std::vector<RobotStateRecord> states;  // time ordered (stable sort by stamp)
  ReadReport report;
};

// Throws core::InputError for a missing file or header column (and any row problem if strict).
RobotStateCsvData ReadRobotStateCsv(const std::string& path, const ReadOptions& options = {});

// Writes atomically with round-trip precision (%.17g).
void WriteRobotStateCsv(const std::string& path, const std::vector<RobotStateRecord>& states);

}  // namespace tonus::recording
