#include "dds/ping.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

#include "dds/fastdds_transport.hpp"

extern char** environ;

namespace tonus::dds {

using Clock = std::chrono::steady_clock;

bool PingOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!dds.IsValid(why)) return false;
  if (samples < 1) return fail("ping.samples = " + std::to_string(samples) + " must be >= 1");
  if (warmup < 0) return fail("ping.warmup = " + std::to_string(warmup) + " must be >= 0");
  if (!(period_ms >= 0))
    return fail("ping.period_ms = " + std::to_string(period_ms) + " must be >= 0");
  if (!(reply_timeout_s > 0))
    return fail("ping.reply_timeout_s = " + std::to_string(reply_timeout_s) + " must be > 0");
  if (!(match_timeout_s > 0))
    return fail("ping.match_timeout_s = " + std::to_string(match_timeout_s) + " must be > 0");
  if (profile.empty()) return fail("ping.profile is empty");
  return true;
}

std::string PingResult::Summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "sent %d received %d lost %d | round trip us: min %.1f p50 %.1f p90 %.1f p99 %.1f "
                "max %.1f mean %.1f | one-way ~ p50 %.1f p99 %.1f us",
                sent, received, lost, min_us, p50_us, p90_us, p99_us, max_us, mean_us, p50_us / 2,
                p99_us / 2);
  return buf;
}

namespace {

void Check(const PingOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::runtime_error("ping options: " + why);
}

// Nearest-rank percentile of sorted values.
double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  std::size_t rank = static_cast<std::size_t>(q * static_cast<double>(sorted.size()) + 0.999999);
  rank = std::clamp<std::size_t>(rank, 1, sorted.size());
  return sorted[rank - 1];
}

}  // namespace

PingResult RunPing(const PingOptions& o) {
  Check(o);
  FastDdsTransport t(o.dds);
  PingResult result;
  {
    EndpointOptions po{kTopicPing, o.profile, 16, Overflow::kDropOldest};
    EndpointOptions so{kTopicPong, o.profile, 64, Overflow::kDropOldest};
    auto pub = t.CreatePublisher<msg::ArmStiffness>(po);
    auto sub = t.CreateSubscriber<msg::ArmStiffness>(so);
    const auto match_end = Clock::now() + std::chrono::duration<double>(o.match_timeout_s);
    while (pub->matched() < 1 || sub->status().matched_writers < 1) {
      if (Clock::now() > match_end)
        throw std::runtime_error("ping: no pong peer matched on domain " +
                                 std::to_string(o.dds.domain_id) + " within " +
                                 std::to_string(o.match_timeout_s) + " s");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // both directions matched
    std::vector<double> rtt_us;
    rtt_us.reserve(static_cast<std::size_t>(o.samples));
    msg::ArmStiffness ping, pong;
    for (int j = 0; j < 9; ++j) ping.k[j] = 100.0 + j;
    const int total = o.warmup + o.samples;
    for (int i = 0; i < total; ++i) {
      const bool measured = i >= o.warmup;
      ping.source_stamp_ns = i;  // sequence number of this ping
      const auto t0 = Clock::now();
      ping.stamp_ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count();
      if (measured) ++result.sent;
      pub->Publish(ping);
      const auto reply_end = t0 + std::chrono::duration<double>(o.reply_timeout_s);
      bool got = false;
      while (!got && Clock::now() < reply_end) {
        t.activity().WaitFor(std::chrono::milliseconds(1));
        while (sub->Take(&pong)) {
          if (pong.source_stamp_ns == i) got = true;  // stale pongs of lost pings are skipped
        }
      }
      const auto t1 = Clock::now();
      if (measured) {
        if (got) {
          ++result.received;
          rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        } else {
          ++result.lost;
        }
      }
      if (o.period_ms > 0) {
        const auto next = t0 + std::chrono::duration<double, std::milli>(o.period_ms);
        std::this_thread::sleep_until(next);
      }
    }
    std::sort(rtt_us.begin(), rtt_us.end());
    if (!rtt_us.empty()) {
      result.min_us = rtt_us.front();
      result.max_us = rtt_us.back();
      result.p50_us = Percentile(rtt_us, 0.50);
      result.p90_us = Percentile(rtt_us, 0.90);
      result.p99_us = Percentile(rtt_us, 0.99);
      double sum = 0;
      for (double v : rtt_us) sum += v;
      result.mean_us = sum / static_cast<double>(rtt_us.size());
    }
  }
  return result;
}

void RunPong(const PingOptions& o, const std::atomic<bool>& stop) {
  Check(o);
  FastDdsTransport t(o.dds);
  EndpointOptions so{kTopicPing, o.profile, 64, Overflow::kDropOldest};
  EndpointOptions po{kTopicPong, o.profile, 16, Overflow::kDropOldest};
  auto sub = t.CreateSubscriber<msg::ArmStiffness>(so);
  auto pub = t.CreatePublisher<msg::ArmStiffness>(po);
  while (!stop.load()) {
    t.activity().WaitFor(std::chrono::milliseconds(50));
    sub->Drain([&](const msg::ArmStiffness& m) { pub->Publish(m); });
  }
}

PingResult RunPingWithPongProcess(const PingOptions& o, const std::string& pong_executable) {
  Check(o);
  std::vector<std::string> args = {pong_executable,
                                   "--role",
                                   "pong",
                                   "--domain",
                                   std::to_string(o.dds.domain_id),
                                   "--profiles",
                                   o.dds.profiles_xml,
                                   "--participant-profile",
                                   o.dds.participant_profile,
                                   "--transport",
                                   ToString(o.dds.transport),
                                   "--profile",
                                   o.profile};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, pong_executable.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw std::runtime_error("ping: cannot start the pong process '" + pong_executable + "'");
  PingResult r;
  try {
    r = RunPing(o);
  } catch (...) {
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
    throw;
  }
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  return r;
}

}  // namespace tonus::dds
