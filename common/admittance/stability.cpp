#include "admittance/stability.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

namespace tonus::admittance {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool AllFiniteNonNegative(const AxisModel& a) {
  const double v[] = {a.m_d, a.d_d, a.k_d, a.m_h, a.d_h, a.k_h};
  for (double x : v) {
    if (!std::isfinite(x) || x < 0.0) return false;
  }
  return a.m_d > 0.0;
}

}  // namespace

AxisStability AnalyzeAxis(const AxisModel& ax) {
  AxisStability out;
  if (!AllFiniteNonNegative(ax)) return out;  // zero margin, not stable
  out.hf_gain = ax.m_h / ax.m_d;
  out.undelayed_stable =
      (ax.m_d + ax.m_h) > 0.0 && (ax.d_d + ax.d_h) > 0.0 && (ax.k_d + ax.k_h) >= 0.0;
  if (!out.undelayed_stable) return out;

  // |Z(jw)|^2 = |P(jw)|^2 as a quadratic in w = omega^2.
  const double a = ax.m_h * ax.m_h - ax.m_d * ax.m_d;
  const double b =
      ax.d_h * ax.d_h - 2.0 * ax.k_h * ax.m_h - ax.d_d * ax.d_d + 2.0 * ax.k_d * ax.m_d;
  const double c = ax.k_h * ax.k_h - ax.k_d * ax.k_d;
  if (a >= 0.0) {
    // Neutral system with |L(j inf)| >= 1: crossovers at arbitrarily high frequency, so any
    // positive delay destabilises (or leaves it marginal): margin 0.
    out.delay_margin_s = 0.0;
    return out;
  }
  const double disc = b * b - 4.0 * a * c;
  double roots[2];
  int n_roots = 0;
  if (disc >= 0.0) {
    // Cancellation-free roots of a w^2 + b w + c.
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    if (q != 0.0) {
      roots[n_roots++] = q / a;
      roots[n_roots++] = c / q;
    } else {
      roots[n_roots++] = 0.0;  // b = 0 and c = 0
    }
  }
  out.delay_margin_s = kInf;
  for (int i = 0; i < n_roots; ++i) {
    const double w2 = roots[i];
    if (!(w2 > 0.0)) continue;
    const double w = std::sqrt(w2);
    const double arg_z = std::atan2(ax.d_h * w, ax.k_h - ax.m_h * w2);
    const double arg_p = std::atan2(ax.d_d * w, ax.k_d - ax.m_d * w2);
    double pm = kPi + arg_z - arg_p;  // phase the delay must add to reach -pi (mod 2 pi)
    while (pm <= 0.0) pm += 2.0 * kPi;
    while (pm > 2.0 * kPi) pm -= 2.0 * kPi;
    ++out.crossovers;
    const double tau = pm / w;
    if (tau < out.delay_margin_s) {
      out.delay_margin_s = tau;
      out.crossover_rad_s = w;
      out.phase_margin_rad = pm;
    }
  }
  return out;
}

bool StabilityConfig::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (!std::isfinite(loop_delay_s) || loop_delay_s < 0.0) {
    msg << "stability.loop_delay_s = " << loop_delay_s << " must be >= 0";
  } else if (!std::isfinite(delay_margin_factor) || delay_margin_factor < 1.0) {
    msg << "stability.delay_margin_factor = " << delay_margin_factor << " must be >= 1";
  } else if (!std::isfinite(max_hf_gain) || max_hf_gain <= 0.0 || max_hf_gain >= 1.0) {
    msg << "stability.max_hf_gain = " << max_hf_gain << " must be in (0, 1)";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

bool AxisPasses(const AxisStability& axis, const StabilityConfig& config) {
  const double t = config.loop_delay_s;
  return axis.undelayed_stable && axis.hf_gain <= config.max_hf_gain &&
         axis.delay_margin_s >= config.delay_margin_factor * t &&
         (t <= 0.0 || axis.delay_margin_s > t);
}

ArmAxes DecomposeArm(const ArmImpedance& arm) {
  ArmAxes out;
  const Eigen::Matrix3d ks = 0.5 * (arm.k + arm.k.transpose());
  const Eigen::Matrix3d ds = 0.5 * (arm.d + arm.d.transpose());
  const Eigen::Matrix3d ms = 0.5 * (arm.m + arm.m.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ks);
  if (eig.info() != Eigen::Success) return out;
  out.basis = eig.eigenvectors();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d u = out.basis.col(i);
    out.k(i) = std::max(0.0, eig.eigenvalues()(i));
    out.d(i) = std::max(0.0, u.dot(ds * u));
    out.m(i) = std::max(0.0, u.dot(ms * u));
  }
  return out;
}

