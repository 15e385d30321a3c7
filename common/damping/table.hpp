#pragma once
// Damping lookup table of spec §2.8 (thesis end of §3.5): for each calibrated arm
// configuration and co-activation level (low/mid/high = 0/1/2) one 3x3 endpoint damping D_H
// [N s/m, base frame], plus one constant endpoint inertia M_H [kg]. Level hysteresis is done
// upstream (EMG library); the table takes a level.
//
// File format (YAML), documented in docs/identification.md:
//   format: tonus-damping-table
//   version: 1
//   metadata: {source: "...", <key>: <string>, ...}   # source is required
//   M_H: [9 numbers]                                    # kg, row-major
//   entries:
//     - {hand_position_m: [x, y, z], q_rad: [7 numbers] (optional), level: 0|1|2,
//        D_H: [9 numbers], n_trials: N (optional), D_spread: [9] (optional, N s/m)}

#include <Eigen/Core>
#include <array>
#include <map>
#include <string>
#include <vector>

namespace tonus::damping {

constexpr int kNumLevels = 3;      // low, mid, high
const char* LevelName(int level);  // "low", "mid", "high" or "invalid"

using JointVector = Eigen::Matrix<double, 7, 1>;

struct DampingEntry {
  Eigen::Vector3d hand_position_m = Eigen::Vector3d::Zero();  // [m] palm centre, base frame
  bool has_q = false;                           // q_rad is known (needed for joint-space lookup)
  JointVector q_rad = JointVector::Zero();      // [rad] arm configuration (spec §2.1 joints)
  int level = 0;                                // 0 low, 1 mid, 2 high
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();  // D_H [N s/m]
  int n_trials = 1;                             // trials averaged into d
  Eigen::Matrix3d d_spread = Eigen::Matrix3d::Zero();  // [N s/m] per-entry sample std over trials
};

struct DampingTable {
  std::map<std::string, std::string> metadata;  // "source" says where the numbers come from
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();  // M_H [kg], constant
  std::vector<DampingEntry> entries;
};

// Physical check of an inertia or damping matrix [kg or N s/m]: a passive, dissipative arm has
// a positive definite symmetric part (x^T A x > 0 for every direction x). Returns "" when it
// holds, else the problem with the smallest eigenvalue of (A + A^T)/2 and its direction.
std::string NotPositiveDefinite(const Eigen::Matrix3d& a, const char* unit);

// Structural and physical check: finite numbers, M_H and every D_H positive definite
// (NotPositiveDefinite: a live service must never render negative inertia or damping), levels in
// 0..2, metadata.source present, every level has at least one entry, no two entries at the same
// configuration and level. Returns false + why.
bool ValidateTable(const DampingTable& table, std::string* why);

std::string DampingTableYaml(const DampingTable& table);
// Atomic write (core::WriteFileAtomically). Throws std::runtime_error on an invalid table.
void WriteDampingTable(const std::string& path, const DampingTable& table);
// Throws std::runtime_error naming file, entry index and key on malformed or invalid tables.
DampingTable ReadDampingTable(const std::string& path);

enum class LookupSpace {
  kHandPosition,  // Euclidean distance of hand positions [m]
  kJoint,         // Euclidean distance of joint vectors [rad]; every entry needs q_rad
};

struct LookupOptions {
  LookupSpace space = LookupSpace::kHandPosition;
  int k = 3;  // [-] nearest entries blended (1..kMaxNeighbours); 3 spans a triangle of a grid
  double power = 2.0;  // [-] inverse-distance weight exponent, w = 1 / d^power (> 0)
  // Calibrated region: a query farther than this from every entry (of that level) is outside
  // it and gets the nearest entry, flagged extrapolated. [m] in hand space (default 0.1 m = one
  // grid spacing of the calibration layout), [rad] in joint space.
  double radius = 0.10;
  double exact_distance = 1e-9;  // [m or rad] closer than this counts as "at the entry"
  static constexpr int kMaxNeighbours = 8;
  bool IsValid(std::string* why) const;
};

enum class LookupStatus {
  kOk,
  kInvalidLevel,    // level not in 0..2
  kNonFiniteQuery,  // NaN/inf in the configuration
  kNoEntries,       // the table has no entry at this level
  kWrongSpace,      // hand-position query on a joint-space lookup or vice versa
};
const char* LookupStatusText(LookupStatus status);

struct DampingLookupResult {
  LookupStatus status = LookupStatus::kNoEntries;
  bool valid = false;         // status == kOk
  bool extrapolated = false;  // outside the calibrated region: nearest entry returned
  bool exact = false;         // query coincides with an entry
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();                 // D_H [N s/m]
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();                 // M_H [kg]
  double nearest_distance = 0.0;                               // [m or rad]
  int n_used = 0;                                              // entries blended
  std::array<int, LookupOptions::kMaxNeighbours> used{};       // their indices in the table
  std::array<double, LookupOptions::kMaxNeighbours> weight{};  // their weights (sum 1)
};

// Lookup over a fixed table. Construction validates table and options (throws
// std::invalid_argument); Lookup() allocates nothing and never throws.
class DampingLookup {
 public:
  DampingLookup(DampingTable table, const LookupOptions& options);

  // Hand-space query (options.space must be kHandPosition, else status kWrongSpace).
  void LookupHand(const Eigen::Vector3d& hand_position_m, int level,
                  DampingLookupResult* out) const;
  // Joint-space query (options.space must be kJoint, else status kWrongSpace).
  void LookupJoints(const JointVector& q_rad, int level, DampingLookupResult* out) const;

  const DampingTable& table() const { return table_; }
  const LookupOptions& options() const { return options_; }

 private:
  template <typename Distance>
  void LookupImpl(int level, Distance distance, DampingLookupResult* out) const;

  DampingTable table_;
  LookupOptions options_;
  std::array<std::vector<int>, kNumLevels> by_level_;  // entry indices per level
};

}  // namespace tonus::damping
