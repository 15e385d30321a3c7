// Retuner tests: config validation, the law, the step limiter, a randomized property test of the
// published sets, and the fail-safe state machine.
#include "admittance/retuner.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

namespace tonus::admittance {
namespace {

constexpr int64_t kMs = 1000000;

Eigen::Vector3d Eigs(const Eigen::Matrix3d& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (a + a.transpose()),
                                                        Eigen::EigenvaluesOnly)
      .eigenvalues();
}
// Generalised eigenvalues of M v = tau D v: the time constants of the admittance.
Eigen::Vector3d TimeConstants(const Eigen::Matrix3d& m, const Eigen::Matrix3d& d) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> g(m, d, Eigen::EigenvaluesOnly);
  return g.eigenvalues();
}

ArmImpedance Arm(int64_t stamp, const Eigen::Matrix3d& r, const Eigen::Vector3d& k, double d,
                 double m) {
  ArmImpedance a;
  a.stamp_ns = stamp;
  a.source_stamp_ns = stamp;
  a.k = r * k.asDiagonal() * r.transpose();
  a.d = d * Eigen::Matrix3d::Identity();
  a.m = m * Eigen::Matrix3d::Identity();
  a.valid = true;
  return a;
}

TEST(RetunerConfigTest, DefaultsValidAndErrorsNameTheField) {
  RetunerConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.d_min = -1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("retuner.d_min = -1"), std::string::npos) << why;
  c = RetunerConfig{};
  c.d_max = 40;  // too little conservative damping for the stiff envelope arm
  c.m_conservative = 6;
  c.tau_max = 0.5;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("conservative set"), std::string::npos) << why;
  EXPECT_THROW(Retuner r(c), std::runtime_error);
}

TEST(RetunerLawTest, MoreDampingAlongStifferAxesAndTargetPassesCheck) {
  RetunerConfig c;
  c.unmeasured_stiffness_floor = 0.0;  // the per-axis law and its axes alone (floor: coupling test)
  double prev_d = 0.0;
  for (double k = 0; k <= 5000; k += 250) {
    const AxisTarget t = LawForAxis(c, k, 15.0, 1.5);
    ASSERT_TRUE(t.feasible) << k;
    EXPECT_GE(t.d_d, prev_d - 1e-9) << "damping must not fall as stiffness rises, k=" << k;
    prev_d = t.d_d;
    EXPECT_GE(t.d_d, c.d_min);
    EXPECT_LE(t.d_d, c.d_max);
    EXPECT_GE(t.m_d / t.d_d, c.tau_min - 1e-12);
    EXPECT_LE(t.m_d / t.d_d, c.tau_max + 1e-12);
    AxisModel ax{t.m_d, t.d_d, 0.0, 1.5, 15.0, k};
    EXPECT_TRUE(AxisPasses(AnalyzeAxis(ax), c.stability)) << k;
  }
  EXPECT_NEAR(LawForAxis(c, 0.0, 15.0, 1.5).d_d, c.d_min, 1e-12);  // relaxed: least damping
  EXPECT_GT(LawForAxis(c, 2000.0, 15.0, 1.5).d_d, 5 * c.d_min);

  // Principal axes: the retuner's target damping has K_H's eigenvectors, larger where stiffer.
  Retuner ret(c);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, -1, 0.5).normalized()).toRotationMatrix();
  ret.Step(0, Arm(0, r, Eigen::Vector3d(150, 600, 2500), 15, 1.5));
  const Eigen::Matrix3d& d = ret.target().d;
  const double d0 = r.col(0).dot(d * r.col(0)), d1 = r.col(1).dot(d * r.col(1)),
               d2 = r.col(2).dot(d * r.col(2));
  EXPECT_LT(d0, d1);
  EXPECT_LT(d1, d2);
  EXPECT_NEAR((d * r.col(2) - d2 * r.col(2)).norm(), 0.0, 1e-9);  // an eigenvector
}

TEST(RetunerStepTest, LimitStepMeetsRatesAndPassivity) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_spd = [&](double lo, double hi) {
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(6.28 * u(rng), Eigen::Vector3d::Random().normalized()).toRotationMatrix();
    Eigen::Vector3d e(lo + (hi - lo) * u(rng), lo + (hi - lo) * u(rng), lo + (hi - lo) * u(rng));
    return Eigen::Matrix3d(r * e.asDiagonal() * r.transpose());
  };
  for (int i = 0; i < 2000; ++i) {
    ParamSet prev{random_spd(2, 20), random_spd(10, 200)};
    ParamSet target{random_spd(2, 20), random_spd(10, 200)};
    StepLimits lim{0.001 * (1 + 9 * u(rng)), 0.03 * u(rng), 2000, 100, 0.9};
    ParamSet out;
    const double s = LimitStep(prev, target, lim, &out);
    ASSERT_GE(s, 0.0);
    ASSERT_LE(s, 1.0);
    // Convex combination prev + s (target - prev).
    EXPECT_NEAR((out.m - (prev.m + s * (target.m - prev.m))).norm(), 0.0, 1e-9);
    const Eigen::Vector3d em = Eigs(out.m - prev.m), ed = Eigs(out.d - prev.d);
    EXPECT_LE(em.cwiseAbs().maxCoeff(), 100 * lim.dt_s * (1 + 1e-9));
    EXPECT_LE(ed.cwiseAbs().maxCoeff(), 2000 * lim.dt_s * (1 + 1e-9));
    EXPECT_GE(PassivityMargin(prev.m, out.m, out.d, lim.dt_s), 0.0);
  }
}

