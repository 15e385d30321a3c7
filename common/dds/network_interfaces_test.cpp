// The interface check a client of a remote discovery server makes before it creates its
// participant (network_interfaces.hpp), and the transport's refusal when no interface is up.

#include "dds/network_interfaces.hpp"

#include <gtest/gtest.h>
#include <sched.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

#include "dds/config.hpp"
#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"

namespace tonus::dds {
namespace {

TEST(NetworkInterfaces, OnlyARunningNonLoopbackAddressIsReachable) {
  Ipv4Interface lo{"lo", "127.0.0.1", true, true};
  Ipv4Interface eth_down{"eth0", "10.91.1.2", false, false};
  Ipv4Interface eth_up{"eth0", "10.91.1.2", true, false};
  EXPECT_FALSE(HasReachableInterface({}));
  EXPECT_FALSE(HasReachableInterface({lo}));
  EXPECT_FALSE(HasReachableInterface({lo, eth_down}));
  EXPECT_TRUE(HasReachableInterface({lo, eth_up}));
  EXPECT_EQ(Describe({lo, eth_down}), "lo 127.0.0.1, eth0 10.91.1.2 (not running)");
  EXPECT_EQ(Describe({}), "no IPv4 interface");
}

TEST(NetworkInterfaces, ThisHostsLoopbackIsListedAsLoopback) {
  bool found = false;
  for (const auto& i : Ipv4Interfaces())
    if (i.address == "127.0.0.1") {
      found = true;
      EXPECT_TRUE(i.loopback);
    } else if (i.address.rfind("127.", 0) != 0) {
      EXPECT_FALSE(i.loopback) << i.name << " " << i.address;
    }
  EXPECT_TRUE(found) << Describe(Ipv4Interfaces());
}

TEST(NetworkInterfaces, WaitingZeroSecondsLooksOnce) {
  const auto start = std::chrono::steady_clock::now();
  const NetworkWait w = WaitForReachableInterface(0.0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  EXPECT_EQ(w.reachable, HasReachableInterface(w.interfaces));
}

TEST(NetworkInterfaces, NetworkWaitIsChecked) {
  DdsConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  EXPECT_DOUBLE_EQ(c.network_wait_s, 10.0);
  c.network_wait_s = -1.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("dds.network_wait_s = -1"), std::string::npos) << why;
  c.network_wait_s = 601.0;
  EXPECT_FALSE(c.IsValid(&why));
}

// In a network namespace of its own (only a loopback that is down: what a service sees when it
// starts before the network), a client of a server on another host waits network_wait_s and
// then refuses, naming what it found; a server on 127.x needs no network and is not waited for.
TEST(NetworkInterfaces, AClientOfARemoteServerRefusesToStartWithoutANetwork) {
  std::string skip, error;
  double waited_s = -1.0, local_waited_s = -1.0;
  bool local_created = false;
  const int domain = TestDomain(0);
  std::thread thread([&] {
    if (::unshare(CLONE_NEWNET) != 0) {
      skip = std::string("unshare(CLONE_NEWNET): ") + std::strerror(errno);
      return;
    }
    DdsConfig c;
    c.domain_id = domain;
    c.profiles_xml = std::string(TONUS_SOURCE_DIR) + "/deploy/qos/tonus_profiles.xml";
    c.transport = TransportKind::kUdp;
    c.discovery_server = "10.254.254.1:11811";
    c.network_wait_s = 0.5;
    const auto start = std::chrono::steady_clock::now();
    try {
      FastDdsTransport t(c);
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
    waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    c.discovery_server = "127.0.0.1:11811";
    try {
      FastDdsTransport t(c);
      local_created = true;
      local_waited_s = t.network_waited_s();
    } catch (const std::runtime_error& e) {
      error += std::string(" | local: ") + e.what();
    }
  });
  thread.join();
  if (!skip.empty())
    GTEST_SKIP() << "needs CAP_SYS_ADMIN for a private network namespace: " << skip;
  EXPECT_NE(error.find("no network interface is up"), std::string::npos) << error;
  EXPECT_NE(error.find("10.254.254.1:11811"), std::string::npos) << error;
  EXPECT_NE(error.find("0.5"), std::string::npos) << error;
  EXPECT_GE(waited_s, 0.5);
  EXPECT_TRUE(local_created) << error;
  EXPECT_EQ(local_waited_s, 0.0);
}

}  // namespace
}  // namespace tonus::dds
