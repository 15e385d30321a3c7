#include "admittance/retuner.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tonus::admittance {
namespace {

constexpr double kNsToS = 1e-9;

Eigen::Matrix3d Sym(const Eigen::Matrix3d& a) { return 0.5 * (a + a.transpose()); }

// Largest |eigenvalue| of a symmetric matrix (its spectral norm).
double SpectralNorm(const Eigen::Matrix3d& a) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Sym(a), Eigen::EigenvaluesOnly);
  return std::max(std::abs(eig.eigenvalues()(0)), std::abs(eig.eigenvalues()(2)));
}

bool AllFinite(const Eigen::Matrix3d& a) { return a.allFinite(); }

// The envelope corners used to validate the conservative set (isotropic arms).
struct Corner {
  double k, d, m;
};

}  // namespace

const char* ToString(Mode mode) {
  switch (mode) {
    case Mode::kStartup:
      return "startup";
    case Mode::kAdaptive:
      return "adaptive";
    case Mode::kFallback:
      return "fallback";
  }
  return "unknown";
}

const char* ToString(Reason reason) {
  switch (reason) {
    case Reason::kNone:
      return "none";
    case Reason::kNoEstimateYet:
      return "no_estimate_yet";
    case Reason::kResumeHold:
      return "resume_hold";
    case Reason::kStale:
      return "stale";
    case Reason::kInvalidEstimate:
      return "invalid_estimate";
    case Reason::kPublisherLost:
      return "publisher_lost";
    case Reason::kDeadlineMissed:
      return "deadline_missed";
    case Reason::kSteppingConservative:
      return "stepping_conservative";
    case Reason::kHolding:
      return "holding";
    case Reason::kNoStableSetReachable:
      return "no_stable_set_reachable";
    case Reason::kTimeNotAdvancing:
      return "time_not_advancing";
    case Reason::kLawTargetInfeasible:
      return "law_target_infeasible";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
bool RetunerConfig::IsValid(std::string* why) const {
  std::ostringstream msg;
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  auto positive = [&](const char* name, double v) {
    if (std::isfinite(v) && v > 0.0) return true;
    msg << "retuner." << name << " = " << v << " must be finite and > 0";
    return false;
  };
  if (!positive("d_min", d_min) || !positive("d_max", d_max) || !positive("m_min", m_min) ||
      !positive("m_max", m_max) || !positive("tau_min", tau_min) || !positive("tau_max", tau_max) ||
      !positive("damping_ratio_target", damping_ratio_target) ||
      !positive("tau_nominal", tau_nominal) || !positive("m_conservative", m_conservative) ||
      !positive("d_rate_max", d_rate_max) || !positive("m_rate_max", m_rate_max) ||
      !positive("stale_deadline_s", stale_deadline_s) || !positive("k_h_max", k_h_max) ||
      !positive("d_h_max", d_h_max) || !positive("m_h_max", m_h_max)) {
    return fail(msg.str());
  }
  if (d_max <= d_min) {
    msg << "retuner.d_max = " << d_max << " must be > d_min = " << d_min;
  } else if (m_max < m_min) {
    msg << "retuner.m_max = " << m_max << " must be >= m_min = " << m_min;
  } else if (tau_max <= tau_min) {
    msg << "retuner.tau_max = " << tau_max << " must be > tau_min = " << tau_min;
  } else if (!std::isfinite(k_d) || k_d < 0.0) {
    msg << "retuner.k_d = " << k_d << " must be finite and >= 0";
  } else if (tau_nominal < tau_min || tau_nominal > tau_max) {
    msg << "retuner.tau_nominal = " << tau_nominal << " must be in [tau_min, tau_max] = ["
        << tau_min << ", " << tau_max << "]";
  } else if (!std::isfinite(mass_ratio_min) || mass_ratio_min * stability.max_hf_gain < 1.0) {
    msg << "retuner.mass_ratio_min = " << mass_ratio_min
        << " must be >= 1/stability.max_hf_gain = " << 1.0 / stability.max_hf_gain;
  } else if (!(human_damping_credit >= 0.0 && human_damping_credit <= 1.0)) {
    msg << "retuner.human_damping_credit = " << human_damping_credit << " must be in [0, 1]";
  } else if (tau_min * d_max > m_max) {
    msg << "retuner.m_max = " << m_max << " must be >= tau_min * d_max = " << tau_min * d_max
        << " (D_max needs an admissible mass)";
  } else if (m_min > tau_max * d_max || mass_ratio_min * m_h_max > tau_max * d_max) {
    msg << "retuner.tau_max * d_max = " << tau_max * d_max
        << " must be >= max(m_min, mass_ratio_min * m_h_max) = "
        << std::max(m_min, mass_ratio_min * m_h_max);
  } else if (mass_ratio_min * m_h_max > m_max) {
    msg << "retuner.m_max = " << m_max
        << " must be >= mass_ratio_min * m_h_max = " << mass_ratio_min * m_h_max;
  } else if (m_conservative < std::max({m_min, mass_ratio_min * m_h_max, tau_min * d_max}) ||
             m_conservative > std::min(m_max, tau_max * d_max)) {
    msg << "retuner.m_conservative = " << m_conservative << " must be in ["
        << std::max({m_min, mass_ratio_min * m_h_max, tau_min * d_max}) << ", "
        << std::min(m_max, tau_max * d_max) << "] (mass bounds, mass ratio, tau bounds at d_max)";
  } else if (!std::isfinite(smoothing_tau_s) || smoothing_tau_s < 0.0) {
    msg << "retuner.smoothing_tau_s = " << smoothing_tau_s << " must be >= 0";
  } else if (!std::isfinite(safety_rate_factor) || safety_rate_factor < 1.0) {
    msg << "retuner.safety_rate_factor = " << safety_rate_factor << " must be >= 1";
  } else if (!(passivity_fraction > 0.0 && passivity_fraction < 1.0)) {
    msg << "retuner.passivity_fraction = " << passivity_fraction << " must be in (0, 1)";
  } else if (!std::isfinite(resume_hold_s) || resume_hold_s < 0.0) {
    msg << "retuner.resume_hold_s = " << resume_hold_s << " must be >= 0";
  } else if (!std::isfinite(max_future_stamp_s) || max_future_stamp_s < 0.0) {
    msg << "retuner.max_future_stamp_s = " << max_future_stamp_s << " must be >= 0";
  } else if (!std::isfinite(k_h_min) || k_h_min > 0.0) {
    msg << "retuner.k_h_min = " << k_h_min << " must be finite and <= 0";
  } else if (!std::isfinite(unmeasured_stiffness_floor) || unmeasured_stiffness_floor < 0.0 ||
             unmeasured_stiffness_floor > k_h_max) {
    msg << "retuner.unmeasured_stiffness_floor = " << unmeasured_stiffness_floor
        << " must be in [0, k_h_max = " << k_h_max << "]";
  } else if (!std::isfinite(unmeasured_stiffness_min) || unmeasured_stiffness_min < 0.0 ||
             (unmeasured_stiffness_floor > 0.0 &&
              unmeasured_stiffness_min > unmeasured_stiffness_floor)) {
    msg << "retuner.unmeasured_stiffness_min = " << unmeasured_stiffness_min
        << " must be in [0, unmeasured_stiffness_floor = " << unmeasured_stiffness_floor << "]";
  } else if (!(asymmetry_max >= 0.0 && asymmetry_max <= 1.0)) {
    msg << "retuner.asymmetry_max = " << asymmetry_max << " must be in [0, 1]";
  } else if (!(std::isfinite(k_h_rate_max) && k_h_rate_max >= 0.0)) {
    msg << "retuner.k_h_rate_max = " << k_h_rate_max << " must be finite and >= 0 N/m per s";
  } else if (!(std::isfinite(estimate_lag_s) && estimate_lag_s >= 0.0 && estimate_lag_s <= 2.0)) {
    msg << "retuner.estimate_lag_s = " << estimate_lag_s << " must be in [0, 2] s";
  } else if (!(std::isfinite(k_h_release_rate) && k_h_release_rate >= 0.0)) {
    msg << "retuner.k_h_release_rate = " << k_h_release_rate
        << " must be finite and >= 0 N/m per s";
  } else if (!(std::isfinite(design_margin_headroom) && design_margin_headroom >= 0.0 &&
               design_margin_headroom <= 1.0)) {
    msg << "retuner.design_margin_headroom = " << design_margin_headroom << " must be in [0, 1]";
  } else {
    std::string sub;
    if (!stability.IsValid(&sub)) return fail(sub);
    // The conservative set must be stable against every corner of the plausible-arm box, so
    // that falling back is always safe whatever the (unknown) arm does.
    const Corner corners[] = {
        {0, 0, 0},       {0, 0, m_h_max},       {0, d_h_max, 0},       {0, d_h_max, m_h_max},
        {k_h_max, 0, 0}, {k_h_max, 0, m_h_max}, {k_h_max, d_h_max, 0}, {k_h_max, d_h_max, m_h_max}};
    for (const Corner& c : corners) {
      AxisModel ax{m_conservative, d_max, k_d, c.m, c.d, c.k};
      const AxisStability st = AnalyzeAxis(ax);
      if (!AxisPasses(st, stability)) {
        msg << "conservative set (m_conservative = " << m_conservative << " kg, d_max = " << d_max
            << " N s/m) fails the stability check for the envelope arm k_h = " << c.k
            << " N/m, d_h = " << c.d << " N s/m, m_h = " << c.m << " kg: delay margin "
            << st.delay_margin_s << " s < " << stability.delay_margin_factor << " * "
            << stability.loop_delay_s << " s (or hf gain " << st.hf_gain << ")";
        return fail(msg.str());
      }
    }
    return true;
  }
  return fail(msg.str());
}

// ---------------------------------------------------------------------------------------------
void AxisSetForDamping(const RetunerConfig& c, double d_in, double m_h, double* m_d, double* d_d) {
  double d = std::isfinite(d_in) ? std::clamp(d_in, c.d_min, c.d_max) : c.d_max;
  const double m_lo = std::max(c.m_min, c.mass_ratio_min * m_h);
  // A heavy arm needs a heavy robot; keep M_d/D_d <= tau_max by raising D if needed.
  if (m_lo > c.tau_max * d) d = std::min(c.d_max, m_lo / c.tau_max);
  const double lo = std::max(m_lo, c.tau_min * d);
  const double hi = std::min(c.m_max, c.tau_max * d);
  *m_d = std::clamp(c.tau_nominal * d, lo, std::max(lo, hi));
  *d_d = d;
}

AxisTarget LawForAxis(const RetunerConfig& c, double k_h, double d_h, double m_h) {
  AxisTarget out;
  const double t = c.stability.loop_delay_s;
  const double k = std::max(0.0, k_h);
  double m = std::max(c.m_min, c.mass_ratio_min * m_h);
  double d = c.d_min;
  // Coupled loop with the delay expanded to first order, e^{-sT} ~ 1 - sT:
  //   (M_d + M_H - D_H T) s^2 + (D_d + D_H - K_H T) s + K_H.
  // The delay turns the arm's spring into negative damping K_H T. Choose D_d so the damping
  // ratio of this polynomial is zeta: D_d = 2 zeta sqrt(K_H (M_d + M_H - D_H T)) + K_H T - D_H.
  // M_d depends on D_d through tau_nominal: a few fixed-point passes converge (contraction for
  // the defaults; the exact check below is what guarantees stability anyway).
  for (int it = 0; it < 6; ++it) {
    const double eff_mass = std::max(0.0, m + m_h - d_h * t);
    out.d_law = 2.0 * c.damping_ratio_target * std::sqrt(k * eff_mass) + k * t -
                c.human_damping_credit * d_h;
    AxisSetForDamping(c, out.d_law, m_h, &m, &d);
  }
  auto passes = [&](double mm, double dd) {
    AxisModel ax{mm, dd, c.k_d, m_h, d_h, k};
    return AxisPasses(AnalyzeAxis(ax), c.stability);
  };
  if (!passes(m, d)) {
    double m_hi = 0.0, d_hi = 0.0;
    AxisSetForDamping(c, c.d_max, m_h, &m_hi, &d_hi);
    if (!passes(m_hi, d_hi)) {
      out.feasible = false;
      out.m_d = m_hi;
      out.d_d = d_hi;
      return out;
    }
    // Bisection on the requested damping, keeping "hi passes" invariant.
    double lo = d, hi = c.d_max;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      double mm = 0.0, dd = 0.0;
      AxisSetForDamping(c, mid, m_h, &mm, &dd);
      if (passes(mm, dd)) {
        hi = mid;
      } else {
        lo = mid;
      }
    }
    AxisSetForDamping(c, hi, m_h, &m, &d);
    out.raised = true;
  }
  out.m_d = m;
  out.d_d = d;
  return out;
}

ArmImpedance CheckedArm(const ArmImpedance& est) {
  ArmImpedance out = est;
  auto clamp_sym = [](const Eigen::Matrix3d& a) {
    const Eigen::Matrix3d skew = 0.5 * (a - a.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Sym(a));
    const Eigen::Vector3d ev = eig.eigenvalues().cwiseMax(0.0);
    return Eigen::Matrix3d(eig.eigenvectors() * ev.asDiagonal() * eig.eigenvectors().transpose() +
                           skew);
  };
  out.k = clamp_sym(est.k);
  out.d = clamp_sym(est.d);
  out.m = Sym(clamp_sym(est.m));  // an inertia is symmetric
  return out;
}

ParamSet LawTarget(const RetunerConfig& c, const ArmImpedance& arm, const ArmAxes& axes,
                   bool* feasible, double* beta_out) {
  Eigen::Vector3d m0, d0;
  bool axes_feasible = true;
  for (int i = 0; i < 3; ++i) {
    const AxisTarget a = LawForAxis(c, axes.k(i), axes.d(i), axes.m(i));
    m0(i) = a.m_d;
    d0(i) = a.d_d;
    axes_feasible = axes_feasible && a.feasible;
  }
  const Eigen::Matrix3d& r = axes.basis;
  const Eigen::Matrix3d k_d = c.k_d * Eigen::Matrix3d::Identity();
  auto set_for = [&](double beta) {
    ParamSet s;
    Eigen::Vector3d m, d;
    for (int i = 0; i < 3; ++i) {
      const double di = beta == 0.0 ? d0(i) : d0(i) + beta * (c.d_max - d0(i));
      if (beta == 0.0) {
        m(i) = m0(i);
        d(i) = d0(i);
      } else {
        AxisSetForDamping(c, di, axes.m(i), &m(i), &d(i));
        m(i) = std::max(m(i), m0(i));  // never lighter than the per-axis design
        m(i) = std::min(m(i), std::min(c.m_max, c.tau_max * d(i)));
      }
    }
    s.m = Sym(r * m.asDiagonal() * r.transpose());
    s.d = Sym(r * d.asDiagonal() * r.transpose());
    return s;
  };
  auto passes = [&](const ParamSet& s) {
    return CheckStability(s.m, s.d, k_d, arm, c.stability).ok;
  };
  *beta_out = 0.0;
  ParamSet best = set_for(0.0);
  if (axes_feasible && passes(best)) {
    *feasible = true;
    return best;
  }
  ParamSet top = set_for(1.0);
  if (!passes(top)) {
    *feasible = false;
    *beta_out = 1.0;
    return top;
  }
  // Bisection keeping "hi passes" invariant; 10 halvings: beta to 0.1 %.
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 10; ++it) {
    const double mid = 0.5 * (lo + hi);
    const ParamSet s = set_for(mid);
    if (passes(s)) {
      hi = mid;
      top = s;
    } else {
      lo = mid;
    }
  }
  *feasible = true;
  *beta_out = hi;
  return top;
}

