// tonus-posture: myo/imu (both armbands) + robot/state -> arm/posture (spec §2.4).
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "calibration/calibration_file.hpp"
#include "config/yaml_config.hpp"
#include "services/common/service.hpp"
#include "services/posture/posture_node.hpp"

namespace {

// The posture's segment lengths must be the calibration's (the stiffness service uses those):
// a posture computed for another arm gives elbow/wrist positions of a different person.
void CheckArmAgainstCalibration(const tonus::arm::ArmParameters& posture_arm,
                                const std::string& calibration_path) {
  const auto cal = tonus::calibration::LoadCalibration(calibration_path);
  const auto& c = cal.model.arm;
  const struct {
    const char* name;
    double posture, calibration;
  } lengths[] = {{"upper_arm_length", posture_arm.upper_arm_length, c.upper_arm_length},
                 {"forearm_length", posture_arm.forearm_length, c.forearm_length},
                 {"hand_length", posture_arm.hand_length, c.hand_length}};
  for (const auto& l : lengths)
    if (std::abs(l.posture - l.calibration) > 1e-6) {
      std::ostringstream s;
      s.precision(10);
      s << "posture: arm." << l.name << " = " << l.posture << " m differs from the calibration's "
        << l.calibration << " m (" << calibration_path
        << "): the posture config must describe the calibrated arm (tolerance 1e-6 m)";
      throw std::invalid_argument(s.str());
    }
}

}  // namespace

int main(int argc, char** argv) {
  std::string calibration_path;
  return tonus::service::RunService(
      argc, argv, "posture",
      "Arm posture q1..q7, triangle (r, l, alpha), elbow and wrist from the two armbands' "
      "IMUs and the robot state",
      [&](CLI::App& app) {
        app.add_option("--calibration", calibration_path,
                       "calibration YAML whose arm: the config's arm lengths must equal (checked "
                       "at start; default: not checked)")
            ->check(CLI::ExistingFile);
      },
      [&](const tonus::service::ServiceContext& ctx) {
        auto reader = ctx.OpenConfig();
        const auto config = tonus::posture_service::ReadConfig(reader);
        if (!calibration_path.empty()) CheckArmAgainstCalibration(config.arm, calibration_path);
        auto transport = ctx.MakeTransport();
        tonus::posture_service::PostureNode node(config, *transport,
                                                 ctx.Endpoint<tonus::msg::ImuSample>(1024));
        return node.Run(ctx.shutdown(), &ctx.node_counts());
      });
}
