#pragma once
// Exact delay margin of the 3-DOF loop Tonus closes (spec §2.10), with the full, non-symmetric
// arm impedance; no principal-axis decomposition, no frequency grid.
//
// Loop: the robot renders P(s) x = e^{-sT} F, P(s) = M_d s^2 + D_d s + K_d; the arm pushes back
// F = -Z(s) x, Z(s) = M_H s^2 + D_H s + K_H (3x3, base frame; K_H, D_H, M_H as estimated,
// antisymmetric parts included). Characteristic equation: det(P(s) + e^{-sT} Z(s)) = 0.
//
// Method. (1) T = 0: the 6x6 state matrix of (M_d+M_H) x'' + (D_d+D_H) x' + (K_d+K_H) x = 0 must
// have no eigenvalue with positive real part (a rigid-body root at s = 0, K_d + K_H singular, is
// allowed: hand guiding). (2) Neutral part: the roots that come from infinity as T grows stay in
// the left half plane iff the spectral radius of M_d^{-1} M_H is < 1 (hf_gain). (3) Crossings: a
// root is at s = jw for delay T iff G(jw) = P(jw)^{-1} Z(jw) has an eigenvalue lambda with
// |lambda| = 1 and e^{-jwT} lambda = -1. Every such w is a purely imaginary root of
// det(P(s) (x) P(-s) - Z(s) (x) Z(-s)) = 0 (Kronecker product; eliminating the delay term from
// the equation and its complex conjugate, Louisell's construction), a 9x9 matrix polynomial of
// degree 4, solved as a 36x36 companion eigenvalue problem: all candidates, no grid. Each
// candidate is refined by Newton on |lambda(w)| = 1 and gives T = ((pi + arg lambda) mod 2 pi)/w;
// the delay margin T* is the least over candidates. With (1) and (2) the loop is stable for every
// delay in [0, T*). Candidates that are not crossings (|lambda_i| |lambda_j| = 1, i != j) are
// rejected by the refinement; a candidate whose refinement fails but lies within the solver's
// tolerance of the unit circle is kept (the margin can only come out lower, never higher).
//
// Fixed-size Eigen types only: no allocation.

#include <Eigen/Core>
#include <limits>

#include "admittance/types.hpp"

namespace tonus::admittance {

struct LoopStability {
  bool inputs_ok = false;         // finite; M_d, D_d symmetric positive definite
  bool undelayed_stable = false;  // T = 0 roots in the closed left half plane (s = 0 allowed)
  double undelayed_abscissa = std::numeric_limits<double>::infinity();  // 1/s, max Re at T = 0
  double hf_gain = std::numeric_limits<double>::infinity();  // 1, spectral radius M_d^-1 M_H
  int crossings = 0;             // frequencies w > 0 with an eigenvalue of G(jw) on |.| = 1
  double crossover_rad_s = 0.0;  // rad/s, crossing giving the margin (0 if none)
  double phase_rad = 0.0;        // rad, w T* at that crossing
  double delay_margin_s = 0.0;   // s, T*; +inf when no crossing, 0 when not stable at T = 0
};

// Full 3-DOF analysis (see top of file). The arm's stamps and valid flag are ignored.
LoopStability AnalyzeLoop(const Eigen::Matrix3d& m_d, const Eigen::Matrix3d& d_d,
                          const Eigen::Matrix3d& k_d, const ArmImpedance& arm);

}  // namespace tonus::admittance
