#pragma once
// Robot simulator core for closing the loop without a robot: a position-controlled robot whose
// handle follows an admittance filter M_d x'' + D_d x' + K_d (x - x_d) = F_h after a pure loop
// delay, and a simulated human arm pulling the handle toward an intended minimum-jerk path.
// Base frame (shoulder centre, z up, x right, y forward), SI units, time in seconds / ns.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tonus::robotsim {

struct RobotSimConfig {
  double dt_s = 0.001;          // s, servo period of the admittance filter (1 kHz)
  double loop_delay_s = 0.03;   // s, delay from measured force to handle motion (actuation,
                                // position-loop lag and F/T filtering lumped), multiple of dt_s
  double max_speed_m_s = 5.0;   // m/s, safety stop: beyond it the run is flagged diverged
  Eigen::Vector3d x0 = Eigen::Vector3d::Zero();  // m, initial handle position (base frame)
  bool IsValid(std::string* why) const;
};

// What a robot driver would publish as robot/state.
struct RobotState {
  int64_t stamp_ns = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m, handle (end-effector) position
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // m/s^2
  Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();  // N, N m: force
                                      // the hand applies on the handle; torque 0 (applied at
                                      // the sensor origin)
  bool diverged = false;              // speed above max_speed_m_s at some step (sticky)
};

constexpr int kMaxDelaySteps = 1000;  // ring-buffer size: loop delay <= 1000 servo periods

// The admittance filter plus the delayed position-controlled handle. No allocation per step.
class AdmittanceRobot {
 public:
  explicit AdmittanceRobot(const RobotSimConfig& config);  // throws on an invalid config

  // One servo period with the force measured now and the current admittance set. The filter
  // is integrated with implicit damping and stiffness (backward Euler on velocity):
  //   (M + dt D + dt^2 K) v1 = M v0 + dt (F - K (x0 - x_d)),  x1 = x0 + dt v1
  // unconditionally stable and dissipative; at 1 kHz its numerical damping of a 3 Hz mode is
  // ~0.2 1/s, negligible against the delay effects studied. The handle replays the filter's
  // state loop_delay_s later (ideal position tracking apart from the delay).
  const RobotState& Step(const Eigen::Vector3d& f_h, const Eigen::Matrix3d& m_d,
                         const Eigen::Matrix3d& d_d, const Eigen::Matrix3d& k_d,
                         const Eigen::Vector3d& x_d);
  const RobotState& state() const { return state_; }
  int delay_steps() const { return delay_steps_; }

 private:
  struct Sample {
    Eigen::Vector3d x, v, a;
  };
  RobotSimConfig config_;
  int delay_steps_ = 1;
  std::array<Sample, kMaxDelaySteps + 1> ring_;
  int head_ = 0;  // index of the newest filter sample
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();
  int64_t step_count_ = 0;
  RobotState state_;
};

// Minimum-jerk point-to-point move (Flash & Hogan 1985).
struct MinJerkMove {
  double t0_s = 0.0;        // s, start
  double duration_s = 1.0;  // s
  Eigen::Vector3d from = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d to = Eigen::Vector3d::Zero();    // m
};

// Human arm: endpoint impedance about an intended (equilibrium-point) trajectory,
//   F_h = K_H (x_ref - x) + D_H (xdot_ref - xdot) - M_H xddot
// (the hand's mass is carried by the handle, so its inertial force is in the F/T reading).
// Stiffness and damping blend linearly from relaxed to stiff over a ramp (co-contraction).
struct HumanArmConfig {
  Eigen::Matrix3d m_h = 1.5 * Eigen::Matrix3d::Identity();          // kg
  Eigen::Matrix3d d_relaxed = 10.0 * Eigen::Matrix3d::Identity();   // N s/m
  Eigen::Matrix3d d_stiff = 25.0 * Eigen::Matrix3d::Identity();     // N s/m
  Eigen::Matrix3d k_relaxed = 300.0 * Eigen::Matrix3d::Identity();  // N/m
  Eigen::Matrix3d k_stiff = 2000.0 * Eigen::Matrix3d::Identity();   // N/m
  double stiffen_at_s = 3.0;     // s, start of co-contraction
  double stiffen_ramp_s = 0.2;   // s, relaxed -> stiff blend duration
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  // m, reference before the first move
  std::vector<MinJerkMove> moves;                    // in time order, non-overlapping
};

struct ArmAt {
  Eigen::Matrix3d k, d, m;  // N/m, N s/m, kg
  Eigen::Vector3d x_ref, v_ref, a_ref;  // m, m/s, m/s^2
};

// Impedance and reference at t_s (no allocation).
ArmAt EvaluateArm(const HumanArmConfig& arm, double t_s);
Eigen::Vector3d HumanForce(const ArmAt& arm, const Eigen::Vector3d& x, const Eigen::Vector3d& v,
                           const Eigen::Vector3d& a);

}  // namespace tonus::robotsim
