#pragma once
// tonus-robotsim node: the robot simulator service for the closed loop without a robot. Renders
// the admittance of controller/admittance (M_d x'' + D_d x' + K_d (x - x_d) = F_h) at 1 kHz
// with robotsim::AdmittanceRobot, driven by the simulated arm of a robotsim scenario
// (HumanArmConfig), publishes robot/state (handle position, orientation, velocity, wrench = F_h)
// at publish_rate_hz, and optionally the simulated TRUE arm impedance on arm/impedance
// (publish_true_impedance) so the loop runs without the estimation chain.
//
// Commands are interpolated linearly from the set in force to the newly received one over
// command_interpolation_s (the retuner's publish period): the retuner's passivity condition is
// stated per servo step, and a jump of M_d between two 10 ms commands would break it.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "admittance/retuner.hpp"
#include "dds/transport.hpp"
#include "messages/messages.hpp"
#include "robotsim/robotsim.hpp"
#include "robotsim/scenario.hpp"
#include "services/common/service.hpp"

namespace tonus::robotsim_service {

struct RobotsimNodeConfig {
  // Robot, arm and metric windows: robotsim::DefaultScenario (docs/admittance.md §5); the
  // retuner part of it sets the initial (conservative) set and the fixed sets below.
  robotsim::ScenarioConfig scenario = robotsim::DefaultScenario(robotsim::ControllerKind::kRetuned);
  double publish_rate_hz = 500.0;         // Hz, robot/state rate (divides the 1 kHz servo rate)
  bool publish_true_impedance = false;    // publish the simulated arm's M, D, K on arm/impedance
  double impedance_rate_hz = 100.0;       // Hz, rate of that (the estimate rate of the scenario)
  double command_interpolation_s = 0.01;  // s, ramp to a new command (retuner publish period)
  // Which set the robot renders: "command" (controller/admittance; conservative until the
  // first), or a fixed set for comparison runs without a retuner: "fixed_low" (the law's set for
  // the relaxed arm), "fixed_high" (the conservative set, D_max).
  std::string controller = "command";
  // Sim time starts when the first ADAPTIVE command arrives (a run's phases then do not depend
  // on discovery and on the retuner's resume hold); false: at start. Ignored for fixed sets.
  bool start_on_adaptive = false;
  bool loop_scenario = false;  // restart the arm's scenario after duration_s (robot state kept)
  bool stop_at_end = false;    // Run() returns after duration_s of sim time (demo runs)
  std::string trace_csv;       // write the run (robotsim scenario CSV columns) here at exit
  bool IsValid(std::string* why) const;
};

struct RobotsimNodeCounters {
  uint64_t steps = 0;
  uint64_t states_published = 0;
  uint64_t impedances_published = 0;
  uint64_t commands = 0;
  uint64_t fallback_commands = 0;
  uint64_t unstable_commands = 0;  // stability_margin <= 0 received
  uint64_t publish_failures = 0;
  uint64_t overruns = 0;
  uint64_t transport_events = 0;  // middleware status events taken (and logged) by Run
};

class RobotsimNode {
 public:
  RobotsimNode(const RobotsimNodeConfig& config, dds::Transport& transport,
               const dds::EndpointOptions& endpoint);

  // Real time: one servo step per dt of the steady clock (catching up at most 20 steps after a
  // late wake-up, then resyncing) until shutdown or, with stop_at_end, the end. Returns 0 (3 when
  // the simulation diverged: safety stop).
  // `counts` (optional): node-level counts for the status topic (service::NodeCounts).
  int Run(service::ShutdownFlag shutdown, service::NodeCounts* counts = nullptr);
  // One servo step; stamps robot/state and arm/impedance with now_ns (this is where robot/state
  // originates; tests pass synthetic time). Returns the state after the step.
  const robotsim::RobotState& Step(int64_t now_ns);

  double sim_time_s() const { return sim_time_s_; }
  bool started() const { return started_; }
  bool done() const;
  // Metrics over the recorded samples, as robotsim::RunScenario computes them.
  robotsim::ScenarioResult Result() const;
  const RobotsimNodeCounters& counters() const { return counters_; }
  const admittance::ParamSet& set_in_force() const { return set_; }

 private:
  void TakeCommands();

  RobotsimNodeConfig config_;
  dds::Transport& transport_;
  robotsim::AdmittanceRobot robot_;
  robotsim::RobotState state_;
  std::unique_ptr<dds::Subscriber<msg::AdmittanceCommand>> command_sub_;
  std::unique_ptr<dds::Publisher<msg::RobotState>> state_pub_;
  std::unique_ptr<dds::Publisher<msg::ArmImpedance>> impedance_pub_;
  admittance::ParamSet set_;  // in force this step
  admittance::ParamSet ramp_from_, ramp_to_;
  int ramp_steps_ = 0, ramp_left_ = 0;
  Eigen::Matrix3d k_d_ = Eigen::Matrix3d::Zero();
  int mode_ = -1;  // last command's mode (msg::AdmittanceMode), -1 none/fixed
  bool started_ = false;
  double sim_time_s_ = 0.0;  // s, scenario time (0 until started)
  int64_t step_index_ = 0;   // servo steps since start
  int state_every_ = 2, impedance_every_ = 10;
  std::vector<robotsim::ScenarioSample> samples_;  // reserved once: duration_s at 1 kHz
  RobotsimNodeCounters counters_;
};

}  // namespace tonus::robotsim_service
