#pragma once
// Variable-admittance retuner (spec §2.10): from the arm's estimated endpoint impedance choose the
// robot's virtual mass M_d and damping D_d, rate-limited, passive, stability-checked, with a
// fail-safe fallback to a conservative set. See docs/admittance.md for the law and its constants.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "admittance/stability.hpp"
#include "admittance/types.hpp"

namespace tonus::admittance {

struct RetunerConfig {
  // --- bounds of the published set (eigenvalues of the 3x3 matrices) ---
  double d_min = 10.0;    // N s/m, least robot damping (relaxed arm: easy guiding)
  double d_max = 200.0;   // N s/m, most robot damping (also the conservative set)
  double m_min = 2.0;     // kg, least virtual mass
  double m_max = 20.0;    // kg, most virtual mass
  double tau_min = 0.02;  // s, least M_d/D_d (admittance bandwidth <= 1/tau_min rad/s)
  double tau_max = 0.5;   // s, most M_d/D_d (sluggish, "floating" feel beyond)
  double k_d = 0.0;       // N/m, constant isotropic virtual stiffness (0: hand guiding)

  // --- law (per principal axis of K_H) ---
  double damping_ratio_target = 0.3;  // 1, zeta of the coupled loop after the delay's damping loss
  double tau_nominal = 0.05;          // s, M_d = tau_nominal * D_d before the bounds
  double mass_ratio_min = 1.3;        // 1, M_d >= mass_ratio_min * M_H along each axis
  double human_damping_credit = 1.0;  // 1, fraction of the arm's D_H counted in the law

  // --- conservative (fallback) set: D_max isotropic with this mass ---
  double m_conservative = 8.0;  // kg, M_d of the conservative set (tau = m/d_max)

  StabilityConfig stability;  // loop delay and required margins

  // --- smoothing and rate limits (comfort) ---
  double smoothing_tau_s = 0.03;     // s, first-order smoothing of every parameter toward target
  double d_rate_max = 2000.0;        // N s/m per s, max spectral-norm rate of D_d
  double m_rate_max = 100.0;         // kg/s, max spectral-norm rate of M_d (passivity caps too)
  double safety_rate_factor = 10.0;  // 1, rate multiplier when stepping to safety (see .md)
  double passivity_fraction = 0.9;   // 1, use at most this share of the passivity budget

  // --- fail-safe ---
  double stale_deadline_s = 0.1;      // s, no valid estimate for longer -> fallback
  double resume_hold_s = 0.2;         // s, valid estimates needed this long before adapting
  double max_future_stamp_s = 0.005;  // s, estimate stamps ahead of now by more are invalid

  // --- plausibility of an estimate (outside: invalid) and the envelope arm ---
  double k_h_max = 5000.0;     // N/m, largest plausible stiffness eigenvalue
  double k_h_min = -50.0;      // N/m, smallest tolerated eigenvalue (clamped to 0 in the law)
  double d_h_max = 100.0;      // N s/m, largest plausible damping eigenvalue
  double m_h_max = 4.0;        // kg, largest plausible mass eigenvalue
  double asymmetry_max = 0.5;  // 1, ||K - K'||_F / (2 ||K||_F) above this is invalid

  // --- unknown is not soft (issue 12) ---
  // The planar calibration trials do not constrain the vertical endpoint stiffness (shoulder
  // frame z): the estimate's K_zz is ~0 because Kbar_J is 0 for the joints the trials cannot
  // see, not because the arm is soft. Along z the law designs for at least this stiffness, and
  // every set must pass the check both for the estimate and for the estimate stiffened to the
  // floor along z. 0 disables. 2000 N/m: the middle of the 1000-3000 N/m vertical endpoint
  // stiffness range issue 12 asks the closed loop to cover (see docs/admittance.md §2).
  double unmeasured_stiffness_floor = 2000.0;  // N/m
  // The other end of that range: along z the estimate's own value (~0 N/m, an unmeasured zero)
  // is not information either, and a loop with zero vertical stiffness and the estimate's small
  // cross-couplings to z has spurious near-zero-frequency crossings (T* ~ 0 for a growth time of
  // hours) that made the main job fall back at 30 Hz (issue 12). The checks and the law use
  // K_zz >= this. An assumption (docs/admittance.md §6): a relaxed arm holding itself against
  // gravity is not vertically free. 0 keeps the estimate's value; with the floor at 0 (z
  // measured) it is not applied either.
  double unmeasured_stiffness_min = 300.0;  // N/m

  // --- the estimate's lag (issue 12 "The lag in the guarantee") ---
  // The estimate p (hence K_H) lags the EMG by ~0.19 s (co-activation filter + posture), so the
  // arm the robot meets can be stiffer than the estimate by what it can stiffen within the lag.
  // Every set must also pass for the estimate with each eigenvalue of sym(K_H) raised by
  // k_h_rate_max * estimate_lag_s (capped at k_h_max), and the law designs for that arm.
  // 0 for either disables. Numbers: docs/admittance.md §6.
  double k_h_rate_max = 2500.0;  // N/m per s, bound on how fast the arm's stiffness can grow
  double estimate_lag_s = 0.19;  // s, lag of the estimate behind the muscles (EMG)

