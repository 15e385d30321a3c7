#include "admittance/loop_stability.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>

namespace tonus::admittance {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

using Cx = std::complex<double>;
using Matrix3cd = Eigen::Matrix<Cx, 3, 3>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Matrix36d = Eigen::Matrix<double, 36, 36>;

Eigen::Matrix3d Sym(const Eigen::Matrix3d& a) { return 0.5 * (a + a.transpose()); }

Matrix9d Kron(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  Matrix9d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.block<3, 3>(3 * i, 3 * j) = a(i, j) * b;
  return out;
}

bool SymmetricPositiveDefinite(const Eigen::Matrix3d& a) {
  if ((a - a.transpose()).norm() > 1e-9 * (1.0 + a.norm())) return false;
  Eigen::LLT<Eigen::Matrix3d> llt(Sym(a));
  return llt.info() == Eigen::Success;
}

// Eigenvalues of G(jw) = P(jw)^-1 Z(jw).
Eigen::Matrix<Cx, 3, 1> LoopEigenvalues(const Eigen::Matrix3d& m_d, const Eigen::Matrix3d& d_d,
                                        const Eigen::Matrix3d& k_d, const ArmImpedance& arm,
                                        double w) {
  const Cx jw(0.0, w);
  const Matrix3cd p = (k_d - w * w * m_d).cast<Cx>() + jw * d_d.cast<Cx>();
  const Matrix3cd z = (arm.k - w * w * arm.m).cast<Cx>() + jw * arm.d.cast<Cx>();
  const Matrix3cd g = p.partialPivLu().solve(z);
  Eigen::ComplexEigenSolver<Matrix3cd> eig(g, false);
  return eig.eigenvalues();
}

int Closest(const Eigen::Matrix<Cx, 3, 1>& values, Cx target) {
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(values(i) - target) < std::abs(values(best) - target)) best = i;
  return best;
}

// The delay at which an eigenvalue lambda on the unit circle at w puts a root at s = jw.
double CrossingDelay(Cx lambda, double w, double* phase) {
  double pm = kPi + std::arg(lambda);
  while (pm <= 0.0) pm += 2.0 * kPi;
  while (pm > 2.0 * kPi) pm -= 2.0 * kPi;
  *phase = pm;
  return pm / w;
}

}  // namespace

