// The Foxglove server over real loopback sockets (Beast clients in the test): the page over
// HTTP, the protocol's handshake and message frames, and a client that never reads, which must
// cost the other client nothing (its own queue drops, counted).
#include "services/viz/server.hpp"

#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

namespace tonus::viz_service {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using nlohmann::json;

ServerConfig LoopbackConfig() {
  ServerConfig c;
  c.address = "127.0.0.1";
  c.ws_port = 0;
  c.http_port = 0;
  return c;
}

struct Client {
  net::io_context io;
  websocket::stream<tcp::socket> ws{io};
  explicit Client(int port) {
    tcp::resolver resolver(io);
    net::connect(ws.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws.set_option(websocket::stream_base::decorator([](websocket::request_type& r) {
      r.set(http::field::sec_websocket_protocol, kSubprotocol);
    }));
    websocket::response_type response;
    ws.handshake(response, "127.0.0.1", "/");
    EXPECT_EQ(response[http::field::sec_websocket_protocol], kSubprotocol);
  }
  std::string Read(bool* binary = nullptr) {
    beast::flat_buffer b;
    ws.read(b);
    if (binary != nullptr) *binary = ws.got_binary();
    return beast::buffers_to_string(b.data());
  }
  void Send(const json& j) {
    ws.text(true);
    ws.write(net::buffer(j.dump()));
  }
};

TEST(VizServer, ServesThePageAndStats) {
  Server server(LoopbackConfig(), MakeChannelTable(), "test");
  server.Start();
  for (const char* target : {"/", "/dashboard.js", "/stats", "/missing"}) {
    net::io_context io;
    beast::tcp_stream stream(io);
    tcp::resolver resolver(io);
    stream.connect(resolver.resolve("127.0.0.1", std::to_string(server.http_port())));
    http::request<http::empty_body> req{http::verb::get, target, 11};
    req.set(http::field::host, "127.0.0.1");
    http::write(stream, req);
    beast::flat_buffer b;
    http::response<http::string_body> res;
    http::read(stream, b, res);
    if (std::string(target) == "/missing") {
      EXPECT_EQ(res.result(), http::status::not_found);
    } else {
      EXPECT_EQ(res.result(), http::status::ok) << target;
    }
    if (std::string(target) == "/") {
      EXPECT_NE(res.body().find("dashboard.js"), std::string::npos);
    }
    if (std::string(target) == "/stats") {
      EXPECT_TRUE(json::parse(res.body()).contains("frames_dropped"));
    }
  }
  server.Stop();
}

TEST(VizServer, HandshakeAdvertiseSubscribeAndFrames) {
  const ChannelTable table = MakeChannelTable();
  Server server(LoopbackConfig(), table, "test");
  server.Start();
  Client c(server.ws_port());
  const json info = json::parse(c.Read());
  EXPECT_EQ(info["op"], "serverInfo");
  const json adv = json::parse(c.Read());
  ASSERT_EQ(adv["op"], "advertise");
  EXPECT_EQ(adv["channels"].size(), table.channels.size());
  const uint32_t channel = table.IdOfTopic("/tonus/arm/stiffness");
  c.Send({{"op", "subscribe"}, {"subscriptions", {{{"id", 42}, {"channelId", channel}}}}});
  c.Send({{"op", "subscribe"}, {"subscriptions", {{{"id", 43}, {"channelId", 9999}}}}});
  const json status = json::parse(c.Read());  // the unknown channel is refused with a status
  EXPECT_EQ(status["op"], "status");
  // The status answers the second subscribe, so the first is registered by now.
  server.Publish(table.scene, 1, 0, std::make_shared<const std::string>("{}"));  // not subscribed
  server.Publish(channel, 1000, 0, std::make_shared<const std::string>("payload0"));
  bool binary = false;
  const std::string frame = c.Read(&binary);
  ASSERT_TRUE(binary);
  ASSERT_EQ(static_cast<uint8_t>(frame[0]), 0x01);
  uint32_t sub = 0;
  uint64_t stamp = 0;
  for (int i = 0; i < 4; ++i)
    sub |= uint32_t{static_cast<uint8_t>(frame[static_cast<std::size_t>(1 + i)])} << (8 * i);
  for (int i = 0; i < 8; ++i)
    stamp |= uint64_t{static_cast<uint8_t>(frame[static_cast<std::size_t>(5 + i)])} << (8 * i);
  EXPECT_EQ(sub, 42u);
  EXPECT_EQ(stamp, 1000u);
  EXPECT_EQ(frame.substr(13), "payload0");
  server.Stop();
}

TEST(VizServer, AClientThatNeverReadsCostsTheOthersNothing) {
  ServerConfig config = LoopbackConfig();
  config.client_queue_frames = 16;
  config.send_buffer_bytes = 4096;
  const ChannelTable table = MakeChannelTable();
  const uint32_t channel = table.IdOfTopic("/tonus/myo/emg");
  Server server(config, table, "test");
  server.Start();
  Client stalled(server.ws_port());
  stalled.Send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", channel}}}}});
  Client reader(server.ws_port());
  reader.Read();
  reader.Read();
  reader.Send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", channel}}}}});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // both subscriptions registered
  const std::string payload(2000, 'x');
  constexpr int kBatches = 100, kPerBatch = 10;
  int got = 0;
  for (int b = 0; b < kBatches; ++b) {
    for (int i = 0; i < kPerBatch; ++i)
      server.Publish(channel, static_cast<uint64_t>(b * kPerBatch + i), 0,
                     std::make_shared<const std::string>(payload));
    for (int i = 0; i < kPerBatch; ++i) {
      bool binary = false;
      const std::string f = reader.Read(&binary);
      ASSERT_TRUE(binary);
      uint64_t stamp = 0;
      for (int k = 0; k < 8; ++k)
        stamp |= uint64_t{static_cast<uint8_t>(f[static_cast<std::size_t>(5 + k)])} << (8 * k);
      ASSERT_EQ(stamp, static_cast<uint64_t>(got))
          << "the reading client lost or reordered a frame";
      ++got;
    }
  }
  EXPECT_EQ(got, kBatches * kPerBatch);
  const ServerStats s = server.stats();
  EXPECT_EQ(s.clients, 2u);
  // 2 MB to a client that reads nothing: far beyond its socket buffers and 16 queued frames.
  EXPECT_GT(s.frames_dropped, 0u);
  EXPECT_LT(s.frames_dropped, static_cast<uint64_t>(kBatches * kPerBatch));
  server.Stop();
}

}  // namespace
}  // namespace tonus::viz_service
