#pragma once
// Test-only helpers shared by the admittance tests: seeded random non-symmetric arms within the
// retuner's accepted bounds, and an independent delay margin by a frequency sweep of the
// eigenvalue loci of G(jw) = P(jw)^-1 Z(jw) (no Kronecker construction, no Newton).

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "admittance/types.hpp"

namespace tonus::admittance::testing_oracles {

constexpr double kPi = 3.14159265358979323846;
using Cx = std::complex<double>;

struct Loop {
  Eigen::Matrix3d m_d, d_d, k_d;
  ArmImpedance arm;
};

inline Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

inline Eigen::Matrix3d RandomSpd(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  const Eigen::Matrix3d r = RandomRotation(rng);
  return r * Eigen::Vector3d(u(rng), u(rng), u(rng)).asDiagonal() * r.transpose();
}

// K_H = S + A, S symmetric with eigenvalues in [k_lo, k_hi], A antisymmetric with
// ||K - K'||_F / (2 ||K||_F) = asym (the retuner's asymmetry measure).
inline Eigen::Matrix3d RandomArmStiffness(std::mt19937_64& rng, double k_lo, double k_hi,
                                          double asym) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d s = RandomSpd(rng, k_lo, k_hi);
  Eigen::Matrix3d a;
  const double x = n(rng), y = n(rng), z = n(rng);
  a << 0, -z, y, z, 0, -x, -y, x, 0;
  // ||A|| / sqrt(||S||^2 + ||A||^2) = asym.
  a *= asym * s.norm() / std::sqrt(1.0 - asym * asym) / a.norm();
  return s + a;
}

inline Loop RandomLoop(std::mt19937_64& rng, int i) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Loop l;
  l.arm.k = RandomArmStiffness(rng, 50.0, 5000.0, 0.5 * u(rng));
  l.arm.d = RandomSpd(rng, 2.0, 60.0);
  l.arm.m = RandomSpd(rng, 0.3, 2.5);
  l.m_d = RandomSpd(rng, 3.5, 20.0);
  l.d_d = RandomSpd(rng, 10.0, 200.0);
  l.k_d = Eigen::Matrix3d::Identity() * ((i % 4 == 0) ? 100.0 * u(rng) : 0.0);
  return l;
}

inline Eigen::VectorXcd LociEigenvalues(const Loop& l, double w) {
  const Cx jw(0.0, w);
  const Eigen::MatrixXcd p = (l.k_d - w * w * l.m_d).cast<Cx>() + jw * l.d_d.cast<Cx>();
  const Eigen::MatrixXcd z = (l.arm.k - w * w * l.arm.m).cast<Cx>() + jw * l.arm.d.cast<Cx>();
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(p.inverse() * z);
  return eig.eigenvalues();
}

// Symmetric in the eigenvalues, so continuous in w without tracking them.
inline double LociSign(const Loop& l, double w) {
  const Eigen::VectorXcd lam = LociEigenvalues(l, w);
  double h = 1.0;
  for (int k = 0; k < lam.size(); ++k) h *= std::norm(lam(k)) - 1.0;
  return h;
}

// Oracle (a): sweep of the eigenvalue loci on a log grid (1e-2 .. 1e4 rad/s) + bisection.
inline double SweepMargin(const Loop& l) {
  double best = std::numeric_limits<double>::infinity();
  const int n = 6000;
  double w_prev = 1e-2, h_prev = LociSign(l, w_prev);
  for (int i = 1; i <= n; ++i) {
    const double w = 1e-2 * std::pow(1e6, static_cast<double>(i) / n);
    const double h = LociSign(l, w);
    if ((h_prev > 0.0) != (h > 0.0)) {
      double lo = w_prev, hi = w;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        ((LociSign(l, mid) > 0.0) == (h_prev > 0.0) ? lo : hi) = mid;
      }
      const double wc = 0.5 * (lo + hi);
      const Eigen::VectorXcd lam = LociEigenvalues(l, wc);
      int k_best = 0;
      for (int k = 1; k < lam.size(); ++k)
        if (std::abs(std::abs(lam(k)) - 1.0) < std::abs(std::abs(lam(k_best)) - 1.0)) k_best = k;
      double pm = kPi + std::arg(lam(k_best));
      while (pm <= 0.0) pm += 2.0 * kPi;
      while (pm > 2.0 * kPi) pm -= 2.0 * kPi;
      best = std::min(best, pm / wc);
    }
    w_prev = w;
    h_prev = h;
  }
  return best;
}

}  // namespace tonus::admittance::testing_oracles
