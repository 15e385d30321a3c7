#include "services/viz/server.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "services/viz/assets.hpp"
#include "viz/stats.hpp"

namespace tonus::viz_service {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {

int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Frame {
  std::shared_ptr<const std::string> data;
  bool binary = false;
  int64_t arrival_steady_ns = 0;  // > 0: a forwarded DDS sample (latency measured)
};

class WsSession;

}  // namespace

bool ServerConfig::IsValid(std::string* why) const {
  auto bad_port = [](int p) { return p < 0 || p > 65535; };
  if (bad_port(ws_port)) {
    *why = "--port = " + std::to_string(ws_port) + " must be in 0..65535";
    return false;
  }
  if (bad_port(http_port)) {
    *why = "--http-port = " + std::to_string(http_port) + " must be in 0..65535";
    return false;
  }
  if (client_queue_frames < 1) {
    *why = "viz.client_queue_frames = 0 must be >= 1";
    return false;
  }
  if (send_buffer_bytes < 0) {
    *why = "viz.send_buffer_bytes = " + std::to_string(send_buffer_bytes) + " must be >= 0";
    return false;
  }
  boost::system::error_code ec;
  net::ip::make_address(address, ec);
  if (ec) {
    *why = "viz.address = '" + address + "' is not an IP address";
    return false;
  }
  return true;
}

struct Server::Impl : std::enable_shared_from_this<Server::Impl> {
  ServerConfig config;
  ChannelTable channels;
  std::string name;
  net::io_context io{1};
  std::vector<std::unique_ptr<tcp::acceptor>> acceptors;
  std::thread thread;
  std::set<std::shared_ptr<WsSession>> sessions;  // io thread only
  int ws_port = 0, http_port = 0;
  // Counters: written on the io thread, read by stats().
  mutable std::mutex mutex;
  ServerStats totals;
  viz::LatencyHistogram latency;
  bool stopped = false;

  void Accept(tcp::acceptor* acceptor);
  void Http(std::shared_ptr<beast::tcp_stream> stream);
  void Serve(std::shared_ptr<beast::tcp_stream> stream,
             std::shared_ptr<http::request<http::string_body>> request);
  std::string StatsJson() const;
};

namespace {

// One Foxglove client. Every member is touched on the io thread only.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Server::Impl* server, beast::tcp_stream&& stream)
      : server_(server), ws_(std::move(stream)) {}

