#pragma once
// Stability of the coupled robot-admittance + human-arm loop with a pure loop delay T.
//
// One principal axis (1-DOF): the robot renders x = e^{-sT} F / P(s), P(s) = M_d s^2 + D_d s + K_d,
// and the arm pushes back F = -Z(s) x, Z(s) = M_H s^2 + D_H s + K_H (the F/T sensor sees the
// hand's inertial force too). Characteristic quasi-polynomial
//     c(s) = P(s) + e^{-sT} Z(s).
// Method (exact for this model, no frequency grid, no Padé): at T = 0, c(s) = (M_d+M_H) s^2 +
// (D_d+D_H) s + (K_d+K_H) is Hurwitz when its coefficients are positive. As T grows, roots
// cross the imaginary axis only at frequencies where |Z(jw)| = |P(jw)|, i.e. the positive roots
// w^2 of the quadratic (M_H^2-M_d^2) w^4 + (D_H^2 - 2 K_H M_H - D_d^2 + 2 K_d M_d) w^2 +
// (K_H^2 - K_d^2) = 0, and first at the delay T* = min over those w of PM(w)/w with
// PM = pi + arg Z(jw) - arg P(jw) (in (0, 2pi)). The first crossing from a stable T = 0 is
// destabilising, so the loop is stable for every delay in [0, T) iff T < T* (the delay margin).
// Neutral type: with M_H >= M_d the loop gain stays >= 1 at infinite frequency and any delay
// destabilises, so hf_gain = M_H/M_d < 1 is required (with margin, see StabilityConfig).
//
// 3-DOF: CheckStability analyses the loop as closed, all three axes together, with the full
// (non-symmetric) K_H, D_H, M_H (loop_stability.hpp). The 1-DOF analysis is kept for the law's
// per-axis design and for validating the conservative set against isotropic envelope arms;
// CheckStabilityPerAxis (principal axes of sym(K_H)) is kept only to show what it misses.

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>

#include "admittance/loop_stability.hpp"
#include "admittance/types.hpp"

namespace tonus::admittance {

struct AxisModel {
  double m_d = 0.0;  // kg, robot virtual mass along the axis
  double d_d = 0.0;  // N s/m, robot virtual damping
  double k_d = 0.0;  // N/m, robot virtual stiffness
  double m_h = 0.0;  // kg, arm endpoint mass
  double d_h = 0.0;  // N s/m, arm endpoint damping
  double k_h = 0.0;  // N/m, arm endpoint stiffness (>= 0)
};

struct AxisStability {
  bool undelayed_stable = false;  // T = 0 closed loop Hurwitz (rigid-body mode at s = 0 allowed)
  double hf_gain = std::numeric_limits<double>::infinity();  // 1, M_H / M_d
  int crossovers = 0;             // number of w > 0 with |Z(jw)| = |P(jw)| (0, 1 or 2)
  double crossover_rad_s = 0.0;   // rad/s, crossover giving the delay margin (0 if none)
  double phase_margin_rad = 0.0;  // rad, at that crossover
  double delay_margin_s = 0.0;    // s, T*; +inf when there is no crossover, 0 when unstable
};

// Exact 1-DOF analysis (see top of file). Non-finite or negative inputs give a zero margin.
AxisStability AnalyzeAxis(const AxisModel& axis);

struct StabilityConfig {
  double loop_delay_s = 0.03;        // s, total actuation + measurement delay of the robot loop
  double delay_margin_factor = 1.5;  // 1, required T* >= factor * loop_delay_s (delay uncertainty)
  double max_hf_gain = 0.8;          // 1, required M_H/M_d <= this along each axis
  bool IsValid(std::string* why) const;
};

// The per-axis acceptance rule CheckStability applies: undelayed stable, hf_gain <= max_hf_gain,
// delay_margin_s >= delay_margin_factor * loop_delay_s (and > loop_delay_s).
bool AxisPasses(const AxisStability& axis, const StabilityConfig& config);

// The arm decomposed along the principal axes of its symmetrised stiffness.
struct ArmAxes {
  Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();  // columns u_i, base frame
  Eigen::Vector3d k = Eigen::Vector3d::Zero();  // N/m, eigenvalues of sym(K_H), clamped >= 0
  Eigen::Vector3d d = Eigen::Vector3d::Zero();  // N s/m, u_i' sym(D_H) u_i
  Eigen::Vector3d m = Eigen::Vector3d::Zero();  // kg, u_i' sym(M_H) u_i
};

// Symmetrises K_H, D_H, M_H and projects them on K_H's eigenvectors (ascending stiffness).
ArmAxes DecomposeArm(const ArmImpedance& arm);

struct StabilityReport {
  bool ok = false;
  const char* why = "";               // static text: which condition failed
  double delay_margin_s = 0.0;        // s, delay margin T* of the loop
  double delay_margin_ratio = 0.0;    // 1, delay_margin_s / loop_delay_s (inf if delay 0)
  double hf_gain = 0.0;               // 1, spectral radius of M_d^-1 M_H
  LoopStability loop;                 // the full 3-DOF analysis (CheckStability)
  int worst_axis = 0;                 // CheckStabilityPerAxis only: axis with least margin
  std::array<AxisStability, 3> axes;  // CheckStabilityPerAxis only: per principal axis
};

// The check every published set passes (spec §2.10): the robot set (M_d, D_d, K_d) against the
// full arm impedance, the 3-DOF loop as closed, with the configured loop delay. Passes when the
// undelayed loop is stable, hf_gain <= max_hf_gain and T* >= delay_margin_factor * loop_delay_s.
StabilityReport CheckStability(const Eigen::Matrix3d& m_d, const Eigen::Matrix3d& d_d,
                               const Eigen::Matrix3d& k_d, const ArmImpedance& arm,
                               const StabilityConfig& config);

// NOT a guarantee: the pre-issue-12 check, axis by axis on the principal axes of sym(K_H),
// antisymmetric parts dropped. Kept so tests can show the loops it accepts wrongly.
StabilityReport CheckStabilityPerAxis(const Eigen::Matrix3d& m_d, const Eigen::Matrix3d& d_d,
                                      const Eigen::Matrix3d& k_d, const ArmAxes& arm,
                                      const StabilityConfig& config);

}  // namespace tonus::admittance