  // --- no chatter (issue 12): what the law designs for, versus what the check requires ---
  // The design arm is an upper envelope of the checked (floored, lag-grown) arms: it follows a
  // stiffer estimate at once (toward safety) and relaxes at most at k_h_release_rate (away from
  // safety), in the Loewner order of sym(K_H). Estimate noise then no longer moves the target
  // every 20 ms, and a set designed for the envelope passes for every estimate below it.
  // 0: no envelope (the design arm is the latest checked arm). Numbers: docs/admittance.md §3.
  double k_h_release_rate = 2500.0;  // N/m per s
  // The law designs for T* >= (1 + design_margin_headroom) * delay_margin_factor * T, the check
  // requires delay_margin_factor * T: a target on the check's boundary fails for the next
  // estimate that is a little stiffer than the envelope. Where the headroom is infeasible within
  // the bounds the law designs for the check's margin alone.
  double design_margin_headroom = 0.15;  // 1

  bool IsValid(std::string* why) const;
};

// A robot admittance set.
struct ParamSet {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();  // kg
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();  // N s/m
};

// One principal axis of the law's target.
struct AxisTarget {
  double m_d = 0.0;      // kg
  double d_d = 0.0;      // N s/m
  double d_law = 0.0;    // N s/m, the damping-ratio rule before bounds and the check
  bool raised = false;   // damping raised above the rule to pass the exact check
  bool feasible = true;  // a set within the bounds passes the check
};

// The damping-ratio rule along one axis (see docs/admittance.md), then the bounds, then the
// exact check (damping raised by bisection up to d_max until it passes).
AxisTarget LawForAxis(const RetunerConfig& config, double k_h, double d_h, double m_h);

// Projects a damping onto the bounds and returns the matching mass (tau_nominal, mass ratio,
// time-constant bounds). Exposed for tests.
void AxisSetForDamping(const RetunerConfig& config, double d_in, double m_h, double* m_d,
                       double* d_d);

// The arm the stability check uses for an accepted estimate: K_H, D_H, M_H as estimated,
// antisymmetric parts kept, with negative eigenvalues of the symmetric parts clamped to 0 (the
// estimator's -G(q) term can make sym(K_H) slightly indefinite, within k_h_min; a human arm does
// not push away from its own equilibrium).
ArmImpedance CheckedArm(const ArmImpedance& est);

// The law's target for the full arm: per principal axis of sym(K_H) (LawForAxis), then, when the
// full 3-DOF check fails (antisymmetric coupling), every axis' damping is raised toward D_max,
// d_i(beta) = d_i + beta (d_max - d_i), with the least beta in [0, 1] that passes (bisection).
// *feasible is false when even beta = 1 fails. *beta_out: the beta used.
ParamSet LawTarget(const RetunerConfig& config, const ArmImpedance& checked_arm,
                   const ArmAxes& axes, bool* feasible, double* beta_out);

// The arm with each eigenvalue of sym(K) raised by k_h_rate_max * estimate_lag_s, capped at
// k_h_max, antisymmetric part kept: the stiffest arm reachable before the estimate shows it.
ArmImpedance ReachableArm(const RetunerConfig& config, const ArmImpedance& arm);

// One step of the design envelope: the least change of sym(env) (antisymmetric part: next's)
// with sym(result) >= sym(next) and sym(result) >= sym(env) - max_drop I (Loewner order), then
// eigenvalues capped at k_max. max_drop = k_h_release_rate * dt (N/m).
Eigen::Matrix3d EnvelopeStep(const Eigen::Matrix3d& env, const Eigen::Matrix3d& next,
                             double max_drop, double k_max);

// The conservative set: D_max I, m_conservative I.
ParamSet ConservativeSet(const RetunerConfig& config);

struct StepLimits {
  double dt_s = 0.001;              // s, time since the previous output
  double smoothing_tau_s = 0.0;     // s, 0: no smoothing
  double d_rate_max = 0.0;          // N s/m per s
  double m_rate_max = 0.0;          // kg/s
  double passivity_fraction = 0.9;  // 1
};

// prev + s * alpha * (target - prev), alpha = dt/(tau_s + dt), with the largest s in [0, 1]
// meeting the rate limits and D_new - (M_new - M_prev)/(2 dt) >= (1 - fraction) D_prev.
// A convex combination of prev and target, so linear matrix bounds that both meet (eigenvalue
// bounds, tau_min D <= M <= tau_max D) hold for the result. Returns the step fraction s*alpha.
double LimitStep(const ParamSet& prev, const ParamSet& target, const StepLimits& limits,
                 ParamSet* out);

// lambda_min(D[k] - (M[k] - M[k-1]) / (2 dt)), N s/m: >= 0 is the passivity condition.
double PassivityMargin(const Eigen::Matrix3d& m_prev, const Eigen::Matrix3d& m_now,
                       const Eigen::Matrix3d& d_now, double dt_s);

// Why an estimate is rejected, or nullptr when it is acceptable at now_ns.
const char* ValidateEstimate(const RetunerConfig& config, const ArmImpedance& est, int64_t now_ns);

// What the caller knows about the estimate's transport (DDS status).
enum class LinkStatus : uint8_t { kOk = 0, kPublisherLost, kDeadlineMissed };

class Retuner {
 public:
  // Throws std::runtime_error when the config is invalid (message names field and value), or
  // when the conservative set fails the stability check against the envelope arm.
  explicit Retuner(const RetunerConfig& config);