Eigen::Matrix3d EnvelopeStep(const Eigen::Matrix3d& env, const Eigen::Matrix3d& next,
                             double max_drop, double k_max) {
  const Eigen::Matrix3d s_env = Sym(env), s_next = Sym(next);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(s_next - s_env);
  const Eigen::Vector3d step = eig.eigenvalues().cwiseMax(-std::max(0.0, max_drop));
  Eigen::Matrix3d s_out =
      s_env + eig.eigenvectors() * step.asDiagonal() * eig.eigenvectors().transpose();
  // Cap at the plausible bound (the checked arms are capped there too).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> cap(Sym(s_out));
  const Eigen::Vector3d ev = cap.eigenvalues().cwiseMin(k_max);
  s_out = cap.eigenvectors() * ev.asDiagonal() * cap.eigenvectors().transpose();
  return Sym(s_out) + 0.5 * (next - next.transpose());
}

ParamSet ConservativeSet(const RetunerConfig& c) {
  ParamSet s;
  s.m = c.m_conservative * Eigen::Matrix3d::Identity();
  s.d = c.d_max * Eigen::Matrix3d::Identity();
  return s;
}

// ---------------------------------------------------------------------------------------------
double LimitStep(const ParamSet& prev, const ParamSet& target, const StepLimits& lim,
                 ParamSet* out) {
  const double dt = lim.dt_s;
  if (!(dt > 0.0)) {
    *out = prev;
    return 0.0;
  }
  const double alpha = lim.smoothing_tau_s > 0.0 ? dt / (lim.smoothing_tau_s + dt) : 1.0;
  const Eigen::Matrix3d dm = alpha * Sym(target.m - prev.m);
  const Eigen::Matrix3d dd = alpha * Sym(target.d - prev.d);
  double s = 1.0;
  const double nd = SpectralNorm(dd);
  const double nm = SpectralNorm(dm);
  if (nd > lim.d_rate_max * dt) s = std::min(s, lim.d_rate_max * dt / nd);
  if (nm > lim.m_rate_max * dt) s = std::min(s, lim.m_rate_max * dt / nm);
  // Passivity: D_prev + s (dD - dM/(2 dt)) >= (1 - fraction) D_prev. With D_prev = L L' and
  // X = L^-1 (dM/(2 dt) - dD) L^-T, this holds for s <= fraction / lambda_max(X).
  Eigen::LLT<Eigen::Matrix3d> llt(Sym(prev.d));
  if (llt.info() != Eigen::Success) {
    *out = prev;
    return 0.0;
  }
  const Eigen::Matrix3d b = dm / (2.0 * dt) - dd;
  const Eigen::Matrix3d l_inv_b = llt.matrixL().solve(b);
  const Eigen::Matrix3d x = llt.matrixL().solve(l_inv_b.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Sym(x), Eigen::EigenvaluesOnly);
  const double mu = eig.eigenvalues()(2);
  if (mu > 0.0) s = std::min(s, lim.passivity_fraction / mu);
  out->m = Sym(prev.m + s * dm);
  out->d = Sym(prev.d + s * dd);
  return s * alpha;
}