StabilityReport CheckStability(const Eigen::Matrix3d& m_d, const Eigen::Matrix3d& d_d,
                               const Eigen::Matrix3d& k_d, const ArmImpedance& arm,
                               const StabilityConfig& config) {
  StabilityReport rep;
  rep.loop = AnalyzeLoop(m_d, d_d, k_d, arm);
  rep.delay_margin_s = rep.loop.delay_margin_s;
  rep.hf_gain = rep.loop.hf_gain;
  const double t = config.loop_delay_s;
  rep.delay_margin_ratio =
      t > 0.0 ? rep.delay_margin_s / t : (rep.delay_margin_s > 0.0 ? kInf : 0.0);
  if (!rep.loop.inputs_ok) {
    rep.why = "robot set not finite or M_d, D_d not symmetric positive definite";
  } else if (!rep.loop.undelayed_stable) {
    rep.why = "undelayed 3-DOF loop not stable (e.g. circulatory K_H asymmetry)";
  } else if (!(rep.hf_gain <= config.max_hf_gain)) {
    rep.why = "spectral radius of M_d^-1 M_H above max_hf_gain (neutral delay system)";
  } else if (!(rep.delay_margin_s >= config.delay_margin_factor * t) ||
             (t > 0.0 && !(rep.delay_margin_s > t))) {
    rep.why = "3-DOF delay margin below delay_margin_factor * loop_delay_s";
  } else {
    rep.ok = true;
  }
  return rep;
}

StabilityReport CheckStabilityPerAxis(const Eigen::Matrix3d& m_d, const Eigen::Matrix3d& d_d,
                                      const Eigen::Matrix3d& k_d, const ArmAxes& arm,
                                      const StabilityConfig& config) {
  StabilityReport rep;
  rep.delay_margin_s = kInf;
  rep.hf_gain = 0.0;
  bool undelayed = true;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d u = arm.basis.col(i);
    AxisModel ax;
    ax.m_d = u.dot(m_d * u);
    ax.d_d = u.dot(d_d * u);
    ax.k_d = u.dot(k_d * u);
    ax.m_h = arm.m(i);
    ax.d_h = arm.d(i);
    ax.k_h = arm.k(i);
    rep.axes[i] = AnalyzeAxis(ax);
    undelayed = undelayed && rep.axes[i].undelayed_stable;
    rep.hf_gain = std::max(rep.hf_gain, rep.axes[i].hf_gain);
    if (rep.axes[i].delay_margin_s < rep.delay_margin_s || i == 0) {
      rep.delay_margin_s = rep.axes[i].delay_margin_s;
      rep.worst_axis = i;
    }
  }
  const double t = config.loop_delay_s;
  rep.delay_margin_ratio =
      t > 0.0 ? rep.delay_margin_s / t : (rep.delay_margin_s > 0.0 ? kInf : 0.0);
  if (!undelayed) {
    rep.why = "undelayed loop not stable (non-positive or non-finite parameters)";
  } else if (!(rep.hf_gain <= config.max_hf_gain)) {
    rep.why = "M_H/M_d above max_hf_gain (neutral delay system near instability)";
  } else if (!(rep.delay_margin_s >= config.delay_margin_factor * t) ||
             (t > 0.0 && !(rep.delay_margin_s > t))) {
    rep.why = "delay margin below delay_margin_factor * loop_delay_s";
  } else {
    rep.ok = true;
    rep.why = "";
  }
  return rep;
}

}  // namespace tonus::admittance
