#include "robotsim/robotsim.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace tonus::robotsim {

bool RobotSimConfig::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    msg << "robotsim.dt_s = " << dt_s << " must be > 0";
  } else if (!(std::isfinite(loop_delay_s) && loop_delay_s >= dt_s &&
               loop_delay_s <= kMaxDelaySteps * dt_s)) {
    msg << "robotsim.loop_delay_s = " << loop_delay_s << " must be in [dt_s, " << kMaxDelaySteps
        << " * dt_s] = [" << dt_s << ", " << kMaxDelaySteps * dt_s << "]";
  } else if (std::abs(loop_delay_s / dt_s - std::round(loop_delay_s / dt_s)) > 1e-6) {
    msg << "robotsim.loop_delay_s = " << loop_delay_s << " must be a multiple of dt_s = " << dt_s;
  } else if (!(std::isfinite(max_speed_m_s) && max_speed_m_s > 0.0)) {
    msg << "robotsim.max_speed_m_s = " << max_speed_m_s << " must be > 0";
  } else if (!x0.allFinite()) {
    msg << "robotsim.x0 must be finite";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

AdmittanceRobot::AdmittanceRobot(const RobotSimConfig& config) : config_(config) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::runtime_error("invalid robot sim config: " + why);
  delay_steps_ = static_cast<int>(std::lround(config_.loop_delay_s / config_.dt_s));
  x_ = config_.x0;
  v_.setZero();
  for (Sample& s : ring_) {
    s.x = config_.x0;
    s.v.setZero();
    s.a.setZero();
  }
  state_.position = config_.x0;
}

const RobotState& AdmittanceRobot::Step(const Eigen::Vector3d& f_h, const Eigen::Matrix3d& m_d,
                                        const Eigen::Matrix3d& d_d, const Eigen::Matrix3d& k_d,
                                        const Eigen::Vector3d& x_d) {
  const double dt = config_.dt_s;
  const Eigen::Matrix3d a_mat = m_d + dt * d_d + dt * dt * k_d;
  const Eigen::Vector3d rhs = m_d * v_ + dt * (f_h - k_d * (x_ - x_d));
  const Eigen::Vector3d v1 = a_mat.partialPivLu().solve(rhs);
  const Eigen::Vector3d acc = (v1 - v_) / dt;
  x_ += dt * v1;
  v_ = v1;
  head_ = (head_ + 1) % (kMaxDelaySteps + 1);
  ring_[head_] = Sample{x_, v_, acc};
  const int idx = (head_ - delay_steps_ + (kMaxDelaySteps + 1)) % (kMaxDelaySteps + 1);
  ++step_count_;
  state_.stamp_ns = static_cast<int64_t>(std::llround(static_cast<double>(step_count_) * dt * 1e9));
  state_.position = ring_[idx].x;
  state_.velocity = ring_[idx].v;
  state_.acceleration = ring_[idx].a;
  state_.wrench.head<3>() = f_h;
  state_.wrench.tail<3>().setZero();
  if (!(state_.velocity.norm() <= config_.max_speed_m_s) || !v_.allFinite()) {
    state_.diverged = true;
  }
  return state_;
}

ArmAt EvaluateArm(const HumanArmConfig& arm, double t_s) {
  ArmAt out;
  double w = 0.0;
  if (t_s >= arm.stiffen_at_s) {
    w = arm.stiffen_ramp_s > 0.0 ? std::min(1.0, (t_s - arm.stiffen_at_s) / arm.stiffen_ramp_s)
                                 : 1.0;
  }
  out.k = (1.0 - w) * arm.k_relaxed + w * arm.k_stiff;
  out.d = (1.0 - w) * arm.d_relaxed + w * arm.d_stiff;
  out.m = arm.m_h;
  out.x_ref = arm.start;
  out.v_ref.setZero();
  out.a_ref.setZero();
  for (const MinJerkMove& mv : arm.moves) {
    if (t_s < mv.t0_s) break;
    const double tau = std::min(1.0, (t_s - mv.t0_s) / mv.duration_s);
    const Eigen::Vector3d dx = mv.to - mv.from;
    const double t2 = tau * tau, t3 = t2 * tau;
    const double s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
    const double ds = (30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2) / mv.duration_s;
    const double dds = (60.0 * tau - 180.0 * t2 + 120.0 * t3) / (mv.duration_s * mv.duration_s);
    out.x_ref = mv.from + s * dx;
    out.v_ref = tau < 1.0 ? Eigen::Vector3d(ds * dx) : Eigen::Vector3d::Zero();
    out.a_ref = tau < 1.0 ? Eigen::Vector3d(dds * dx) : Eigen::Vector3d::Zero();
  }
  return out;
}

Eigen::Vector3d HumanForce(const ArmAt& arm, const Eigen::Vector3d& x, const Eigen::Vector3d& v,
                           const Eigen::Vector3d& a) {
  return arm.k * (arm.x_ref - x) + arm.d * (arm.v_ref - v) - arm.m * a;
}

}  // namespace tonus::robotsim