  void Accept(const http::request<http::string_body>& request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
      response.set(http::field::sec_websocket_protocol, kSubprotocol);
      response.set(http::field::server, "tonus-viz");
    }));
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->Close("accept: " + ec.message());
      self->Opened();
    });
  }

  // A data message of `channel`: queued once per subscription of this client to it.
  void Offer(uint32_t channel, uint64_t receive_time_ns, int64_t arrival_steady_ns,
             const std::string& payload) {
    auto it = by_channel_.find(channel);
    if (it == by_channel_.end() || closed_) return;
    for (uint32_t sub : it->second) {
      if (data_queued_ >= server_->config.client_queue_frames) DropOldest();
      Enqueue(Frame{
          std::make_shared<const std::string>(MessageDataFrame(sub, receive_time_ns, payload)),
          true, arrival_steady_ns});
      ++data_queued_;
    }
    Write();
  }

  void Close(const std::string& why) {
    if (closed_) return;
    closed_ = true;
    spdlog::info("viz: client {} gone ({}; {} frames dropped for it)", peer_, why, dropped_);
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
    server_->sessions.erase(shared_from_this());
    std::lock_guard<std::mutex> lock(server_->mutex);
    if (server_->totals.clients > 0) --server_->totals.clients;
  }

 private:
  void Opened() {
    beast::error_code ec;
    auto& socket = beast::get_lowest_layer(ws_).socket();
    peer_ = socket.remote_endpoint(ec).address().to_string() + ":" +
            std::to_string(socket.remote_endpoint(ec).port());
    // Frames are small and latency matters: no Nagle delay waiting for the peer's ACK.
    socket.set_option(tcp::no_delay(true), ec);
    if (server_->config.send_buffer_bytes > 0)
      socket.set_option(net::socket_base::send_buffer_size(server_->config.send_buffer_bytes), ec);
    {
      std::lock_guard<std::mutex> lock(server_->mutex);
      ++server_->totals.clients;
      ++server_->totals.connections;
    }
    spdlog::info("viz: client {} connected", peer_);
    // Control messages are never dropped (they are not counted in data_queued_).
    Enqueue(Frame{std::make_shared<const std::string>(ServerInfoJson(server_->name, session_id())),
                  false, 0});
    Enqueue(Frame{std::make_shared<const std::string>(AdvertiseJson(server_->channels.channels)),
                  false, 0});
    Write();
    Read();
  }

  static std::string session_id() {
    static const std::string id = std::to_string(SteadyNs());
    return id;
  }

  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->Close(ec == websocket::error::closed ? "closed" : ec.message());
      if (self->ws_.got_text()) self->Handle(beast::buffers_to_string(self->buffer_.data()));
      self->buffer_.consume(self->buffer_.size());
      self->Read();
    });
  }

  void Handle(const std::string& text) {
    const ClientMessage m = ParseClientMessage(text);
    switch (m.op) {
      case ClientMessage::Op::kSubscribe:
        for (const auto& [sub, channel] : m.subscriptions) {
          if (server_->channels.Find(channel) == nullptr) {
            Status(1, "subscribe: no channel " + std::to_string(channel));
            continue;
          }
          if (subs_.count(sub) != 0) {
            Status(1, "subscribe: subscription id " + std::to_string(sub) + " already in use");
            continue;
          }
          subs_[sub] = channel;
          by_channel_[channel].insert(sub);
        }
        break;
      case ClientMessage::Op::kUnsubscribe:
        for (uint32_t sub : m.unsubscriptions) {
          auto it = subs_.find(sub);
          if (it == subs_.end()) continue;
          by_channel_[it->second].erase(sub);
          subs_.erase(it);
        }
        break;
      case ClientMessage::Op::kOther:
        Status(1, "op '" + m.op_name + "' is not supported by tonus-viz");
        break;
      case ClientMessage::Op::kInvalid:
        Status(2, "invalid message: " + m.error);
        break;
    }
  }

  void Status(int level, const std::string& message) {
    Enqueue(Frame{std::make_shared<const std::string>(StatusJson(level, message)), false, 0});
    Write();
  }

  void Enqueue(Frame f) { queue_.push_back(std::move(f)); }

  void DropOldest() {
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      if (!it->binary) continue;
      queue_.erase(it);
      --data_queued_;
      ++dropped_;
      std::lock_guard<std::mutex> lock(server_->mutex);
      ++server_->totals.frames_dropped;
      return;
    }
  }

  void Write() {
    if (writing_ || queue_.empty() || closed_) return;
    writing_ = true;
    in_flight_ = std::move(queue_.front());
    queue_.pop_front();
    if (in_flight_.binary) {
      --data_queued_;
      std::lock_guard<std::mutex> lock(server_->mutex);
      ++server_->totals.frames_sent;
      if (in_flight_.arrival_steady_ns > 0)
        server_->latency.Add(SteadyNs() - in_flight_.arrival_steady_ns);
    }
    ws_.binary(in_flight_.binary);
    ws_.async_write(net::buffer(*in_flight_.data),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      self->in_flight_ = Frame{};
                      if (ec) return self->Close("write: " + ec.message());
                      self->Write();
                    });
  }

  Server::Impl* server_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::deque<Frame> queue_;
  Frame in_flight_;
  std::size_t data_queued_ = 0;
  bool writing_ = false, closed_ = false;
  uint64_t dropped_ = 0;
  std::string peer_ = "?";
  std::map<uint32_t, uint32_t> subs_;                  // subscription id -> channel
  std::map<uint32_t, std::set<uint32_t>> by_channel_;  // channel -> subscription ids
};

}  // namespace

void Server::Impl::Accept(tcp::acceptor* acceptor) {
  acceptor->async_accept(
      [this, self = shared_from_this(), acceptor](beast::error_code ec, tcp::socket socket) {
        if (ec) {
          if (ec != net::error::operation_aborted) spdlog::warn("viz: accept: {}", ec.message());
          if (stopped) return;
        } else {
          Http(std::make_shared<beast::tcp_stream>(std::move(socket)));
        }
        Accept(acceptor);
      });
}

void Server::Impl::Http(std::shared_ptr<beast::tcp_stream> stream) {
  auto buffer = std::make_shared<beast::flat_buffer>();
  auto request = std::make_shared<http::request<http::string_body>>();
  stream->expires_after(std::chrono::seconds(30));
  http::async_read(*stream, *buffer, *request,
                   [this, self = shared_from_this(), stream, buffer, request](beast::error_code ec,
                                                                              std::size_t) {
                     if (ec) return;  // a port scan, a closed tab: nothing to answer
                     if (websocket::is_upgrade(*request)) {
                       stream->expires_never();
                       auto session = std::make_shared<WsSession>(this, std::move(*stream));
                       sessions.insert(session);
                       session->Accept(*request);
                       return;
                     }
                     Serve(stream, request);
                   });
}

std::string Server::Impl::StatsJson() const {
  std::lock_guard<std::mutex> lock(mutex);
  return "{\"clients\":" + std::to_string(totals.clients) +
         ",\"connections\":" + std::to_string(totals.connections) +
         ",\"frames_sent\":" + std::to_string(totals.frames_sent) +
         ",\"frames_dropped\":" + std::to_string(totals.frames_dropped) +
         ",\"latency_count\":" + std::to_string(latency.count()) + ",\"latency_p50_us\":" +
         std::to_string(static_cast<double>(latency.Percentile(0.5)) * 1e-3) +
         ",\"latency_p99_us\":" +
         std::to_string(static_cast<double>(latency.Percentile(0.99)) * 1e-3) + "}";
}

