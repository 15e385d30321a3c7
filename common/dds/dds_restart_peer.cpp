// Test peer for restarts on one host (run_restarted_reader.sh, run_simultaneous_start.sh):
//   --role calibration  publishes one transient-local Calibration (tonus_calibration), then
//                       stays, silent, until SIGTERM (like tonus-calibration)
//   --role stream       publishes StiffnessSample(0, 1, ...) every --period-ms until SIGTERM
//   --role listen       reads both; passes (exit 0) once it has the calibration, equal to what
//                       was published, and --count stream samples in a row, each equal to
//                       StiffnessSample(its index); --then stay: then waits for SIGKILL/SIGTERM
//   --role crowd        one of --peers processes started together: publishes a transient-local
//                       ProcessStatus with its pid and passes once it has the status of the
//                       --peers - 1 others, then waits for SIGTERM
// Every role prints "<role>: participant id N" first. Exit code 0 = pass; stderr says what failed.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <set>
#include <thread>

#include "dds/fastdds_transport.hpp"
#include "dds/test_messages.hpp"

using namespace tonus;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

msg::Calibration CalibrationSample() {
  msg::Calibration c;
  c.stamp_ns = c.source_stamp_ns = 1700000000000000000LL;
  c.upper_arm_length = 0.31;
  c.forearm_length = 0.27;
  c.hand_length = 0.08;
  for (int i = 0; i < 49; ++i) c.kbar_j[i] = 10.0 * i + 0.5;
  c.version = 7;
  c.label.Set("dds_restart_peer");
  return c;
}

struct Args {
  std::string role, then = "exit";
  int count = 100, peers = 6;
  double period_ms = 10.0, timeout_s = 30.0;
};

bool TimedOut(Clock::time_point deadline) { return Clock::now() > deadline; }

void WaitForStop(dds::Transport& t, Clock::time_point deadline) {
  while (!g_stop.load() && !TimedOut(deadline)) t.activity().WaitFor(std::chrono::milliseconds(50));
}

int RunCalibration(dds::Transport& t, Clock::time_point deadline) {
  auto pub = t.CreatePublisher<msg::Calibration>({});
  if (!pub->Publish(CalibrationSample())) {
    std::fprintf(stderr, "calibration: Publish failed\n");
    return 3;
  }
  std::printf("calibration: published version %u\n", CalibrationSample().version);
  std::fflush(stdout);
  WaitForStop(t, deadline);
  return 0;
}

int RunStream(dds::Transport& t, const Args& a, Clock::time_point deadline) {
  auto pub = t.CreatePublisher<msg::ArmStiffness>({});
  std::printf("stream: writing every %.1f ms\n", a.period_ms);
  std::fflush(stdout);
  int i = 0;
  for (; !g_stop.load() && !TimedOut(deadline); ++i) {
    pub->Publish(dds::testing_msgs::StiffnessSample(i));  // no reader is fine (like a service)
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(a.period_ms));
  }
  std::printf("stream: wrote %d\n", i);
  return 0;
}

