// Robot simulator tests: the admittance filter and delay, the minimum-jerk reference, the
// time-domain loop against the analytic delay margin, and the closed-loop claims (a)-(c).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

#include "robotsim/scenario.hpp"

namespace tonus::robotsim {
namespace {

const Eigen::Matrix3d kI = Eigen::Matrix3d::Identity();

TEST(RobotSimTest, ConstantForceGivesVelocityForceOverDampingAfterTheDelay) {
  RobotSimConfig c;
  c.loop_delay_s = 0.02;
  AdmittanceRobot robot(c);
  EXPECT_EQ(robot.delay_steps(), 20);
  const Eigen::Vector3d f(10.0, -5.0, 2.0);
  // Record the filter's own state through a zero-delay twin and compare.
  RobotSimConfig c1 = c;
  c1.loop_delay_s = 0.001;
  AdmittanceRobot twin(c1);
  std::vector<Eigen::Vector3d> twin_x;
  for (int i = 0; i < 3000; ++i) {
    robot.Step(f, 2.0 * kI, 40.0 * kI, Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero());
    twin_x.push_back(
        twin.Step(f, 2.0 * kI, 40.0 * kI, Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero())
            .position);
  }
  EXPECT_NEAR((robot.state().velocity - f / 40.0).norm(), 0.0, 1e-9);  // tau = 0.05 s, 3 s run
  // Delay: the handle equals the twin (1-step delay) 19 steps earlier.
  EXPECT_NEAR((robot.state().position - twin_x[3000 - 1 - 19]).norm(), 0.0, 1e-12);
  // Free response of a first-order velocity mode: v(t) = F/D (1 - e^{-t D/M}); check 50 ms.
  AdmittanceRobot r2(c1);
  for (int i = 0; i < 51; ++i)
    r2.Step(f, 2.0 * kI, 40.0 * kI, Eigen::Matrix3d::Zero(), Eigen::Vector3d::Zero());
  const double expect = 10.0 / 40.0 * (1.0 - std::exp(-0.05 * 20.0));
  EXPECT_NEAR(r2.state().velocity.x(), expect, 0.01 * expect);  // backward Euler, 1 ms
}

TEST(RobotSimTest, ConfigValidation) {
  RobotSimConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why));
  c.loop_delay_s = 0.0305;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("robotsim.loop_delay_s = 0.0305"), std::string::npos) << why;
  EXPECT_THROW(AdmittanceRobot r(c), std::runtime_error);
}

TEST(RobotSimTest, MinimumJerkReference) {
  HumanArmConfig arm;
  const Eigen::Vector3d a(0, 0.4, 0), b(0.3, 0.4, 0.1);
  arm.start = a;
  arm.moves = {MinJerkMove{1.0, 0.8, a, b}};
  EXPECT_NEAR((EvaluateArm(arm, 0.5).x_ref - a).norm(), 0.0, 1e-12);
  EXPECT_NEAR((EvaluateArm(arm, 2.0).x_ref - b).norm(), 0.0, 1e-12);
  EXPECT_NEAR((EvaluateArm(arm, 1.4).x_ref - 0.5 * (a + b)).norm(), 0.0, 1e-12);  // symmetric
  // Peak speed of a minimum-jerk move: 15/8 * distance / duration, at mid-move.
  EXPECT_NEAR(EvaluateArm(arm, 1.4).v_ref.norm(), 1.875 * (b - a).norm() / 0.8, 1e-9);
  // Velocity is the derivative of position (central difference).
  const double h = 1e-6;
  const Eigen::Vector3d fd =
      (EvaluateArm(arm, 1.2 + h).x_ref - EvaluateArm(arm, 1.2 - h).x_ref) / (2 * h);
  EXPECT_NEAR((fd - EvaluateArm(arm, 1.2).v_ref).norm(), 0.0, 1e-6);
}