void Server::Impl::Serve(std::shared_ptr<beast::tcp_stream> stream,
                         std::shared_ptr<http::request<http::string_body>> request) {
  auto response = std::make_shared<http::response<http::string_body>>();
  response->version(request->version());
  response->keep_alive(false);
  response->set(http::field::server, "tonus-viz");
  response->set(http::field::cache_control, "no-store");
  std::string target(request->target());
  if (const auto q = target.find('?'); q != std::string::npos) target.resize(q);
  std::string_view body;
  std::string dynamic;
  const char* type = "text/plain; charset=utf-8";
  if (request->method() != http::verb::get && request->method() != http::verb::head) {
    response->result(http::status::method_not_allowed);
    dynamic = "tonus-viz serves GET only\n";
  } else if (target == "/" || target == "/index.html") {
    body = EmbeddedFile("index.html");
    type = "text/html; charset=utf-8";
  } else if (target == "/dashboard.js") {
    body = EmbeddedFile("dashboard.js");
    type = "text/javascript; charset=utf-8";
  } else if (target == "/stats") {
    dynamic = StatsJson();
    type = "application/json";
  } else {
    response->result(http::status::not_found);
    dynamic = "not found: " + target + " (tonus-viz serves /, /dashboard.js, /stats)\n";
  }
  if (response->result_int() == 0) response->result(http::status::ok);
  response->set(http::field::content_type, type);
  response->body() = body.empty() ? dynamic : std::string(body);
  response->prepare_payload();
  http::async_write(*stream, *response, [stream, response](beast::error_code, std::size_t) {
    beast::error_code ignored;
    stream->socket().shutdown(tcp::socket::shutdown_send, ignored);
  });
}

Server::Server(ServerConfig config, ChannelTable channels, std::string name)
    : impl_(std::make_shared<Impl>()) {
  impl_->config = std::move(config);
  impl_->channels = std::move(channels);
  impl_->name = std::move(name);
}

Server::~Server() { Stop(); }

void Server::Start() {
  const auto address = net::ip::make_address(impl_->config.address);
  auto listen = [&](int port, const char* flag) {
    auto acceptor = std::make_unique<tcp::acceptor>(impl_->io);
    beast::error_code ec;
    const tcp::endpoint endpoint(address, static_cast<unsigned short>(port));
    acceptor->open(endpoint.protocol(), ec);
    if (!ec) acceptor->set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor->bind(endpoint, ec);
    if (!ec) acceptor->listen(net::socket_base::max_listen_connections, ec);
    if (ec)
      throw std::runtime_error(std::string("tonus-viz: cannot listen on ") + impl_->config.address +
                               ":" + std::to_string(port) + " (" + flag + "): " + ec.message());
    const int bound = acceptor->local_endpoint().port();
    impl_->Accept(acceptor.get());
    impl_->acceptors.push_back(std::move(acceptor));
    return bound;
  };
  impl_->ws_port = listen(impl_->config.ws_port, "--port");
  impl_->http_port = impl_->config.http_port == impl_->config.ws_port && impl_->config.ws_port != 0
                         ? impl_->ws_port
                         : listen(impl_->config.http_port, "--http-port");
  impl_->thread = std::thread([impl = impl_] { impl->io.run(); });
}

void Server::Stop() {
  if (!impl_->thread.joinable()) return;
  net::post(impl_->io, [impl = impl_] {
    impl->stopped = true;
    for (auto& a : impl->acceptors) {
      beast::error_code ec;
      a->close(ec);
    }
    const auto sessions = impl->sessions;  // Close() erases from the set
    for (const auto& s : sessions) s->Close("tonus-viz stopping");
  });
  // Let the closes run, then stop whatever is still pending (e.g. a write to a stalled client).
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  impl_->io.stop();
  impl_->thread.join();
}

int Server::ws_port() const { return impl_->ws_port; }
int Server::http_port() const { return impl_->http_port; }

void Server::Publish(uint32_t channel, uint64_t receive_time_ns, int64_t arrival_steady_ns,
                     std::shared_ptr<const std::string> payload) {
  net::post(impl_->io, [impl = impl_, channel, receive_time_ns, arrival_steady_ns,
                        payload = std::move(payload)] {
    for (const auto& s : impl->sessions)
      s->Offer(channel, receive_time_ns, arrival_steady_ns, *payload);
  });
}

ServerStats Server::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  ServerStats s = impl_->totals;
  s.latency_count = impl_->latency.count();
  s.latency_p50_ns = impl_->latency.Percentile(0.5);
  s.latency_p99_ns = impl_->latency.Percentile(0.99);
  s.latency_max_ns = impl_->latency.max_ns();
  return s;
}

}  // namespace tonus::viz_service
