// tonus-record: records the Tonus topics into a rosbag2 bag (SQLite3, CDR payloads,
// metadata.yaml) that tonus-replay --bag and ROS 2 tools (ros2 bag info/play) read. Spec §5.
//
//   tonus-record --output DIR [--topics myo/emg,myo/imu,...] [--duration S] [--lossless] ...
//
// SIGINT/SIGTERM: stops, drains what arrived, commits and writes metadata.yaml (exit 0).
// Exit 1 when the bag cannot be created (directory not empty, ...), 3 on write errors.

#include <spdlog/spdlog.h>

#include <iostream>

#include "replay/record_node.hpp"
#include "services/common/service.hpp"

int main(int argc, char** argv) {
  using namespace tonus;
  replay::RecordConfig config;
  double duration_s = -1.0;
  const auto add_flags = [&](CLI::App& app) {
    app.add_option("--output", config.output,
                   "bag directory to create (must not exist or be empty)")
        ->required();
    app.add_option("--topics", config.topics,
                   "record only these topics (rt/tonus/myo/emg, /tonus/myo/emg or myo/emg); "
                   "default: every Tonus topic")
        ->delimiter(',');
    app.add_option("--duration", duration_s,
                   "stop after S > 0 seconds (default: at SIGINT/SIGTERM)")
        ->check(service::NumberAbove(0.0));
    app.footer(
        "Config YAML (--config, optional): duration_s, queue_capacity, "
        "bag.messages_per_transaction, bag.synchronous.\nUse --lossless when the publishers "
        "replay with --max-speed --lossless.");
  };
  const auto run = [&](const service::ServiceContext& ctx) -> int {
    config::ConfigReader reader = ctx.OpenConfig();
    reader.Number("duration_s", &config.duration_s);
    int64_t queue = static_cast<int64_t>(config.queue_capacity);
    if (reader.Integer("queue_capacity", &queue)) {
      if (queue < 1) reader.Fail("queue_capacity", "must be >= 1");
      config.queue_capacity = static_cast<std::size_t>(queue);
    }
    int64_t per_transaction = static_cast<int64_t>(config.bag.messages_per_transaction);
    if (reader.Integer("bag.messages_per_transaction", &per_transaction)) {
      if (per_transaction < 1) reader.Fail("bag.messages_per_transaction", "must be >= 1");
      config.bag.messages_per_transaction = static_cast<std::size_t>(per_transaction);
    }
    reader.Bool("bag.synchronous", &config.bag.synchronous);
    reader.Finish();
    if (duration_s >= 0.0) config.duration_s = duration_s;
    std::string why;
    if (!config.IsValid(&why)) throw config::ConfigError(reader.name() + ": " + why);

    auto transport = ctx.MakeTransport();
    dds::EndpointOptions endpoint = ctx.Endpoint<msg::EmgSample>(config.queue_capacity);
    replay::RecordNode node(config, *transport, endpoint);
    const int code = node.Run(ctx.shutdown());
    std::cout << replay::RecordSummaryToText(node.summary()) << std::flush;
    return code;
  };
  return service::RunService(argc, argv, "record", "record the Tonus topics into a rosbag2 bag",
                             add_flags, run);
}
