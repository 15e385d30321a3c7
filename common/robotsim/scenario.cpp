#include "robotsim/scenario.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/csv.hpp"

namespace tonus::robotsim {
namespace {

Eigen::Vector3d Eigs(const Eigen::Matrix3d& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (a + a.transpose()),
                                                        Eigen::EigenvaluesOnly)
      .eigenvalues();
}

}  // namespace

ScenarioConfig DefaultScenario(ControllerKind kind) {
  ScenarioConfig c;
  c.controller = kind;
  c.robot.loop_delay_s = 0.03;
  c.retuner.stability.loop_delay_s = c.robot.loop_delay_s;
  // Arm: horizontal-plane anisotropy rotated 30 deg about z (the stiff axis of a human arm's
  // stiffness ellipse points roughly from shoulder to hand; Mussa-Ivaldi et al. 1985).
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  c.arm.m_h = 1.5 * Eigen::Matrix3d::Identity();
  c.arm.k_relaxed = r * Eigen::Vector3d(250, 400, 300).asDiagonal() * r.transpose();
  c.arm.k_stiff = r * Eigen::Vector3d(1500, 3000, 1800).asDiagonal() * r.transpose();
  c.arm.d_relaxed = 10.0 * Eigen::Matrix3d::Identity();
  c.arm.d_stiff = 25.0 * Eigen::Matrix3d::Identity();
  c.arm.stiffen_at_s = 3.0;
  c.arm.stiffen_ramp_s = 0.2;
  const Eigen::Vector3d p0(0.0, 0.45, 0.0), p1(0.3, 0.45, 0.0), p2(0.03, 0.45, 0.0);
  c.arm.start = p0;
  c.arm.moves = {MinJerkMove{0.5, 1.0, p0, p1}, MinJerkMove{1.8, 1.0, p1, p0},
                 MinJerkMove{3.8, 0.3, p0, p2}};
  c.robot.x0 = p0;
  c.fixed = kind == ControllerKind::kFixed ? FixedHighSet(c) : admittance::ParamSet{};
  return c;
}

ScenarioConfig Arm3dLagScenario(ControllerKind kind) {
  ScenarioConfig c = DefaultScenario(kind);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Vertical (z) stiffness 1000 N/m relaxed, 3000 N/m stiff: issue 12's range. Horizontal as in
  // the default scenario.
  c.arm.k_relaxed = r * Eigen::Vector3d(250, 400, 1000).asDiagonal() * r.transpose();
  c.arm.k_stiff = r * Eigen::Vector3d(1500, 3000, 3000).asDiagonal() * r.transpose();
  // Reaches are not planar: 5 cm up on the outward move, 2 cm up in the excitation, so the
  // vertical mode is excited like the others.
  const Eigen::Vector3d p0 = c.arm.start, p1(0.3, 0.45, 0.05), p2(0.03, 0.45, 0.02);
  c.arm.moves = {MinJerkMove{0.5, 1.0, p0, p1}, MinJerkMove{1.8, 1.0, p1, p0},
                 MinJerkMove{3.8, 0.3, p0, p2}};
  c.estimate_lag_s = 0.19;
  c.estimate_planar = true;
  c.fixed = kind == ControllerKind::kFixed ? FixedHighSet(c) : admittance::ParamSet{};
  return c;
}

admittance::RetunerConfig PreIssue12Retuner(const admittance::RetunerConfig& shipped) {
  admittance::RetunerConfig rc = shipped;
  rc.unmeasured_stiffness_floor = 0.0;
  rc.unmeasured_stiffness_min = 0.0;
  rc.k_h_rate_max = 0.0;
  rc.estimate_lag_s = 0.0;
  rc.k_h_release_rate = 0.0;
  rc.design_margin_headroom = 0.0;
  return rc;
}

admittance::ParamSet FixedLowSet(const ScenarioConfig& c) {
  admittance::RetunerConfig rc = c.retuner;
  rc.stability.loop_delay_s = c.robot.loop_delay_s;
  const double k_relaxed_max = Eigs(c.arm.k_relaxed).maxCoeff();
  const admittance::AxisTarget t = admittance::LawForAxis(
      rc, k_relaxed_max, Eigs(c.arm.d_relaxed).minCoeff(), Eigs(c.arm.m_h).maxCoeff());
  admittance::ParamSet s;
  s.m = t.m_d * Eigen::Matrix3d::Identity();
  s.d = t.d_d * Eigen::Matrix3d::Identity();
  return s;
}

admittance::ParamSet FixedHighSet(const ScenarioConfig& c) {
  return admittance::ConservativeSet(c.retuner);
}

