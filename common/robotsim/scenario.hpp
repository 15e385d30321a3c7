#pragma once
// Closed-loop scenario: simulated arm + admittance robot + (optionally) the retuner, for the
// claims of docs/admittance.md: retuning stays stable when the arm stiffens, a fixed low damping
// does not, and retuning needs less operator force than a fixed high damping while relaxed.

#include <string>
#include <vector>

#include "admittance/retuner.hpp"
#include "robotsim/robotsim.hpp"

namespace tonus::robotsim {

enum class ControllerKind { kRetuned, kFixed };

struct ScenarioConfig {
  RobotSimConfig robot;
  HumanArmConfig arm;
  admittance::RetunerConfig retuner;  // its stability.loop_delay_s is set to robot.loop_delay_s
  ControllerKind controller = ControllerKind::kRetuned;
  admittance::ParamSet fixed;       // used when controller == kFixed
  double duration_s = 7.0;          // s
  double estimate_period_s = 0.01;  // s, the true arm impedance is fed to the retuner this often
  // What the retuner is fed (issue 12, "the estimate's real lag"): the arm's impedance at
  // t - estimate_lag_s (p lags the EMG by ~0.19 s in the main job: co-activation filter +
  // window), and with estimate_planar the stiffness' z row and column zeroed, as the planar
  // calibration gives them (K_zz ~ 0, unmeasured; the retuner's unmeasured_stiffness_floor marks
  // z, base frame, as the unmeasured direction). Stamps stay "now": the lag is in the filters,
  // not in the transport.
  double estimate_lag_s = 0.0;  // s, >= 0
  bool estimate_planar = false;
  // Metric windows (s): relaxed phase for force; two windows after the stiff-phase excitation
  // for the oscillation envelope (peak handle speed; the reference is at rest in both).
  double relaxed_from_s = 0.0, relaxed_to_s = 3.0;
  double early_from_s = 4.3, early_to_s = 4.8;
  double late_from_s = 6.5, late_to_s = 7.0;
};

// The documented default: relaxed anisotropic arm making two 0.3 m minimum-jerk moves, stiffening
// at 3.0 s (x6-8 along its stiff axis), then a small 3 cm move at 3.8 s as an excitation.
ScenarioConfig DefaultScenario(ControllerKind kind);
// Issue 12, closed loop in 3-D: the default scenario with a vertical stiffness of 1000 N/m
// relaxed and 3000 N/m stiff (the top of the 1000-3000 N/m range the issue asks for), moves with
// a vertical component, and the retuner fed the estimate as the main job sees it (0.19 s lag,
// planar z row). 30 ms loop delay.
ScenarioConfig Arm3dLagScenario(ControllerKind kind);
// The retuner's options that reproduce its pre-issue-12 law: no vertical floor or minimum (z at
// D_min because K_zz reads 0), no lag term, no design envelope, no headroom. The check stays
// the full 3-DOF one (the retuner has no per-axis option); against the estimate it passes.
admittance::RetunerConfig PreIssue12Retuner(const admittance::RetunerConfig& shipped);
// A fixed set tuned for the relaxed arm (the law's set for the relaxed arm's stiffest axis) and
// the conservative set (D_max).
admittance::ParamSet FixedLowSet(const ScenarioConfig& config);
admittance::ParamSet FixedHighSet(const ScenarioConfig& config);

struct ScenarioSample {
  double t_s;
  Eigen::Vector3d x, v, f_h, x_ref;  // m, m/s, N, m
  double k_h_max;                    // N/m, stiffest eigenvalue of the arm
  double d_d_max, d_d_min, m_d_max;  // N s/m, N s/m, kg: eigenvalue extremes of the set
  int mode;                          // admittance::Mode as int (fixed: -1)
  double delay_margin_s;             // s, of the published set (fixed: computed likewise)
};

struct ScenarioResult {
  std::vector<ScenarioSample> samples;  // one per servo step
  bool diverged = false;                // safety stop reached (speed limit)
  double relaxed_rms_force_n = 0.0;     // N, RMS |F_h| over the relaxed window
  double relaxed_peak_force_n = 0.0;    // N
  double relaxed_work_j = 0.0;          // J, integral of |F_h . v| over the relaxed window
  double early_peak_speed_m_s = 0.0;    // m/s, oscillation envelope after the excitation
  double late_peak_speed_m_s = 0.0;     // m/s, same at the end
  double growth_ratio = 0.0;            // late / early (inf if diverged)
  double min_delay_margin_s = 0.0;      // s, smallest delay margin of the sets used (stiff phase)
  int fallback_steps = 0;
  // Per axis (base frame x, y, z): late / early peak |v_i| (inf on an axis if diverged).
  Eigen::Vector3d axis_growth = Eigen::Vector3d::Zero();
  double diverged_at_s = -1.0;  // s, time of the safety stop (-1: none)
  // Steps whose set, flagged stability_ok by the retuner, has T* < loop delay for the true arm.
  int unstable_ok_steps = 0;
  double min_delay_margin_all_s = 0.0;  // s, smallest T* of the sets used, whole run
};

// Runs the closed loop (setup allocates the sample vector once; the loop itself does not).
ScenarioResult RunScenario(const ScenarioConfig& config);

// CSV: t,x,y,z,vx,vy,vz,fx,fy,fz,x_ref,y_ref,z_ref,k_h_max,d_d_max,d_d_min,m_d_max,mode,
// delay_margin_s. Written atomically.
void WriteScenarioCsv(const std::string& path, const ScenarioResult& result);

}  // namespace tonus::robotsim
