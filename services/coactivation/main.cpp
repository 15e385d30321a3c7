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
        auto config = tonus::coactivation_service::ReadConfig(reader);
        // Live QoS cannot take the held MVC window released at once; under --lossless the
        // backpressure can, and the first seconds then carry valid values (coactivation_node.hpp).
        config.publish_during_mvc = !ctx.flags().lossless;
        auto transport = ctx.MakeTransport();
        tonus::coactivation_service::CoactivationNode node(
            config, *transport, ctx.Endpoint<tonus::msg::EmgSample>(1024));
        return node.Run(ctx.shutdown());
      });
}
