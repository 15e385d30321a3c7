#include "services/robotsim/robotsim_node.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <thread>

namespace tonus::robotsim_service {

namespace {

Eigen::Vector3d Eigs(const Eigen::Matrix3d& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (a + a.transpose()),
                                                        Eigen::EigenvaluesOnly)
      .eigenvalues();
}

Eigen::Matrix3d FromRow(const std::array<double, 9>& a) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = a[static_cast<std::size_t>(i)];
  return m;
}

void Put(const Eigen::Matrix3d& a, std::array<double, 9>* out) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) (*out)[static_cast<std::size_t>(3 * i + j)] = a(i, j);
}

// Steps per publication of a rate, or 0 when it does not divide the servo rate.
int Every(double servo_hz, double rate_hz) {
  const double n = servo_hz / rate_hz;
  const long r = std::lround(n);
  return (r >= 1 && std::abs(n - static_cast<double>(r)) < 1e-9) ? static_cast<int>(r) : 0;
}

}  // namespace

bool RobotsimNodeConfig::IsValid(std::string* why) const {
  std::ostringstream m;
  std::string inner;
  const double servo_hz = 1.0 / scenario.robot.dt_s;
  if (!scenario.robot.IsValid(&inner))
    m << inner;
  else if (!(std::isfinite(publish_rate_hz) && publish_rate_hz > 0 &&
             Every(servo_hz, publish_rate_hz) > 0))
    m << "publish_rate_hz = " << publish_rate_hz << " must divide the servo rate " << servo_hz
      << " Hz";
  else if (!(std::isfinite(impedance_rate_hz) && impedance_rate_hz > 0 &&
             Every(servo_hz, impedance_rate_hz) > 0))
    m << "impedance_rate_hz = " << impedance_rate_hz << " must divide the servo rate " << servo_hz
      << " Hz";
  else if (!(std::isfinite(command_interpolation_s) && command_interpolation_s >= 0 &&
             command_interpolation_s <= 1))
    m << "command_interpolation_s = " << command_interpolation_s << " must be in [0, 1] s";
  else if (controller != "command" && controller != "fixed_low" && controller != "fixed_high")
    m << "controller = '" << controller << "' is not command, fixed_low or fixed_high";
  else if (!(std::isfinite(scenario.duration_s) && scenario.duration_s > 0 &&
             scenario.duration_s <= 3600))
    m << "scenario.duration_s = " << scenario.duration_s << " must be in (0, 3600] s";
  else if (!scenario.retuner.IsValid(&inner))
    m << inner;
  else
    return true;
  if (why) *why = m.str();
  return false;
}

RobotsimNode::RobotsimNode(const RobotsimNodeConfig& config, dds::Transport& transport,
                           const dds::EndpointOptions& endpoint)
    : config_(config), transport_(transport), robot_(config.scenario.robot) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::invalid_argument(why);
  config_.scenario.retuner.stability.loop_delay_s = config_.scenario.robot.loop_delay_s;
  state_ = robot_.state();
  const double servo_hz = 1.0 / config_.scenario.robot.dt_s;
  state_every_ = Every(servo_hz, config_.publish_rate_hz);
  impedance_every_ = Every(servo_hz, config_.impedance_rate_hz);
  k_d_ = config_.scenario.retuner.k_d * Eigen::Matrix3d::Identity();
  if (config_.controller == "fixed_low") {
    set_ = robotsim::FixedLowSet(config_.scenario);
  } else {
    set_ = robotsim::FixedHighSet(config_.scenario);  // conservative until the first command
  }
  if (config_.controller == "command") {
    command_sub_ = transport.CreateSubscriber<msg::AdmittanceCommand>();
  }
  started_ = config_.controller != "command" || !config_.start_on_adaptive;
  dds::EndpointOptions state = endpoint;
  state.profile.clear();  // live sensor stream (tonus_sensor_robot)
  state.retry = {};       // ... whose writes never wait: the servo loop keeps its period
  state_pub_ = transport.CreatePublisher<msg::RobotState>(state);
  if (config_.publish_true_impedance)
    impedance_pub_ = transport.CreatePublisher<msg::ArmImpedance>(endpoint);
  samples_.reserve(static_cast<std::size_t>(
                       std::ceil(config_.scenario.duration_s / config_.scenario.robot.dt_s)) +
                   1);
}

bool RobotsimNode::done() const {
  return started_ && !config_.scenario.arm.moves.empty() && !config_.loop_scenario &&
         sim_time_s_ >= config_.scenario.duration_s - 0.5 * config_.scenario.robot.dt_s;
}