// The time-domain loop agrees with the analytic delay margin: the stiff arm against the fixed
// low set decays at 0.8 T* and grows at 1.2 T* (delays rounded to the 1 ms servo period).
TEST(RobotSimTest, TimeDomainInstabilityOnsetMatchesDelayMargin) {
  ScenarioConfig base = DefaultScenario(ControllerKind::kFixed);
  base.fixed = FixedLowSet(base);
  base.arm.k_relaxed = base.arm.k_stiff;  // stiff from the start
  base.arm.d_relaxed = base.arm.d_stiff;
  base.arm.start = base.robot.x0 + Eigen::Vector3d(0.01, 0.0, 0.0);  // 1 cm step excitation
  base.arm.moves.clear();
  base.duration_s = 4.0;
  base.early_from_s = 0.5;
  base.early_to_s = 1.0;
  base.late_from_s = 3.5;
  base.late_to_s = 4.0;
  admittance::ArmImpedance truth;
  truth.k = base.arm.k_stiff;
  truth.d = base.arm.d_stiff;
  truth.m = base.arm.m_h;
  const double t_star =
      admittance::CheckStability(base.fixed.m, base.fixed.d, Eigen::Matrix3d::Zero(), truth,
                                 base.retuner.stability)
          .delay_margin_s;
  ASSERT_GT(t_star, 0.01);
  ASSERT_LT(t_star, 0.08);
  for (double factor : {0.8, 1.2}) {
    ScenarioConfig c = base;
    c.robot.loop_delay_s = 1e-3 * std::round(factor * t_star / 1e-3);
    const ScenarioResult r = RunScenario(c);
    if (factor < 1.0) {
      EXPECT_FALSE(r.diverged);
      EXPECT_LT(r.growth_ratio, 0.2) << "delay " << c.robot.loop_delay_s << " T* " << t_star;
    } else {
      EXPECT_TRUE(r.diverged || r.growth_ratio > 5.0)
          << "delay " << c.robot.loop_delay_s << " T* " << t_star << " growth " << r.growth_ratio;
    }
  }
}

// Claims (a), (b), (c) on the default scenario (30 ms loop delay).
TEST(RobotSimTest, RetuningStableWhenArmStiffensFixedLowGrowsAndFixedHighIsHeavier) {
  const ScenarioConfig retuned_cfg = DefaultScenario(ControllerKind::kRetuned);
  ScenarioConfig low_cfg = DefaultScenario(ControllerKind::kFixed);
  low_cfg.fixed = FixedLowSet(low_cfg);
  ScenarioConfig high_cfg = DefaultScenario(ControllerKind::kFixed);
  high_cfg.fixed = FixedHighSet(high_cfg);
  const ScenarioResult retuned = RunScenario(retuned_cfg);
  const ScenarioResult low = RunScenario(low_cfg);
  const ScenarioResult high = RunScenario(high_cfg);

  // (a) with retuning the stiffened loop decays after the excitation, with the margin the
  // retuner promises at every step of the stiff phase.
  EXPECT_FALSE(retuned.diverged);
  EXPECT_LT(retuned.growth_ratio, 1e-2);
  EXPECT_GE(retuned.min_delay_margin_s,
            retuned_cfg.retuner.stability.delay_margin_factor * retuned_cfg.robot.loop_delay_s);
  EXPECT_EQ(retuned.fallback_steps, 0);
  // (b) the same arm and delay with the fixed low (relaxed-tuned) damping: growing oscillation.
  EXPECT_TRUE(low.diverged || low.growth_ratio > 2.0) << low.growth_ratio;
  EXPECT_LT(low.min_delay_margin_s, low_cfg.robot.loop_delay_s);
  // (c) relaxed phase: retuning needs much less operator force than the fixed high damping.
  EXPECT_LT(retuned.relaxed_rms_force_n, 0.5 * high.relaxed_rms_force_n);
  EXPECT_LT(retuned.relaxed_peak_force_n, 0.5 * high.relaxed_peak_force_n);
  // Work: 0.6 before issue 12 round two; the lag term (sets stable for the arm 475 N/m stiffer
  // than estimated) costs relaxed damping: measured 0.71 of the fixed high set's work.
  EXPECT_LT(retuned.relaxed_work_j, 0.75 * high.relaxed_work_j);
  // The relaxed-tuned fixed set is itself fine while relaxed (it is the stiffening that hurts).
  EXPECT_LT(low.relaxed_rms_force_n, 0.5 * high.relaxed_rms_force_n);
  std::printf("retuned rmsF %.3f growth %.3g | low growth %.3g | high rmsF %.3f\n",
              retuned.relaxed_rms_force_n, retuned.growth_ratio, low.growth_ratio,
              high.relaxed_rms_force_n);
}

