// Retuner, issue 12 session 7 (no chatter): the design envelope (EnvelopeStep) against its
// definition checked independently (Loewner order by eigenvalues of differences), and the
// vertical lower bound of the check (unmeasured_stiffness_min) on a planar estimate.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "admittance/retuner.hpp"

namespace tonus::admittance {
namespace {

constexpr int64_t kMs = 1000000;

Eigen::Matrix3d Sym(const Eigen::Matrix3d& a) { return 0.5 * (a + a.transpose()); }
double MinEig(const Eigen::Matrix3d& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Sym(a), Eigen::EigenvaluesOnly)
      .eigenvalues()(0);
}
double MaxEig(const Eigen::Matrix3d& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Sym(a), Eigen::EigenvaluesOnly)
      .eigenvalues()(2);
}

TEST(RetunerEnvelopeTest, EnvelopeCoversTheNewArmAndDropsAtMostTheRate) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_k = [&](double hi) {
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(6.28 * u(rng), Eigen::Vector3d::Random().normalized()).toRotationMatrix();
    const Eigen::Vector3d e(hi * u(rng), hi * u(rng), hi * u(rng));
    Eigen::Matrix3d k = r * e.asDiagonal() * r.transpose();
    Eigen::Matrix3d skew = Eigen::Matrix3d::Random() * 0.2 * hi;
    return Eigen::Matrix3d(k + 0.5 * (skew - skew.transpose()));
  };
  const double k_max = 5000.0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Matrix3d env = random_k(4000), next = random_k(4000);
    const double drop = 200.0 * u(rng);
    const Eigen::Matrix3d out = EnvelopeStep(env, next, drop, k_max);
    // sym(out) >= sym(next) and >= sym(env) - drop I (tolerance: rounding of 1e-9 relative).
    EXPECT_GE(MinEig(out - next), -1e-9 * k_max) << i;
    EXPECT_GE(MinEig(out - env) + drop, -1e-9 * k_max) << i;
    EXPECT_LE(MaxEig(out), k_max * (1 + 1e-12)) << i;
    // The antisymmetric part is the new arm's.
    EXPECT_NEAR(((out - out.transpose()) - (next - next.transpose())).norm(), 0.0, 1e-9 * k_max);
  }
  // Stiffer arm: followed at once. Softer by much more than the drop: drops by exactly the drop.
  const Eigen::Matrix3d a = Eigen::Vector3d(300, 800, 2000).asDiagonal();
  const Eigen::Matrix3d b = a + 500.0 * Eigen::Matrix3d::Identity();
  EXPECT_NEAR((EnvelopeStep(a, b, 50.0, k_max) - b).norm(), 0.0, 1e-9);
  EXPECT_NEAR((EnvelopeStep(b, a, 50.0, k_max) - (b - 50.0 * Eigen::Matrix3d::Identity())).norm(),
              0.0, 1e-9);
}

// A planar estimate (K_zz = 0, small non-symmetric couplings to z, as the planar calibration
// gives) is checked with K_zz raised to unmeasured_stiffness_min, not with the unmeasured zero.
TEST(RetunerEnvelopeTest, UnmeasuredVerticalZeroIsCheckedAtTheLowerBound) {
  ArmImpedance est;
  est.k << 1060.9, 1391.8, -14.8, 305.9, 1290.2, -4.0, -10.3, -5.4, 0.2;  // session, t = 8.64 s
  est.d = 10.0 * Eigen::Matrix3d::Identity();
  est.m = Eigen::Vector3d(1.4, 0.9, 1.6).asDiagonal();
  est.valid = true;
  RetunerConfig c;
  Retuner r(c);
  AdmittanceCommand cmd;
  for (int i = 0; i <= 1500; ++i) {  // ends on a checked step
    std::optional<ArmImpedance> e;
    if (i % 20 == 0) {
      e = est;
      e->stamp_ns = e->source_stamp_ns = i * kMs;
    }
    cmd = r.Step(i * kMs, e, LinkStatus::kOk, i % 10 == 0);
  }
  ASSERT_EQ(cmd.mode, Mode::kAdaptive);
  EXPECT_TRUE(cmd.stability_ok);
  EXPECT_NEAR(r.reference_arm().k(2, 2), c.unmeasured_stiffness_min, 1e-9);
  // Against the unmeasured zero itself the same set has (almost) no delay margin: the
  // spurious result the lower bound avoids.
  ArmImpedance zero = CheckedArm(est);
  const StabilityReport rep = CheckStability(cmd.m_d, cmd.d_d, cmd.k_d, zero, c.stability);
  std::printf("set vs K_zz = %.0f N/m: T* %.1f ms; vs the estimate's K_zz = 0.2 N/m: T* %.3f ms\n",
              c.unmeasured_stiffness_min, 1e3 * cmd.delay_margin_s, 1e3 * rep.delay_margin_s);
  EXPECT_GE(cmd.delay_margin_s, c.stability.delay_margin_factor * c.stability.loop_delay_s);
}

}  // namespace
}  // namespace tonus::admittance