int RunListen(dds::Transport& t, const Args& a, Clock::time_point deadline) {
  auto calibration = t.CreateSubscriber<msg::Calibration>({});
  auto stream = t.CreateSubscriber<msg::ArmStiffness>({});
  int calibrations = 0, wrong = 0, in_row = 0, next = -1, received = 0;
  std::printf("listen: ready\n");
  std::fflush(stdout);
  auto passed = [&] { return calibrations > 0 && wrong == 0 && in_row >= a.count; };
  while (!passed() && !g_stop.load() && !TimedOut(deadline)) {
    t.activity().WaitFor(std::chrono::milliseconds(50));
    calibration->Drain([&](const msg::Calibration& c) {
      ++calibrations;
      if (!(c == CalibrationSample())) {
        ++wrong;
        std::fprintf(stderr, "listen: calibration differs (version %u)\n", c.version);
      }
    });
    stream->Drain([&](const msg::ArmStiffness& m) {
      ++received;
      const int index = static_cast<int>(m.stamp_ns / 1000000LL) - 1;  // StiffnessSample(i)
      if (!(m == dds::testing_msgs::StiffnessSample(index))) {
        ++wrong;
        std::fprintf(stderr, "listen: stream sample %d differs\n", index);
      }
      in_row = index == next ? in_row + 1 : 1;  // a hole restarts the run
      next = index + 1;
    });
  }
  std::printf("listen: calibrations %d, stream samples %d (last %d in a row), wrong %d\n",
              calibrations, received, in_row, wrong);
  std::fflush(stdout);
  if (!passed()) {
    std::fprintf(stderr, "listen: %s\n",
                 calibrations == 0 ? "never got the transient-local calibration"
                 : wrong > 0       ? "wrong values"
                                   : "too few stream samples in a row");
    return 1;
  }
  std::printf("listen: passed\n");
  std::fflush(stdout);
  if (a.then == "stay") WaitForStop(t, deadline);
  return 0;
}

int RunCrowd(dds::Transport& t, const Args& a, Clock::time_point deadline) {
  dds::EndpointOptions eo;
  eo.queue_capacity = 256;
  auto sub = t.CreateSubscriber<msg::ProcessStatus>(eo);
  auto pub = t.CreatePublisher<msg::ProcessStatus>({});
  msg::ProcessStatus mine;
  mine.process.Set("crowd");
  mine.pid = static_cast<uint32_t>(::getpid());
  pub->Publish(mine);
  std::set<uint32_t> others;
  while (static_cast<int>(others.size()) < a.peers - 1 && !g_stop.load() && !TimedOut(deadline)) {
    t.activity().WaitFor(std::chrono::milliseconds(50));
    sub->Drain([&](const msg::ProcessStatus& s) {
      if (s.pid != mine.pid && s.process.Str() == "crowd") others.insert(s.pid);
    });
  }
  std::printf("crowd: heard %zu of %d others\n", others.size(), a.peers - 1);
  if (static_cast<int>(others.size()) < a.peers - 1) return 1;
  std::printf("crowd: passed\n");
  std::fflush(stdout);
  WaitForStop(t, deadline);  // the late ones still need this one's status
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tonus_dds restart test peer (one host, shared memory)"};
  Args a;
  dds::DdsConfig config;
  app.add_option("--role", a.role, "calibration, stream, listen or crowd")
      ->required()
      ->check(CLI::IsMember({"calibration", "stream", "listen", "crowd"}));
  app.add_option("--domain", config.domain_id, "DDS domain id")->required();
  app.add_option("--profiles", config.profiles_xml, "QoS profiles XML")->required();
  app.add_option("--count", a.count, "listen: stream samples in a row to pass")
      ->check(CLI::PositiveNumber);
  app.add_option("--peers", a.peers, "crowd: processes started together")->check(CLI::Range(2, 64));
  app.add_option("--period-ms", a.period_ms, "stream: ms between samples")
      ->check(CLI::PositiveNumber);
  app.add_option("--then", a.then, "listen, once passed: exit, or stay until a signal")
      ->check(CLI::IsMember({"exit", "stay"}));
  app.add_option("--timeout-s", a.timeout_s, "give up (or stop) after this long, s");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  config.participant_name = "tonus_restart_" + a.role;
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(a.timeout_s));
  try {
    dds::FastDdsTransport t(config);
    std::printf("%s: participant id %d: %s\n", a.role.c_str(), t.participant_id(),
                t.participant_id_note().c_str());
    std::fflush(stdout);
    if (a.role == "calibration") return RunCalibration(t, deadline);
    if (a.role == "stream") return RunStream(t, a, deadline);
    if (a.role == "listen") return RunListen(t, a, deadline);
    return RunCrowd(t, a, deadline);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", a.role.c_str(), e.what());
    return 4;
  }
}
