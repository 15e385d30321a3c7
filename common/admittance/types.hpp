#pragma once
// Plain data exchanged by the retuner: the arm's estimated endpoint impedance (input) and the
// robot admittance set (output). All matrices are translational 3x3 in the base frame
// (shoulder centre, z up, x right, y forward), SI units; stamps are sensor-time nanoseconds.

#include <Eigen/Core>
#include <cstdint>

namespace tonus::admittance {

// The human arm's endpoint impedance F = -(M s^2 + D s + K) x about its equilibrium.
struct ArmImpedance {
  int64_t stamp_ns = 0;         // ns, stamp of the estimate (sensor time)
  int64_t source_stamp_ns = 0;  // ns, stamp of the sensor sample it derives from (spec §1)
  Eigen::Matrix3d k = Eigen::Matrix3d::Zero();  // N/m, endpoint stiffness K_H
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();  // N s/m, endpoint damping D_H
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();  // kg, endpoint inertia M_H
  bool valid = false;                           // the estimator's own validity flag
};

enum class Mode : uint8_t {
  kStartup = 0,   // no accepted estimate yet (or within the resume hold): conservative set
  kAdaptive = 1,  // set chosen from the current estimate
  kFallback = 2,  // estimate stale/invalid/link lost: ramping to / holding the conservative set
};

// Why the command is what it is. kNone in normal adaptive operation.
enum class Reason : uint8_t {
  kNone = 0,
  kNoEstimateYet,         // startup, nothing accepted yet
  kResumeHold,            // valid estimates are back; waiting resume_hold_s before adapting
  kStale,                 // no valid estimate for longer than stale_deadline_s
  kInvalidEstimate,       // the latest estimate was rejected (see reason_text)
  kPublisherLost,         // told by the caller (DDS liveliness lost)
  kDeadlineMissed,        // told by the caller (DDS deadline missed)
  kSteppingConservative,  // the step toward the target failed the stability check
  kHolding,               // every step failed but the previous set passes: held
  kNoStableSetReachable,  // no admissible set passes the check (arm outran the rate limits)
  kTimeNotAdvancing,      // now_ns did not increase: previous command repeated
  kLawTargetInfeasible,   // no set within bounds passes for this arm: target = conservative
};

const char* ToString(Mode mode);
const char* ToString(Reason reason);

struct AdmittanceCommand {
  int64_t stamp_ns = 0;         // ns, time of the Step() that produced it
  int64_t source_stamp_ns = 0;  // ns, source stamp of the estimate it is based on (0: none)
  Eigen::Matrix3d m_d = Eigen::Matrix3d::Zero();  // kg, virtual mass M_d
  Eigen::Matrix3d d_d = Eigen::Matrix3d::Zero();  // N s/m, virtual damping D_d
  Eigen::Matrix3d k_d = Eigen::Matrix3d::Zero();  // N/m, virtual stiffness K_d (constant)
  Mode mode = Mode::kStartup;
  Reason reason = Reason::kNoEstimateYet;
  const char* reason_text = "";     // static string with detail (e.g. which field was invalid)
  bool estimate_accepted = false;   // this step's estimate became the reference arm
  bool stability_ok = false;        // the set passed the coupled stability check
  bool stability_checked = false;   // the check ran on this set (false: Step(..., check=false))
  bool safety_rates_used = false;   // the step used the safety (not comfort) rate limits
  double delay_margin_s = 0.0;      // s, smallest delay margin over the principal axes
  double delay_margin_ratio = 0.0;  // 1, delay_margin_s / configured loop delay
  double hf_loop_gain = 0.0;        // 1, max over axes of m_H/M_d (< 1 needed with delay)
  double passivity_margin = 0.0;    // N s/m, lambda_min(D_d - (M_d[k]-M_d[k-1])/(2 dt))
};

}  // namespace tonus::admittance
