// Retuner, issue 12 round two: (a) the estimate's lag in the guarantee (every set stable for the
// arm as stiff as it can become within the lag), (b) the exact check run only on the steps the
// caller publishes, never an unchecked set reported as checked.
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
using testing_oracles::SweepMargin;

ArmImpedance PlanarArm(int64_t stamp, double kxx, double kyy) {
  ArmImpedance a;
  a.stamp_ns = stamp;
  a.source_stamp_ns = stamp;
  a.k = Eigen::Vector3d(kxx, kyy, 0.0).asDiagonal();
  a.d = 5.0 * Eigen::Matrix3d::Identity();
  a.m = 1.0 * Eigen::Matrix3d::Identity();
  a.valid = true;
  return a;
}

// Runs the retuner 1.5 s at 1 kHz on a constant estimate (50 Hz), returns the final command.
AdmittanceCommand Converge(Retuner* r, const ArmImpedance& arm, int check_every = 1,
                           int64_t t0_ms = 0) {
  AdmittanceCommand c;
  for (int i = 0; i < 1500; ++i) {
    const int64_t now = (t0_ms + i) * kMs;
    std::optional<ArmImpedance> est;
    if (i % 20 == 0) {
      est = arm;
      est->stamp_ns = now;
    }
    c = r->Step(now, est, LinkStatus::kOk, (i + 1) % check_every == 0);
  }
  return c;
}

// Independent margin (eigenvalue-loci sweep) of the published set against an arm.
double Margin(const AdmittanceCommand& c, const ArmImpedance& arm) {
  Loop l;
  l.m_d = c.m_d;
  l.d_d = c.d_d;
  l.k_d = c.k_d;
  l.arm = arm;
  return SweepMargin(l);
}

TEST(RetunerLagTest, SetStaysStableForTheStiffnessReachableWithinTheLag) {
  // A relaxed planar arm: the law gives little damping in x, y. Within the estimate's lag
  // (0.19 s) the arm can stiffen by k_h_rate_max * lag = 475 N/m per eigenvalue (grown by hand
  // here, isotropically: below k_h_max that is the same as raising each eigenvalue).
  RetunerConfig with;
  const double growth = with.k_h_rate_max * with.estimate_lag_s;
  ASSERT_NEAR(growth, 475.0, 1e-9);
  const ArmImpedance est = PlanarArm(0, 150.0, 300.0);
  ArmImpedance grown = est;
  grown.k(2, 2) = with.unmeasured_stiffness_floor;  // z: the floor (not measured)
  grown.k += growth * Eigen::Matrix3d::Identity();
  const double t_req = with.stability.delay_margin_factor * with.stability.loop_delay_s;

  Retuner r_with(with);
  const AdmittanceCommand c_with = Converge(&r_with, est);
  ASSERT_EQ(c_with.mode, Mode::kAdaptive);
  ASSERT_TRUE(c_with.stability_ok);
  const double m_with = Margin(c_with, grown);
  EXPECT_GE(m_with, t_req) << "set not stable for the arm reachable within the lag";
  EXPECT_GE(Margin(c_with, est), t_req);

  // Without the lag term the same estimate gives a set that the grown arm destabilises (or
  // leaves below the required margin): the test above fails without it.
  RetunerConfig without = with;
  without.estimate_lag_s = 0.0;
  Retuner r_without(without);
  const AdmittanceCommand c_without = Converge(&r_without, est);
  ASSERT_TRUE(c_without.stability_ok);
  const double m_without = Margin(c_without, grown);
  EXPECT_LT(m_without, t_req) << "scenario does not exercise the lag term";
  // More damping along the measured directions is the price.
  EXPECT_GT(c_with.d_d(0, 0), c_without.d_d(0, 0));
  std::printf("lag term: margin vs grown arm %.1f ms (without: %.1f ms), D_xx %.1f (%.1f) N s/m\n",
              1e3 * m_with, 1e3 * m_without, c_with.d_d(0, 0), c_without.d_d(0, 0));
}

