// tonus-linkimpair: impairs every IP packet routed through a TUN device (fixed delay, seeded
// loss), for multi-host tests on a kernel without the netem qdisc (docs/deployment-hosts.md).
// Run it in the namespace that routes between the hosts; policy routing there sends what
// arrives from the hosts' links into the device, and what this tool writes back leaves by the
// normal routes:
//
//   ip tuntap add dev imp0 mode tun && ip link set imp0 up
//   ip rule add iif veth-a lookup 100 && ip route add default dev imp0 table 100
//   tonus-linkimpair --tun imp0 --delay-ms 5 --loss 0.01 --seed 1

#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>

#include "tools/linkimpair/delay_line.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Attaches to (or creates) the TUN device `name`: raw IP packets, no packet-info header.
int OpenTun(const std::string& name) {
  const int fd = ::open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(std::string("cannot open /dev/net/tun: ") + strerror(errno));
  struct ifreq ifr {};
  ifr.ifr_flags = IFF_TUN | IFF_NO_PI;
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, TUNSETIFF, &ifr) < 0) {
    const std::string error = strerror(errno);
    ::close(fd);
    throw std::runtime_error("cannot attach to TUN device '" + name + "': " + error +
                             " (root or CAP_NET_ADMIN in its network namespace needed)");
  }
  return fd;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Delays and drops every IP packet routed through a TUN device (user-space netem)",
               "tonus-linkimpair"};
  std::string tun, ready_file, stats_file;
  double delay_ms = 5.0;
  tonus::linkimpair::ImpairConfig config;
  app.add_option("--tun", tun, "TUN device to attach to (created if missing)")->required();
  app.add_option("--delay-ms", delay_ms, "ms added to every packet, >= 0")->capture_default_str();
  app.add_option("--loss", config.loss, "probability of dropping a packet, [0, 1)")
      ->capture_default_str();
  app.add_option("--seed", config.seed, "seed of the loss draws")->capture_default_str();
  app.add_option("--ready-file", ready_file, "written once attached to the device");
  app.add_option("--stats", stats_file, "at exit, write the packet counts here (YAML)");
  CLI11_PARSE(app, argc, argv);
  config.delay_s = delay_ms * 1e-3;
  std::string why;
  if (!config.IsValid(&why)) {
    std::cerr << "tonus-linkimpair: error: " << why << "\n";
    return 2;
  }
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  int fd = -1;
  try {
    fd = OpenTun(tun);
  } catch (const std::exception& e) {
    std::cerr << "tonus-linkimpair: error: " << e.what() << "\n";
    return 1;
  }
  if (!ready_file.empty()) std::ofstream(ready_file) << "ready\n";
  std::cerr << "tonus-linkimpair: " << tun << ": delay " << delay_ms << " ms, loss " << config.loss
            << ", seed " << config.seed << "\n";
  tonus::linkimpair::DelayLine line(config);
  std::vector<uint8_t> buffer(65536), out;
  uint64_t write_errors = 0;
  while (!g_stop.load()) {
    const int64_t wait = line.NsUntilNext(NowNs());
    struct timespec timeout {
      0, 100000000  // 100 ms: the stop flag is polled at least this often
    };
    if (wait >= 0 && wait < 100000000) timeout.tv_nsec = static_cast<long>(wait);
    struct pollfd p {
      fd, POLLIN, 0
    };
    const int n = ::ppoll(&p, 1, &timeout, nullptr);
    if (n < 0 && errno != EINTR) {
      std::cerr << "tonus-linkimpair: poll: " << strerror(errno) << "\n";
      break;
    }
    if (n > 0 && (p.revents & POLLIN) != 0) {
      for (;;) {
        const ssize_t got = ::read(fd, buffer.data(), buffer.size());
        if (got <= 0) break;  // EAGAIN: drained
        line.Push(NowNs(), buffer.data(), static_cast<std::size_t>(got));
      }
    }
    for (const int64_t now = NowNs(); line.PopDue(now, &out);)
      if (::write(fd, out.data(), out.size()) != static_cast<ssize_t>(out.size())) ++write_errors;
  }
  ::close(fd);
  const auto& c = line.counts();
  std::cerr << "tonus-linkimpair: received " << c.received << ", dropped " << c.dropped
            << ", overflow " << c.overflow << ", forwarded " << c.forwarded << ", write errors "
            << write_errors << "\n";
  if (!stats_file.empty())
    std::ofstream(stats_file) << "received: " << c.received << "\ndropped: " << c.dropped
                              << "\noverflow: " << c.overflow << "\nforwarded: " << c.forwarded
                              << "\nwrite_errors: " << write_errors << "\n";
  return 0;
}
