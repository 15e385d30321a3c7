#pragma once
// The network side of tonus-viz: one Boost.Beast io thread serving, on every listening port,
// HTTP (the dashboard page and /stats) and WebSocket upgrades speaking the Foxglove protocol
// (services/viz/protocol.hpp). The WebSocket framing is Beast's.
//
// A slow client never slows anyone: Publish() only posts to the io thread, which offers each
// message to every subscribed client's bounded queue; a full queue drops its OLDEST frame (a
// live view wants the newest) and counts it. Nothing here blocks the caller (the node's worker).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "services/viz/protocol.hpp"

namespace tonus::viz_service {

struct ServerConfig {
  std::string address = "0.0.0.0";         // listening address (all interfaces)
  int ws_port = 8765;                      // Foxglove WebSocket; 0 = any free port
  int http_port = 8080;                    // the page (WebSocket too); = ws_port: one listener
  std::size_t client_queue_frames = 2048;  // frames queued per client before the oldest drops
  int send_buffer_bytes = 0;               // SO_SNDBUF of each client socket, bytes; 0 = OS's
  bool IsValid(std::string* why) const;
};

struct ServerStats {
  uint64_t clients = 0;         // connected WebSocket clients now
  uint64_t connections = 0;     // WebSocket clients accepted so far
  uint64_t frames_sent = 0;     // data frames handed to the sockets
  uint64_t frames_dropped = 0;  // data frames dropped by full client queues
  uint64_t latency_count = 0;   // frames with a DDS arrival time (forwarded topics)
  int64_t latency_p50_ns = 0;   // DDS arrival -> start of the WebSocket write, ns
  int64_t latency_p99_ns = 0;
  int64_t latency_max_ns = 0;
};

class Server {
 public:
  Server(ServerConfig config, ChannelTable channels, std::string name);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and starts the io thread. Throws std::runtime_error naming address and port.
  void Start();
  void Stop();          // idempotent; closes every connection
  int ws_port() const;  // bound ports (after Start)
  int http_port() const;

  // Any thread: one message of `channel` to every client subscribed to it. receive_time_ns is
  // the frame's timestamp (ns since the Unix epoch); arrival_steady_ns > 0 marks a forwarded
  // DDS sample whose latency to the socket is measured.
  void Publish(uint32_t channel, uint64_t receive_time_ns, int64_t arrival_steady_ns,
               std::shared_ptr<const std::string> payload);
  ServerStats stats() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace tonus::viz_service
