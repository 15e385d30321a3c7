// tonus-coactivation: myo/emg (upper-arm armband) -> arm/coactivation (spec §2.5).
#include <string>

#include "config/yaml_config.hpp"
#include "services/coactivation/coactivation_node.hpp"
#include "services/common/service.hpp"

int main(int argc, char** argv) {
  return tonus::service::RunService(
      argc, argv, "coactivation",
      "Muscle co-activation p (eq. 3.20), COC (eq. 4.6) and level from the upper-arm EMG", nullptr,
      [&](const tonus::service::ServiceContext& ctx) {
        auto reader = ctx.OpenConfig();
        const auto config = tonus::coactivation_service::ReadConfig(reader);
        auto transport = ctx.MakeTransport();
        tonus::coactivation_service::CoactivationNode node(
            config, *transport, ctx.Endpoint<tonus::msg::EmgSample>(1024));
        return node.Run(ctx.shutdown(), &ctx.node_counts());
      });
}