  // One control step at now_ns (monotonic, ns). `estimate`: a new estimate received since the
  // last step, or nullopt. No allocation; never throws.
  // check = false (CPU bound, issue 12 round two): the exact check (~0.3 ms per arm) is skipped;
  // the step repeats the last checked step's choice (toward the target, toward conservative,
  // hold, safety rates) and the command says stability_checked = false, stability_ok = false.
  // A caller that publishes at a lower rate checks only the steps it publishes.
  AdmittanceCommand Step(int64_t now_ns, const std::optional<ArmImpedance>& estimate,
                         LinkStatus link = LinkStatus::kOk, bool check = true);

  const RetunerConfig& config() const { return config_; }
  const ParamSet& target() const { return target_; }               // current law target
  const ArmAxes& reference_axes() const { return ref_arm_; }       // principal axes the law uses
  const ArmImpedance& reference_arm() const { return ref_full_; }  // full arm the checks use
  bool has_reference_arm() const { return has_ref_; }
  // The check every published set passes: against the reference arm and, with
  // unmeasured_stiffness_floor > 0, the same arm stiffened to the floor along z, and, with
  // k_h_rate_max * estimate_lag_s > 0, the floored arm grown by what it can stiffen in the lag.
  StabilityReport CheckSet(const ParamSet& set) const { return Check(set); }
  // The measured link delay (s, >= 0; LinkDelayEstimator): every check from now on uses
  // T = config().stability.loop_delay_s (the robot's own delay, as configured) + link_delay_s.
  // The next estimate's law designs for it too. Never throws; a non-finite or negative value
  // counts as 0.
  void SetLinkDelay(double link_delay_s);
  double loop_delay_s() const { return checked_stability_.loop_delay_s; }  // s, T in use

 private:
  void AcceptEstimate(const ArmImpedance& est);
  StabilityReport Check(const ParamSet& set) const;

  RetunerConfig config_;
  StabilityConfig checked_stability_;  // config_.stability with the measured link delay added
  ParamSet conservative_;
  ParamSet target_;
  bool target_feasible_ = true;
  ArmAxes ref_arm_;           // latest accepted estimate's principal axes (the law's design)
  ArmImpedance ref_full_;     // latest accepted estimate, full; envelope corner before any
  ArmImpedance ref_floored_;  // the same, stiffened to unmeasured_stiffness_floor along z
  ArmImpedance ref_reach_;    // the floored arm grown by the stiffening reachable in the lag
  ArmImpedance design_;       // what the law designs for: upper envelope of ref_reach_ (above)
  int64_t design_stamp_ns_ = 0;
  bool has_design_ = false;
  RetunerConfig design_config_;  // config_ with the design margin (headroom) in its stability
  // What the last checked step chose; unchecked steps repeat it.
  enum class Choice : uint8_t { kTarget, kConservative, kHold, kSafety };
  Choice last_choice_ = Choice::kTarget;
  StabilityReport last_report_;
  Mode last_checked_mode_ = Mode::kStartup;
  Reason last_checked_reason_ = Reason::kNoEstimateYet;
  const char* last_checked_text_ = "";
  bool has_ref_ = false;
  int64_t ref_source_stamp_ns_ = 0;
  Eigen::Matrix3d k_d_ = Eigen::Matrix3d::Zero();

  // The exact check costs ~0.3 ms: the last checked set and its report are kept (same arm).
  mutable ParamSet checked_set_;
  mutable StabilityReport checked_report_;
  mutable bool checked_valid_ = false;

  AdmittanceCommand last_;
  bool started_ = false;
  int64_t last_now_ns_ = 0;
  int64_t last_valid_stamp_ns_ = 0;
  bool ever_valid_ = false;
  bool last_estimate_ok_ = true;  // the latest received estimate was accepted
  const char* last_invalid_text_ = "";
  bool valid_run_ = false;  // estimates valid and fresh since valid_since_ns_
  int64_t valid_since_ns_ = 0;
  Mode mode_ = Mode::kStartup;
};

}  // namespace tonus::admittance
