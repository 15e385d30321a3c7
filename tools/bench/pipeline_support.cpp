#include "tools/bench/pipeline_support.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/layout.hpp"

namespace tonus::bench {

std::string ShippedBin(const std::string& name) { return core::Shipped().bin_dir + "/" + name; }

std::string BundledRecording() { return core::Shipped().recordings_dir + "/session-p5p7"; }

const std::vector<std::string>& Pipeline::Names() {
  static const std::vector<std::string> names = {"calibration", "posture", "coactivation",
                                                 "stiffness",   "damping", "retuner"};
  return names;
}

namespace {
bool Exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}
}  // namespace

namespace {
bool HasMode(const std::string& name) {
  return name == "posture" || name == "stiffness" || name == "damping" || name == "retuner";
}
}  // namespace

Pipeline::Pipeline(const PipelineArgs& args, bool lossless, const std::string& dir,
                   const std::string& mode) {
  const std::string config_dir = core::Shipped().config_dir;
  std::vector<std::string> ready_files;
  for (const std::string& name : Names()) {
    std::vector<std::string> argv = {ShippedBin("tonus-" + name),
                                     "--domain",
                                     std::to_string(args.domain),
                                     "--participant-profile",
                                     args.participant_profile,
                                     "--log-level",
                                     "warn"};
    // calibration.yaml is the calibration itself; the service's settings have another name.
    const std::string config =
        config_dir + "/" + (name == "calibration" ? "calibration_service" : name) + ".yaml";
    if (std::ifstream(config).good()) argv.insert(argv.end(), {"--config", config});
    if (name == "calibration")
      argv.insert(argv.end(), {"--calibration", config_dir + "/calibration.yaml"});
    if (name == "damping") argv.insert(argv.end(), {"--table", config_dir + "/damping_table.yaml"});
    if (lossless) argv.push_back("--lossless");
    if (!mode.empty() && HasMode(name)) argv.insert(argv.end(), {"--mode", mode});
    if (!args.cell.empty()) argv.insert(argv.end(), {"--cell", args.cell});
    // One directory holds several runs' files: each run's names carry its kind (and cell).
    const std::string run_name = (args.cell.empty() ? "" : args.cell + "_") + name +
                                 (lossless ? "_lossless" : "") + (mode.empty() ? "" : "_" + mode);
    // The calibration has no pipeline reader; the others are wired before data flows.
    if (name != "calibration") {
      ready_files.push_back(dir + "/" + run_name + ".ready");
      std::remove(ready_files.back().c_str());
      argv.insert(argv.end(), {"--ready-file", ready_files.back()});
    }
    processes_.emplace_back(
        name, std::make_unique<launch::ChildProcess>(argv, dir + "/" + run_name + ".log"));
    if (name == "calibration") std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  const auto check_running = [this] {
    for (auto& [name, p] : processes_)
      if (!p->Running())
        throw std::runtime_error(p->CommandLine() + " exited at start:\n" + p->Log());
  };
  {
    launch::WaitUntil(
        [&] {
          for (auto& [name, p] : processes_)
            if (!p->Running()) return true;  // reported below
          for (const auto& f : ready_files)
            if (!Exists(f)) return false;
          return true;
        },
        std::chrono::seconds(90));
    check_running();
    std::string waiting;
    for (const auto& f : ready_files)
      if (!Exists(f)) waiting += " " + f;
    if (!waiting.empty())
      throw std::runtime_error("services not wired within 90 s (no ready file):" + waiting);
  }
  check_running();
}

Pipeline::~Pipeline() {
  // Downstream first, one at a time (docs/dds.md, "Shutdown abort").
  for (auto it = processes_.rbegin(); it != processes_.rend(); ++it)
    if (it->second->Running()) it->second->Stop(std::chrono::seconds(3));
}

int Pipeline::Stop(const std::string& name) {
  for (auto& [n, p] : processes_)
    if (n == name) return p->Stop(std::chrono::seconds(10));
  throw std::invalid_argument("no service '" + name + "' in the benchmark's pipeline");
}

pid_t Pipeline::Pid(const std::string& name) {
  for (auto& [n, p] : processes_)
    if (n == name) return p->Running() ? p->pid() : -1;
  return -1;
}

ProcStats ReadProcStats(pid_t pid) {
  ProcStats s;
  if (pid <= 0) return s;
  const std::string dir = "/proc/" + std::to_string(pid);
  std::ifstream stat(dir + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return s;
  // Fields after the command (in parentheses, which may hold spaces): utime and stime are the
  // 14th and 15th fields of the line, in clock ticks (man 5 proc).
  const std::size_t close = line.rfind(')');
  if (close == std::string::npos) return s;
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  double ticks = 0.0;
  for (int i = 3; i <= 15 && rest >> field; ++i)
    if (i >= 14) ticks += std::stod(field);
  s.cpu_s = ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
  std::ifstream status(dir + "/status");
  while (std::getline(status, line)) {
    const auto kb = [&line](const char* key, double* out) {
      const std::string k(key);
      if (line.compare(0, k.size(), k) == 0) *out = std::stod(line.substr(k.size())) / 1024.0;
    };
    kb("VmRSS:", &s.rss_mb);
    kb("VmHWM:", &s.peak_mb);
  }
  s.ok = true;
  return s;
}

double CpuSeconds(pid_t pid) {
  const ProcStats s = ReadProcStats(pid);
  return s.ok ? s.cpu_s : -1.0;
}

std::vector<std::string> ReplayArgs(const PipelineArgs& args) {
  std::vector<std::string> argv = {ShippedBin("tonus-replay"),
                                   "--domain",
                                   std::to_string(args.domain),
                                   "--participant-profile",
                                   args.participant_profile,
                                   "--myo-upper",
                                   args.recording + "/upper_arm",
                                   "--myo-forearm",
                                   args.recording + "/forearm",
                                   "--robot",
                                   args.recording + "/robot_state.csv",
                                   "--log-level",
                                   "warn"};
  if (!args.cell.empty()) argv.insert(argv.end(), {"--cell", args.cell});
  return argv;
}

dds::DdsConfig BenchDdsConfig(const PipelineArgs& args) {
  dds::DdsConfig config;
  config.domain_id = args.domain;
  config.profiles_xml = core::Shipped().profiles_xml;
  config.participant_profile = args.participant_profile;
  config.participant_name = "tonus_bench";
  config.cell = args.cell;
  return config;
}

void AddPipelineOptions(CLI::App* app, PipelineArgs* args) {
  // The services' rule (dds::CheckDomainIdText): an explicit -1 is an error, not "unset".
  app->add_option("--domain", args->domain,
                  "private DDS domain id 0..232 (default: TONUS_DOMAIN_ID, else a free leased id)")
      ->check(
          CLI::Validator([](std::string& text) { return dds::CheckDomainIdText(text); }, "0..232"));
  app->add_option("--recording", args->recording, "Myo CSV session directory")
      ->capture_default_str();
  app->add_option("--participant-profile", args->participant_profile,
                  "transport: tonus_participant_shm or tonus_participant_udp_localhost")
      ->capture_default_str();
}

int ResolveDomain(int requested, dds::DomainLease* lease) {
  if (requested >= 0) return requested;
  const char* env = std::getenv("TONUS_DOMAIN_ID");
  if (env != nullptr && *env != '\0') return std::atoi(env);
  *lease = dds::DomainLease::Acquire(1);
  return lease->base();
}

}  // namespace tonus::bench
