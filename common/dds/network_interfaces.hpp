// The host's IPv4 interfaces as Fast DDS's UDP transport sees them when a participant is
// created. Fast DDS 2.9 reads them once: an interface counts only if it is RUNNING (carrier and
// operational state up), and a participant created while only loopback runs announces
// 127.0.0.1 as its locators for good, so no other host can ever reach it (it keeps pinging its
// discovery server, which cannot answer). No Fast DDS here: getifaddrs(3) only.
#pragma once

#include <string>
#include <vector>

namespace tonus::dds {

struct Ipv4Interface {
  std::string name;       // e.g. "eth0"
  std::string address;    // dotted IPv4
  bool running = false;   // IFF_RUNNING: what Fast DDS requires
  bool loopback = false;  // 127.0.0.0/8
};

// Every IPv4 address of this network namespace (getifaddrs); empty if it fails.
std::vector<Ipv4Interface> Ipv4Interfaces();

// True when `interfaces` has a running, non-loopback address (one other hosts can reach).
bool HasReachableInterface(const std::vector<Ipv4Interface>& interfaces);

// "eth0 10.91.1.2, lo 127.0.0.1 (not running)": for logs and errors.
std::string Describe(const std::vector<Ipv4Interface>& interfaces);

struct NetworkWait {
  bool reachable = false;                 // a running, non-loopback interface was found
  double waited_s = 0.0;                  // s spent waiting for it
  std::vector<Ipv4Interface> interfaces;  // as last read
};

// Polls every `poll_s` until HasReachableInterface or `timeout_s` elapsed (0 = look once).
NetworkWait WaitForReachableInterface(double timeout_s, double poll_s = 0.05);

}  // namespace tonus::dds
