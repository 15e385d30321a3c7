#include "posture/rotation_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tonus::posture {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Quaterniond RandomQuaternion(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

Eigen::Matrix3d Rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

TEST(PostureRotationFit, XyzwRoundTripAndOrder) {
  const Eigen::Quaterniond q = FromXyzw({0.1, 0.2, 0.3, 0.9});
  EXPECT_EQ(q.w(), 0.9);
  EXPECT_EQ(q.x(), 0.1);
  const auto back = ToXyzw(q);
  EXPECT_EQ(back[2], 0.3);
  EXPECT_EQ(back[3], 0.9);
}

TEST(PostureRotationFit, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3.0 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.5 + 4.0 * kPi), -0.5, 1e-12);
}

// Two samples: the eigenvector mean is the slerp midpoint, whatever the samples' signs.
TEST(PostureRotationFit, AverageOfTwoIsSlerpMidpointSignInvariant) {
  std::mt19937_64 rng(12345);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Quaterniond a = RandomQuaternion(rng);
    const Eigen::Quaterniond b =
        (a * Eigen::Quaterniond(Eigen::AngleAxisd(2.5 * (trial + 1) / 200.0, RandomUnit(rng))))
            .normalized();
    const Eigen::Quaterniond mid = a.slerp(0.5, b);
    Eigen::Quaterniond samples[2] = {a, b};
    if (trial % 2) samples[1].coeffs() *= -1.0;  // the same rotation, other sign
    const QuaternionAverage avg = AverageQuaternions(samples, 2);
    EXPECT_LT(QuaternionDistance(avg.mean, mid), 1e-9) << trial;
    EXPECT_NEAR(avg.max_deviation_rad, 0.5 * QuaternionDistance(a, b), 1e-9);
  }
}

// Many noisy samples around a known rotation: the mean is much closer than any sample.
TEST(PostureRotationFit, AverageOfNoisySamples) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0 * kPi / 180.0);
  const Eigen::Quaterniond truth = RandomQuaternion(rng);
  std::vector<Eigen::Quaterniond> samples;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d w(noise(rng), noise(rng), noise(rng));
    Eigen::Quaterniond s = truth * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()));
    if (i % 3 == 0) s.coeffs() *= -1.0;
    samples.push_back(s);
  }
  const QuaternionAverage avg = AverageQuaternions(samples.data(), samples.size());
  // sigma / sqrt(n) per axis = 0.05 deg; allow 4 sigma of the norm.
  EXPECT_LT(QuaternionDistance(avg.mean, truth), 4.0 * std::sqrt(3.0) * 0.05 * kPi / 180.0);
  EXPECT_GT(avg.rms_deviation_rad, 1.3 * kPi / 180.0);  // ~ sqrt(3) deg
}

// Consistent data: the fit recovers the angles exactly; the model has a unique solution when
// c b is not along a.
TEST(PostureRotationFit, RecoversExactTwoAxisRotation) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d a = RandomUnit(rng), b = RandomUnit(rng);
    const Eigen::Matrix3d c = RandomQuaternion(rng).toRotationMatrix();
    if ((c * b).cross(a).norm() < 0.1) continue;
    const double ta = angle(rng), tb = angle(rng);
    const Eigen::Matrix3d d = Rot(ta, a) * c * Rot(tb, b);
    for (bool global : {false, true}) {
      const TwoAxisFit fit = FitTwoAxisRotation(a, c, b, d, global);
      EXPECT_LT(fit.residual_rad, 1e-9) << trial;
      EXPECT_NEAR(WrapAngle(fit.theta_a - ta), 0.0, 1e-9) << trial;
      EXPECT_NEAR(WrapAngle(fit.theta_b - tb), 0.0, 1e-9) << trial;
    }
  }
}

// Inconsistent data: the fit is the best on a fine grid (independent brute force), and its
// residual is no larger than the perturbation that made the data inconsistent.
TEST(PostureRotationFit, LeastSquaresBeatsBruteForceGrid) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Vector3d a = RandomUnit(rng), b = RandomUnit(rng);
    const Eigen::Matrix3d c = RandomQuaternion(rng).toRotationMatrix();
    const double perturbation = 0.02 + 0.6 * trial / 30.0;
    const Eigen::Matrix3d d =
        Rot(angle(rng), a) * c * Rot(angle(rng), b) * Rot(perturbation, RandomUnit(rng));
    const TwoAxisFit fit = FitTwoAxisRotation(a, c, b, d, /*global_search=*/true);
    EXPECT_LE(fit.residual_rad, perturbation + 1e-9);
    double best_trace = -10.0;
    constexpr int kN = 300;
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) {
        const double ta = -kPi + 2.0 * kPi * i / kN, tb = -kPi + 2.0 * kPi * j / kN;
        best_trace = std::max(best_trace, (d.transpose() * Rot(ta, a) * c * Rot(tb, b)).trace());
      }
    const double fit_trace =
        (d.transpose() * Rot(fit.theta_a, a) * c * Rot(fit.theta_b, b)).trace();
    EXPECT_GE(fit_trace, best_trace - 1e-12) << trial;
  }
}

}  // namespace
}  // namespace tonus::posture
