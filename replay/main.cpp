// tonus-replay: publishes a recording (Myo CSV sets + robot-state CSV, or a rosbag2 bag) on the
// Tonus topics with the recorded stamps (spec §1, §5). docs/replay.md.
//
//   tonus-replay --myo-upper DIR --myo-forearm DIR [--robot FILE]   (CSV sets)
//   tonus-replay --bag DIR                                          (tonus-record bag)
//     [--speed F | --max-speed] [--start S] [--end S] [--loop | --loops N]
//     [--wait-subscribers N] [--wait-timeout S] [--summary FILE] [--lossless] ...
//
// Exit: 0 when something was replayed to a subscriber; 1 when the recording cannot be opened at
// all (message names the file), the subscribers did not match in time, or no topic ever had a
// subscriber (everything sent into nothing); 2 usage; 3 nothing in the window, or a sample was
// refused by the middleware (counted in the summary).

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "core/csv.hpp"
#include "replay/recording_source.hpp"
#include "replay/replay_node.hpp"
#include "services/common/service.hpp"

int main(int argc, char** argv) {
  using namespace tonus;
  replay::ReplayConfig config;
  replay::MyoSources myo;
  std::string bag, summary_path;
  std::vector<std::string> topics;
  bool loop = false, no_progress = false;
  double speed = 0.0, start_s = -1.0, end_s = -1.0, wait_timeout_s = 0.0;
  int loops = -1, wait_subscribers = -1;
  bool max_speed = false;
  recording::ReadOptions read;

  const auto add_flags = [&](CLI::App& app) {
    auto* upper = app.add_option("--myo-upper", myo.upper_dir,
                                 "Myo Data Capture CSV set of the upper-arm armband (armband 0)")
                      ->check(CLI::ExistingDirectory);
    auto* forearm = app.add_option("--myo-forearm", myo.forearm_dir,
                                   "Myo Data Capture CSV set of the forearm armband (armband 1)")
                        ->check(CLI::ExistingDirectory);
    auto* robot = app.add_option("--robot", myo.robot_csv,
                                 "robot-state CSV (t_ns,x,y,z,qx,qy,qz,qw,vx,vy,vz,fx,..,tz)")
                      ->check(CLI::ExistingFile);
    auto* bag_opt = app.add_option("--bag", bag, "rosbag2 bag directory (tonus-record output)")
                        ->check(CLI::ExistingDirectory);
    bag_opt->excludes(upper)->excludes(forearm)->excludes(robot);
    app.add_option("--topics", topics,
                   "with --bag: replay only these topics (e.g. myo/emg,myo/imu)")
        ->delimiter(',');
    auto* speed_opt =
        app.add_option("--speed", speed, "real time x F, > 0 (default 1: the recording's pace)")
            ->check(service::NumberAbove(0.0));
    app.add_flag("--max-speed", max_speed,
                 "as fast as the subscribers take it, without loss (reliable keep-all "
                 "tonus_replay_lossless writers; run the subscribers with --lossless)")
        ->excludes(speed_opt);
    app.add_option("--start", start_s, "window start, s after the recording's first stamp")
        ->check(service::NumberAtLeast(0.0));
    app.add_option("--end", end_s, "window end (exclusive), s after the first stamp")
        ->check(service::NumberAtLeast(0.0));
    auto* loop_opt =
        app.add_flag("--loop", loop, "replay the window again and again until SIGINT/SIGTERM");
    app.add_option("--loops", loops,
                   "replay the window N >= 1 times (stamps shifted each loop; --loop: forever)")
        ->check(service::NumberAtLeast(1.0))
        ->excludes(loop_opt);
    app.add_option("--wait-subscribers", wait_subscribers,
                   "before sending, wait until every topic has N >= 0 matched readers")
        ->check(service::NumberAtLeast(0.0))
        ->capture_default_str();
    app.add_option("--wait-timeout", wait_timeout_s, "give up waiting after S > 0 seconds (exit 1)")
        ->check(service::NumberAbove(0.0))
        ->capture_default_str();
    app.add_option("--summary", summary_path, "write the per-topic counts as YAML here");
    app.add_flag("--no-progress", no_progress, "no progress bar even on a terminal");
    app.add_flag("--restamp", config.restamp,
                 "move every stamp so the first sample is stamped with the wall clock at start "
                 "(latency measurements; the recorded spacing is kept)");
    app.footer(
        "Config YAML (--config, every field optional): speed, max_speed, start_s, end_s,\n"
        "loops, wait_subscribers, wait_timeout_s, settle_s, ack_timeout_s,\n"
        "read.imu_join_tolerance_us, read.max_issues_kept.\n"
        "Flags override it. Corrupt rows are reported with file:line and skipped; the rest is\n"
        "replayed. Exit 0 when something was replayed to a subscriber, 1 when the recording\n"
        "cannot be opened, the subscribers did not match in time or no topic ever had a\n"
        "subscriber, 3 when the window holds no sample or a sample was refused.");
  };

  const auto run = [&](const service::ServiceContext& ctx) -> int {
    config::ConfigReader reader = ctx.OpenConfig();
    reader.Number("speed", &config.speed);
    reader.Bool("max_speed", &config.max_speed);
    reader.Number("start_s", &config.start_s);
    reader.Number("end_s", &config.end_s);
    reader.Integer("loops", &config.loops);
    reader.Integer("wait_subscribers", &config.wait_subscribers);
    reader.Number("wait_timeout_s", &config.wait_timeout_s);
    reader.Number("settle_s", &config.settle_s);
    reader.Number("ack_timeout_s", &config.ack_timeout_s);
    reader.Integer("read.imu_join_tolerance_us", &read.imu_join_tolerance_us);
    int64_t max_issues = static_cast<int64_t>(read.max_issues_kept);
    if (reader.Integer("read.max_issues_kept", &max_issues)) {
      if (max_issues < 0) reader.Fail("read.max_issues_kept", "must be >= 0");
      read.max_issues_kept = static_cast<std::size_t>(max_issues);
    }
    reader.Finish();
    if (speed != 0.0) config.speed = speed;
    if (max_speed) config.max_speed = true;
    if (start_s >= 0.0) config.start_s = start_s;
    if (end_s >= 0.0) config.end_s = end_s;
    if (loop) config.loops = 0;
    if (loops >= 0) config.loops = loops;
    if (wait_subscribers >= 0) config.wait_subscribers = wait_subscribers;
    if (wait_timeout_s > 0.0) config.wait_timeout_s = wait_timeout_s;
    std::string why;
    if (!config.IsValid(&why)) throw config::ConfigError(reader.name() + ": " + why);
    if (!read.IsValid(&why)) throw config::ConfigError(reader.name() + ": read." + why);

    replay::Recording recording;
    if (!bag.empty()) {
      recording = replay::LoadBagRecording(bag, topics);
    } else {
      if (!topics.empty()) throw std::invalid_argument("--topics needs --bag");
      recording = replay::LoadMyoRecording(myo, read);
    }
    // Corrupt rows: reported with file and line, the rest is replayed.
    if (!recording.report.issues.empty() || !recording.report.notes.empty() ||
        recording.report.issues_dropped > 0)
      std::cerr << "tonus-replay: " << recording.source << ": " << recording.report.Summary();
    if (recording.entries().empty())
      throw std::runtime_error(recording.source + ": no sample could be read");

    dds::EndpointOptions endpoint = ctx.Endpoint<msg::EmgSample>();
    if (config.max_speed && endpoint.profile != dds::kProfileReplayLossless) {
      // As fast as possible needs the reliable keep-all path (spec §3). A reliable writer also
      // matches the best-effort live readers, but those may drop: say so.
      endpoint.profile = dds::kProfileReplayLossless;
      spdlog::warn(
          "--max-speed: publishing on tonus_replay_lossless; subscribers must run with "
          "--lossless too, or they may drop samples");
    }
    auto transport = ctx.MakeTransport();
    replay::ReplayNode node(config, recording, *transport, endpoint);
    node.set_progress(!no_progress && isatty(STDERR_FILENO) != 0);
    spdlog::info("replaying {}: {} samples per loop on {} topic(s), {} s window, {}",
                 recording.source, node.plan().size(), recording.streams.size(),
                 static_cast<double>(node.plan().period_ns()) * 1e-9,
                 config.max_speed ? "max speed" : "speed " + std::to_string(config.speed));
    const int code = node.Run(ctx.shutdown());
    const replay::ReplaySummary summary = node.summary();
    uint64_t failed = 0;
    for (const auto& t : summary.topics) failed += t.failed;
    // Status topic: inputs = rows played, outputs = samples sent (at exit only).
    ctx.node_counts().Set(summary.sent + failed, summary.sent, summary.skipped, failed);
    std::cout << replay::SummaryToText(summary) << std::flush;
    if (!summary_path.empty())
      core::WriteFileAtomically(summary_path, replay::SummaryToYaml(summary));
    return code;
  };

  return service::RunService(argc, argv, "replay",
                             "replay a recording on the Tonus topics with the recorded stamps",
                             add_flags, run);
}
