#pragma once
// The optimisation problems of the calibration (spec §2.9, thesis §4.1.3), solved with Ceres, and
// the least-squares refit of the previous method (spec §2.7).
//
//   eq. 4.4   Kbar_J = argmin sum_i ||Kbar - J_i^T K_i J_i - G_i||_F^2,  diag(Kbar) >= 0
//             over the minimum-activity trials (J_i: the x, y rows of the 3x7 position Jacobian
//             for planar data, all three rows for 3x3 data)
//   eq. 4.11  c(m) = argmin sum_i ||c Kbar - J_i^T K_i(m) J_i - G_i||_F^2,  c >= 1, per level m
//   eq. 4.17  c1, c2 (p0) = argmin sum_m (c(p_m) - c(m))^2,  c1, c2 >= 0, c(p) the spec §2.6 form
//   Cartesian (this project's alternative): Kbar = L L^T (PSD) or general, c(m) per level
//             (c = 1 at the minimum level), minimising the model's own prediction error
//             sum_{i,m} ||[J_i+^T (c(m) Kbar - G_i) J_i+]_planar - K_i(m)||_F^2 + ridge ||Kbar||_F^2

#include <Eigen/Core>
#include <string>
#include <vector>

#include "arm/kinematics.hpp"
#include "stiffness/previous_method.hpp"
#include "stiffness/proposed_model.hpp"

namespace tonus::fitting {

// One trial as the fits see it: posture quantities precomputed at the trial's q.
struct FitTrial {
  int posture = 0;
  double level = 0.0;   // nominal level [fraction of MVC]
  double p = 0.0;       // co-activation index
  double coc = 0.0;     // COC index
  int dims = 2;         // 2: planar (x, y block), 3: full
  Eigen::Matrix3d k = Eigen::Matrix3d::Zero();       // measured [N/m] (top-left dims x dims)
  arm::JointVector q = arm::JointVector::Zero();     // [rad]
  Eigen::Vector3d hand = Eigen::Vector3d::Zero();    // endpoint from FK [m], base frame
  arm::PositionJacobian j = arm::PositionJacobian::Zero();  // endpoint position Jacobian [m/rad]
  arm::JointMatrix g = arm::JointMatrix::Zero();     // G(q) [N m/rad], f0 = 0
  Eigen::Matrix<double, arm::kNumJoints, 3> pinv = Eigen::Matrix<double, arm::kNumJoints, 3>::Zero();
  double manipulability = 0.0;                       // sqrt(det J J^T) [m^3]
};

// Fills q-dependent fields (hand, j, g, pinv, manipulability) from `q` with the model's arm and
// endpoint; pinv is the estimator's own (damped below the threshold) so fits and estimates agree.
void PreparePosture(const stiffness::ProposedModel& model, FitTrial* trial);

// J^T K J + G for one trial (7x7), with J the dims rows of the position Jacobian.
arm::JointMatrix JointSpaceTarget(const FitTrial& trial);

// What a Ceres solve did, for the fit report.
struct SolveSummary {
  std::string problem;        // e.g. "kbar_j (eq. 4.4)"
  std::string termination;    // CONVERGENCE / NO_CONVERGENCE / FAILURE / USER_SUCCESS
  int iterations = 0;
  double initial_cost = 0.0;  // Ceres cost = 1/2 sum of squared residuals
  double final_cost = 0.0;
  bool usable = false;        // Ceres says the solution is usable
  std::string brief;          // Summary::BriefReport()
};

struct KbarFit {
  arm::JointMatrix kbar = arm::JointMatrix::Zero();  // [N m/rad]
  int active_bounds = 0;      // diagonal entries held at 0 by diag >= 0
  double relative_residual = 0.0;  // sqrt(sum ||Kbar - A_i||^2 / sum ||A_i||^2)
  SolveSummary summary;
};
// eq. 4.4 over `trials` (the caller passes the minimum-activity ones). Throws if empty.
KbarFit FitKbarJointSpace(const std::vector<FitTrial>& trials);

struct LevelGain {
  double level = 0.0;
  double p = 0.0;             // mean p of the level's trials
  double coc = 0.0;           // mean COC of the level's trials
  double c = 1.0;
  bool at_bound = false;      // c held at its bound 1
  int trials = 0;
  double relative_residual = 0.0;  // of the level's objective (eq. 4.11), joint space
  SolveSummary summary;
};
// eq. 4.11 for the trials of one level.
LevelGain FitLevelGain(const arm::JointMatrix& kbar, const std::vector<FitTrial>& trials);

struct SizeIndexFitOptions {
  bool fit_p0 = false;        // also fit p0 (else held at the given value)
  double c1_max = 1e3;        // [1] upper bound: reaching it means c1 -> inf (degenerate)
  double c2_max = 1e3;        // [1/index] upper bound: reaching it means a step in p
};
struct SizeIndexFit {
  stiffness::SizeIndexParameters params;
  double rms = 0.0;           // RMS of c(p_m) - c(m) over the points
  std::vector<std::string> warnings;  // degenerate fits, c at bound 1, ...
  SolveSummary summary;
};
// eq. 4.17 on (p, c) points; `p0` the minimum-activity index (start value when fit_p0).
SizeIndexFit FitSizeIndex(const std::vector<double>& p, const std::vector<double>& c, double p0,
                          const SizeIndexFitOptions& options = {});

struct CartesianFitOptions {
  double ridge = 1.0;        // [1/m^2] weight of Kbar's entries beside the N/m residuals
  // true: Kbar = L L^T (symmetric PSD, a conservative joint stiffness); false: a general 7x7
  // with diag >= 0 like eq. 4.4 (can follow the measured matrices' antisymmetric part).
  bool psd = true;
  int max_iterations = 500;
};
struct CartesianFit {
  arm::JointMatrix kbar = arm::JointMatrix::Zero();  // L L^T (PSD) or general [N m/rad]
  std::vector<LevelGain> gains;   // per level, ascending; the first is held at c = 1
  double relative_error = 0.0;    // in-sample, with the per-level gains
  SolveSummary summary;
};
// Cartesian fit over all `trials`; `kbar_start` seeds L (its symmetric part, made PD).
CartesianFit FitCartesian(const std::vector<FitTrial>& trials, const arm::JointMatrix& kbar_start,
                          const CartesianFitOptions& options = {});

// The model's prediction at a trial (dims x dims block of the estimator's 3x3, zero elsewhere).
Eigen::Matrix3d PredictProposed(const stiffness::ProposedModel& model, const FitTrial& trial);
Eigen::Matrix3d PredictPrevious(const stiffness::PreviousMethodCoefficients& coefficients,
                                const FitTrial& trial);

// Previous method refit (spec §2.7): per diagonal axis K_ii = poly(x, y) + m_i COC by linear least
// squares (minimum-norm when underdetermined). `quadratic` = the full Table 4.2 form (6 + 1
// coefficients), else the reduced p00 + p10 x + p01 y + m COC (4), for fewer postures.
stiffness::PreviousMethodCoefficients FitPrevious(const std::vector<FitTrial>& trials,
                                                  bool quadratic);

// ||A - B||_F over the dims x dims block, and the block's norm.
double BlockNorm(const Eigen::Matrix3d& m, int dims);

}  // namespace tonus::fitting
