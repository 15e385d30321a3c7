#pragma once
// What processes put on the wire, for tests: a raw AF_PACKET socket on the loopback interface
// hands every UDP payload whose destination port is in a range (one DDS domain's RTPS ports) to a
// callback on the capture thread. Needs CAP_NET_RAW (root in CI); without it the constructor
// throws CaptureUnavailable, which a test turns into a skip with the reason.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <thread>

namespace tonus::testing {

struct CaptureUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CaptureStats {
  uint64_t datagrams = 0;     // UDP datagrams in the port range handed to the sink
  uint64_t bytes = 0;         // their payload bytes
  uint64_t other = 0;         // packets seen on lo outside the range (other domains, TCP, ...)
  uint64_t kernel_drops = 0;  // packets the kernel dropped for this socket (PACKET_STATISTICS)
};

// The RTPS ports of DDS domain d (default port mapping, RTPS 2.x §9.6.1.1: PB 7400, DG 250):
// every discovery and user port of every participant of the domain is in [7400 + 250 d,
// 7400 + 250 d + 249].
inline uint16_t RtpsFirstPort(int domain) { return static_cast<uint16_t>(7400 + 250 * domain); }
inline uint16_t RtpsLastPort(int domain) {
  return static_cast<uint16_t>(7400 + 250 * domain + 249);
}

class LoopbackCapture {
 public:
  using Sink = std::function<void(const uint8_t* payload, std::size_t size)>;
  LoopbackCapture(uint16_t first_port, uint16_t last_port, Sink sink);
  ~LoopbackCapture();  // stops
  LoopbackCapture(const LoopbackCapture&) = delete;
  LoopbackCapture& operator=(const LoopbackCapture&) = delete;

  // Drains what the kernel still holds, stops the thread and returns the totals. Idempotent.
  CaptureStats Stop();

 private:
  void Loop();
  // One packet as delivered by the socket (IPv4 header first): counts it, hands the payload on.
  void Handle(const uint8_t* packet, std::size_t size);
  void ReadDrops();

  int fd_ = -1;
  uint16_t first_, last_;
  Sink sink_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  CaptureStats stats_;
};

}  // namespace tonus::testing
