// Multi-process test on real Fast DDS (a leased domain, shared memory): tonus-retuner runs as its
// own process; a helper process publishes arm/impedance. Adaptive once estimates flow; the helper
// is SIGKILLed -> fallback within the configured deadline (tonus_estimate deadline 200 ms; the
// retuner's own stale_deadline_s is 100 ms); a new helper -> adaptive again; SIGTERM -> exit 0.

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "dds/config.hpp"
#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"

extern char** environ;

namespace {

const int kDomain = tonus::dds::TestDomain(0);  // leased for this process alone
const std::string kBin = TONUS_BIN_DIR;
const std::string kProfiles = std::string(TONUS_SOURCE_DIR) + "/deploy/qos/tonus_profiles.xml";

pid_t Spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
}

int WaitExit(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

using Clock = std::chrono::steady_clock;

// Kills and reaps a child when the test ends early (an ASSERT), so none outlives the test.
struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      int status = 0;
      waitpid(pid, &status, 0);
    }
  }
};

// Waits until a command with the given mode arrives; returns it and the arrival time.
bool WaitForMode(tonus::dds::Subscriber<tonus::msg::AdmittanceCommand>& sub, uint8_t mode,
                 double timeout_s, tonus::msg::AdmittanceCommand* out, Clock::time_point* when) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    tonus::msg::AdmittanceCommand c;
    while (sub.Take(&c)) {
      if (c.mode == mode) {
        *out = c;
        *when = Clock::now();
        return true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

TEST(RetunerDds, FallbackWhenTheEstimatorDiesAndAdaptiveWhenItReturns) {
  tonus::dds::DdsConfig config;
  config.domain_id = kDomain;
  config.profiles_xml = kProfiles;
  config.participant_name = "retuner_dds_test";
  tonus::dds::FastDdsTransport transport(config);
  auto sub = transport.CreateSubscriber<tonus::msg::AdmittanceCommand>();

  const std::vector<std::string> common = {"--domain", std::to_string(kDomain), "--profiles",
                                           kProfiles,  "--log-level",           "info"};
  std::vector<std::string> retuner_args = {kBin + "/tonus-retuner"};
  retuner_args.insert(retuner_args.end(), common.begin(), common.end());
  std::vector<std::string> pub_args = {kBin + "/../tests/retuner_test_impedance_pub"};
  pub_args.insert(pub_args.end(), common.begin(), common.end());

  Child retuner{Spawn(retuner_args)};
  ASSERT_GT(retuner.pid, 0);
  Child pub{Spawn(pub_args)};
  ASSERT_GT(pub.pid, 0);

  tonus::msg::AdmittanceCommand c;
  Clock::time_point t_adaptive, t_fallback;
  ASSERT_TRUE(WaitForMode(*sub, 0, 8.0, &c, &t_adaptive)) << "never adaptive";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // steady adaptive operation

  // Kill the estimator: fallback within the deadline.
  const auto t_kill = Clock::now();
  kill(pub.pid, SIGKILL);
  WaitExit(pub.pid, 2.0);
  pub.pid = -1;
  // Commands already queued from before the kill are adaptive; the first fallback one counts.
  ASSERT_TRUE(WaitForMode(*sub, 1, 3.0, &c, &t_fallback)) << "no fallback after the kill";
  const double latency_s = std::chrono::duration<double>(t_fallback - t_kill).count();
  std::printf("fallback %.0f ms after SIGKILL of the estimator, reason '%s'\n", 1e3 * latency_s,
              c.reason.Str().c_str());
  // Configured: tonus_estimate deadline 200 ms (stale_deadline_s 100 ms acts first). Slack for
  // a loaded 2-core machine: one more deadline period.
  EXPECT_LT(latency_s, 0.2 + 0.2);
  const std::string reason = c.reason.Str();
  EXPECT_TRUE(reason.find("stale") != std::string::npos ||
              reason.find("deadline_missed") != std::string::npos ||
              reason.find("publisher_lost") != std::string::npos)
      << reason;

  // Restart the estimator: adaptive again after the resume hold.
  pub.pid = Spawn(pub_args);
  ASSERT_GT(pub.pid, 0);
  const auto t_restart = Clock::now();
  ASSERT_TRUE(WaitForMode(*sub, 0, 8.0, &c, &t_adaptive)) << "not adaptive after the restart";
  std::printf("adaptive again %.0f ms after the restart\n",
              1e3 * std::chrono::duration<double>(t_adaptive - t_restart).count());
  EXPECT_EQ(c.reason.Str().rfind("adaptive", 0), 0u) << c.reason.Str();

  kill(pub.pid, SIGTERM);
  EXPECT_EQ(WaitExit(pub.pid, 5.0), 0);
  pub.pid = -1;
  kill(retuner.pid, SIGTERM);
  EXPECT_EQ(WaitExit(retuner.pid, 5.0), 0);
  retuner.pid = -1;
}

}  // namespace