// Property test: random estimate streams with NaN, invalid flags, gaps, jumps, future stamps
// and link faults. Every published set must respect the bounds, the rate limits, the time
// constant bounds and passivity (all recomputed here from consecutive outputs), and pass the
// stability check against the arm the retuner accepted (tracked here) unless flagged.
TEST(RetunerPropertyTest, RandomEstimateStreamsNeverBreakInvariants) {
  RetunerConfig c;
  Retuner ret(c);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int64_t dt_ns = 1 * kMs;
  int64_t now = 5'000 * kMs;
  ArmImpedance current =
      Arm(now, Eigen::Matrix3d::Identity(), Eigen::Vector3d(300, 300, 300), 12, 1.5);
  ArmImpedance accepted;  // the test's own copy of the reference arm
  bool has_accepted = false;
  AdmittanceCommand prev = ret.Step(now, std::nullopt);
  int n_adaptive = 0, n_fallback = 0, n_unreachable = 0, n_jumps = 0, n_invalid = 0;
  int run = 0, max_run = 0;  // consecutive steps with no stable set reachable
  bool ramped_phase = false;
  const int kSteps = 60000;
  for (int k = 1; k <= kSteps; ++k) {
    now += dt_ns;
    // The last 20000 steps: only physiological (ramped) stiffness changes, no faults.
    ramped_phase = k > kSteps - 20000;
    std::optional<ArmImpedance> est;
    LinkStatus link = LinkStatus::kOk;
    if (k % 10 == 0) {
      const double p = u(rng);
      if (ramped_phase) {
        // Stiffness drifting smoothly between 100 and 3000 N/m (period ~ 1 s).
        const double t = static_cast<double>(k) * 1e-3;
        const double kk = 1550 + 1450 * std::sin(6.0 * t);
        const Eigen::Matrix3d r =
            Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        current =
            Arm(now, r, Eigen::Vector3d(0.3 * kk + 50, 0.6 * kk + 50, kk), 10 + 0.005 * kk, 1.5);
        est = current;
      } else if (p < 0.05) {
        // Jump to a random plausible arm.
        const Eigen::Matrix3d r =
            Eigen::AngleAxisd(6.28 * u(rng), Eigen::Vector3d::Random().normalized())
                .toRotationMatrix();
        current = Arm(now, r, Eigen::Vector3d(5000 * u(rng), 5000 * u(rng), 5000 * u(rng)),
                      5 + 45 * u(rng), 0.5 + 1.5 * u(rng));
        est = current;
        ++n_jumps;
      } else if (p < 0.08) {
        est = current;
        est->k(0, 1) = std::nan("");
      } else if (p < 0.10) {
        est = current;
        est->valid = false;
      } else if (p < 0.11) {
        est = current;
        est->stamp_ns = now + 50 * kMs;  // future
      } else if (p < 0.12) {
        est = current;
        est->k *= 10.0;  // implausible
      } else if (p < 0.13) {
        link = u(rng) < 0.5 ? LinkStatus::kPublisherLost : LinkStatus::kDeadlineMissed;
      } else if (p < 0.16) {
        // gap: skip this and the next 150 estimates -> stale
        now += 150 * kMs;
      } else {
        // small random walk of the current arm
        current.k *= 1.0 + 0.05 * (u(rng) - 0.5);
        current.stamp_ns = now;
        est = current;
      }
    }
    const int64_t step_ns = now - prev.stamp_ns;
    const AdmittanceCommand cmd = ret.Step(now, est, link);
    if (cmd.estimate_accepted) {
      accepted = CheckedArm(*est);
      has_accepted = true;
    }
    if (est && !cmd.estimate_accepted) ++n_invalid;
    const double dt = static_cast<double>(step_ns) * 1e-9;

    // Bounds.
    const Eigen::Vector3d em = Eigs(cmd.m_d), ed = Eigs(cmd.d_d);
    ASSERT_GE(em.minCoeff(), c.m_min - 1e-9) << k;
    ASSERT_LE(em.maxCoeff(), c.m_max + 1e-9) << k;
    ASSERT_GE(ed.minCoeff(), c.d_min - 1e-9) << k;
    ASSERT_LE(ed.maxCoeff(), c.d_max + 1e-9) << k;
    const Eigen::Vector3d tc = TimeConstants(cmd.m_d, cmd.d_d);
    ASSERT_GE(tc.minCoeff(), c.tau_min * (1 - 1e-9)) << k;
    ASSERT_LE(tc.maxCoeff(), c.tau_max * (1 + 1e-9)) << k;
    // Rate limits (comfort rates unless the command says it used the safety rates).
    const double f = cmd.safety_rates_used ? c.safety_rate_factor : 1.0;
    ASSERT_LE(Eigs(cmd.d_d - prev.d_d).cwiseAbs().maxCoeff(),
              f * c.d_rate_max * dt * (1 + 1e-9) + 1e-12)
        << k;
    ASSERT_LE(Eigs(cmd.m_d - prev.m_d).cwiseAbs().maxCoeff(),
              f * c.m_rate_max * dt * (1 + 1e-9) + 1e-12)
        << k;
    // Passivity from consecutive outputs.
    const double pm = Eigs(cmd.d_d - (cmd.m_d - prev.m_d) / (2.0 * dt)).minCoeff();
    ASSERT_GE(pm, 0.0) << k;
    EXPECT_NEAR(pm, cmd.passivity_margin, 1e-6 * (1 + std::abs(pm)));
    // Stability against the accepted arm (envelope arm before any).
    // The exact check costs ~0.3 ms: recomputed here on every 3rd step and every flagged one.
    if (has_accepted && (k % 3 == 0 || !cmd.stability_ok)) {
      StabilityReport rep = CheckStability(cmd.m_d, cmd.d_d, cmd.k_d, accepted, c.stability);
      // ... and the same arm stiffened to the unmeasured-direction floor along z.
      ArmImpedance floored = accepted;
      floored.k(2, 2) = std::max(floored.k(2, 2), c.unmeasured_stiffness_floor);
      const StabilityReport rep_floor =
          CheckStability(cmd.m_d, cmd.d_d, cmd.k_d, floored, c.stability);
      // ... and that arm grown by the stiffening reachable within the estimate's lag.
      const StabilityReport rep_reach =
          CheckStability(cmd.m_d, cmd.d_d, cmd.k_d, ReachableArm(c, floored), c.stability);
      rep.ok = rep.ok && rep_floor.ok && rep_reach.ok;
      ASSERT_EQ(rep.ok, cmd.stability_ok) << k;
      if (!rep.ok) {
        // Only allowed as the flagged reaction to an arm that outran the rate limits.
        ASSERT_EQ(cmd.reason, Reason::kNoStableSetReachable) << k;
        ASSERT_EQ(cmd.mode, Mode::kFallback) << k;
        ASSERT_FALSE(ramped_phase)
            << "unstable set with physiological stiffness changes, step " << k;
        ++n_unreachable;
        max_run = std::max(max_run, ++run);
      } else {
        run = 0;
      }
    } else if (!has_accepted) {
      ASSERT_TRUE(cmd.stability_ok);
    }
    if (cmd.mode == Mode::kAdaptive) ++n_adaptive;
    if (cmd.mode == Mode::kFallback) ++n_fallback;
    prev = cmd;
  }
  // The stream exercised every branch.
  EXPECT_GT(n_adaptive, 10000);
  EXPECT_GT(n_fallback, 1000);
  EXPECT_GT(n_invalid, 100);
  EXPECT_GT(n_jumps, 100);
  // Recovery from an instantaneous jump to an unstable arm takes tens of ms at most.
  EXPECT_LE(max_run, 60) << "longest run of unstable sets, steps of 1 ms";
  std::printf("adaptive %d fallback %d invalid %d jumps %d unreachable-steps %d longest-run %d\n",
              n_adaptive, n_fallback, n_invalid, n_jumps, n_unreachable, max_run);
}

