// tonus-posture: myo/imu (both armbands) + robot/state -> arm/posture (spec §2.4).
#include <spdlog/spdlog.h>

#include <string>

#include "calibration/calibration_file.hpp"
#include "config/yaml_config.hpp"
#include "core/layout.hpp"
#include "services/common/pairing_mode.hpp"
#include "services/common/service.hpp"
#include "services/posture/posture_node.hpp"

int main(int argc, char** argv) {
  std::string calibration_path, mode;
  return tonus::service::RunService(
      argc, argv, "posture",
      "Arm posture q1..q7, triangle (r, l, alpha), elbow and wrist from the two armbands' "
      "IMUs and the robot state",
      [&](CLI::App& app) {
        app.add_option("--calibration", calibration_path,
                       "calibration YAML whose arm: the posture uses (one source of truth with "
                       "the stiffness service; default: the shipped calibration.yaml)")
            ->check(CLI::ExistingFile);
        tonus::service::AddModeFlag(app, &mode);
      },
      [&](const tonus::service::ServiceContext& ctx) {
        auto reader = ctx.OpenConfig();
        auto config = tonus::posture_service::ReadConfig(reader, mode);
        // The posture's segment lengths must be the calibration's (the stiffness service uses
        // those): a posture computed for another arm gives another person's elbow and wrist.
        const std::string path = calibration_path.empty()
                                     ? tonus::core::Shipped().config_dir + "/calibration.yaml"
                                     : calibration_path;
        const auto cal = tonus::calibration::LoadCalibration(path);
        bool redundant = false;
        tonus::posture_service::ApplyCalibrationArm(cal.model.arm, path, &config, &redundant);
        if (redundant)
          spdlog::warn(
              "posture: the config's arm: block is redundant (the arm comes from the "
              "calibration {}): remove it",
              path);
        spdlog::info("posture: arm from {}: upper arm {:.4f} m, forearm {:.4f} m, palm {:.4f} m",
                     path, config.arm.upper_arm_length, config.arm.forearm_length,
                     config.arm.hand_length);
        spdlog::info("posture: mode {}", tonus::service::ToString(config.mode));
        auto transport = ctx.MakeTransport();
        tonus::posture_service::PostureNode node(config, *transport,
                                                 ctx.Endpoint<tonus::msg::ImuSample>(1024));
        return node.Run(ctx.shutdown(), &ctx.node_counts());
      });
}
