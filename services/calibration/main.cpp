// tonus-calibration: publishes a calibration file on `calibration` (reliable, transient local)
// and keeps it available to late joiners until SIGINT/SIGTERM; re-publishes when the file changes.
#include <string>

#include "config/yaml_config.hpp"
#include "services/calibration/calibration_node.hpp"
#include "services/common/service.hpp"

int main(int argc, char** argv) {
  std::string calibration_flag;
  return tonus::service::RunService(
      argc, argv, "calibration",
      "Publishes the calibration (arm, Kbar_J, c1, c2, p0) on rt/tonus/calibration for late "
      "joiners; re-publishes when the file changes",
      [&](CLI::App& app) {
        app.add_option("--calibration", calibration_flag,
                       "calibration YAML (default: config calibration_file, else " +
                           tonus::service::ConfigDir() + "/calibration.yaml)");
      },
      [&](const tonus::service::ServiceContext& ctx) {
        auto reader = ctx.OpenConfig();
        const auto config = tonus::calibration_service::ReadConfig(reader, calibration_flag);
        auto transport = ctx.MakeTransport();
        // Always tonus_calibration (transient local), also under --lossless: the replay profile
        // is volatile, so a late joiner would miss the calibration, and a transient-local
        // reader would not match it.
        tonus::dds::EndpointOptions endpoint;
        endpoint.profile = tonus::dds::kProfileCalibration;
        tonus::calibration_service::CalibrationNode node(config, *transport, endpoint);
        return node.Run(ctx.shutdown());
      });
}