double PassivityMargin(const Eigen::Matrix3d& m_prev, const Eigen::Matrix3d& m_now,
                       const Eigen::Matrix3d& d_now, double dt_s) {
  Eigen::Matrix3d p = Sym(d_now);
  if (dt_s > 0.0) p -= Sym(m_now - m_prev) / (2.0 * dt_s);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(p, Eigen::EigenvaluesOnly);
  return eig.eigenvalues()(0);
}

const char* ValidateEstimate(const RetunerConfig& c, const ArmImpedance& est, int64_t now_ns) {
  if (!est.valid) return "estimator flagged the estimate invalid";
  if (!AllFinite(est.k)) return "K_H not finite";
  if (!AllFinite(est.d)) return "D_H not finite";
  if (!AllFinite(est.m)) return "M_H not finite";
  const double age_s = static_cast<double>(now_ns - est.stamp_ns) * kNsToS;
  if (age_s < -c.max_future_stamp_s) return "estimate stamp in the future";
  if (age_s > c.stale_deadline_s) return "estimate older than stale_deadline_s on arrival";
  const double kn = est.k.norm();
  if (kn > 0.0 && (est.k - est.k.transpose()).norm() / (2.0 * kn) > c.asymmetry_max) {
    return "K_H antisymmetric part above asymmetry_max";
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ek(Sym(est.k), Eigen::EigenvaluesOnly);
  if (ek.eigenvalues()(0) < c.k_h_min || ek.eigenvalues()(2) > c.k_h_max) {
    return "K_H eigenvalue outside [k_h_min, k_h_max]";
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ed(Sym(est.d), Eigen::EigenvaluesOnly);
  if (ed.eigenvalues()(0) < 0.0 || ed.eigenvalues()(2) > c.d_h_max) {
    return "D_H eigenvalue outside [0, d_h_max]";
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> em(Sym(est.m), Eigen::EigenvaluesOnly);
  if (em.eigenvalues()(0) < 0.0 || em.eigenvalues()(2) > c.m_h_max) {
    return "M_H eigenvalue outside [0, m_h_max]";
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
Retuner::Retuner(const RetunerConfig& config) : config_(config) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::runtime_error("invalid retuner config: " + why);
  conservative_ = ConservativeSet(config_);
  checked_stability_ = config_.stability;
  design_config_ = config_;
  design_config_.stability.delay_margin_factor *= 1.0 + config_.design_margin_headroom;
  target_ = conservative_;
  k_d_ = config_.k_d * Eigen::Matrix3d::Identity();
  // Before any estimate the checks use the envelope's stiffest, heaviest, most damped arm.
  ref_arm_.basis.setIdentity();
  ref_arm_.k.setConstant(config_.k_h_max);
  ref_arm_.d.setConstant(config_.d_h_max);
  ref_arm_.m.setConstant(config_.m_h_max);
  ref_full_.k = config_.k_h_max * Eigen::Matrix3d::Identity();
  ref_full_.d = config_.d_h_max * Eigen::Matrix3d::Identity();
  ref_full_.m = config_.m_h_max * Eigen::Matrix3d::Identity();
  ref_floored_ = ref_full_;
  ref_reach_ = ref_full_;
  last_.m_d = conservative_.m;
  last_.d_d = conservative_.d;
  last_.k_d = k_d_;
}

StabilityReport Retuner::Check(const ParamSet& set) const {
  if (checked_valid_ && set.m == checked_set_.m && set.d == checked_set_.d) return checked_report_;
  checked_report_ = CheckStability(set.m, set.d, k_d_, ref_full_, checked_stability_);
  // Must also hold for the arm as stiff as the floor where the calibration cannot see, and for
  // the arm as stiff as it can become within the estimate's lag. The worst report is kept.
  auto also = [&](const ArmImpedance& arm) {
    if (!checked_report_.ok) return;
    const StabilityReport r = CheckStability(set.m, set.d, k_d_, arm, checked_stability_);
    if (!r.ok || r.delay_margin_s < checked_report_.delay_margin_s) checked_report_ = r;
  };
  if (config_.unmeasured_stiffness_floor > 0.0) also(ref_floored_);
  if (config_.k_h_rate_max * config_.estimate_lag_s > 0.0) also(ref_reach_);
  checked_set_ = set;
  checked_valid_ = true;
  return checked_report_;
}

void Retuner::SetLinkDelay(double link_delay_s) {
  const double link = std::isfinite(link_delay_s) && link_delay_s > 0.0 ? link_delay_s : 0.0;
  const double t = config_.stability.loop_delay_s + link;
  if (t == checked_stability_.loop_delay_s) return;
  checked_stability_.loop_delay_s = t;
  design_config_.stability.loop_delay_s = t;
  checked_valid_ = false;  // the cached report was for the previous delay
}

ArmImpedance ReachableArm(const RetunerConfig& c, const ArmImpedance& arm) {
  ArmImpedance out = arm;
  const double growth = c.k_h_rate_max * c.estimate_lag_s;  // N/m
  if (!(growth > 0.0)) return out;
  // Raise each eigenvalue of sym(K) by the growth, capped at k_h_max (beyond is implausible);
  // the antisymmetric part is kept.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Sym(arm.k));
  Eigen::Vector3d add;
  for (int i = 0; i < 3; ++i) add(i) = std::clamp(c.k_h_max - eig.eigenvalues()(i), 0.0, growth);
  out.k += eig.eigenvectors() * add.asDiagonal() * eig.eigenvectors().transpose();
  return out;
}

void Retuner::AcceptEstimate(const ArmImpedance& est) {
  ref_full_ = CheckedArm(est);
  checked_valid_ = false;
  // Along z (not measured by the planar calibration) the estimate's ~0 is raised to the least
  // vertical stiffness assumed of a real arm.
  if (config_.unmeasured_stiffness_floor > 0.0 &&
      ref_full_.k(2, 2) < config_.unmeasured_stiffness_min)
    ref_full_.k(2, 2) = config_.unmeasured_stiffness_min;
  ref_floored_ = ref_full_;
  const double k_zz = ref_full_.k(2, 2);
  if (k_zz < config_.unmeasured_stiffness_floor) {
    ref_floored_.k(2, 2) += config_.unmeasured_stiffness_floor - k_zz;
  }
  ref_reach_ = ReachableArm(config_, ref_floored_);
  // The law designs for the upper envelope of the floored arms grown over the lag (more damping
  // where the data cannot see, for what the arm can do before the estimate shows it, and for the
  // stiffest recent estimate until the envelope has relaxed at k_h_release_rate).
  const double dt_s = static_cast<double>(est.stamp_ns - design_stamp_ns_) * kNsToS;
  if (!has_design_ || !(config_.k_h_release_rate > 0.0) || !(dt_s >= 0.0)) {
    design_ = ref_reach_;
  } else {
    const ArmImpedance previous = design_;
    design_ = ref_reach_;
    design_.k =
        EnvelopeStep(previous.k, ref_reach_.k, config_.k_h_release_rate * dt_s, config_.k_h_max);
  }
  design_stamp_ns_ = est.stamp_ns;
  has_design_ = true;
  ref_arm_ = DecomposeArm(design_);
  has_ref_ = true;
  ref_source_stamp_ns_ = est.source_stamp_ns;
  double beta = 0.0;
  // With the headroom first; where that is infeasible within the bounds, the check's margin.
  target_ = LawTarget(design_config_, design_, ref_arm_, &target_feasible_, &beta);
  if (!target_feasible_ && config_.design_margin_headroom > 0.0)
    target_ = LawTarget(config_, design_, ref_arm_, &target_feasible_, &beta);
}

AdmittanceCommand Retuner::Step(int64_t now_ns, const std::optional<ArmImpedance>& estimate,
                                LinkStatus link, bool check) {
  const bool first = !started_;
  const double dt = first ? 0.0 : static_cast<double>(now_ns - last_now_ns_) * kNsToS;
  if (!first && !(dt > 0.0)) {
    AdmittanceCommand c = last_;
    c.reason = Reason::kTimeNotAdvancing;
    c.reason_text = "now_ns did not increase; previous set repeated, estimate ignored";
    c.estimate_accepted = false;
    return c;
  }
  started_ = true;
  last_now_ns_ = now_ns;

  // 1. Ingest the estimate.
  bool accepted = false;
  if (estimate) {
    const char* bad = ValidateEstimate(config_, *estimate, now_ns);
    if (bad == nullptr) {
      AcceptEstimate(*estimate);
      accepted = true;
      last_estimate_ok_ = true;
      last_valid_stamp_ns_ =
          ever_valid_ ? std::max(last_valid_stamp_ns_, estimate->stamp_ns) : estimate->stamp_ns;
      ever_valid_ = true;
      if (!valid_run_) {
        valid_run_ = true;
        valid_since_ns_ = now_ns;
      }
    } else {
      last_estimate_ok_ = false;
      last_invalid_text_ = bad;
      valid_run_ = false;
    }
  }

  // 2. Faults and mode.
  Reason fault = Reason::kNone;
  const char* text = "";
  if (link == LinkStatus::kPublisherLost) {
    fault = Reason::kPublisherLost;
    text = "caller reports the impedance publisher lost";
  } else if (link == LinkStatus::kDeadlineMissed) {
    fault = Reason::kDeadlineMissed;
    text = "caller reports the impedance deadline missed";
  } else if (!last_estimate_ok_) {
    fault = Reason::kInvalidEstimate;
    text = last_invalid_text_;
  } else if (!ever_valid_) {
    fault = Reason::kNoEstimateYet;
    text = "no valid estimate received yet";
  } else if (static_cast<double>(now_ns - last_valid_stamp_ns_) * kNsToS >
             config_.stale_deadline_s) {
    fault = Reason::kStale;
    text = "no valid estimate within stale_deadline_s";
  }
  Reason reason = Reason::kNone;
  if (fault != Reason::kNone) {
    valid_run_ = false;  // resuming needs a fresh run of valid estimates after the fault
    mode_ = fault == Reason::kNoEstimateYet ? Mode::kStartup : Mode::kFallback;
    reason = fault;
  } else if (mode_ != Mode::kAdaptive) {
    if (valid_run_ &&
        static_cast<double>(now_ns - valid_since_ns_) * kNsToS >= config_.resume_hold_s) {
      mode_ = Mode::kAdaptive;
    } else {
      reason = Reason::kResumeHold;
      text = "valid estimates are back; holding before adapting";
    }
  }
  const ParamSet* target = &conservative_;
  if (mode_ == Mode::kAdaptive) {
    if (target_feasible_) {
      target = &target_;
    } else {
      reason = Reason::kLawTargetInfeasible;
      text = "no set within the bounds passes the check for this arm; target conservative";
    }
  }

  // 3. Candidate sets, in order of preference; the first that passes the check is published.
  ParamSet prev;
  prev.m = last_.m_d;
  prev.d = last_.d_d;
  StepLimits normal{dt, config_.smoothing_tau_s, config_.d_rate_max, config_.m_rate_max,
                    config_.passivity_fraction};
  StepLimits safety{dt, 0.0, config_.d_rate_max * config_.safety_rate_factor,
                    config_.m_rate_max * config_.safety_rate_factor, config_.passivity_fraction};
  Mode out_mode = mode_;
  bool safety_used = false;
  ParamSet next;
  LimitStep(prev, *target, normal, &next);
  // Converged (the smoothing's geometric tail below 1e-9 relative): land exactly on the target,
  // so a held set is not re-checked every step.
  if ((next.m - target->m).norm() <= 1e-9 * target->m.norm() &&
      (next.d - target->d).norm() <= 1e-9 * target->d.norm()) {
    next = *target;
  }
  StabilityReport rep;
  if (!check) {
    // Unchecked step: repeat the last checked step's choice; never reported as checked.
    switch (last_choice_) {
      case Choice::kTarget:
        break;
      case Choice::kConservative:
        LimitStep(prev, conservative_, normal, &next);
        break;
      case Choice::kHold:
        next = prev;
        break;
      case Choice::kSafety:
        LimitStep(prev, conservative_, safety, &next);
        safety_used = true;
        break;
    }
    rep = last_report_;
    rep.ok = false;
    if (last_choice_ != Choice::kTarget) {
      // Same mode and reason as the checked step whose choice is repeated (no log flapping).
      out_mode = last_checked_mode_;
      if (fault == Reason::kNone) {
        reason = last_checked_reason_;
        text = last_checked_text_;
      }
    }
  } else {
    rep = Check(next);
    last_choice_ = Choice::kTarget;
  }
  if (check && !rep.ok) {
    ParamSet toward_safe;
    LimitStep(prev, conservative_, normal, &toward_safe);
    StabilityReport rep_safe = Check(toward_safe);
    if (rep_safe.ok) {
      next = toward_safe;
      rep = rep_safe;
      last_choice_ = Choice::kConservative;
      if (fault == Reason::kNone) {
        reason = Reason::kSteppingConservative;
        text = "step toward the target fails the check; stepping toward conservative";
      }
    } else {
      StabilityReport rep_prev = Check(prev);
      if (rep_prev.ok) {
        next = prev;
        rep = rep_prev;
        last_choice_ = Choice::kHold;
        if (fault == Reason::kNone) {
          reason = Reason::kHolding;
          text = "every admissible step fails the check; previous set held";
        }
      } else {
        LimitStep(prev, conservative_, safety, &next);
        rep = Check(next);
        safety_used = true;
        last_choice_ = Choice::kSafety;
        if (rep.ok) {
          if (fault == Reason::kNone) {
            reason = Reason::kSteppingConservative;
            text = "stepping toward conservative at the safety rates";
          }
        } else {
          out_mode = Mode::kFallback;
          reason = Reason::kNoStableSetReachable;
          text = "no admissible set passes the check (arm changed faster than the rate limits)";
        }
      }
    }
  }
  if (check) {
    last_report_ = rep;
    last_checked_mode_ = out_mode;
    last_checked_reason_ = reason;
    last_checked_text_ = text;
  }

  AdmittanceCommand c;
  c.stamp_ns = now_ns;
  c.source_stamp_ns = has_ref_ ? ref_source_stamp_ns_ : 0;
  c.m_d = next.m;
  c.d_d = next.d;
  c.k_d = k_d_;
  c.mode = out_mode;
  c.reason = reason;
  c.reason_text = text;
  c.estimate_accepted = accepted;
  c.stability_ok = check && rep.ok;
  c.stability_checked = check;
  c.safety_rates_used = safety_used;
  c.delay_margin_s = rep.delay_margin_s;
  c.delay_margin_ratio = rep.delay_margin_ratio;
  c.hf_loop_gain = rep.hf_gain;
  c.passivity_margin = PassivityMargin(prev.m, next.m, next.d, dt);
  last_ = c;
  return c;
}

}  // namespace tonus::admittance
