// tonus-posture: myo/imu (both armbands) + robot/state -> arm/posture (spec §2.4).
#include <array>
#include <string>

#include "config/yaml_config.hpp"
#include "services/common/service.hpp"
#include "services/posture/posture_node.hpp"

int main(int argc, char** argv) {
  return tonus::service::RunService(
      argc, argv, "posture",
      "Arm posture q1..q7, triangle (r, l, alpha), elbow and wrist from the two armbands' "
      "IMUs and the robot state",
      nullptr, [&](const tonus::service::ServiceContext& ctx) {
        auto reader = ctx.OpenConfig();
        const auto config = tonus::posture_service::ReadConfig(reader);
        auto transport = ctx.MakeTransport();
        tonus::posture_service::PostureNode node(config, *transport,
                                                 ctx.Endpoint<tonus::msg::ImuSample>(1024));
        return node.Run(ctx.shutdown());
      });
}
