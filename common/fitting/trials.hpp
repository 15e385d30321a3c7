#pragma once
// Trial data of a stiffness calibration (spec §2.9, §4.2): the perturbation stiffness measured at
// a set of postures and co-activation levels, and where the hand was.
//
// Trials CSV (comment lines '#' allowed; any column order; extra columns ignored):
//   posture,level                      required: posture id, nominal level (fraction of MVC)
//   kxx,kxy,kyx,kyy                    planar 2x2 [N/m], base frame, as measured (not symmetric)
//   or kxx,kxy,kxz,kyx,...,kzz         full 3x3 [N/m], row-major
//   q1..q7                             optional: measured joint angles [rad] (no IK needed)
//   p                                  optional: co-activation index of the trial (eq. 3.20)
//   coc                                optional: the previous method's index (eq. 4.6)
//   used_in_thesis                     optional: 1/0 selection of the thesis' Table 4.1
// Positions CSV: posture,x,y[,z]       hand position [m], base frame (shoulder centre, z up).
//
// Nominal-level mapping (spec §2.5) when p / coc are absent: both muscles at a fraction m of MVC
// give p = 2 m and COC = m/m * (m + m)/2 * 100 = 100 m (= 50 p).

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "arm/kinematics.hpp"

namespace tonus::fitting {

struct TrialRow {
  std::size_t line = 0;    // 1-based line in the trials file (for messages)
  int posture = 0;
  double level = 0.0;      // nominal co-activation level [fraction of MVC]
  double p = 0.0;          // co-activation index [index]
  double coc = 0.0;        // COC index [0..100]
  Eigen::Matrix3d k = Eigen::Matrix3d::Zero();  // measured stiffness [N/m]; 2x2 top-left if planar
  bool has_q = false;
  arm::JointVector q = arm::JointVector::Zero();  // [rad], when has_q
  bool used_in_thesis = true;
};

struct TrialTable {
  std::string file;
  int dims = 2;             // 2: planar x,y; 3: full translational
  bool has_p = false;       // p came from the file (else p = 2 level)
  bool has_coc = false;     // coc came from the file (else COC = 100 level)
  bool has_q = false;       // q1..q7 came from the file (else IK of the positions)
  bool has_used = false;    // used_in_thesis column present
  std::vector<std::string> comments;
  std::vector<TrialRow> rows;

  std::string Where(const TrialRow& row) const { return file + ":" + std::to_string(row.line); }
};

// p and COC of a nominal level m (both muscles at m of MVC): p = 2 m, COC = 100 m.
constexpr double PFromLevel(double level) { return 2.0 * level; }
constexpr double CocFromLevel(double level) { return 100.0 * level; }

// Reads and checks a trials file: required columns, every value finite (core::InputError naming
// file:line:field), posture an integer >= 0, level in [0, 1], q all-or-none, a stiffness layout.
TrialTable ReadTrials(const std::string& path);

struct PositionTable {
  std::string file;
  std::map<int, Eigen::Vector3d> hand;  // posture -> hand position [m], base frame
  std::map<int, std::size_t> line;      // posture -> line in the file
};

// Reads posture,x,y[,z]; throws core::InputError for non-finite values or repeated postures.
PositionTable ReadPositions(const std::string& path);

// The layout this project assumes for the thesis' 12 postures (docs/calibration.md): a 4 x 3 grid
// of 10 cm pitch, row-major, P_k at x = -0.1 (k % 4 + 1), y = 0.2 + 0.1 (k / 4), z = 0 [m].
// Identical to deploy/data/thesis_positions.csv (a test checks it).
PositionTable ThesisLayout();

// Exact duplicate measurements: groups of rows whose stiffness entries are all equal (the thesis
// table repeats some matrices at different postures). Each group lists row indices into `rows`.
std::vector<std::vector<std::size_t>> FindDuplicateMeasurements(const TrialTable& table);

}  // namespace tonus::fitting