TEST(RetunerFallbackTest, StaleEntersWithinDeadlinePlusOneStepRampsAndResumes) {
  RetunerConfig c;
  c.unmeasured_stiffness_floor = 0.0;  // a relaxed arm gets little damping (floor tested elsewhere)
  Retuner ret(c);
  const int64_t step = 1 * kMs;
  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  int64_t now = 0;
  AdmittanceCommand cmd, prev;
  // Valid relaxed estimates every 10 ms for 1 s: adaptive after the resume hold.
  for (; now <= 1000 * kMs; now += step) {
    std::optional<ArmImpedance> e;
    if (now % (10 * kMs) == 0) e = Arm(now, id, Eigen::Vector3d(200, 300, 400), 12, 1.5);
    cmd = ret.Step(now, e);
    if (now < static_cast<int64_t>(c.resume_hold_s * 1e9)) {
      EXPECT_EQ(cmd.mode, Mode::kStartup) << now;
    }
  }
  ASSERT_EQ(cmd.mode, Mode::kAdaptive);
  ASSERT_EQ(cmd.reason, Reason::kNone);
  const double d_adaptive = Eigs(cmd.d_d).maxCoeff();
  EXPECT_LT(d_adaptive, 0.5 * c.d_max);
  const int64_t last_stamp = 1000 * kMs;  // last estimate's stamp
  const int64_t deadline = static_cast<int64_t>(c.stale_deadline_s * 1e9);
  prev = cmd;
  int64_t entered = -1;
  double max_rate_d = 0.0;
  for (; now <= 2000 * kMs; now += step) {
    cmd = ret.Step(now, std::nullopt);
    if (entered < 0 && cmd.mode == Mode::kFallback) {
      entered = now;
      EXPECT_EQ(cmd.reason, Reason::kStale);
    }
    if (entered >= 0) {
      EXPECT_EQ(cmd.mode, Mode::kFallback);
      max_rate_d = std::max(max_rate_d, Eigs(cmd.d_d - prev.d_d).cwiseAbs().maxCoeff() / 1e-3);
    }
    prev = cmd;
  }
  ASSERT_GE(entered, 0);
  EXPECT_GT(entered, last_stamp + deadline - step);
  EXPECT_LE(entered, last_stamp + deadline + step);
  EXPECT_LE(max_rate_d, c.d_rate_max * (1 + 1e-9));
  EXPECT_GT(max_rate_d, 0.0);
  // After ~0.9 s of fallback the set is the conservative one.
  EXPECT_NEAR(Eigs(cmd.d_d).minCoeff(), c.d_max, 1e-3);
  EXPECT_NEAR(Eigs(cmd.m_d).minCoeff(), c.m_conservative, 1e-3);
  // Valid estimates return: hold for resume_hold_s, then adaptive again.
  const int64_t back = now;
  int64_t resumed = -1;
  for (; now <= 3000 * kMs; now += step) {
    std::optional<ArmImpedance> e;
    if ((now - back) % (10 * kMs) == 0) e = Arm(now, id, Eigen::Vector3d(200, 300, 400), 12, 1.5);
    cmd = ret.Step(now, e);
    if (resumed < 0 && cmd.mode == Mode::kAdaptive) resumed = now;
    if (resumed < 0) {
      EXPECT_EQ(cmd.mode, Mode::kFallback);
    }
  }
  ASSERT_GE(resumed, 0);
  EXPECT_GE(resumed - back, static_cast<int64_t>(c.resume_hold_s * 1e9));
  EXPECT_LE(resumed - back, static_cast<int64_t>(c.resume_hold_s * 1e9) + 10 * kMs);
  EXPECT_NEAR(Eigs(cmd.d_d).maxCoeff(), d_adaptive, 1e-3);
}

