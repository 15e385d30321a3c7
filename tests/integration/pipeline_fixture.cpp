#include "pipeline_fixture.hpp"

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <thread>

namespace tonus::testing {

std::vector<std::string> CommonArgs(const PipelineOptions& options) {
  std::vector<std::string> args = {"--domain", std::to_string(options.domain),
                                   "--participant-profile", options.participant_profile,
                                   "--log-level", "info"};
  if (options.lossless) args.push_back("--lossless");
  return args;
}

std::vector<std::string> PipelineRun::ServiceArgs(const std::string& name) const {
  const std::string deploy = std::string(TONUS_SOURCE_DIR) + "/deploy/config/";
  std::vector<std::string> argv = {launch::Bin("tonus-" + name)};
  for (const auto& a : CommonArgs(options_)) argv.push_back(a);
  // calibration.yaml is the calibration itself; the service's own settings have another name.
  const std::string config = deploy + (name == "calibration" ? "calibration_service" : name) + ".yaml";
  if (std::ifstream(config).good()) argv.insert(argv.end(), {"--config", config});
  if (name == "calibration") argv.insert(argv.end(), {"--calibration", deploy + "calibration.yaml"});
  if (name == "damping") argv.insert(argv.end(), {"--table", deploy + "damping_table.yaml"});
  return argv;
}

void PipelineRun::StartService(const std::string& name) {
  for (auto& [n, p] : services_)
    if (n == name && p->Running()) throw std::runtime_error(name + " already running");
  services_.emplace_back(name, std::make_unique<launch::ChildProcess>(
                                   ServiceArgs(name), dir_ + "/" + name + ".log"));
}

PipelineRun::PipelineRun(const std::string& name, const PipelineOptions& options)
    : dir_(launch::MakeTempDir(name)), options_(options) {
  for (const auto& s : options_.services) {
    StartService(s);
    if (s == "calibration") std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  std::vector<std::string> monitor = {launch::Bin("tonus-monitor"), "--output", dir_ + "/monitor"};
  for (const auto& a : CommonArgs(options_)) monitor.push_back(a);
  monitor_ = std::make_unique<launch::ChildProcess>(monitor, dir_ + "/monitor.log");
  if (options_.with_cyclone)
    cyclone_ = std::make_unique<launch::ChildProcess>(
        std::vector<std::string>{std::string(TONUS_SOURCE_DIR_BUILD_TESTS) + "/cyclone_tap",
                                 std::to_string(options_.domain), dir_, "600"},
        dir_ + "/cyclone.log");
  // Discovery of every endpoint before the replay starts (it also waits for subscribers).
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  for (auto& [n, p] : services_)
    if (!p->Running()) throw std::runtime_error("tonus-" + n + " exited at start:\n" + p->Log());
}

PipelineRun::~PipelineRun() {
  if (replay_) replay_->Kill();
  StopSubscribers();
  for (auto& [n, p] : services_) p->Stop(std::chrono::seconds(3));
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
  std::vector<std::string> argv = {launch::Bin("tonus-replay"), "--myo-upper", r + "/upper_arm",
                                   "--myo-forearm", r + "/forearm", "--robot",
                                   r + "/robot_state.csv", "--summary", ReplaySummary()};
  for (const auto& a : CommonArgs(options_)) argv.push_back(a);
  if (options_.replay_speed > 0)
    argv.insert(argv.end(), {"--speed", std::to_string(options_.replay_speed)});
  else
    argv.insert(argv.end(), {"--max-speed", "--wait-subscribers", "1"});
  for (const auto& a : extra_args) argv.push_back(a);
  replay_ = std::make_unique<launch::ChildProcess>(argv, dir_ + "/replay.log");
}

int PipelineRun::WaitReplay(std::chrono::seconds timeout) {
  const auto code = replay_->Wait(timeout);
  if (!code) {
    replay_->Kill();
    return -1;
  }
  return *code;
}

void PipelineRun::StopSubscribers() {
  // Let the chain drain: the monitor has written everything once nothing arrives for a while.
  if (monitor_ && monitor_->Running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    monitor_->Stop(std::chrono::seconds(5));
  }
  if (cyclone_ && cyclone_->Running()) cyclone_->Stop(std::chrono::seconds(5));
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
