#include "dds/network_interfaces.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>

#include <chrono>
#include <thread>

namespace tonus::dds {

std::vector<Ipv4Interface> Ipv4Interfaces() {
  std::vector<Ipv4Interface> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    char text[INET_ADDRSTRLEN] = {};
    if (::inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) == nullptr) continue;
    Ipv4Interface i;
    i.name = a->ifa_name != nullptr ? a->ifa_name : "";
    i.address = text;
    i.running = (a->ifa_flags & IFF_RUNNING) != 0;
    i.loopback = (ntohl(in->sin_addr.s_addr) >> 24) == 127;
    out.push_back(std::move(i));
  }
  ::freeifaddrs(list);
  return out;
}

bool HasReachableInterface(const std::vector<Ipv4Interface>& interfaces) {
  for (const auto& i : interfaces)
    if (i.running && !i.loopback) return true;
  return false;
}

std::string Describe(const std::vector<Ipv4Interface>& interfaces) {
  if (interfaces.empty()) return "no IPv4 interface";
  std::string out;
  for (const auto& i : interfaces) {
    if (!out.empty()) out += ", ";
    out += i.name + " " + i.address + (i.running ? "" : " (not running)");
  }
  return out;
}

NetworkWait WaitForReachableInterface(double timeout_s, double poll_s) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  NetworkWait wait;
  for (bool first = true;; first = false) {
    wait.interfaces = Ipv4Interfaces();
    wait.reachable = HasReachableInterface(wait.interfaces);
    // 0 when the first look found one: only time spent sleeping for it counts as waiting.
    wait.waited_s = first ? 0.0 : std::chrono::duration<double>(Clock::now() - start).count();
    if (wait.reachable || std::chrono::duration<double>(Clock::now() - start).count() >= timeout_s)
      return wait;
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
}

}  // namespace tonus::dds