LoopStability AnalyzeLoop(const Eigen::Matrix3d& m_d, const Eigen::Matrix3d& d_d,
                          const Eigen::Matrix3d& k_d, const ArmImpedance& arm) {
  LoopStability out;
  if (!m_d.allFinite() || !d_d.allFinite() || !k_d.allFinite() || !arm.k.allFinite() ||
      !arm.d.allFinite() || !arm.m.allFinite() || !SymmetricPositiveDefinite(m_d) ||
      !SymmetricPositiveDefinite(d_d)) {
    return out;  // zero margin, not stable
  }
  out.inputs_ok = true;

  // (1) Undelayed loop: x' = A x, A = [0 I; -M^-1 K, -M^-1 D].
  const Eigen::Matrix3d m_sum = m_d + arm.m;
  const Eigen::Matrix3d d_sum = d_d + arm.d;
  const Eigen::Matrix3d k_sum = k_d + arm.k;
  Eigen::FullPivLU<Eigen::Matrix3d> m_lu(m_sum);
  if (!m_lu.isInvertible()) return out;
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
  a.block<3, 3>(0, 3).setIdentity();
  a.block<3, 3>(3, 0) = -m_lu.solve(k_sum);
  a.block<3, 3>(3, 3) = -m_lu.solve(d_sum);
  Eigen::EigenSolver<Eigen::Matrix<double, 6, 6>> eig_a(a, false);
  if (eig_a.info() != Eigen::Success) return out;
  out.undelayed_abscissa = eig_a.eigenvalues().real().maxCoeff();
  // A rigid-body root at s = 0 (no stiffness along a direction) is computed as ~eps ||A||.
  const double rigid_tol = 1e-10 * (1.0 + a.lpNorm<Eigen::Infinity>());
  out.undelayed_stable = out.undelayed_abscissa <= rigid_tol;
  if (!out.undelayed_stable) return out;

  // (2) Neutral part: spectral radius of M_d^-1 M_H.
  const Eigen::Matrix3d md_inv_mh = m_d.llt().solve(arm.m);
  Eigen::EigenSolver<Eigen::Matrix3d> eig_hf(md_inv_mh, false);
  if (eig_hf.info() != Eigen::Success) return out;
  out.hf_gain = eig_hf.eigenvalues().cwiseAbs().maxCoeff();
  if (!(out.hf_gain < 1.0)) return out;  // any delay destabilises (or leaves it marginal)

  // (3) Crossing candidates: imaginary roots of det(P(s) (x) P(-s) - Z(s) (x) Z(-s)), with
  // P(s) (x) P(-s) = s^4 M(x)M + s^3 (D(x)M - M(x)D) + s^2 (K(x)M + M(x)K - D(x)D)
  //                  + s (D(x)K - K(x)D) + K(x)K.
  // s is scaled by sigma ~ sqrt(K/M) so the companion matrix is balanced.
  const double sigma = std::sqrt((k_d.norm() + arm.k.norm() + 1.0) / (m_d.norm() + arm.m.norm()));
  const Eigen::Matrix3d& mh = arm.m;
  const Eigen::Matrix3d& dh = arm.d;
  const Eigen::Matrix3d& kh = arm.k;
  const Matrix9d q4 = Kron(m_d, m_d) - Kron(mh, mh);
  Matrix9d q[4];
  q[3] = (Kron(d_d, m_d) - Kron(m_d, d_d)) - (Kron(dh, mh) - Kron(mh, dh));
  q[2] = (Kron(k_d, m_d) + Kron(m_d, k_d) - Kron(d_d, d_d)) -
         (Kron(kh, mh) + Kron(mh, kh) - Kron(dh, dh));
  q[1] = (Kron(d_d, k_d) - Kron(k_d, d_d)) - (Kron(dh, kh) - Kron(kh, dh));
  q[0] = Kron(k_d, k_d) - Kron(kh, kh);
  Eigen::PartialPivLU<Matrix9d> q4_lu(q4);
  Matrix36d comp = Matrix36d::Zero();
  comp.block<27, 27>(0, 9).setIdentity();
  for (int i = 0; i < 4; ++i) {
    comp.block<9, 9>(27, 9 * i) = -std::pow(sigma, i - 4) * q4_lu.solve(q[i]);
  }
  Eigen::EigenSolver<Matrix36d> eig_c(comp, false);
  if (eig_c.info() != Eigen::Success) {
    out.delay_margin_s = 0.0;  // cannot certify: no margin
    return out;
  }

  out.delay_margin_s = kInf;
  double last_w = -1.0;
  for (int c = 0; c < 36; ++c) {
    const Cx s_hat = eig_c.eigenvalues()(c);
    if (!(s_hat.imag() > 0.0) || std::abs(s_hat.real()) > 1e-4 * std::abs(s_hat)) continue;
    const double w0 = sigma * s_hat.imag();
    if (!(w0 > 1e-9 * sigma)) continue;  // the rigid-body root s = 0 is not a crossing
    const Eigen::Matrix<Cx, 3, 1> lam0 = LoopEigenvalues(m_d, d_d, k_d, arm, w0);
    for (int k = 0; k < 3; ++k) {
      if (!(std::abs(std::log(std::abs(lam0(k)))) < 0.02)) continue;
      // Newton on f(w) = log|lambda(w)|, tracking the eigenvalue by continuity.
      double w = w0;
      Cx lam = lam0(k);
      bool converged = false;
      for (int it = 0; it < 12; ++it) {
        const double f = std::log(std::abs(lam));
        if (std::abs(f) < 1e-12) {
          converged = true;
          break;
        }
        const double h = 1e-7 * w;
        const Eigen::Matrix<Cx, 3, 1> lh = LoopEigenvalues(m_d, d_d, k_d, arm, w + h);
        const double fh = std::log(std::abs(lh(Closest(lh, lam))));
        const double df = (fh - f) / h;
        if (!(std::abs(df) > 0.0)) break;
        const double w_next = w - f / df;
        if (!(w_next > 0.9 * w0 && w_next < 1.1 * w0)) break;
        const Eigen::Matrix<Cx, 3, 1> ln = LoopEigenvalues(m_d, d_d, k_d, arm, w_next);
        lam = ln(Closest(ln, lam));
        w = w_next;
      }
      if (!converged) {
        // Not refined: keep it only if it is on the circle to the solver's precision.
        if (!(std::abs(std::log(std::abs(lam0(k)))) < 1e-6)) continue;
        w = w0;
        lam = lam0(k);
      }
      if (std::abs(w - last_w) > 1e-9 * w) ++out.crossings;
      last_w = w;
      double phase = 0.0;
      const double tau = CrossingDelay(lam, w, &phase);
      if (tau < out.delay_margin_s) {
        out.delay_margin_s = tau;
        out.crossover_rad_s = w;
        out.phase_rad = phase;
      }
    }
  }
  return out;
}

}  // namespace tonus::admittance