// Issue 12: a 3-D arm (vertical stiffness 2000 N/m when stiff) whose stiffness has an
// antisymmetric part within the retuner's asymmetry_max. The pre-issue-12 behaviour (per-axis law
// on sym(K_H), per-axis check) is the fixed set below: its own check passes, the loop diverges.
// The retuner (full 3-DOF check, damping raised for the coupling) stays stable.
TEST(RobotSimTest, NonSymmetricArmPerAxisDesignDivergesRetunerStaysStable) {
  ScenarioConfig cfg = DefaultScenario(ControllerKind::kRetuned);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d sym = r * Eigen::Vector3d(1500, 3000, 2000).asDiagonal() * r.transpose();
  cfg.arm.k_relaxed = r * Eigen::Vector3d(250, 400, 1000).asDiagonal() * r.transpose();
  // Search (deterministically) the direction of the curl part for a case the old check misses.
  admittance::ParamSet old_set;
  bool found = false;
  for (int i = 0; i < 40 && !found; ++i) {
    Eigen::Vector3d axis(std::cos(0.7 * i), std::sin(0.7 * i), std::cos(1.3 * i));
    axis.normalize();
    Eigen::Matrix3d skew;
    skew << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
    const double asym = 0.45;  // ||K - K'|| / (2 ||K||), below asymmetry_max = 0.5
    skew *= asym * sym.norm() / std::sqrt(1 - asym * asym) / skew.norm();
    admittance::ArmImpedance truth;
    truth.k = sym + skew;
    truth.d = cfg.arm.d_stiff;
    truth.m = cfg.arm.m_h;
    const admittance::ArmAxes axes = admittance::DecomposeArm(truth);
    Eigen::Vector3d m, d;
    for (int k = 0; k < 3; ++k) {
      const admittance::AxisTarget a =
          admittance::LawForAxis(cfg.retuner, axes.k(k), axes.d(k), axes.m(k));
      m(k) = a.m_d;
      d(k) = a.d_d;
    }
    old_set.m = axes.basis * m.asDiagonal() * axes.basis.transpose();
    old_set.d = axes.basis * d.asDiagonal() * axes.basis.transpose();
    const auto old_rep = admittance::CheckStabilityPerAxis(
        old_set.m, old_set.d, Eigen::Matrix3d::Zero(), axes, cfg.retuner.stability);
    const auto full_rep = admittance::CheckStability(old_set.m, old_set.d, Eigen::Matrix3d::Zero(),
                                                     truth, cfg.retuner.stability);
    if (old_rep.ok && full_rep.delay_margin_s < 0.8 * cfg.robot.loop_delay_s) {
      cfg.arm.k_stiff = truth.k;
      found = true;
      std::printf("curl case %d: per-axis T* %.1f ms, full T* %.1f ms\n", i,
                  1e3 * old_rep.delay_margin_s, 1e3 * full_rep.delay_margin_s);
    }
  }
  ASSERT_TRUE(found);
  ScenarioConfig old_cfg = cfg;
  old_cfg.controller = ControllerKind::kFixed;
  old_cfg.fixed = old_set;
  const ScenarioResult retuned = RunScenario(cfg);
  const ScenarioResult old = RunScenario(old_cfg);
  // With the retuner: stable at every step for the true arm (T* > T), bounded and decaying in
  // every axis. Measured: the 0.2 s stiffening ramp outruns the comfort rate limits for ~18 ms
  // (flagged no_stable_set_reachable, T* >= 40 ms > T throughout), and with T* ~ 1.5 T the
  // critical mode decays slowly (late/early ~ 0.1), not at the rate of the symmetric scenario.
  EXPECT_FALSE(retuned.diverged);
  EXPECT_LT(retuned.growth_ratio, 0.2);
  EXPECT_GT(retuned.min_delay_margin_s, cfg.robot.loop_delay_s);
  EXPECT_LE(retuned.fallback_steps, 30);
  EXPECT_TRUE(old.diverged || old.growth_ratio > 2.0) << old.growth_ratio;
  for (int axis = 0; axis < 3; ++axis) {
    double early = 0.0, late = 0.0;
    for (const ScenarioSample& smp : retuned.samples) {
      if (smp.t_s >= cfg.early_from_s && smp.t_s < cfg.early_to_s)
        early = std::max(early, std::abs(smp.v(axis)));
      if (smp.t_s >= cfg.late_from_s && smp.t_s < cfg.late_to_s)
        late = std::max(late, std::abs(smp.v(axis)));
    }
    EXPECT_LT(late, 0.5 * early) << "axis " << axis;
  }
  // TONUS_FIGURE_DIR=DIR writes the two runs for docs/figures (see docs/admittance.md §6).
  if (const char* dir = std::getenv("TONUS_FIGURE_DIR")) {
    WriteScenarioCsv(std::string(dir) + "/curl_retuned.csv", retuned);
    WriteScenarioCsv(std::string(dir) + "/curl_per_axis.csv", old);
  }
  std::printf(
      "retuned growth %.3g min T* %.1f ms fallback %d | per-axis design growth %.3g "
      "diverged %d\n",
      retuned.growth_ratio, 1e3 * retuned.min_delay_margin_s, retuned.fallback_steps,
      old.growth_ratio, old.diverged ? 1 : 0);
}

