// tonus-monitor: subscribes to the estimates and commands like any other DDS application would,
// writes them to CSV (with arrival times) and transport events to events.csv, and prints a
// summary at the end. Exit 1 when nothing arrived (or an --until-* count was not reached).
// The CSV columns (clocks, units, integer codes) are documented in docs/monitor.md.
#include <iostream>
#include <stdexcept>

#include "messages/cell.hpp"
#include "tools/monitor/monitor_node.hpp"

int main(int argc, char** argv) {
  tonus::monitor::MonitorOptions options;
  std::string cells;
  return tonus::service::RunService(
      argc, argv, "monitor", "tonus-monitor: record and summarise Tonus estimates",
      [&](CLI::App& app) {
        app.add_option("--output", options.output_dir, "directory for the CSV files")->required();
        app.add_option("--duration", options.duration_s, "stop after S >= 0 seconds (0: never)")
            ->check(tonus::service::NumberAtLeast(0.0));
        app.add_option("--idle-timeout", options.idle_timeout_s,
                       "stop S >= 0 seconds after the last message (0: never)")
            ->check(tonus::service::NumberAtLeast(0.0));
        app.add_option("--until-stiffness", options.until_stiffness,
                       "stop after N arm/stiffness messages");
        app.add_option("--until-admittance", options.until_admittance,
                       "stop after N controller/admittance messages (with --cells: in each cell)");
        app.add_option("--cells", cells,
                       "watch these cells (comma-separated ids) on one participant, each "
                       "written to DIR/<cell>/ (docs/monitor.md; default: the --cell one, to DIR)")
            ->type_name("A,B,...")
            ->check(CLI::Validator(
                [](std::string& text) {
                  try {
                    tonus::msg::ParseCellList(text);
                  } catch (const std::invalid_argument& e) {
                    return std::string(e.what());
                  }
                  return std::string();
                },
                "A,B,..."))
            ->excludes(app.get_option("--cell"));
      },
      [&](const tonus::service::ServiceContext& ctx) {
        // The monitor has no configuration keys (its settings are flags): a --config file must be
        // an empty mapping. A broken or non-empty YAML is refused (file:line:field) before any
        // DDS participant, not silently ignored.
        ctx.OpenConfig().Finish();
        if (!cells.empty()) options.cells = tonus::msg::ParseCellList(cells);
        auto transport = ctx.MakeTransport();
        int code = 0;
        {
          tonus::monitor::Monitor monitor(options, *transport, ctx);
          std::cerr << "tonus-monitor: listening, writing " << options.output_dir << "\n";
          code = monitor.Run(ctx.shutdown());
          std::cout << monitor.Summary() << std::flush;
        }
        return code;
      });
}