TEST(RetunerFallbackTest, LinkFaultsAndInvalidEstimatesTriggerFallbackWithReason) {
  RetunerConfig c;
  Retuner ret(c);
  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  int64_t now = 0;
  AdmittanceCommand cmd;
  for (; now <= 500 * kMs; now += kMs) {
    std::optional<ArmImpedance> e;
    if (now % (10 * kMs) == 0) e = Arm(now, id, Eigen::Vector3d(200, 300, 400), 12, 1.5);
    cmd = ret.Step(now, e);
  }
  ASSERT_EQ(cmd.mode, Mode::kAdaptive);
  cmd = ret.Step(now += kMs, std::nullopt, LinkStatus::kPublisherLost);
  EXPECT_EQ(cmd.mode, Mode::kFallback);
  EXPECT_EQ(cmd.reason, Reason::kPublisherLost);
  cmd = ret.Step(now += kMs, std::nullopt, LinkStatus::kDeadlineMissed);
  EXPECT_EQ(cmd.reason, Reason::kDeadlineMissed);
  ArmImpedance bad = Arm(now + kMs, id, Eigen::Vector3d(200, 300, 400), 12, 1.5);
  bad.d(2, 2) = std::nan("");
  cmd = ret.Step(now += kMs, bad);
  EXPECT_EQ(cmd.mode, Mode::kFallback);
  EXPECT_EQ(cmd.reason, Reason::kInvalidEstimate);
  EXPECT_STREQ(cmd.reason_text, "D_H not finite");
  EXPECT_FALSE(cmd.estimate_accepted);
  // Time not advancing: previous command repeated, flagged.
  const AdmittanceCommand again = ret.Step(now, std::nullopt);
  EXPECT_EQ(again.reason, Reason::kTimeNotAdvancing);
  EXPECT_TRUE(again.d_d.isApprox(cmd.d_d));
  EXPECT_STREQ(ToString(Mode::kFallback), "fallback");
}

}  // namespace
}  // namespace tonus::admittance
