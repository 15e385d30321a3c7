// tonus bag: rosbag2 bags of the Tonus topics (spec §5; docs/replay.md).
//   tonus bag info DIR [--verify]
//       topics, types, QoS, message counts, start and duration; --verify decodes every payload.
//   tonus bag convert --myo-upper DIR --myo-forearm DIR [--robot FILE] --output BAGDIR
//       [--skip-corrupt]
//       offline conversion of a Myo CSV session into a bag with CDR payloads (the messages
//       tonus-replay publishes for the same CSV set), for ROS 2 tools (ros2 bag info/play).
// Corrupt CSV rows exit 1 naming file, line and field (--skip-corrupt: reported, the rest
// converted). The bag is written beside BAGDIR and moved into place when complete.

#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "recording/bag.hpp"
#include "replay/bag_io.hpp"
#include "replay/recording_source.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

namespace fs = std::filesystem;

struct InfoArgs {
  std::string bag;
  bool verify = false;
};

struct ConvertArgs {
  replay::MyoSources sources;
  std::string output;
  bool skip_corrupt = false;
};

std::string UtcTime(int64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  std::ostringstream out;
  out << std::put_time(&tm, "%Y-%m-%d %H:%M:%S") << "." << std::setw(3) << std::setfill('0')
      << (ns % 1000000000) / 1000000 << " UTC";
  return out.str();
}

std::string QosText(const std::string& qos) {
  if (qos.empty()) return "-";
  const auto profiles = recording::ParseOfferedQos(qos);
  if (profiles.empty()) return "-";
  const auto& q = profiles.front();
  std::ostringstream out;
  out << (q.reliability == recording::QosReliability::kReliable     ? "reliable"
          : q.reliability == recording::QosReliability::kBestEffort ? "best_effort"
                                                                    : "default")
      << ", "
      << (q.history == recording::QosHistory::kKeepAll ? std::string("keep_all")
                                                       : "keep_last " + std::to_string(q.depth));
  if (q.durability == recording::QosDurability::kTransientLocal) out << ", transient_local";
  if (q.deadline_ns > 0 && q.deadline_ns != recording::kQosDurationInfinite)
    out << ", deadline " << q.deadline_ns / 1000000 << " ms";
  return out.str();
}

int RunInfo(const InfoArgs& args) {
  recording::BagReader reader(args.bag);
  const recording::BagMetadata& m = reader.metadata();
  std::cout << "bag:        " << args.bag
            << (reader.metadata_from_yaml() ? "" : "  (no metadata.yaml: rebuilt from storage)")
            << "\n"
            << "storage:    " << m.storage_identifier << ", metadata version " << m.version
            << ", files:";
  for (const auto& f : m.relative_file_paths) std::cout << " " << f;
  std::cout << "\n"
            << "start:      " << m.starting_time_ns << " ns (" << UtcTime(m.starting_time_ns)
            << ")\n"
            << "duration:   " << std::fixed << std::setprecision(3)
            << static_cast<double>(m.duration_ns) * 1e-9 << " s\n"
            << "messages:   " << m.message_count << "\n"
            << "topics:     " << reader.topics().size() << "\n";
  std::size_t name_w = 5, type_w = 4;
  for (const auto& t : reader.topics()) {
    name_w = std::max(name_w, t.topic.name.size());
    type_w = std::max(type_w, t.topic.type.size());
  }
  for (const auto& t : reader.topics())
    std::cout << "  " << std::left << std::setw(static_cast<int>(name_w)) << t.topic.name << "  "
              << std::setw(static_cast<int>(type_w)) << t.topic.type << "  " << std::right
              << std::setw(8) << t.message_count << "  " << t.topic.serialization_format << "  "
              << QosText(t.topic.offered_qos_profiles) << "\n";
  if (!args.verify) return 0;

  // Decode every payload by its topic's type.
  std::map<std::string, replay::MsgType> types;
  std::map<std::string, uint64_t> bad;
  for (const auto& t : reader.topics()) {
    replay::MsgType type;
    if (replay::MsgTypeFromName(t.topic.type, &type)) types[t.topic.name] = type;
  }
  reader.Open();
  recording::BagMessage message;
  uint64_t ordinal = 0, decoded = 0, failed = 0, foreign = 0;
  while (reader.Next(&message)) {
    ++ordinal;
    const auto it = types.find(message.topic);
    if (it == types.end()) {
      ++foreign;
      continue;
    }
    std::string why;
    const bool ok = replay::VisitType(it->second, [&](auto* tag) {
      using Msg = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
      Msg out;
      return dds::Deserialize(message.data.data(), message.data.size(), &out, &why);
    });
    if (ok) {
      ++decoded;
    } else {
      if (failed++ < 20)
        std::cerr << args.bag << ":" << ordinal << ": field '" << message.topic
                  << "': payload does not decode: " << why << "\n";
    }
  }
  std::cout << "verify:     " << decoded << " decoded, " << failed << " undecodable, " << foreign
            << " of non-Tonus types\n";
  return failed == 0 ? 0 : 1;
}

