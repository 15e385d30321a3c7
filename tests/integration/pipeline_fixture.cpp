#include "pipeline_fixture.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>

#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"

namespace tonus::testing {
namespace {

bool Exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

int g_next_domain_offset = 0;  // each run of a test process gets its own leased domain

}  // namespace

std::size_t Lines(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

std::vector<std::string> CommonArgs(const PipelineOptions& options) {
  std::vector<std::string> args = {"--domain",
                                   std::to_string(options.domain),
                                   "--participant-profile",
                                   options.participant_profile,
                                   "--log-level",
                                   "info"};
  if (options.lossless) args.push_back("--lossless");
  if (!options.secure_dir.empty()) args.insert(args.end(), {"--secure", options.secure_dir});
  if (!options.cell.empty()) args.insert(args.end(), {"--cell", options.cell});
  if (!options.transport.empty()) args.insert(args.end(), {"--transport", options.transport});
  if (!options.discovery_server.empty())
    args.insert(args.end(), {"--discovery-server", options.discovery_server});
  return args;
}

std::vector<std::string> MonitorRowsWithoutArrival(const std::string& csv) {
  std::ifstream in(csv);
  std::vector<std::string> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const std::size_t a = line.find(',');
    const std::size_t b = a == std::string::npos ? a : line.find(',', a + 1);
    const std::size_t c = b == std::string::npos ? b : line.find(',', b + 1);
    rows.push_back(c == std::string::npos ? line : line.substr(0, b) + line.substr(c));
  }
  return rows;
}

std::vector<std::string> InNetns(const std::string& netns, std::vector<std::string> argv) {
  if (netns.empty()) return argv;
  std::string ip = "/usr/sbin/ip";  // iproute2; /sbin/ip on systems without a merged /usr
  for (const char* candidate : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
    if (Exists(candidate)) {
      ip = candidate;
      break;
    }
  argv.insert(argv.begin(), {ip, "netns", "exec", netns});
  return argv;
}

namespace {
std::string NetnsOf(const PipelineOptions& options, const std::string& who) {
  const auto it = options.netns.find(who);
  return it == options.netns.end() ? "" : it->second;
}

// Runs `make` on a thread that first enters the network namespace `netns` (ip netns add NAME:
// /var/run/netns/NAME): the sockets Fast DDS opens while creating the participant, and the
// threads it starts then, belong to that namespace.
template <class Make>
void InNetnsThread(const std::string& netns, Make make) {
  std::string error;
  std::thread thread([&] {
    try {
      if (!netns.empty()) {
        const std::string path = "/var/run/netns/" + netns;
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0 || ::setns(fd, CLONE_NEWNET) != 0) {
          if (fd >= 0) ::close(fd);
          throw std::runtime_error("cannot enter network namespace " + path);
        }
        ::close(fd);
      }
      make();
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  thread.join();
  if (!error.empty()) throw std::runtime_error(error);
}
}  // namespace

namespace {
// The services that write --ready-file (deploy/scripts/tonus-pipeline's wired_services).
bool IsWired(const std::string& name) {
  for (const char* w : {"posture", "coactivation", "stiffness", "damping", "retuner", "robotsim"})
    if (name == w) return true;
  return false;
}
}  // namespace

std::vector<std::string> PipelineRun::ServiceArgs(const std::string& name) const {
  const std::string deploy = std::string(TONUS_SOURCE_DIR) + "/deploy/config/";
  std::vector<std::string> argv = {launch::Bin("tonus-" + name)};
  for (const auto& a : CommonArgs(options_)) argv.push_back(a);
  argv = InNetns(NetnsOf(options_, name), argv);
  // calibration.yaml is the calibration itself; the service's own settings have another name.
  const std::string config =
      deploy + (name == "calibration" ? "calibration_service" : name) + ".yaml";
  if (std::ifstream(config).good()) argv.insert(argv.end(), {"--config", config});
  if (name == "calibration")
    argv.insert(argv.end(), {"--calibration", deploy + "calibration.yaml"});
  if (name == "damping") argv.insert(argv.end(), {"--table", deploy + "damping_table.yaml"});
  if (IsWired(name)) argv.insert(argv.end(), {"--ready-file", dir_ + "/" + name + ".ready"});
  if (!options_.mode.empty() &&
      (name == "posture" || name == "stiffness" || name == "damping" || name == "retuner"))
    argv.insert(argv.end(), {"--mode", options_.mode});
  return argv;
}

void PipelineRun::StartService(const std::string& name) {
  for (auto& [n, p] : services_)
    if (n == name && p->Running()) throw std::runtime_error(name + " already running");
  services_.emplace_back(
      name, std::make_unique<launch::ChildProcess>(ServiceArgs(name), dir_ + "/" + name + ".log"));
}

void PipelineRun::WaitForFile(const std::string& path, const std::string& who) {
  // Generous: discovery on a loaded 2-core machine shared with other builds.
  const bool ok = launch::WaitUntil(
      [&] {
        for (auto& [n, p] : services_)
          if (!p->Running()) return true;  // reported below
        return Exists(path);
      },
      std::chrono::seconds(90));
  for (auto& [n, p] : services_)
    if (!p->Running()) throw std::runtime_error("tonus-" + n + " exited at start:\n" + p->Log());
  if (!ok || !Exists(path))
    throw std::runtime_error(who + " did not report matched writers within 90 s:\n" + Logs());
}

PipelineRun::PipelineRun(const std::string& name, const PipelineOptions& options)
    : dir_(launch::MakeTempDir(name)), options_(options) {
  if (options_.domain < 0) options_.domain = dds::TestDomain(g_next_domain_offset++);
  // The test's own status subscriber, before any process: it sees every process' last status.
  dds::DdsConfig dds_config;
  dds_config.domain_id = options_.domain;
  dds_config.profiles_xml = std::string(TONUS_SOURCE_DIR) + "/deploy/qos/tonus_profiles.xml";
  dds_config.participant_profile = options_.participant_profile;
  dds_config.participant_name = "tonus_test_status";
  dds_config.cell = options_.cell;
  // Created before any process, so it creates the host's shared discovery port: with the
  // default 1 s healthy check, Fast DDS would give up the ports of a stalled subscriber.
  if (options_.lossless) dds::MakeLossless(&dds_config);
  if (!options_.secure_dir.empty()) {
    dds_config.security_dir = options_.secure_dir;
    dds_config.security_role = "monitor";  // reads the status topic like the monitor
  }
  if (!options_.transport.empty())
    dds_config.transport = dds::ParseTransportKind(options_.transport);
  dds_config.discovery_server = options_.discovery_server;
  InNetnsThread(options_.status_netns, [&] {
    status_transport_ = std::make_unique<dds::FastDdsTransport>(dds_config);
    dds::EndpointOptions status;
    status.queue_capacity = 8192;
    status_sub_ = status_transport_->CreateSubscriber<msg::ProcessStatus>(status);
  });
  for (const auto& s : options_.services) StartService(s);
  std::vector<std::string> monitor = {launch::Bin("tonus-monitor"), "--output", dir_ + "/monitor",
                                      "--ready-file", dir_ + "/monitor_ready"};
  for (const auto& a : CommonArgs(options_)) monitor.push_back(a);
  monitor = InNetns(NetnsOf(options_, "monitor"), monitor);
  monitor_ = std::make_unique<launch::ChildProcess>(monitor, dir_ + "/monitor.log");
  if (options_.with_cyclone)
    cyclone_ = std::make_unique<launch::ChildProcess>(
        std::vector<std::string>{std::string(TONUS_SOURCE_DIR_BUILD_TESTS) + "/cyclone_tap",
                                 std::to_string(options_.domain), dir_, "600"},
        dir_ + "/cyclone.log");
  // Events, not a guess: every subscriber has matched a writer on each of its topics (the
  // replay then waits for the services' readers itself, --wait-subscribers).
  WaitForFile(dir_ + "/monitor_ready", "tonus-monitor");
  // Lossless: every reader between the services has matched its writer before any data flows
  // (a volatile reader misses what was published before it matched), as tonus-pipeline does.
  if (options_.lossless || options_.wait_wired)
    for (const auto& s : options_.services)
      if (IsWired(s)) WaitForFile(dir_ + "/" + s + ".ready", "tonus-" + s);
  if (cyclone_) WaitForFile(dir_ + "/cyclone_ready", "cyclone_tap");
}

PipelineRun::~PipelineRun() {
  if (!finished_) {
    const std::vector<std::string> bad = Finish();
    for (const auto& b : bad) ADD_FAILURE() << "process did not exit cleanly: " << b;
    if (!bad.empty()) ADD_FAILURE() << Logs();
  }
  const ::testing::UnitTest* unit = ::testing::UnitTest::GetInstance();
  const char* keep = std::getenv("TONUS_KEEP_RUN_DIR");  // 1: keep the logs of a passing run too
  if (unit->Passed() && !::testing::Test::HasFailure() && !(keep && std::string(keep) == "1"))
    launch::RemoveTree(dir_);
  else
    std::fprintf(stderr, "PipelineRun: kept %s for inspection\n", dir_.c_str());
}

launch::ChildProcess* PipelineRun::Service(const std::string& name) {
  launch::ChildProcess* last = nullptr;
  for (auto& [n, p] : services_)
    if (n == name) last = p.get();
  return last;
}

int PipelineRun::Replay(const std::vector<std::string>& extra_args) {
  StartReplay(extra_args);
  return WaitReplay();
}

void PipelineRun::StartReplay(const std::vector<std::string>& extra_args) {
  const std::string& r = options_.recording;
  std::vector<std::string> argv = {launch::Bin("tonus-replay"),
                                   "--myo-upper",
                                   r + "/upper_arm",
                                   "--myo-forearm",
                                   r + "/forearm",
                                   "--robot",
                                   r + "/robot_state.csv",
                                   "--summary",
                                   ReplaySummary(),
                                   "--wait-subscribers",
                                   std::to_string(options_.wait_subscribers),
                                   "--wait-timeout",
                                   "90"};
  for (const auto& a : CommonArgs(options_)) argv.push_back(a);
  if (options_.replay_speed > 0)
    argv.insert(argv.end(), {"--speed", std::to_string(options_.replay_speed)});
  else
    argv.insert(argv.end(), {"--max-speed"});
  for (const auto& a : extra_args) argv.push_back(a);
  argv = InNetns(NetnsOf(options_, "replay"), argv);
  replay_ = std::make_unique<launch::ChildProcess>(argv, dir_ + "/replay.log");
}

int PipelineRun::WaitReplay(std::chrono::seconds timeout) {
  const auto code = replay_->Wait(timeout);
  if (!code) {
    replay_->Kill();
    return -1;
  }
  exit_codes_["replay"] = *code;
  return *code;
}

std::vector<msg::ProcessStatus> PipelineRun::Statuses(bool exiting_only) {
  if (status_sub_)
    status_sub_->Drain([this](const msg::ProcessStatus& s) { statuses_.push_back(s); });
  std::vector<msg::ProcessStatus> out;
  for (const auto& s : statuses_)
    if (!exiting_only || s.exiting) out.push_back(s);
  return out;
}

int PipelineRun::StopSubscribers() {
  // The chain drains after the replay: wait until the monitor's files stop growing (nothing new
  // for 3 s; the lossless replay has already waited for every acknowledgement of its writers).
  if (monitor_ && monitor_->Running()) {
    // Event, not only quiet time: the monitor must also hold at least what each upstream service
    // says (status topic, 1 Hz) it published. A stalled-then-resumed chain can pause for more
    // than 3 s while reliable repairs catch up; stopping the monitor then loses what is in flight.
    const std::vector<std::pair<const char*, const char*>> topics = {
        {"posture", "posture"},
        {"coactivation", "coactivation"},
        {"stiffness", "stiffness"},
        {"impedance", "damping"}};
    std::size_t last = 0;
    int quiet_polls = 0;
    bool caught_up = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!(quiet_polls >= 6 && caught_up) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      // Only processes still running count (a killed service's last status may name samples
      // that never left it; a restarted one reports its own counts under a new pid).
      std::map<std::string, pid_t> running;
      for (auto& [name, p] : services_)
        if (p->Running()) running[name] = p->pid();
      std::map<std::string, uint64_t> published;
      for (const auto& st : Statuses(false)) {
        const auto r = running.find(st.process.Str());
        if (r != running.end() && static_cast<pid_t>(st.pid) == r->second)
          published[st.process.Str()] = st.published;
      }
      std::size_t now = 0;
      caught_up = true;
      // Replay-driven topics only: the retuner's admittance commands are on its own clock and
      // never stop while it runs.
      for (const auto& [csv, service] : topics) {
        const std::size_t lines = Lines(MonitorCsv(csv));  // header + one line per sample
        now += lines;
        const std::size_t rows = lines > 0 ? lines - 1 : 0;
        const auto it = published.find(service);
        // Lossless runs only: at live QoS a subscriber may legitimately miss samples.
        if (options_.lossless && it != published.end() && rows < it->second) caught_up = false;
      }
      quiet_polls = now == last ? quiet_polls + 1 : 0;
      last = now;
    }
    exit_codes_["monitor"] = monitor_->Stop(std::chrono::seconds(10));
  }
  if (cyclone_ && cyclone_->Running())
    exit_codes_["cyclone"] = cyclone_->Stop(std::chrono::seconds(10));
  return exit_codes_.count("monitor") ? exit_codes_["monitor"] : -1;
}

std::vector<std::string> PipelineRun::Finish() {
  finished_ = true;
  std::vector<std::string> bad;
  if (replay_ && replay_->Running()) {
    replay_->Kill();
    bad.push_back("replay: still running at teardown (killed)");
  }
  StopSubscribers();
  // Downstream first, one at a time (never a burst of simultaneous participant removals).
  for (auto it = services_.rbegin(); it != services_.rend(); ++it) {
    auto& [n, p] = *it;
    if (p->killed()) continue;
    const bool was_running = p->Running();
    const int code = p->Stop(std::chrono::seconds(10));
    exit_codes_[n] = code;
    if (code != 0 || !was_running)
      bad.push_back("tonus-" + n + ": exit " + std::to_string(code) +
                    (was_running ? "" : " (had exited before teardown)"));
  }
  for (const char* who : {"monitor", "cyclone"})
    if (exit_codes_.count(who) && exit_codes_[who] != 0)
      bad.push_back(std::string(who) + ": exit " + std::to_string(exit_codes_[who]));
  Statuses(false);  // every last status is in (each process waited for its acknowledgement)
  return bad;
}

std::string PipelineRun::Logs() const {
  std::string all;
  for (const auto& [n, p] : services_) all += "---- " + n + "\n" + p->Log();
  if (monitor_) all += "---- monitor\n" + monitor_->Log();
  if (replay_) all += "---- replay\n" + replay_->Log();
  if (cyclone_) all += "---- cyclone\n" + cyclone_->Log();
  return all.size() > 20000 ? all.substr(all.size() - 20000) : all;
}

}  // namespace tonus::testing