TEST(RetunerLagTest, ReachableArmRaisesEigenvaluesCappedAndKeepsTheAntisymmetricPart) {
  RetunerConfig c;
  ArmImpedance a;
  a.k << 4800, 100, 0, -100, 300, 0, 0, 0, 1000;
  const ArmImpedance g = ReachableArm(c, a);
  const Eigen::Matrix3d skew_a = a.k - a.k.transpose(), skew_g = g.k - g.k.transpose();
  EXPECT_LT((skew_a - skew_g).norm(), 1e-9);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ea(0.5 * (a.k + a.k.transpose()));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eg(0.5 * (g.k + g.k.transpose()));
  EXPECT_NEAR(eg.eigenvalues()(0), ea.eigenvalues()(0) + 475.0, 1e-6);
  EXPECT_NEAR(eg.eigenvalues()(1), ea.eigenvalues()(1) + 475.0, 1e-6);
  EXPECT_NEAR(eg.eigenvalues()(2), c.k_h_max, 1e-6);  // 4800 + 475 capped at 5000
  c.k_h_rate_max = 0.0;
  EXPECT_EQ(ReachableArm(c, a).k, a.k);
  c = RetunerConfig{};
  std::string why;
  c.estimate_lag_s = -0.1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("retuner.estimate_lag_s = -0.1"), std::string::npos) << why;
  c = RetunerConfig{};
  c.k_h_rate_max = NAN;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("retuner.k_h_rate_max"), std::string::npos) << why;
}

TEST(RetunerCheckRateTest, UncheckedStepsNeverClaimCheckedAndCheckedOnesPass) {
  // Ramped random stiffening estimates; the caller checks one step in 10 (its publish rate).
  std::mt19937_64 rng(1212);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RetunerConfig cfg;
  Retuner every(cfg), tenth(cfg);
  int checked = 0, unchecked = 0, verified = 0;
  ArmImpedance arm = PlanarArm(0, 200.0, 300.0);
  for (int i = 0; i < 3000; ++i) {
    std::optional<ArmImpedance> est;
    if (i % 20 == 0) {
      arm.k(0, 0) = std::min(4000.0, arm.k(0, 0) + 150.0 * u(rng));  // stiffening ramp
      arm.k(1, 1) = std::min(4000.0, arm.k(1, 1) + 100.0 * u(rng));
      arm.k(0, 1) = 0.3 * arm.k(1, 1) * (u(rng) - 0.5);  // non-symmetric coupling
      arm.stamp_ns = i * kMs;
      est = arm;
    }
    const bool check = (i + 1) % 10 == 0;
    const AdmittanceCommand a = tenth.Step(i * kMs, est, LinkStatus::kOk, check);
    const AdmittanceCommand b = every.Step(i * kMs, est);
    ASSERT_TRUE(b.stability_checked);
    ASSERT_EQ(a.stability_checked, check) << "step " << i;
    if (!check) {
      ++unchecked;
      ASSERT_FALSE(a.stability_ok) << "unchecked set reported ok at step " << i;
      continue;
    }
    ++checked;
    if (a.mode != Mode::kAdaptive) continue;
    // Every checked adaptive set passes, by the retuner's own check and (sampled) by the
    // independent sweep against the estimate.
    ASSERT_TRUE(a.stability_ok) << "step " << i << ": " << ToString(a.reason);
    if (checked % 20 == 0) {
      ArmImpedance ref = tenth.reference_arm();
      EXPECT_GE(Margin(a, ref),
                cfg.stability.delay_margin_factor * cfg.stability.loop_delay_s * (1.0 - 1e-6))
          << "step " << i;
      ++verified;
    }
  }
  EXPECT_EQ(checked, 300);
  EXPECT_EQ(unchecked, 2700);
  EXPECT_GT(verified, 5);
  // Checking at the lower rate does not change where the set converges.
  const AdmittanceCommand a = Converge(&tenth, arm, 10, 3000), b = Converge(&every, arm, 1, 3000);
  EXPECT_LT((a.d_d - b.d_d).norm(), 1e-6 * b.d_d.norm());
  EXPECT_LT((a.m_d - b.m_d).norm(), 1e-6 * b.m_d.norm());
}

}  // namespace
}  // namespace tonus::admittance
