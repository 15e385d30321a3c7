// tonus-viz on a real pipeline (leased DDS domain, real-time replay of the bundled recording,
// every endpoint lossless so the counts are exact), seen by three clients at once:
//  - an independent Foxglove client (@foxglove/ws-protocol's FoxgloveClient in Node, CDR decoded
//    by @foxglove/cdr): the stiffness it decodes and the scene it parses equal what tonus-monitor
//    recorded in the same run, sample for sample;
//  - the dashboard page in headless Chromium (driven over the DevTools protocol): the samples it
//    drew and the values it shows equal the monitor's; a screenshot is kept;
//  - a client that subscribes to every channel and never reads: the pipeline's counts are the
//    replayed totals all the same, the others lose nothing, and tonus-viz counts its drops.
// Node or Chromium missing: the tests that need them are skipped with a message (CI has both:
// tools/setup.sh installs them).

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "pipeline_fixture.hpp"
#include "recording/myo_csv.hpp"

namespace tonus::testing {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using nlohmann::json;

const std::string kHere = std::string(TONUS_SOURCE_DIR) + "/tests/viz";
constexpr double kStiffnessScale = 3e-4;  // m per N/m, ViewConfig's default (docs/viz.md)

std::string Which(const std::vector<std::string>& names) {
  for (const auto& n : names)
    for (const char* dir : {"/usr/bin/", "/usr/local/bin/", "/bin/"})
      if (access((dir + n).c_str(), X_OK) == 0) return dir + n;
  return "";
}
bool Exists(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0;
}

// One row of the monitor's stiffness.csv: stamp (int64, exact) and the values.
struct StiffnessRow {
  int64_t stamp_ns = 0;
  std::array<double, 9> k{};
  double p = 0;
  int valid = 0;
};
std::map<int64_t, StiffnessRow> ReadStiffness(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) header.push_back(f);
  }
  auto col = [&header](const std::string& n) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == n) return i;
    throw std::runtime_error("stiffness.csv has no column " + n);
  };
  const std::size_t kxx = col("kxx"), p = col("p"), valid = col("valid");
  std::map<int64_t, StiffnessRow> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    StiffnessRow r;
    r.stamp_ns = std::stoll(f[0]);
    for (std::size_t i = 0; i < 9; ++i) r.k[i] = std::strtod(f[kxx + i].c_str(), nullptr);
    r.p = std::strtod(f[p].c_str(), nullptr);
    r.valid = std::stoi(f[valid]);
    rows[r.stamp_ns] = r;
  }
  return rows;
}

