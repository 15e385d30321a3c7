// tonus-stiffness: arm/posture + arm/coactivation + calibration -> arm/stiffness (spec §2.6-2.7).

#include <spdlog/spdlog.h>

#include "calibration/calibration_file.hpp"
#include "config/yaml_config.hpp"
#include "services/common/pairing_mode.hpp"
#include "services/common/service.hpp"
#include "services/stiffness/stiffness_node.hpp"

int main(int argc, char** argv) {
  using namespace tonus;
  std::string calibration_path, mode;
  return service::RunService(
      argc, argv, "stiffness",
      "Endpoint stiffness of the arm from posture and co-activation (spec 2.6, 2.7): the same "
      "numbers as `tonus estimate`.",
      [&](CLI::App& app) {
        app.add_option("--calibration", calibration_path,
                       "calibration YAML (tonus calibrate output) instead of the calibration topic")
            ->check(CLI::ExistingFile);
        service::AddModeFlag(app, &mode);
      },
      [&](const service::ServiceContext& ctx) {
        stiffness_service::StiffnessNodeConfig config;
        auto reader = ctx.OpenConfig();
        config.mode = service::ReadPairingMode(reader, mode);
        std::string method = stiffness::MethodName(config.method);
        reader.Choice("method", {"proposed", "previous"}, &method);
        config.method = stiffness::ParseMethod(method);
        reader.String("previous_table", &config.previous_table);
        reader.Bool("compute_6x6", &config.compute_6x6);
        reader.Bool("use_robot_wrench", &config.use_robot_wrench);
        reader.Number("max_wrench_age_s", &config.max_wrench_age_s);
        reader.Numbers("robot_base_to_shoulder_rotation", &config.robot_base_to_shoulder_rotation);
        reader.Number("pairing.max_hold_s", &config.max_hold_s);
        reader.Number("pairing.max_coactivation_age_s", &config.max_coactivation_age_s);
        reader.Integer("pairing.pending_capacity", &config.pending_capacity);
        reader.Integer("pairing.coactivation_ring", &config.coactivation_ring);
        reader.Integer("pairing.robot_state_ring", &config.robot_state_ring);
        std::string config_calibration;
        reader.String("calibration_file", &config_calibration);
        reader.Finish();
        reader.Validate(config);
        if (calibration_path.empty()) calibration_path = config_calibration;
        std::optional<calibration::CalibrationFile> cal;
        if (!calibration_path.empty()) cal = calibration::LoadCalibration(calibration_path);
        spdlog::info("stiffness: mode {}", service::ToString(config.mode));
        auto transport = ctx.MakeTransport();
        stiffness_service::StiffnessNode node(config, *transport, ctx.Endpoint<msg::ArmStiffness>(),
                                              std::move(cal));
        return node.Run(ctx.shutdown(), &ctx.node_counts());
      });
}