int RunConvert(const ConvertArgs& args) {
  recording::ReadOptions options;
  options.strict = !args.skip_corrupt;
  const replay::Recording rec = replay::LoadMyoRecording(args.sources, options);
  if (!rec.report.issues.empty() || rec.report.issues_dropped > 0 || !rec.report.notes.empty())
    std::cerr << "tonus bag convert: " << rec.source << ": " << rec.report.Summary();
  if (rec.entries().empty()) throw std::runtime_error(rec.source + ": no sample could be read");

  const fs::path output = fs::path(args.output).lexically_normal();
  if (fs::exists(output) && !(fs::is_directory(output) && fs::is_empty(output)))
    throw std::invalid_argument("--output " + args.output +
                                " exists and is not an empty directory");
  fs::path partial = output;
  partial += ".partial-" + std::to_string(::getpid());
  fs::remove_all(partial);
  recording::BagWriterOptions writer_options;
  writer_options.bag_name = output.filename().string();  // <bag>/<bag>_0.db3, as ros2 bag
  std::vector<uint64_t> counts;
  try {
    recording::BagWriter writer(partial.string(), writer_options);
    counts = replay::WriteRecordingToBag(rec, &writer);
    writer.Close();
    if (fs::exists(output)) fs::remove(output);  // empty directory
    fs::rename(partial, output);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw;
  }
  uint64_t total = 0;
  for (std::size_t s = 0; s < rec.streams.size(); ++s) {
    std::cout << "bag convert: " << recording::RosTopicName(rec.streams[s].topic) << "  "
              << counts[s] << " messages, " << rec.streams[s].skipped << " corrupt rows skipped\n";
    total += counts[s];
  }
  std::cout << "bag convert: " << total << " messages -> " << output.string() << "\n";
  return 0;
}

CommandRunner Setup(CLI::App* app) {
  app->require_subcommand(1);
  auto info = std::make_shared<InfoArgs>();
  auto convert = std::make_shared<ConvertArgs>();
  CLI::App* info_app = app->add_subcommand("info", "topics, types, counts and duration of a bag");
  info_app->add_option("bag", info->bag, "bag directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  info_app->add_flag("--verify", info->verify,
                     "decode every payload by its topic's type (exit 1 if one fails)");
  CLI::App* conv = app->add_subcommand(
      "convert", "Myo CSV session -> rosbag2 bag with CDR payloads (for ROS 2 tools)");
  conv->add_option("--myo-upper", convert->sources.upper_dir,
                   "Myo CSV set of the upper-arm armband (armband 0)")
      ->check(CLI::ExistingDirectory);
  conv->add_option("--myo-forearm", convert->sources.forearm_dir,
                   "Myo CSV set of the forearm armband (armband 1)")
      ->check(CLI::ExistingDirectory);
  conv->add_option("--robot", convert->sources.robot_csv, "robot-state CSV")
      ->check(CLI::ExistingFile);
  conv->add_option("--output", convert->output,
                   "bag directory to create (must not exist or be empty)")
      ->required();
  conv->add_flag("--skip-corrupt", convert->skip_corrupt,
                 "skip corrupt rows (reported with file:line) instead of failing");
  return [info_app, conv, info, convert]() -> int {
    if (info_app->parsed()) return RunInfo(*info);
    if (conv->parsed()) return RunConvert(*convert);
    return 2;
  };
}

const bool kRegistered =
    RegisterCommand("bag", "rosbag2 bags: info, convert (Myo CSV -> bag)", Setup);

}  // namespace
}  // namespace tonus::cli
