// Issue 12: the retuner's published sets are stable for the FULL arm it was given (antisymmetric
// K_H included), checked here by an independent frequency sweep of the eigenvalue loci, over
// seeded random non-symmetric estimates and random loop delays.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "admittance/retuner.hpp"
#include "admittance/test_oracles.hpp"

namespace tonus::admittance {
namespace {

constexpr int64_t kMs = 1000000;
using testing_oracles::Loop;
using testing_oracles::RandomArmStiffness;
using testing_oracles::RandomSpd;
using testing_oracles::SweepMargin;

double IndependentMargin(const Eigen::Matrix3d& m_d, const Eigen::Matrix3d& d_d,
                         const Eigen::Matrix3d& k_d, const ArmImpedance& arm) {
  Loop l;
  l.m_d = m_d;
  l.d_d = d_d;
  l.k_d = k_d;
  l.arm = arm;
  return SweepMargin(l);
}

ArmImpedance RandomEstimate(std::mt19937_64& rng, double k_max) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ArmImpedance a;
  a.k = RandomArmStiffness(rng, 100.0, k_max, 0.5 * u(rng));  // asymmetry up to asymmetry_max
  a.d = RandomSpd(rng, 5.0, 40.0);
  a.m = RandomSpd(rng, 0.5, 2.0);
  a.valid = true;
  return a;
}

// The per-axis law alone (beta = 0) is what the retuner published before issue 12; for
// non-symmetric arms it is often not stable for the full K_H. LawTarget raises it until it is.
TEST(RetunerCouplingTest, LawTargetPassesFullArmWherePerAxisLawFails) {
  RetunerConfig c;
  std::mt19937_64 rng(1212);
  int raised = 0, per_axis_unstable = 0;
  for (int i = 0; i < 60; ++i) {
    const ArmImpedance arm = CheckedArm(RandomEstimate(rng, 4000.0));
    const ArmAxes axes = DecomposeArm(arm);
    bool feasible = false;
    double beta = 0.0;
    const ParamSet target = LawTarget(c, arm, axes, &feasible, &beta);
    const Eigen::Matrix3d k_d = Eigen::Matrix3d::Zero();
    if (!feasible) continue;
    const double t_star = IndependentMargin(target.m, target.d, k_d, arm);
    EXPECT_GE(t_star, c.stability.delay_margin_factor * c.stability.loop_delay_s) << i;
    if (beta > 0.0) {
      ++raised;
      // What the per-axis design gives along the same axes.
      Eigen::Vector3d m, d;
      for (int k = 0; k < 3; ++k) {
        const AxisTarget a = LawForAxis(c, axes.k(k), axes.d(k), axes.m(k));
        m(k) = a.m_d;
        d(k) = a.d_d;
      }
      const Eigen::Matrix3d r = axes.basis;
      const double old = IndependentMargin(r * m.asDiagonal() * r.transpose(),
                                           r * d.asDiagonal() * r.transpose(), k_d, arm);
      if (old < c.stability.delay_margin_factor * c.stability.loop_delay_s) ++per_axis_unstable;
    }
  }
  EXPECT_GT(raised, 5);
  EXPECT_GT(per_axis_unstable, 5);
  std::printf("raised %d of 60, per-axis law below 1.5 T for %d\n", raised, per_axis_unstable);
}

TEST(RetunerCouplingTest, EveryPublishedAdaptiveSetIsStableForTheFullArm) {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int trials = 0, swept = 0, adaptive = 0;
  for (int trial = 0; trial < 6; ++trial) {
    RetunerConfig c;
    c.stability.loop_delay_s = 0.01 + 0.02 * u(rng);  // 10 .. 30 ms (the conservative set
    // of the defaults is validated against the envelope only up to ~35 ms)
    std::string why;
    ASSERT_TRUE(c.IsValid(&why)) << why;
    Retuner ret(c);
    ++trials;
    const double t_req = c.stability.delay_margin_factor * c.stability.loop_delay_s;
    ArmImpedance from = RandomEstimate(rng, 4000.0), to = RandomEstimate(rng, 4000.0);
    ArmImpedance accepted;
    bool has_accepted = false;
    int64_t now = 1000 * kMs;
    for (int k = 0; k < 2500; ++k, now += kMs) {
      std::optional<ArmImpedance> est;
      if (k % 10 == 0) {
        // Ramp from one random arm to the next over 0.5 s; a new target arm every 0.5 s.
        const double s = (k % 500) / 500.0;
        if (k % 500 == 0 && k > 0) {
          from = to;
          to = RandomEstimate(rng, 4000.0);
        }
        ArmImpedance e;
        e.k = (1 - s) * from.k + s * to.k;
        e.d = (1 - s) * from.d + s * to.d;
        e.m = (1 - s) * from.m + s * to.m;
        e.valid = true;
        e.stamp_ns = e.source_stamp_ns = now;
        est = e;
      }
      const AdmittanceCommand cmd = ret.Step(now, est);
      if (cmd.estimate_accepted) {
        accepted = CheckedArm(*est);
        has_accepted = true;
      }
      if (cmd.mode != Mode::kAdaptive) continue;
      ++adaptive;
      ASSERT_TRUE(cmd.stability_ok) << "trial " << trial << " step " << k;
      ASSERT_TRUE(has_accepted);
      ASSERT_GE(cmd.delay_margin_s, t_req) << "trial " << trial << " step " << k;
      if (k % 40 == 0) {
        const double t_star = IndependentMargin(cmd.m_d, cmd.d_d, cmd.k_d, accepted);
        ASSERT_GE(t_star, t_req * (1 - 1e-9)) << "trial " << trial << " step " << k;
        // The reported margin is never above the independent one.
        ASSERT_LE(cmd.delay_margin_s, t_star * (1 + 1e-9)) << "trial " << trial << " step " << k;
        ++swept;
      }
    }
  }
  EXPECT_EQ(trials, 6);
  EXPECT_GT(adaptive, 6 * 2000);
  EXPECT_GT(swept, 200);
}

// Unknown is not soft: the planar calibration gives K_zz ~ 0. With the floor the converged set is
// stable for a real vertical stiffness of 1000-3000 N/m; without it (pre-issue-12: z at D_min)
// it is not stable at 3000 N/m.
TEST(RetunerCouplingTest, UnmeasuredVerticalDirectionIsNotSoft) {
  auto converge = [](const RetunerConfig& c, const ArmImpedance& est) {
    Retuner ret(c);
    AdmittanceCommand cmd;
    for (int64_t k = 0; k < 3000; ++k) {
      const int64_t now = k * kMs;
      std::optional<ArmImpedance> e;
      if (k % 10 == 0) {
        e = est;
        e->stamp_ns = e->source_stamp_ns = now;
      }
      cmd = ret.Step(now, e);
    }
    return cmd;
  };
  ArmImpedance planar;  // what the calibration sees: stiff in the plane, nothing vertical
  planar.k << 600, 150, 0, 150, 900, 0, 0, 0, 0;
  planar.d = 12.0 * Eigen::Matrix3d::Identity();
  planar.m = 1.5 * Eigen::Matrix3d::Identity();
  planar.valid = true;
  RetunerConfig with_floor;
  RetunerConfig without = with_floor;
  without.unmeasured_stiffness_floor = 0.0;
  without.estimate_lag_s = 0.0;  // the pre-issue-12 law: no floor, no lag term
  const AdmittanceCommand a = converge(with_floor, planar);
  const AdmittanceCommand b = converge(without, planar);
  ASSERT_EQ(a.mode, Mode::kAdaptive);
  ASSERT_EQ(b.mode, Mode::kAdaptive);
  EXPECT_NEAR(b.d_d(2, 2), without.d_min, 1e-6);  // today: D_min along z
  EXPECT_GT(a.d_d(2, 2), 3.0 * with_floor.d_min);
  const double t = with_floor.stability.loop_delay_s;
  for (double k_zz : {1000.0, 2000.0, 3000.0}) {
    ArmImpedance real = planar;
    real.k(2, 2) = k_zz;
    const double t_a = IndependentMargin(a.m_d, a.d_d, a.k_d, real);
    const double t_b = IndependentMargin(b.m_d, b.d_d, b.k_d, real);
    std::printf("K_zz %.0f N/m: T* with floor %.1f ms (D_zz %.1f), without %.1f ms (D_zz %.1f)\n",
                k_zz, 1e3 * t_a, a.d_d(2, 2), 1e3 * t_b, b.d_d(2, 2));
    EXPECT_GT(t_a, t) << k_zz;  // stable for the real vertical arm in the whole range
    if (k_zz <= 2000.0) EXPECT_GE(t_a, 1.5 * t) << k_zz;
    if (k_zz == 3000.0) EXPECT_LT(t_b, t);  // the pre-issue-12 set is unstable there
  }
}

}  // namespace
}  // namespace tonus::admittance
