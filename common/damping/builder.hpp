#pragma once
// Building damping tables (spec §2.8): from identified perturbation trials, and the shipped
// default from the project's own identification run on synthetic, literature-typical data.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "damping/table.hpp"
#include "identification/identify.hpp"
#include "identification/synthetic.hpp"

namespace tonus::damping {

struct IdentifiedTrial {
  Eigen::Vector3d hand_position_m = Eigen::Vector3d::Zero();  // [m] base frame
  bool has_q = false;
  JointVector q_rad = JointVector::Zero();  // [rad]
  int level = 0;                            // 0 low, 1 mid, 2 high
  identification::IdentifyResult result;    // I_H, D_H, K_H of the trial
  std::string label;                        // e.g. the PERT file name, for messages
};

struct BuildOptions {
  // Trials within this distance (hand position [m]; and joint vector [rad] when both have q)
  // at the same level are repeats of one cell and are averaged.
  double same_cell_distance = 0.01;
  bool symmetrize = false;  // replace each D by (D + D^T)/2: a passive viscous field is
                            // symmetric; off by default so the table keeps what was identified
  bool IsValid(std::string* why) const;
};

struct CellSpread {
  int entry = 0;  // index into table.entries
  int n_trials = 0;
  double max_std = 0.0;       // [N s/m] largest per-entry sample std over the cell's trials
  double relative_std = 0.0;  // [-] max_std / max |mean entry|
};

struct BuildSummary {
  int n_trials = 0;
  int n_cells = 0;
  std::vector<CellSpread> spreads;                     // one per cell with >= 2 trials
  Eigen::Matrix3d m_spread = Eigen::Matrix3d::Zero();  // [kg] sample std of I_H over all trials
  double max_asymmetry = 0.0;  // [-] max over cells of ||D - D^T||_F / ||D + D^T||_F
  std::vector<std::string> warnings;
};

struct BuildResult {
  DampingTable table;
  BuildSummary summary;
};

// Averages D_H per (configuration, level) cell and I_H over all trials (M_H is constant, spec
// §2.8). Throws std::invalid_argument naming the trial on non-finite results, bad levels, or a
// level with no trial. `metadata` is copied into the table (must contain "source").
BuildResult BuildDampingTable(const std::vector<IdentifiedTrial>& trials,
                              const std::map<std::string, std::string>& metadata,
                              const BuildOptions& options = {});

// Synthetic literature-typical arm: the truth the default table is identified from.
struct DefaultTableOptions {
  // Hand positions [m, base frame]: a 4 x 3 grid 10 cm apart in the horizontal plane through
  // the shoulder (z = 0), anterior to it: x = -0.1..0.2 m, y = 0.2..0.4 m (y = 0.1 would need
  // extreme elbow flexion with the spec §2.2 arm).
  std::vector<Eigen::Vector3d> positions = DefaultPositions();
  // Constant endpoint inertia [kg] (0.5-2 kg range of spec §2.8): larger across the forearm
  // than along it (the arm's apparent mass is anisotropic), small x-y coupling.
  Eigen::Matrix3d m = (Eigen::Matrix3d() << 1.4, 0.2, 0.0, 0.2, 0.9, 0.0, 0.0, 0.0, 1.6).finished();
  // Principal damping at the low level [N s/m]: along the shoulder-to-hand direction, across it
  // (horizontal), vertical. Scaled by level_factor and by 1 + reach_gain (r - 0.3 m).
  Eigen::Vector3d d_low = Eigen::Vector3d(12.0, 7.0, 9.0);
  Eigen::Vector3d k_low = Eigen::Vector3d(600.0, 300.0, 400.0);  // [N/m] same axes
  std::array<double, 3> level_factor = {1.0, 2.0, 3.6};          // damping: low, mid, high
  std::array<double, 3> k_level_factor = {1.0, 1.8, 2.6};        // stiffness rises with it too
  double reach_gain = 0.6;                     // [1/m] more damping when the arm is extended
  identification::SyntheticOptions synthetic;  // perturbation (seed is offset per cell)
  identification::IdentifyOptions identify;
  bool IsValid(std::string* why) const;
  static std::vector<Eigen::Vector3d> DefaultPositions();
};

// The true M, D, K of the synthetic arm at a hand position and level.
void SyntheticArmImpedance(const DefaultTableOptions& options, const Eigen::Vector3d& position_m,
                           int level, Eigen::Matrix3d* m, Eigen::Matrix3d* d, Eigen::Matrix3d* k);

// Runs generator -> Identify on every (position, level) cell and builds the table, labelled
// "synthetic, literature-typical, not measured" with the generator settings in metadata.
BuildResult BuildDefaultDampingTable(const DefaultTableOptions& options = {});

// BuildDefaultDampingTable + WriteDampingTable (atomic). Returns the build result.
BuildResult WriteDefaultDampingTable(const std::string& path,
                                     const DefaultTableOptions& options = {});

}  // namespace tonus::damping
