// tonus-damping: arm/stiffness + arm/posture + arm/coactivation -> arm/impedance (spec §2.8).

#include <spdlog/spdlog.h>

#include "config/yaml_config.hpp"
#include "damping/table.hpp"
#include "services/common/pairing_mode.hpp"
#include "services/common/service.hpp"
#include "services/damping/damping_node.hpp"

int main(int argc, char** argv) {
  using namespace tonus;
  std::string table_path, mode;
  return service::RunService(
      argc, argv, "damping",
      "Arm impedance (M_H, D_H from the damping table, K_H from the stiffness) (spec 2.8).",
      [&](CLI::App& app) {
        app.add_option("--table", table_path,
                       "damping table YAML (default: config 'table', else " + service::ConfigDir() +
                           "/damping_table.yaml)")
            ->check(CLI::ExistingFile);
        service::AddModeFlag(app, &mode);
      },
      [&](const service::ServiceContext& ctx) {
        damping_service::DampingNodeConfig config;
        auto reader = ctx.OpenConfig();
        config.mode = service::ReadPairingMode(reader, mode);
        std::string config_table;
        reader.String("table", &config_table);
        std::string space = config.lookup.space == damping::LookupSpace::kJoint ? "joint" : "hand";
        reader.Choice("lookup.space", {"hand", "joint"}, &space);
        config.lookup.space =
            space == "joint" ? damping::LookupSpace::kJoint : damping::LookupSpace::kHandPosition;
        reader.Integer("lookup.k", &config.lookup.k);
        reader.Number("lookup.power", &config.lookup.power);
        reader.Number("lookup.radius", &config.lookup.radius);
        reader.Bool("arm.from_calibration", &config.arm_from_calibration);
        reader.Number("arm.upper_arm_length", &config.arm.upper_arm_length);
        reader.Number("arm.forearm_length", &config.arm.forearm_length);
        reader.Number("arm.hand_length", &config.arm.hand_length);
        reader.Number("pairing.max_hold_s", &config.max_hold_s);
        reader.Number("pairing.max_coactivation_age_s", &config.max_coactivation_age_s);
        reader.Integer("pairing.pending_capacity", &config.pending_capacity);
        reader.Integer("pairing.posture_ring", &config.posture_ring);
        reader.Integer("pairing.coactivation_ring", &config.coactivation_ring);
        reader.Finish();
        reader.Validate(config);
        if (table_path.empty()) table_path = config_table;
        if (table_path.empty()) table_path = service::ConfigDir() + "/damping_table.yaml";
        damping::DampingTable table = damping::ReadDampingTable(table_path);
        spdlog::info("damping table {} ({} entries, source: {})", table_path, table.entries.size(),
                     table.metadata["source"]);
        spdlog::info("damping: mode {}", service::ToString(config.mode));
        auto transport = ctx.MakeTransport();
        damping_service::DampingNode node(config, std::move(table), *transport,
                                          ctx.Endpoint<msg::ArmImpedance>());
        return node.Run(ctx.shutdown(), &ctx.node_counts());
      });
}
