// tonus-coactivation: myo/emg (upper-arm armband) -> arm/coactivation (spec §2.5).
#include <spdlog/spdlog.h>

#include <stdexcept>
#include <string>

#include "calibration/calibration_file.hpp"
#include "config/yaml_config.hpp"
#include "services/coactivation/coactivation_node.hpp"
#include "services/common/service.hpp"

int main(int argc, char** argv) {
  std::string calibration_path;
  return tonus::service::RunService(
      argc, argv, "coactivation",
      "Muscle co-activation p (eq. 3.20), COC (eq. 4.6) and level from the upper-arm EMG",
      [&](CLI::App& app) {
        app.add_option("--calibration", calibration_path,
                       "the subject's calibration YAML: its emg: (tonus mvc) gives the "
                       "biceps/triceps channels, and with mvc.mode calibration the MVC and rest "
                       "floor (default: none, the config's)")
            ->check(CLI::ExistingFile);
      },
      [&](const tonus::service::ServiceContext& ctx) {
        auto reader = ctx.OpenConfig();
        auto config = tonus::coactivation_service::ReadConfig(reader);
        if (!calibration_path.empty()) {
          const auto cal = tonus::calibration::LoadCalibration(calibration_path);
          if (cal.emg) {
            const auto& e = *cal.emg;
            tonus::coactivation_service::ApplySubjectEmg(e.biceps_channel, e.triceps_channel,
                                                         e.mvc_biceps, e.mvc_triceps, e.rest_biceps,
                                                         e.rest_triceps, calibration_path, &config);
            spdlog::info("coactivation: channels {} / {} from {}", e.biceps_channel,
                         e.triceps_channel, calibration_path);
          } else if (config.mvc_from_calibration) {
            throw std::invalid_argument("coactivation: mvc.mode calibration, but " +
                                        calibration_path +
                                        " has no emg: block (run tonus mvc on the subject's "
                                        "calibration session)");
          }
        } else if (config.mvc_from_calibration) {
          throw std::invalid_argument(
              "coactivation: mvc.mode calibration needs --calibration FILE with an emg: block");
        }
        // Live QoS cannot take the held MVC window released at once; under --lossless the
        // backpressure can, and the first seconds then carry valid values (coactivation_node.hpp).
        config.publish_during_mvc = !ctx.flags().lossless;
        auto transport = ctx.MakeTransport();
        tonus::coactivation_service::CoactivationNode node(
            config, *transport, ctx.Endpoint<tonus::msg::EmgSample>(1024));
        return node.Run(ctx.shutdown(), &ctx.node_counts());
      });
}