// Issue 12, closed loop in 3-D with the estimate's real lag (Arm3dLagScenario): vertical
// stiffness 1000 -> 3000 N/m at 3.0 s, the retuner fed the arm's impedance 0.19 s late with the
// planar calibration's z row (K_zz = 0, unmeasured), 30 ms loop delay. Today's retuner: bounded
// and decaying on x, y and z, and no set it flags stability_ok is unstable for the true arm. The
// pre-issue-12 options (no vertical floor: z at D_min; no lag term) in the same scenario diverge.
TEST(RobotSimTest, Arm3dWithEstimateLagRetunerStableAndPreIssueLawDiverges) {
  const ScenarioConfig today_cfg = Arm3dLagScenario(ControllerKind::kRetuned);
  ScenarioConfig pre_cfg = today_cfg;
  pre_cfg.retuner = PreIssue12Retuner(today_cfg.retuner);
  const ScenarioResult today = RunScenario(today_cfg);
  const ScenarioResult pre = RunScenario(pre_cfg);
  const double t_loop = today_cfg.robot.loop_delay_s;

  EXPECT_FALSE(today.diverged);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(today.axis_growth(axis), 0.5) << "axis " << axis;
  }
  EXPECT_EQ(today.unstable_ok_steps, 0);
  EXPECT_GT(today.min_delay_margin_all_s, t_loop);
  // The checked vertical range tops at floor + lag growth (2000 + 475 N/m) < 3000 N/m: the
  // margin for the true arm dips below 1.5 T only while the estimate lags the stiffening
  // (measured 97 ms, min 37.9 ms), and is >= 1.5 T once the estimate has caught up.
  const double caught_up_s =
      today_cfg.arm.stiffen_at_s + today_cfg.arm.stiffen_ramp_s + today_cfg.estimate_lag_s;
  double below_s = 0.0, min_after_s = 1e9;
  for (const ScenarioSample& smp : today.samples) {
    if (smp.delay_margin_s < 1.5 * t_loop) below_s += today_cfg.robot.dt_s;
    if (smp.t_s >= caught_up_s) min_after_s = std::min(min_after_s, smp.delay_margin_s);
  }
  EXPECT_LT(below_s, 0.2);
  EXPECT_GE(min_after_s, 1.5 * t_loop);
  // What the lag term buys: without it (k_h_rate_max = 0) sets flagged stability_ok have T* < T
  // for the true arm while the estimate lags (measured 60 steps, min 26.9 ms; the transient is
  // too short to diverge here).
  ScenarioConfig no_lag_term_cfg = today_cfg;
  no_lag_term_cfg.retuner.k_h_rate_max = 0.0;
  const ScenarioResult no_lag_term = RunScenario(no_lag_term_cfg);
  EXPECT_GT(no_lag_term.unstable_ok_steps, 0);
  EXPECT_LT(no_lag_term.min_delay_margin_all_s, t_loop);
  // Pre-issue: z gets D_min, whose loop with a 3000 N/m vertical arm has T* < T; the retuner's
  // own check (against the estimate, K_zz = 0) passes it.
  EXPECT_TRUE(pre.diverged || pre.axis_growth(2) > 2.0) << pre.axis_growth(2);
  EXPECT_LT(pre.min_delay_margin_s, t_loop);
  EXPECT_GT(pre.unstable_ok_steps, 0);

  ScenarioConfig bad = today_cfg;
  bad.estimate_lag_s = -0.01;
  EXPECT_THROW(RunScenario(bad), std::runtime_error);

  if (const char* dir = std::getenv("TONUS_FIGURE_DIR")) {
    WriteScenarioCsv(std::string(dir) + "/arm3d_lag_today.csv", today);
    WriteScenarioCsv(std::string(dir) + "/arm3d_lag_pre_issue.csv", pre);
  }
  for (const auto& [name, r] :
       {std::pair<const char*, const ScenarioResult*>{"today", &today}, {"pre-issue", &pre}}) {
    std::printf(
        "%-9s growth x %.3g y %.3g z %.3g | min T* stiff %.1f ms, all %.1f ms | ok-but-unstable "
        "steps %d | fallback %d | diverged %d at %.3f s\n",
        name, r->axis_growth(0), r->axis_growth(1), r->axis_growth(2), 1e3 * r->min_delay_margin_s,
        1e3 * r->min_delay_margin_all_s, r->unstable_ok_steps, r->fallback_steps,
        r->diverged ? 1 : 0, r->diverged_at_s);
  }
  std::printf("today without the lag term: min T* %.1f ms, ok-but-unstable steps %d\n",
              1e3 * no_lag_term.min_delay_margin_all_s, no_lag_term.unstable_ok_steps);
  std::printf("today: %.3f s below 1.5 T, min T* after %.2f s: %.1f ms\n", below_s, caught_up_s,
              1e3 * min_after_s);
}

}  // namespace
}  // namespace tonus::robotsim
