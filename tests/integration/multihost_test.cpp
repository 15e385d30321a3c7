// Three hosts (issue 9 §3): network namespaces "wearable" (replay, posture, coactivation),
// "estimation" (calibration, stiffness, damping and the Fast DDS Discovery Server) and "robot"
// (retuner, monitor), each joined by a veth link to a middle namespace that routes between them.
// UDP only, discovery through the server (every process a client: no multicast crosses the
// router). The estimates that arrive at the monitor on the robot host equal, row for row, those
// of a single-host run of the same recording. Then with the links impaired by tonus-linkimpair
// in the middle namespace (5 ms each way, 1 % seeded loss): the reliable topics lose nothing, a
// best-effort stream's losses are counted, and the retuner's reported margin reflects the 5 ms
// it measures on robot/state. Skips only without the privilege to create network namespaces.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <thread>

#include "core/csv.hpp"
#include "dds/domain_lease.hpp"
#include "pipeline_fixture.hpp"
#include "recording/myo_csv.hpp"
#include "recording/robot_state_csv.hpp"

namespace tonus::testing {
namespace {

constexpr char kPrefix[] = "tonusmh";          // namespaces: tonusmh<pid><role>
constexpr char kServerIp[] = "10.91.2.2";      // the estimation host
constexpr char kServer[] = "10.91.2.2:11811";  // where the discovery server listens
constexpr char kDiscoveryServer[] = "/usr/bin/fast-discovery-server";  // Debian fastdds-tools

int Sh(const std::string& command) {
  const int rc = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

void MustSh(const std::string& command) {
  if (Sh(command) != 0) throw std::runtime_error("multihost: '" + command + "' failed");
}

// Namespaces left by a run of this test that was killed (its pid is gone): removed first.
void RemoveStaleNamespaces() {
  FILE* p = ::popen("ip netns list 2>/dev/null", "r");
  if (p == nullptr) return;
  char line[256];
  std::vector<std::string> stale;
  const std::regex name(std::string("^") + kPrefix + "([0-9]+)[a-z]+");
  while (std::fgets(line, sizeof line, p) != nullptr) {
    std::cmatch m;
    if (std::regex_search(line, m, name) && ::kill(std::stoi(m[1].str()), 0) != 0)
      stale.push_back(m[0].str());
  }
  ::pclose(p);
  for (const auto& n : stale) Sh("ip netns del " + n);
}

// Why this process cannot create network namespaces ("" when it can).
std::string NamespacePrivilegeProblem() {
  const std::string probe = kPrefix + std::to_string(::getpid()) + "probe";
  const std::string cmd = "ip netns add " + probe + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[256];
  while (p != nullptr && std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int rc = p == nullptr ? -1 : ::pclose(p);
  if (rc == 0) {
    Sh("ip netns del " + probe);
    return "";
  }
  return "`ip netns add` failed (" + (out.empty() ? std::string("no ip command?") : out) + ")";
}

// The three hosts and the router between them; removed in the destructor, whatever happened.
class Hosts {
 public:
  Hosts() : base_(kPrefix + std::to_string(::getpid())) {
    try {
      for (const char* role : {"m", "w", "e", "r"}) {
        MustSh("ip netns add " + Ns(role));
        created_.push_back(Ns(role));
      }
      // One /24 per host link: 10.91.<i>.1 on the router, 10.91.<i>.2 on the host.
      int i = 1;
      for (const char* role : {"w", "e", "r"}) {
        const std::string v = "v" + std::to_string(i), net = "10.91." + std::to_string(i);
        MustSh("ip link add " + v + " netns " + Ns("m") + " type veth peer name eth0 netns " +
               Ns(role));
        MustSh("ip -n " + Ns("m") + " addr add " + net + ".1/24 dev " + v);
        MustSh("ip -n " + Ns("m") + " link set " + v + " up");
        MustSh("ip -n " + Ns(role) + " addr add " + net + ".2/24 dev eth0");
        MustSh("ip -n " + Ns(role) + " link set eth0 up");
        MustSh("ip -n " + Ns(role) + " link set lo up");
        MustSh("ip -n " + Ns(role) + " route add default via " + net + ".1");
        ++i;
      }
      MustSh("ip netns exec " + Ns("m") + " sysctl -qw net.ipv4.ip_forward=1");
    } catch (...) {
      Remove();
      throw;
    }
  }
  ~Hosts() { Remove(); }
  std::string Ns(const char* role) const { return base_ + role; }

  // From now on every packet the router receives from a host link goes through the TUN device
  // imp0 and tonus-linkimpair (which writes it back: it then leaves by the normal routes).
  void Impair(double delay_ms, double loss, uint64_t seed, const std::string& dir) {
    const std::string m = "ip -n " + Ns("m") + " ";
    MustSh(m + "tuntap add dev imp0 mode tun");
    MustSh(m + "link set imp0 up");
    // A packet written back comes in on imp0 from a host address routed via a veth: not spoofed.
    MustSh("ip netns exec " + Ns("m") +
           " sysctl -qw net.ipv4.conf.all.rp_filter=0 net.ipv4.conf.imp0.rp_filter=0");
    for (const char* v : {"v1", "v2", "v3"}) MustSh(m + "rule add iif " + v + " lookup 100");
    MustSh(m + "route add default dev imp0 table 100");
    stats_ = dir + "/linkimpair.yaml";
    relay_ = std::make_unique<launch::ChildProcess>(
        InNetns(Ns("m"), {launch::Bin("tonus-linkimpair"), "--tun", "imp0", "--delay-ms",
                          std::to_string(delay_ms), "--loss", std::to_string(loss), "--seed",
                          std::to_string(seed), "--ready-file", dir + "/linkimpair.ready",
                          "--stats", stats_}),
        dir + "/linkimpair.log");
    if (!launch::WaitUntil([&] { return std::ifstream(dir + "/linkimpair.ready").good(); },
                           std::chrono::seconds(10)))
      throw std::runtime_error("tonus-linkimpair did not attach:\n" + relay_->Log());
  }
  // Stops the relay and returns its counts (received, dropped, forwarded).
  YAML::Node StopRelay() {
    if (!relay_) return YAML::Node();
    const int code = relay_->Stop(std::chrono::seconds(5));
    if (code != 0) ADD_FAILURE() << "tonus-linkimpair exit " << code << "\n" << relay_->Log();
    relay_.reset();
    return YAML::LoadFile(stats_);
  }

 private:
  void Remove() {
    relay_.reset();  // SIGKILL if still running
    for (auto it = created_.rbegin(); it != created_.rend(); ++it) Sh("ip netns del " + *it);
    created_.clear();
  }
  std::string base_;
  std::vector<std::string> created_;
  std::unique_ptr<launch::ChildProcess> relay_;
  std::string stats_;
};

// The Fast DDS Discovery Server on the estimation host (server id 0: the GUID prefix every
// client derives from --discovery-server's default id).
std::unique_ptr<launch::ChildProcess> StartDiscoveryServer(const Hosts& hosts,
                                                           const std::string& log) {
  return std::make_unique<launch::ChildProcess>(
      InNetns(hosts.Ns("e"), {kDiscoveryServer, "-i", "0", "-l", kServerIp, "-p", "11811"}), log);
}

// fast-discovery-server shuts down cleanly (exit 0) on SIGINT; SIGTERM kills it.
int StopDiscoveryServer(launch::ChildProcess* server) {
  server->Signal(SIGINT);
  const auto code = server->Wait(std::chrono::seconds(10));
  if (code) return *code;
  server->Kill();
  return -1;
}

PipelineOptions ThreeHostOptions(const Hosts& hosts) {
  PipelineOptions o;
  o.transport = "udp";
  o.discovery_server = kServer;
  for (const char* s : {"replay", "posture", "coactivation"}) o.netns[s] = hosts.Ns("w");
  for (const char* s : {"calibration", "stiffness", "damping"}) o.netns[s] = hosts.Ns("e");
  for (const char* s : {"retuner", "monitor"}) o.netns[s] = hosts.Ns("r");
  o.status_netns = hosts.Ns("r");
  return o;
}

// A monitor CSV without the arrival time (column 3, this run's clock), rows sorted: what the
// install test compares.
std::vector<std::string> Estimates(const std::string& csv) {
  std::vector<std::string> rows = MonitorRowsWithoutArrival(csv);
  std::sort(rows.begin(), rows.end());
  return rows;
}

// The margins of the commands published before any estimate was accepted (source stamp 0): the
// conservative set against the envelope arm, the same set in every run, so T*/T - factor differs
// between runs only by the loop delay T the check used.
std::vector<double> StartupMargins(const std::string& admittance_csv) {
  const core::CsvTable t = core::ReadCsv(admittance_csv);
  const std::size_t source = t.Require("source_stamp_ns"), margin = t.Require("stability_margin");
  std::vector<double> out;
  for (const auto& row : t.rows)
    if (row[source] == 0.0) out.push_back(row[margin]);
  return out;
}

struct Ping {
  int sent = -1, received = -1, lost = -1;
  double one_way_p50_us = 0;
};

// tonus-dds-ping as `role` ("ping" with its sample counts, or "pong") through the discovery
// server `server`, on the best-effort robot-state profile.
std::vector<std::string> PingArgs(const std::string& role, int domain, const std::string& server,
                                  int samples = 0, int warmup = 0) {
  std::vector<std::string> argv = {launch::Bin("tonus-dds-ping"),
                                   "--role",
                                   role,
                                   "--domain",
                                   std::to_string(domain),
                                   "--discovery-server",
                                   server,
                                   "--profile",
                                   "tonus_sensor_robot"};
  if (role == "ping")
    argv.insert(argv.end(), {"--samples", std::to_string(samples), "--warmup",
                             std::to_string(warmup), "--period-ms", "2"});
  return argv;
}

// The result line of a ping's log (what arrived back, counted); -1 counts when it has none.
Ping ParsePing(const std::string& log) {
  Ping r;
  std::smatch m;
  if (std::regex_search(log, m, std::regex("sent (\\d+) received (\\d+) lost (\\d+)"))) {
    r.sent = std::stoi(m[1].str());
    r.received = std::stoi(m[2].str());
    r.lost = std::stoi(m[3].str());
  }
  if (std::regex_search(log, m, std::regex("one-way ~ p50 ([0-9.]+)")))
    r.one_way_p50_us = std::stod(m[1].str());
  return r;
}

// tonus-dds-ping across hosts: pong on the robot host, ping on the wearable host.
Ping PingAcross(const Hosts& hosts, int domain, const std::string& dir, const std::string& tag) {
  launch::ChildProcess pong_process(InNetns(hosts.Ns("r"), PingArgs("pong", domain, kServer)),
                                    dir + "/pong_" + tag + ".log");
  launch::ChildProcess ping_process(
      InNetns(hosts.Ns("w"), PingArgs("ping", domain, kServer, 400, 20)),
      dir + "/ping_" + tag + ".log");
  const auto code = ping_process.Wait(std::chrono::seconds(120));
  pong_process.Stop(std::chrono::seconds(5));
  return code ? ParsePing(ping_process.Log()) : Ping();
}

std::size_t Rows(const std::string& csv) { return core::ReadCsv(csv).rows.size(); }

const char* kTopics[] = {"posture", "coactivation", "stiffness", "impedance"};

class MultiHost : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RemoveStaleNamespaces();
    skip_ = NamespacePrivilegeProblem();
    if (!skip_.empty()) return;
    // The reference: every process on this host, shared memory, simple discovery.
    {
      PipelineRun single("multihost_single", PipelineOptions());
      single_code_ = single.Replay();
      single.StopSubscribers();
      for (const char* t : kTopics) single_[t] = Estimates(single.MonitorCsv(t));
    }
    Hosts hosts;
    // Unimpaired: the same recording across the three hosts.
    {
      const std::string dir = launch::MakeTempDir("multihost_plain_server");
      auto server = StartDiscoveryServer(hosts, dir + "/discovery.log");
      PipelineRun run("multihost_plain", ThreeHostOptions(hosts));
      plain_code_ = run.Replay();
      run.StopSubscribers();
      for (const char* t : kTopics) plain_[t] = Estimates(run.MonitorCsv(t));
      plain_margins_ = StartupMargins(run.MonitorCsv("admittance"));
      plain_ping_ = PingAcross(hosts, run.domain(), run.dir(), "plain");
      plain_bad_ = run.Finish();
      server_code_plain_ = StopDiscoveryServer(server.get());
      launch::RemoveTree(dir);
    }
    // Impaired links, the replay at real time with the stamps moved to now (the robot state's
    // age at the retuner is then its link delay).
    {
      const std::string dir = launch::MakeTempDir("multihost_impaired_relay");
      hosts.Impair(5.0, 0.01, 20261219, dir);
      auto server = StartDiscoveryServer(hosts, dir + "/discovery.log");
      PipelineOptions o = ThreeHostOptions(hosts);
      o.replay_speed = 1.0;
      PipelineRun run("multihost_impaired", o);
      impaired_code_ = run.Replay({"--restamp"});
      run.StopSubscribers();
      for (const char* t : kTopics) impaired_rows_[t] = Rows(run.MonitorCsv(t));
      impaired_margins_ = StartupMargins(run.MonitorCsv("admittance"));
      const YAML::Node sent = YAML::LoadFile(run.ReplaySummary())["sent"];
      for (const char* topic : {"rt/tonus/myo/emg", "rt/tonus/myo/imu", "rt/tonus/robot/state"})
        impaired_sent_[topic] = sent[topic] ? sent[topic].as<std::size_t>() : 0;
      impaired_ping_ = PingAcross(hosts, run.domain(), run.dir(), "impaired");
      impaired_bad_ = run.Finish();
      server_code_impaired_ = StopDiscoveryServer(server.get());
      relay_ = hosts.StopRelay();
      launch::RemoveTree(dir);
    }
  }
  void SetUp() override {
    if (!skip_.empty())
      GTEST_SKIP() << "needs the privilege to create network namespaces (root or CAP_SYS_ADMIN "
                      "and CAP_NET_ADMIN): "
                   << skip_;
  }

  static std::string skip_;
  static int single_code_, plain_code_, impaired_code_, server_code_plain_, server_code_impaired_;
  static std::map<std::string, std::vector<std::string>> single_, plain_;
  static std::map<std::string, std::size_t> impaired_rows_, impaired_sent_;
  static std::vector<double> plain_margins_, impaired_margins_;
  static std::vector<std::string> plain_bad_, impaired_bad_;
  static Ping plain_ping_, impaired_ping_;
  static YAML::Node relay_;
};
std::string MultiHost::skip_;
int MultiHost::single_code_ = -1, MultiHost::plain_code_ = -1, MultiHost::impaired_code_ = -1,
    MultiHost::server_code_plain_ = -1, MultiHost::server_code_impaired_ = -1;
std::map<std::string, std::vector<std::string>> MultiHost::single_, MultiHost::plain_;
std::map<std::string, std::size_t> MultiHost::impaired_rows_, MultiHost::impaired_sent_;
std::vector<double> MultiHost::plain_margins_, MultiHost::impaired_margins_;
std::vector<std::string> MultiHost::plain_bad_, MultiHost::impaired_bad_;
Ping MultiHost::plain_ping_, MultiHost::impaired_ping_;
YAML::Node MultiHost::relay_;

TEST_F(MultiHost, ThreeHostsThroughTheDiscoveryServerGiveTheSingleHostEstimates) {
  ASSERT_EQ(single_code_, 0);
  ASSERT_EQ(plain_code_, 0);
  for (const auto& b : plain_bad_) ADD_FAILURE() << "three hosts: " << b;
  EXPECT_EQ(server_code_plain_, 0) << "the discovery server did not exit cleanly";
  for (const char* t : kTopics) {
    SCOPED_TRACE(t);
    ASSERT_GT(single_[t].size(), 100u) << "the single-host run recorded too few rows";
    ASSERT_EQ(plain_[t].size(), single_[t].size());
    std::size_t differ = 0, first = 0, last = 0;
    for (std::size_t i = 0; i < single_[t].size(); ++i)
      if (plain_[t][i] != single_[t][i]) {
        if (differ++ == 0) first = i;
        last = i;
      }
    EXPECT_EQ(differ, 0u) << "rows differ, sorted rows " << first << ".." << last << " of "
                          << single_[t].size() << "; the first: three hosts '" << plain_[t][first]
                          << "' vs single host '" << single_[t][first] << "'";
  }
  ASSERT_GT(plain_ping_.received, 0) << "best-effort ping across the router";
  std::printf("multihost: one hop across the router (no impairment): p50 %.1f us one-way\n",
              plain_ping_.one_way_p50_us);
}

TEST_F(MultiHost, ImpairedLinksLoseNoReliableSampleAndCountBestEffortLosses) {
  ASSERT_EQ(impaired_code_, 0);
  for (const auto& b : impaired_bad_) ADD_FAILURE() << "impaired: " << b;
  EXPECT_EQ(server_code_impaired_, 0);
  ASSERT_TRUE(relay_["dropped"]) << "no relay counts";
  const auto dropped = relay_["dropped"].as<uint64_t>();
  const auto received = relay_["received"].as<uint64_t>();
  EXPECT_GT(dropped, 0u) << "the relay dropped nothing: the links were not impaired";
  EXPECT_NEAR(static_cast<double>(dropped), 0.01 * static_cast<double>(received),
              5.0 * std::sqrt(0.01 * static_cast<double>(received)) + 1.0);
  // Reliable (lossless profile) topics: everything the single-host run has, nothing less.
  for (const char* t : kTopics) EXPECT_EQ(impaired_rows_[t], single_[t].size()) << t;
  // Best effort across the impaired link: losses happen and are counted (sent - received).
  EXPECT_EQ(impaired_ping_.sent, 400);
  EXPECT_GT(impaired_ping_.lost, 0) << "1 % loss each way over 400 round trips";
  EXPECT_LT(impaired_ping_.lost, 40);
  EXPECT_EQ(impaired_ping_.sent, impaired_ping_.received + impaired_ping_.lost);
  // Each packet is held 5 ms by the relay: a hop cannot be faster.
  EXPECT_GE(impaired_ping_.one_way_p50_us, 5000.0);
  std::printf(
      "multihost: relay received %llu packets, dropped %llu; ping lost %d of %d; one hop "
      "p50 %.1f us one-way\n",
      static_cast<unsigned long long>(received), static_cast<unsigned long long>(dropped),
      impaired_ping_.lost, impaired_ping_.sent, impaired_ping_.one_way_p50_us);
}

TEST_F(MultiHost, TheRetunersMarginReflectsTheMeasuredLinkDelay) {
  ASSERT_EQ(impaired_code_, 0);
  const YAML::Node retuner =
      YAML::LoadFile(std::string(TONUS_SOURCE_DIR) + "/deploy/config/retuner.yaml")["retuner"];
  const double t0 = retuner["stability"]["loop_delay_s"].as<double>();
  const double factor = retuner["stability"]["delay_margin_factor"].as<double>();
  ASSERT_FALSE(plain_margins_.empty()) << "no startup command in the unimpaired run";
  ASSERT_FALSE(impaired_margins_.empty()) << "no startup command in the impaired run";
  // Unimpaired, recorded stamps: no plausible age, the configured delay alone, one margin.
  const double m0 = plain_margins_.front();
  for (const double m : plain_margins_) ASSERT_EQ(m, m0);
  // T used = T0 (m0 + factor) / (m + factor): T* of the conservative set is the same.
  std::vector<double> extra_ms;
  for (const double m : impaired_margins_)
    extra_ms.push_back(1e3 * (t0 * (m0 + factor) / (m + factor) - t0));
  const double most = *std::max_element(extra_ms.begin(), extra_ms.end());
  EXPECT_GE(most, 4.9) << "the check never used the relay's 5 ms";
  // Above the link's 5 ms is real too: the age includes the real-time replay's and the
  // retuner's scheduling, tens of ms on a loaded 2-core host (70-197 ms seen with other builds
  // running). What must hold is the estimator's cap: an older robot state is not a link delay.
  const double cap_ms =
      1e3 * YAML::LoadFile(std::string(TONUS_SOURCE_DIR) +
                           "/deploy/config/retuner.yaml")["link_delay"]["max_plausible_s"]
                .as<double>();
  EXPECT_LE(most, cap_ms + 0.5 + 1e-6) << "a delay above link_delay.max_plausible_s was used";
  std::printf(
      "multihost: the retuner's check used up to %.2f ms on top of the configured %.1f "
      "ms (%zu startup commands)\n",
      most, t0 * 1e3, extra_ms.size());
}

// A participant reads the interfaces once, when it is created. Started while its link is still
// down (a service started by boot before the network, a namespace still being wired), it waits
// for the link (dds.network_wait_s) instead of announcing 127.0.0.1 to the server and staying
// unreachable for good. The pong is started on a host whose only link is down, the link comes up
// 1.5 s later, and the ping from the server's host must get its round trips back.
TEST_F(MultiHost, AServiceStartedBeforeItsLinkIsUpJoinsOnceItIs) {
  const std::string a = kPrefix + std::to_string(::getpid()) + "la";
  const std::string b = kPrefix + std::to_string(::getpid()) + "lb";
  struct Remove {
    std::string a, b;
    ~Remove() {
      Sh("ip netns del " + b);
      Sh("ip netns del " + a);
    }
  } remove{a, b};
  MustSh("ip netns add " + a);
  MustSh("ip netns add " + b);
  MustSh("ip link add vlate netns " + a + " type veth peer name eth0 netns " + b);
  MustSh("ip -n " + a + " addr add 10.93.0.1/24 dev vlate");
  MustSh("ip -n " + a + " link set vlate up");
  MustSh("ip -n " + a + " link set lo up");
  MustSh("ip -n " + b + " addr add 10.93.0.2/24 dev eth0");  // eth0 stays down for now
  MustSh("ip -n " + b + " link set lo up");
  const std::string dir = launch::MakeTempDir("multihost_late_link");
  const int domain = dds::TestDomain(15);  // the pipeline runs above take the first offsets
  launch::ChildProcess server(
      InNetns(a, {kDiscoveryServer, "-i", "0", "-l", "10.93.0.1", "-p", "11811"}),
      dir + "/discovery.log");
  const std::string server_address = "10.93.0.1:11811";
  launch::ChildProcess pong_process(InNetns(b, PingArgs("pong", domain, server_address)),
                                    dir + "/pong.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_TRUE(pong_process.Running()) << "the pong gave up before its link came up:\n"
                                      << pong_process.Log();
  MustSh("ip -n " + b + " link set eth0 up");
  launch::ChildProcess ping_process(InNetns(a, PingArgs("ping", domain, server_address, 100, 10)),
                                    dir + "/ping.log");
  const auto code = ping_process.Wait(std::chrono::seconds(90));
  pong_process.Stop(std::chrono::seconds(5));
  StopDiscoveryServer(&server);
  ASSERT_TRUE(code.has_value()) << "ping did not finish";
  ASSERT_EQ(*code, 0) << ping_process.Log() << "\n---- pong\n" << pong_process.Log();
  const Ping r = ParsePing(ping_process.Log());
  ASSERT_GE(r.sent, 0) << "no result line:\n" << ping_process.Log();
  EXPECT_EQ(r.sent, 100);
  EXPECT_GE(r.received, 50) << "the late host's pong was unreachable:\n" << ping_process.Log();
  launch::RemoveTree(dir);
}

}  // namespace
}  // namespace tonus::testing