void RobotsimNode::TakeCommands() {
  if (!command_sub_) return;
  msg::AdmittanceCommand c;
  while (command_sub_->Take(&c)) {
    ++counters_.commands;
    if (c.mode != static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive))
      ++counters_.fallback_commands;
    if (!(c.stability_margin > 0)) ++counters_.unstable_commands;
    const Eigen::Matrix3d m = FromRow(c.m_d), d = FromRow(c.d_d), k = FromRow(c.k_d);
    if (!(m.allFinite() && d.allFinite() && k.allFinite()) || Eigs(m).minCoeff() <= 0) {
      spdlog::error("admittance command ignored: non-finite or non-positive M_d");
      continue;
    }
    ramp_from_ = set_;
    ramp_to_.m = m;
    ramp_to_.d = d;
    k_d_ = k;
    ramp_steps_ = std::max(1, static_cast<int>(std::lround(config_.command_interpolation_s /
                                                           config_.scenario.robot.dt_s)));
    ramp_left_ = ramp_steps_;
    mode_ = c.mode;
    if (!started_ && c.mode == static_cast<uint8_t>(msg::AdmittanceMode::kAdaptive)) {
      started_ = true;
      spdlog::info("first adaptive command: scenario clock starts");
    }
  }
}

const robotsim::RobotState& RobotsimNode::Step(int64_t now_ns) {
  TakeCommands();
  if (ramp_left_ > 0) {
    --ramp_left_;
    const double w = 1.0 - static_cast<double>(ramp_left_) / ramp_steps_;
    set_.m = ramp_from_.m + w * (ramp_to_.m - ramp_from_.m);
    set_.d = ramp_from_.d + w * (ramp_to_.d - ramp_from_.d);
  }
  const robotsim::ScenarioConfig& sc = config_.scenario;
  double t = sim_time_s_;
  if (config_.loop_scenario) t = std::fmod(t, sc.duration_s);
  const robotsim::ArmAt arm = robotsim::EvaluateArm(sc.arm, t);
  const Eigen::Vector3d f =
      robotsim::HumanForce(arm, state_.position, state_.velocity, state_.acceleration);
  // The arm's true impedance, at the estimate rate (as RunScenario feeds its retuner).
  if (impedance_pub_ && counters_.steps % static_cast<uint64_t>(impedance_every_) == 0) {
    msg::ArmImpedance imp;
    imp.stamp_ns = now_ns;
    imp.source_stamp_ns = now_ns;
    Put(arm.m, &imp.m);
    Put(arm.d, &imp.d);
    Put(arm.k, &imp.k);
    imp.valid = true;
    if (impedance_pub_->Publish(imp))
      ++counters_.impedances_published;
    else
      ++counters_.publish_failures;
  }
  if (started_ && samples_.size() < samples_.capacity()) {
    admittance::ArmImpedance truth;
    truth.k = arm.k;
    truth.d = arm.d;
    truth.m = arm.m;
    const admittance::StabilityReport rep =
        admittance::CheckStability(set_.m, set_.d, k_d_, truth, sc.retuner.stability);
    robotsim::ScenarioSample s;
    s.t_s = sim_time_s_;
    s.x = state_.position;
    s.v = state_.velocity;
    s.f_h = f;
    s.x_ref = arm.x_ref;
    s.k_h_max = Eigs(arm.k).maxCoeff();
    const Eigen::Vector3d ed = Eigs(set_.d);
    s.d_d_max = ed.maxCoeff();
    s.d_d_min = ed.minCoeff();
    s.m_d_max = Eigs(set_.m).maxCoeff();
    s.mode = mode_;
    s.delay_margin_s = rep.delay_margin_s;
    samples_.push_back(s);
  }
  state_ = robot_.Step(f, set_.m, set_.d, k_d_, sc.robot.x0);
  ++counters_.steps;
  if (started_) {
    ++step_index_;
    sim_time_s_ = static_cast<double>(step_index_) * sc.robot.dt_s;
  }
  if (counters_.steps % static_cast<uint64_t>(state_every_) == 0) {
    msg::RobotState rs;
    rs.stamp_ns = now_ns;
    rs.source_stamp_ns = now_ns;
    for (int i = 0; i < 3; ++i) {
      rs.position[static_cast<std::size_t>(i)] = state_.position(i);
      rs.linear_velocity[static_cast<std::size_t>(i)] = state_.velocity(i);
      // The message's convention: the force the handle applies on the HAND, i.e. -F_h (F_h is
      // what the hand applies on the handle and drives the admittance).
      rs.wrench[static_cast<std::size_t>(i)] = -f(i);
    }
    rs.orientation = {0.0, 0.0, 0.0, 1.0};  // the simulated handle does not rotate
    rs.wrench_frame = static_cast<uint8_t>(msg::WrenchFrame::kBase);
    if (state_pub_->Publish(rs))
      ++counters_.states_published;
    else
      ++counters_.publish_failures;
  }
  return state_;
}