// A Foxglove client that subscribes to every channel and then never reads a byte.
struct StalledClient {
  net::io_context io;
  websocket::stream<tcp::socket> ws{io};
  explicit StalledClient(int port) {
    // A small receive buffer (set before connecting: it bounds the TCP window), so the stall
    // reaches tonus-viz's queue within the run.
    ws.next_layer().open(tcp::v4());
    ws.next_layer().set_option(net::socket_base::receive_buffer_size(4096));
    ws.next_layer().connect(
        tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    ws.set_option(websocket::stream_base::decorator([](websocket::request_type& r) {
      r.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws.handshake("127.0.0.1", "/");
    json subs = json::array();
    for (uint32_t id = 1; id <= 15; ++id) subs.push_back({{"id", id}, {"channelId", id}});
    ws.text(true);
    ws.write(net::buffer(json{{"op", "subscribe"}, {"subscriptions", subs}}.dump()));
  }
};

json HttpJson(int port, const std::string& target) {
  net::io_context io;
  beast::tcp_stream stream(io);
  tcp::resolver resolver(io);
  stream.connect(resolver.resolve("127.0.0.1", std::to_string(port)));
  http::request<http::empty_body> req{http::verb::get, target, 11};
  req.set(http::field::host, "127.0.0.1");
  http::write(stream, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(stream, b, res);
  return json::parse(res.body());
}

int PortFrom(const std::string& file, const std::string& key) {
  std::ifstream in(file);
  std::string k;
  int v = -1;
  while (in >> k >> v)
    if (k == key + ":") return v;
  return -1;
}

class VizLive : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    node_ = Which({"node", "nodejs"});
    chromium_ = Which({"chromium", "chromium-browser"});
    PipelineOptions o;
    o.replay_speed = 1.0;    // real time: what a session looks like (23.5 s)
    o.wait_subscribers = 2;  // each sensor topic's service and tonus-viz (started below)
    run_ = new PipelineRun("viz_live", o);
    const std::string dir = run_->dir();
    std::vector<std::string> viz = {launch::Bin("tonus-viz"),
                                    "--port",
                                    "0",
                                    "--http-port",
                                    "0",
                                    "--ports-file",
                                    dir + "/viz.ports",
                                    "--ready-file",
                                    dir + "/viz.ready",
                                    "--config",
                                    kHere + "/viz_test.yaml"};
    for (const auto& a : CommonArgs(run_->options())) viz.push_back(a);
    viz_ = new launch::ChildProcess(viz, dir + "/viz.log");
    launch::WaitUntil([&] { return Exists(dir + "/viz.ready") || !viz_->Running(); },
                      std::chrono::seconds(90));
    ASSERT_TRUE(Exists(dir + "/viz.ready")) << "tonus-viz not ready:\n" << viz_->Log();
    ws_port_ = PortFrom(dir + "/viz.ports", "ws_port");
    http_port_ = PortFrom(dir + "/viz.ports", "http_port");
    ASSERT_GT(ws_port_, 0);
    ASSERT_GT(http_port_, 0);
    stalled_ = new StalledClient(ws_port_);
    if (!node_.empty()) {
      ASSERT_EQ(std::system(("bash " + kHere + "/unpack_vendor.sh " + dir + "/js").c_str()), 0);
      const std::string env = "NODE_PATH=" + dir + "/js/node_modules";
      client_ = new launch::ChildProcess(
          {"/usr/bin/env", env, node_, "--experimental-websocket", kHere + "/foxglove_client.js",
           "ws://127.0.0.1:" + std::to_string(ws_port_) + "/", dir + "/client_ready",
           dir + "/client.json"},
          dir + "/client.log");
      if (!chromium_.empty())
        browser_ = new launch::ChildProcess(
            {"/usr/bin/env", env, node_, "--experimental-websocket", kHere + "/browser_probe.js",
             chromium_, "http://127.0.0.1:" + std::to_string(http_port_) + "/", dir},
            dir + "/browser.log");
      launch::WaitUntil(
          [&] {
            return (Exists(dir + "/client_ready") || !client_->Running()) &&
                   (!browser_ || Exists(dir + "/page_ready") || !browser_->Running());
          },
          std::chrono::seconds(120));
      ASSERT_TRUE(Exists(dir + "/client_ready")) << client_->Log();
      if (browser_) {
        ASSERT_TRUE(Exists(dir + "/page_ready")) << browser_->Log();
      }
    }
    replay_code_ = run_->Replay();
    run_->StopSubscribers();
    // Everything the monitor holds has reached tonus-viz too (same topics, same QoS); give its
    // sockets a moment, then collect.
    std::this_thread::sleep_for(std::chrono::seconds(2));
    stats_ = HttpJson(http_port_, "/stats");
    if (browser_) {
      std::ofstream(dir + "/stop") << "stop\n";
      browser_code_ = browser_->Wait(std::chrono::seconds(60)).value_or(-1000);
    }
    if (client_) client_code_ = client_->Stop(std::chrono::seconds(10));
    delete stalled_;
    stalled_ = nullptr;
    viz_code_ = viz_->Stop(std::chrono::seconds(10));
  }
  static void TearDownTestSuite() {
    delete client_;
    delete browser_;
    delete viz_;
    delete stalled_;
    delete run_;
  }
  static std::string node_, chromium_;
  static PipelineRun* run_;
  static launch::ChildProcess *viz_, *client_, *browser_;
  static StalledClient* stalled_;
  static int ws_port_, http_port_, replay_code_, client_code_, browser_code_, viz_code_;
  static json stats_;
};
std::string VizLive::node_, VizLive::chromium_;
PipelineRun* VizLive::run_ = nullptr;
launch::ChildProcess *VizLive::viz_ = nullptr, *VizLive::client_ = nullptr,
                     *VizLive::browser_ = nullptr;
StalledClient* VizLive::stalled_ = nullptr;
int VizLive::ws_port_ = -1, VizLive::http_port_ = -1, VizLive::replay_code_ = -1,
    VizLive::client_code_ = -1, VizLive::browser_code_ = -1, VizLive::viz_code_ = -1;
json VizLive::stats_;

TEST_F(VizLive, FoxgloveClientDecodesWhatTheMonitorRecorded) {
  if (node_.empty()) GTEST_SKIP() << "node is not installed (tools/setup.sh installs nodejs)";
  ASSERT_EQ(replay_code_, 0) << run_->Logs();
  ASSERT_EQ(client_code_, 0) << client_->Log();
  const json r = json::parse(launch::ReadFile(run_->dir() + "/client.json"));
  EXPECT_TRUE(r["errors"].empty()) << r["errors"].dump();
  EXPECT_EQ(r["serverInfo"]["name"], "tonus-viz");
  std::map<std::string, json> channels;
  for (const auto& c : r["channels"]) channels[c["topic"]] = c;
  ASSERT_TRUE(channels.count("/tonus/arm/stiffness"));
  EXPECT_EQ(channels["/tonus/arm/stiffness"]["encoding"], "cdr");
  EXPECT_EQ(channels["/tonus/arm/stiffness"]["schemaName"], "tonus/msg/ArmStiffness");
  EXPECT_EQ(channels["/tonus/arm/stiffness"]["schemaEncoding"], "omgidl");
  EXPECT_EQ(channels["/tonus/viz/scene"]["schemaName"], "foxglove.SceneUpdate");
  EXPECT_EQ(channels.size(), 15u);

  const auto monitor = ReadStiffness(run_->MonitorCsv("stiffness"));
  ASSERT_GT(monitor.size(), 500u);
  // Lossless: the client subscribed before the replay, so it has every sample, in order.
  ASSERT_EQ(r["stiffness"].size(), monitor.size());
  std::size_t i = 0;
  for (const auto& [stamp, row] : monitor) {
    const json& s = r["stiffness"][i++];
    ASSERT_EQ(std::stoll(s["stamp_ns"].get<std::string>()), stamp) << "sample " << i;
    EXPECT_EQ(s["encapsulation"], json::array({0, 1, 0, 0}));
    for (std::size_t j = 0; j < 9; ++j) ASSERT_EQ(s["k"][j].get<double>(), row.k[j]) << i;
    ASSERT_EQ(s["p"].get<double>(), row.p) << i;
    ASSERT_EQ(s["valid"].get<bool>(), row.valid == 1) << i;
  }
  // One scene per stiffness; its ellipsoid is the monitor's K: sizes = eigenvalues of the
  // symmetric part x scale, stamped with the estimate's stamp.
  ASSERT_EQ(r["scenes"].size(), monitor.size());
  std::size_t checked = 0;
  for (const auto& scene : r["scenes"]) {
    const int64_t stamp = scene["stamp"]["sec"].get<int64_t>() * 1'000'000'000 +
                          scene["stamp"]["nsec"].get<int64_t>();
    const auto it = monitor.find(stamp);
    ASSERT_NE(it, monitor.end()) << "scene stamp " << stamp << " is no stiffness stamp";
    if (scene["ellipsoid"].is_null()) continue;
    Eigen::Matrix3d k;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) k(a, b) = it->second.k[static_cast<std::size_t>(3 * a + b)];
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (k + k.transpose()));
    const json& size = scene["ellipsoid"]["size"];
    EXPECT_NEAR(size["x"].get<double>(), std::abs(es.eigenvalues()(0)) * kStiffnessScale, 1e-9);
    EXPECT_NEAR(size["y"].get<double>(), std::abs(es.eigenvalues()(1)) * kStiffnessScale, 1e-9);
    EXPECT_NEAR(size["z"].get<double>(), std::abs(es.eigenvalues()(2)) * kStiffnessScale, 1e-9);
    // The ellipsoid sits at the palm, the skeleton's last point.
    EXPECT_NEAR(scene["ellipsoid"]["pose"]["position"]["x"].get<double>(),
                scene["points"][3]["x"].get<double>(), 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, monitor.size() / 2);
  EXPECT_TRUE(r["scenes"].back()["damping"].get<bool>());
}

TEST_F(VizLive, DashboardInChromiumShowsWhatTheMonitorRecorded) {
  if (node_.empty() || chromium_.empty())
    GTEST_SKIP() << "node or chromium is not installed (tools/setup.sh installs them)";
  ASSERT_EQ(replay_code_, 0) << run_->Logs();
  ASSERT_EQ(browser_code_, 0) << browser_->Log();
  const json page = json::parse(launch::ReadFile(run_->dir() + "/page.json"));
  const json& st = page["tonusViz"];
  const auto monitor = ReadStiffness(run_->MonitorCsv("stiffness"));
  // Subscribed before the replay started: every estimate reached the page, and it drew them.
  EXPECT_EQ(st["samples"].get<std::size_t>(), monitor.size());
  EXPECT_EQ(st["drawn"].get<std::size_t>(), monitor.size());
  EXPECT_EQ(page["shown"]["samples"], std::to_string(monitor.size()));
  ASSERT_EQ(st["received"].size(), monitor.size());
  for (const auto& s : st["received"]) {
    const auto it = monitor.find(std::stoll(s["stamp_ns"].get<std::string>()));
    ASSERT_NE(it, monitor.end());
    ASSERT_EQ(s["kxx"].get<double>(), it->second.k[0]);
    ASSERT_EQ(s["kyy"].get<double>(), it->second.k[4]);
    ASSERT_EQ(s["p"].get<double>(), it->second.p);
  }
  // The values shown are the last estimate's (one and three decimals, as the page prints).
  const StiffnessRow& last = monitor.rbegin()->second;
  char kxx[32], p[32];
  std::snprintf(kxx, sizeof kxx, "%.1f", last.k[0]);
  std::snprintf(p, sizeof p, "%.3f", last.p);
  EXPECT_EQ(page["shown"]["kxx"], kxx);
  EXPECT_EQ(page["shown"]["p"], p);
  EXPECT_TRUE(page["shown"]["mode"] == "adaptive" || page["shown"]["mode"] == "fallback");
  // Both armbands streamed during the replay (rates from what tonus-viz received).
  EXPECT_FALSE(st["last"]["armbands"].empty());
  EXPECT_TRUE(Exists(run_->dir() + "/page.png"));
  // The screenshot, for a person to look at (docs/viz.md describes it).
  const char* keep = std::getenv("TONUS_VIZ_SCREENSHOT");
  if (keep != nullptr && *keep != '\0')
    std::system(("cp " + run_->dir() + "/page.png " + keep).c_str());
}

TEST_F(VizLive, AClientThatNeverReadsChangesNoCount) {
  ASSERT_EQ(replay_code_, 0) << run_->Logs();
  EXPECT_EQ(viz_code_, 0) << viz_->Log();
  const auto& rec = run_->options().recording;
  const auto upper = recording::ReadMyoCsvSet(recording::FindMyoCsvSet(rec + "/upper_arm"));
  const std::size_t posture = core::ReadCsv(run_->MonitorCsv("posture")).rows.size();
  const std::size_t coactivation = core::ReadCsv(run_->MonitorCsv("coactivation")).rows.size();
  const std::size_t stiffness = core::ReadCsv(run_->MonitorCsv("stiffness")).rows.size();
  const std::size_t impedance = core::ReadCsv(run_->MonitorCsv("impedance")).rows.size();
  // The replayed totals: one estimate per input sample, as in integration_pipeline_test.
  EXPECT_EQ(coactivation, upper.emg.size());
  EXPECT_EQ(posture, upper.imu.size());
  EXPECT_EQ(stiffness, posture);
  EXPECT_EQ(impedance, stiffness);
  // The stall was real: tonus-viz dropped frames for that client (and counted them).
  EXPECT_GT(stats_["frames_dropped"].get<uint64_t>(), 0u) << stats_.dump();
  EXPECT_EQ(stats_["clients"].get<uint64_t>(), node_.empty() ? 1u : chromium_.empty() ? 2u : 3u);
  std::printf("viz: %s\n", stats_.dump().c_str());
}

}  // namespace
}  // namespace tonus::testing