ScenarioResult RunScenario(const ScenarioConfig& config) {
  ScenarioConfig c = config;
  c.retuner.stability.loop_delay_s = c.robot.loop_delay_s;
  if (!(c.estimate_lag_s >= 0.0 && c.estimate_lag_s <= c.duration_s)) {
    throw std::runtime_error("scenario.estimate_lag_s = " + std::to_string(c.estimate_lag_s) +
                             " s: must be in [0, duration_s = " + std::to_string(c.duration_s) +
                             "]");
  }
  AdmittanceRobot robot(c.robot);
  std::optional<admittance::Retuner> retuner;
  if (c.controller == ControllerKind::kRetuned) retuner.emplace(c.retuner);
  const double dt = c.robot.dt_s;
  const int n = static_cast<int>(std::lround(c.duration_s / dt));
  const int est_every = std::max(1, static_cast<int>(std::lround(c.estimate_period_s / dt)));
  ScenarioResult res;
  res.samples.reserve(static_cast<size_t>(n));
  res.min_delay_margin_s = std::numeric_limits<double>::infinity();
  res.min_delay_margin_all_s = std::numeric_limits<double>::infinity();
  Eigen::Vector3d early_axis = Eigen::Vector3d::Zero(), late_axis = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d k_d = c.retuner.k_d * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d x_d = c.robot.x0;
  double f2_sum = 0.0;
  int f_count = 0;
  RobotState st = robot.state();
  admittance::ParamSet set = c.fixed;
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    const int64_t now_ns = static_cast<int64_t>(std::llround(t * 1e9));
    const ArmAt arm = EvaluateArm(c.arm, t);
    // Handle state this step (delayed filter output) and the force the sensor measures now.
    const Eigen::Vector3d f = HumanForce(arm, st.position, st.velocity, st.acceleration);
    int mode = -1;
    double margin = 0.0;
    bool flagged_ok = false;
    if (retuner) {
      std::optional<admittance::ArmImpedance> est;
      if (i % est_every == 0) {
        // The impedance the estimator shows now is the arm's of estimate_lag_s ago.
        const ArmAt seen =
            c.estimate_lag_s > 0.0 ? EvaluateArm(c.arm, std::max(0.0, t - c.estimate_lag_s)) : arm;
        admittance::ArmImpedance a;
        a.stamp_ns = now_ns;
        a.source_stamp_ns = now_ns;
        a.k = seen.k;
        if (c.estimate_planar) {
          a.k.row(2).setZero();
          a.k.col(2).setZero();
        }
        a.d = seen.d;
        a.m = seen.m;
        a.valid = true;
        est = a;
      }
      const admittance::AdmittanceCommand cmd = retuner->Step(now_ns, est);
      set.m = cmd.m_d;
      set.d = cmd.d_d;
      mode = static_cast<int>(cmd.mode);
      flagged_ok = cmd.stability_ok;
      if (cmd.mode == admittance::Mode::kFallback) ++res.fallback_steps;
    }
    // Delay margin of the set in use against the true arm (same exact check as the retuner).
    admittance::ArmImpedance truth;
    truth.k = arm.k;
    truth.d = arm.d;
    truth.m = arm.m;
    const admittance::StabilityReport rep =
        admittance::CheckStability(set.m, set.d, k_d, truth, c.retuner.stability);
    margin = rep.delay_margin_s;
    if (t >= c.arm.stiffen_at_s) res.min_delay_margin_s = std::min(res.min_delay_margin_s, margin);
    res.min_delay_margin_all_s = std::min(res.min_delay_margin_all_s, margin);
    if (flagged_ok && margin < c.robot.loop_delay_s) ++res.unstable_ok_steps;

    ScenarioSample s;
    s.t_s = t;
    s.x = st.position;
    s.v = st.velocity;
    s.f_h = f;
    s.x_ref = arm.x_ref;
    s.k_h_max = Eigs(arm.k).maxCoeff();
    const Eigen::Vector3d ed = Eigs(set.d);
    s.d_d_max = ed.maxCoeff();
    s.d_d_min = ed.minCoeff();
    s.m_d_max = Eigs(set.m).maxCoeff();
    s.mode = mode;
    s.delay_margin_s = margin;
    res.samples.push_back(s);

    if (t >= c.relaxed_from_s && t < c.relaxed_to_s) {
      f2_sum += f.squaredNorm();
      ++f_count;
      res.relaxed_peak_force_n = std::max(res.relaxed_peak_force_n, f.norm());
      res.relaxed_work_j += std::abs(f.dot(st.velocity)) * dt;
    }
    const double speed = st.velocity.norm();
    if (t >= c.early_from_s && t < c.early_to_s) {
      res.early_peak_speed_m_s = std::max(res.early_peak_speed_m_s, speed);
      early_axis = early_axis.cwiseMax(st.velocity.cwiseAbs());
    }
    if (t >= c.late_from_s && t < c.late_to_s) {
      res.late_peak_speed_m_s = std::max(res.late_peak_speed_m_s, speed);
      late_axis = late_axis.cwiseMax(st.velocity.cwiseAbs());
    }
    st = robot.Step(f, set.m, set.d, k_d, x_d);
    if (st.diverged) {
      res.diverged = true;
      res.diverged_at_s = t + dt;
      break;  // safety stop
    }
  }
  for (int k = 0; k < 3; ++k) {
    res.axis_growth(k) =
        res.diverged ? std::numeric_limits<double>::infinity() : late_axis(k) / early_axis(k);
  }
  res.relaxed_rms_force_n = f_count > 0 ? std::sqrt(f2_sum / f_count) : 0.0;
  res.growth_ratio = res.diverged ? std::numeric_limits<double>::infinity()
                                  : res.late_peak_speed_m_s / res.early_peak_speed_m_s;
  return res;
}

void WriteScenarioCsv(const std::string& path, const ScenarioResult& r) {
  std::ostringstream out;
  out << "t,x,y,z,vx,vy,vz,fx,fy,fz,x_ref,y_ref,z_ref,k_h_max,d_d_max,d_d_min,m_d_max,mode,"
         "delay_margin_s\n";
  using core::FormatDouble;
  for (const ScenarioSample& s : r.samples) {
    out << FormatDouble(s.t_s);
    for (const Eigen::Vector3d* v : {&s.x, &s.v, &s.f_h, &s.x_ref}) {
      for (int k = 0; k < 3; ++k) out << ',' << FormatDouble((*v)(k));
    }
    out << ',' << FormatDouble(s.k_h_max) << ',' << FormatDouble(s.d_d_max) << ','
        << FormatDouble(s.d_d_min) << ',' << FormatDouble(s.m_d_max) << ',' << s.mode << ','
        << FormatDouble(s.delay_margin_s) << '\n';
  }
  core::WriteFileAtomically(path, out.str());
}

}  // namespace tonus::robotsim