robotsim::ScenarioResult RobotsimNode::Result() const {
  const robotsim::ScenarioConfig& c = config_.scenario;
  robotsim::ScenarioResult r;
  r.samples = samples_;
  r.diverged = state_.diverged;
  r.min_delay_margin_s = std::numeric_limits<double>::infinity();
  double f2 = 0.0;
  int n = 0;
  const double dt = c.robot.dt_s;
  for (const robotsim::ScenarioSample& s : samples_) {
    if (s.t_s >= c.arm.stiffen_at_s)
      r.min_delay_margin_s = std::min(r.min_delay_margin_s, s.delay_margin_s);
    if (s.t_s >= c.relaxed_from_s && s.t_s < c.relaxed_to_s) {
      f2 += s.f_h.squaredNorm();
      ++n;
      r.relaxed_peak_force_n = std::max(r.relaxed_peak_force_n, s.f_h.norm());
      r.relaxed_work_j += std::abs(s.f_h.dot(s.v)) * dt;
    }
    const double speed = s.v.norm();
    if (s.t_s >= c.early_from_s && s.t_s < c.early_to_s)
      r.early_peak_speed_m_s = std::max(r.early_peak_speed_m_s, speed);
    if (s.t_s >= c.late_from_s && s.t_s < c.late_to_s)
      r.late_peak_speed_m_s = std::max(r.late_peak_speed_m_s, speed);
    if (s.mode == static_cast<int>(msg::AdmittanceMode::kFallback)) ++r.fallback_steps;
  }
  r.relaxed_rms_force_n = n > 0 ? std::sqrt(f2 / n) : 0.0;
  r.growth_ratio = r.diverged ? std::numeric_limits<double>::infinity()
                              : r.late_peak_speed_m_s / r.early_peak_speed_m_s;
  return r;
}

int RobotsimNode::Run(service::ShutdownFlag shutdown, service::NodeCounts* counts) {
  // Inputs: admittance commands taken; outputs: robot states (+ impedances) published.
  const auto report = [&] {
    if (counts != nullptr)
      counts->Set(counters_.commands, counters_.states_published + counters_.impedances_published,
                  counters_.unstable_commands, counters_.publish_failures);
  };
  using clock = std::chrono::steady_clock;
  const auto dt = std::chrono::nanoseconds(
      static_cast<int64_t>(std::llround(config_.scenario.robot.dt_s * 1e9)));
  auto origin = clock::now();
  int64_t done_steps = 0;
  int code = 0;
  while (!shutdown.requested()) {
    std::this_thread::sleep_until(origin + (done_steps + 1) * dt);
    int64_t due = (clock::now() - origin) / dt - done_steps;
    if (due > 20) {  // descheduled for long: do not burst, resync the timer
      ++counters_.overruns;
      origin += (due - 1) * dt;
      due = 1;
    }
    for (int64_t i = 0; i < due; ++i) {
      ++done_steps;
      // Stamped with the step's nominal time on the steady clock: the sensor time of robot/state.
      Step(std::chrono::duration_cast<std::chrono::nanoseconds>(
               (origin + done_steps * dt).time_since_epoch())
               .count());
    }
    if (state_.diverged) {
      spdlog::error("simulation diverged (handle speed > {} m/s): safety stop at t = {} s",
                    config_.scenario.robot.max_speed_m_s, sim_time_s_);
      code = 3;
      break;
    }
    // Transport events (matched, unmatched, lost samples...): taken every loop, so the event
    // queue never fills and drops them (the exit line's "events dropped").
    counters_.transport_events += service::LogStatusEvents(transport_, "robotsim");
    report();
    if (config_.stop_at_end && done()) break;
  }
  counters_.transport_events += service::LogStatusEvents(transport_, "robotsim");
  report();
  state_pub_->WaitForAcknowledgments(std::chrono::milliseconds(200));
  if (impedance_pub_) impedance_pub_->WaitForAcknowledgments(std::chrono::milliseconds(200));
  const robotsim::ScenarioResult r = Result();
  spdlog::info(
      "steps {}, sim time {} s, commands {} ({} fallback), relaxed RMS force {} N, growth {}, "
      "min delay margin {} s, overruns {}, transport events {}",
      counters_.steps, sim_time_s_, counters_.commands, counters_.fallback_commands,
      r.relaxed_rms_force_n, r.growth_ratio, r.min_delay_margin_s, counters_.overruns,
      counters_.transport_events);
  // Failures: writes DDS refused (under --lossless, blocked past max_blocking_time): LOST.
  spdlog::log(counters_.publish_failures > 0 ? spdlog::level::warn : spdlog::level::info,
              "robot states published {}, impedances published {}, publish failures {}",
              counters_.states_published, counters_.impedances_published,
              counters_.publish_failures);
  if (!config_.trace_csv.empty()) {
    robotsim::WriteScenarioCsv(config_.trace_csv, r);
    spdlog::info("trace written to {}", config_.trace_csv);
  }
  return code;
}

}  // namespace tonus::robotsim_service
