// tonus-robotsim: simulated admittance-controlled robot + simulated arm, for the closed loop
// without a robot (docs/services-control.md).

#include <spdlog/spdlog.h>

#include "config/yaml_config.hpp"
#include "services/common/service.hpp"
#include "services/robotsim/robotsim_node.hpp"

int main(int argc, char** argv) {
  using namespace tonus;
  std::string trace_csv;
  return service::RunService(
      argc, argv, "robotsim",
      "Robot simulator: renders controller/admittance at 1 kHz for a simulated arm, publishes "
      "robot/state (and optionally the arm's true impedance).",
      [&](CLI::App& app) {
        app.add_option("--trace", trace_csv,
                       "write the run as CSV here at exit (robotsim columns)");
      },
      [&](const service::ServiceContext& ctx) {
        robotsim_service::RobotsimNodeConfig config;
        auto reader = ctx.OpenConfig();
        reader.Number("publish_rate_hz", &config.publish_rate_hz);
        std::string scenario = "default";
        reader.Choice("scenario.name", {"default"}, &scenario);
        robotsim::ScenarioConfig& sc = config.scenario;
        reader.Number("scenario.duration_s", &sc.duration_s);
        reader.Number("scenario.loop_delay_s", &sc.robot.loop_delay_s);
        reader.Number("scenario.max_speed_m_s", &sc.robot.max_speed_m_s);
        reader.Number("scenario.stiffen_at_s", &sc.arm.stiffen_at_s);
        reader.Number("scenario.stiffen_ramp_s", &sc.arm.stiffen_ramp_s);
        reader.Bool("scenario.loop", &config.loop_scenario);
        reader.Number("conservative.d_max", &sc.retuner.d_max);
        reader.Number("conservative.m_conservative", &sc.retuner.m_conservative);
        reader.Bool("publish_true_impedance", &config.publish_true_impedance);
        reader.Number("impedance_rate_hz", &config.impedance_rate_hz);
        reader.Number("command_interpolation_s", &config.command_interpolation_s);
        reader.Choice("controller", {"command", "fixed_low", "fixed_high"}, &config.controller);
        reader.Bool("start_on_adaptive", &config.start_on_adaptive);
        reader.Bool("stop_at_end", &config.stop_at_end);
        reader.String("trace_csv", &config.trace_csv);
        reader.Finish();
        if (!trace_csv.empty()) config.trace_csv = trace_csv;
        sc.retuner.stability.loop_delay_s = sc.robot.loop_delay_s;
        reader.Validate(config);
        auto transport = ctx.MakeTransport();
        robotsim_service::RobotsimNode node(config, *transport, ctx.Endpoint<msg::ArmImpedance>());
        spdlog::info(
            "robotsim: scenario '{}' {} s, loop delay {} s, controller {}, true impedance {}",
            scenario, sc.duration_s, sc.robot.loop_delay_s, config.controller,
            config.publish_true_impedance ? "published" : "not published");
        return node.Run(ctx.shutdown(), &ctx.node_counts());
      });
}
