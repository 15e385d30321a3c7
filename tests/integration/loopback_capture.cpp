#include "loopback_capture.hpp"

#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

namespace tonus::testing {

LoopbackCapture::LoopbackCapture(uint16_t first_port, uint16_t last_port, Sink sink)
    : first_(first_port), last_(last_port), sink_(std::move(sink)) {
  // SOCK_DGRAM: the kernel strips the link-layer header, every packet starts at its IP header.
  fd_ = ::socket(AF_PACKET, SOCK_DGRAM, htons(ETH_P_IP));
  if (fd_ < 0) {
    const int e = errno;
    const std::string why = std::strerror(e);
    if (e == EPERM || e == EACCES)
      throw CaptureUnavailable("raw AF_PACKET socket refused (" + why +
                               "): capturing on lo needs CAP_NET_RAW (run as root)");
    throw CaptureUnavailable("socket(AF_PACKET): " + why);
  }
  const unsigned lo = ::if_nametoindex("lo");
  sockaddr_ll addr{};
  addr.sll_family = AF_PACKET;
  addr.sll_protocol = htons(ETH_P_IP);
  addr.sll_ifindex = static_cast<int>(lo);
  if (lo == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw CaptureUnavailable("cannot bind a packet socket to lo: " + why);
  }
  // A replay at full speed sends tens of thousands of datagrams a second on lo: a large buffer
  // (beyond rmem_max: FORCE, allowed with CAP_NET_ADMIN) keeps kernel drops rare. Drops are
  // counted and reported either way.
  int size = 256 << 20;  // bytes
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &size, sizeof size) != 0)
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  ReadDrops();  // resets the kernel's counters: only drops from now on count
  stats_.kernel_drops = 0;
  thread_ = std::thread([this] { Loop(); });
}

LoopbackCapture::~LoopbackCapture() { Stop(); }

CaptureStats LoopbackCapture::Stop() {
  if (thread_.joinable()) {
    stop_ = true;
    thread_.join();
  }
  if (fd_ >= 0) {
    ReadDrops();
    ::close(fd_);
    fd_ = -1;
  }
  return stats_;
}

void LoopbackCapture::ReadDrops() {
  tpacket_stats s{};
  socklen_t len = sizeof s;
  if (::getsockopt(fd_, SOL_PACKET, PACKET_STATISTICS, &s, &len) == 0)
    stats_.kernel_drops += s.tp_drops;  // reading resets the kernel's counters
}

void LoopbackCapture::Loop() {
  std::vector<uint8_t> buf(1 << 17);  // > the largest datagram on lo (64 KiB)
  // After stop_, read what is already queued (non-blocking) before leaving.
  for (;;) {
    const bool stopping = stop_.load();
    pollfd p{fd_, POLLIN, 0};
    if (!stopping && ::poll(&p, 1, 100) <= 0) continue;
    sockaddr_ll from{};
    socklen_t from_len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0) {
      if (stopping) return;
      continue;
    }
    // On lo every packet passes twice: once leaving (PACKET_OUTGOING), once arriving. Count it
    // once, on arrival.
    if (from.sll_pkttype == PACKET_OUTGOING) continue;
    Handle(buf.data(), static_cast<std::size_t>(n));
  }
}

void LoopbackCapture::Handle(const uint8_t* packet, std::size_t size) {
  // IPv4 header: version/IHL, ..., protocol at 9, fragment offset in bytes 6-7.
  if (size < 20 || (packet[0] >> 4) != 4) {
    ++stats_.other;
    return;
  }
  const std::size_t ihl = static_cast<std::size_t>(packet[0] & 0x0f) * 4;
  const bool udp = packet[9] == 17;
  const bool first_fragment = ((packet[6] & 0x1f) | packet[7]) == 0;
  if (!udp || !first_fragment || size < ihl + 8) {
    ++stats_.other;
    return;
  }
  const uint8_t* u = packet + ihl;  // UDP header: src port, dst port, length, checksum
  const uint16_t dst = static_cast<uint16_t>((u[2] << 8) | u[3]);
  if (dst < first_ || dst > last_) {
    ++stats_.other;
    return;
  }
  const std::size_t udp_len = static_cast<std::size_t>((u[4] << 8) | u[5]);
  if (udp_len < 8) {
    ++stats_.other;
    return;
  }
  const std::size_t payload = std::min(size - ihl, udp_len) - 8;
  ++stats_.datagrams;
  stats_.bytes += payload;
  sink_(u + 8, payload);
}

}  // namespace tonus::testing
