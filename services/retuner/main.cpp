// tonus-retuner: arm/impedance -> controller/admittance at the servo rate (spec §2.10).

#include <spdlog/spdlog.h>

#include "config/yaml_config.hpp"
#include "services/common/pairing_mode.hpp"
#include "services/common/service.hpp"
#include "services/retuner/retuner_node.hpp"

namespace {

// Every RetunerConfig field under `retuner.` (its IsValid names them so), stability under
// `retuner.stability.`.
void ReadRetunerConfig(tonus::config::ConfigReader& r, tonus::admittance::RetunerConfig* c) {
  const std::pair<const char*, double*> fields[] = {
      {"d_min", &c->d_min},
      {"d_max", &c->d_max},
      {"m_min", &c->m_min},
      {"m_max", &c->m_max},
      {"tau_min", &c->tau_min},
      {"tau_max", &c->tau_max},
      {"k_d", &c->k_d},
      {"damping_ratio_target", &c->damping_ratio_target},
      {"tau_nominal", &c->tau_nominal},
      {"mass_ratio_min", &c->mass_ratio_min},
      {"human_damping_credit", &c->human_damping_credit},
      {"m_conservative", &c->m_conservative},
      {"smoothing_tau_s", &c->smoothing_tau_s},
      {"d_rate_max", &c->d_rate_max},
      {"m_rate_max", &c->m_rate_max},
      {"safety_rate_factor", &c->safety_rate_factor},
      {"passivity_fraction", &c->passivity_fraction},
      {"stale_deadline_s", &c->stale_deadline_s},
      {"resume_hold_s", &c->resume_hold_s},
      {"max_future_stamp_s", &c->max_future_stamp_s},
      {"k_h_max", &c->k_h_max},
      {"k_h_min", &c->k_h_min},
      {"d_h_max", &c->d_h_max},
      {"m_h_max", &c->m_h_max},
      {"asymmetry_max", &c->asymmetry_max},
      {"unmeasured_stiffness_floor", &c->unmeasured_stiffness_floor},
      {"unmeasured_stiffness_min", &c->unmeasured_stiffness_min},
      {"k_h_rate_max", &c->k_h_rate_max},
      {"estimate_lag_s", &c->estimate_lag_s},
      {"k_h_release_rate", &c->k_h_release_rate},
      {"design_margin_headroom", &c->design_margin_headroom},
      {"stability.loop_delay_s", &c->stability.loop_delay_s},
      {"stability.delay_margin_factor", &c->stability.delay_margin_factor},
      {"stability.max_hf_gain", &c->stability.max_hf_gain},
  };
  for (const auto& [name, value] : fields) r.Number(std::string("retuner.") + name, value);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tonus;
  std::string mode;
  return service::RunService(
      argc, argv, "retuner",
      "Variable-admittance retuner (spec 2.10): arm/impedance -> controller/admittance, stepped "
      "at the servo rate, fail-safe on stale estimates or a lost estimator.",
      [&](CLI::App& app) { service::AddModeFlag(app, &mode); },
      [&](const service::ServiceContext& ctx) {
        retuner_service::RetunerNodeConfig config;
        auto reader = ctx.OpenConfig();
        config.mode = service::ReadPairingMode(reader, mode);
        reader.Number("live_max_publish_hz", &config.live_max_publish_hz);
        reader.Number("servo_rate_hz", &config.servo_rate_hz);
        reader.Integer("publish_every", &config.publish_every);
        reader.Number("robot_state_max_age_s", &config.robot_state_max_age_s);
        reader.Numbers("robot_base_to_shoulder_rotation", &config.robot_base_to_shoulder_rotation);
        reader.Bool("link_delay.enabled", &config.link_delay.enabled);
        reader.Number("link_delay.window_s", &config.link_delay.window_s);
        reader.Number("link_delay.max_plausible_s", &config.link_delay.max_plausible_s);
        reader.Number("link_delay.clock_tolerance_s", &config.link_delay.clock_tolerance_s);
        reader.Number("link_delay.resolution_s", &config.link_delay.resolution_s);
        ReadRetunerConfig(reader, &config.retuner);
        reader.Finish();
        reader.Validate(config);
        auto transport = ctx.MakeTransport();
        retuner_service::RetunerNode node(config, *transport, ctx.Endpoint<msg::ArmImpedance>());
        spdlog::info("retuner: {} Hz steps, command every {} steps, loop delay {} s{}, mode {}",
                     config.servo_rate_hz, config.publish_every,
                     config.retuner.stability.loop_delay_s,
                     config.link_delay.enabled ? " + the measured robot/state link delay" : "",
                     service::ToString(config.mode));
        return node.Run(ctx.shutdown(), &ctx.node_counts());
      });
}
