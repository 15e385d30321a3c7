#pragma once
// The status topic (rt/tonus/status, msg::ProcessStatus): every process made with RunService
// publishes its name, pid, uptime, transport counters and node-level counts at 1 Hz and once on
// exit, from here (ServiceContext::MakeTransport starts it with the first transport). The
// status writer is not counted in the transport's totals (EndpointOptions::counted = false), so
// the last status carries exactly the counts the process prints on exit.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dds/transport.hpp"
#include "messages/messages.hpp"

namespace tonus::service {

// Node-level counts a node reports (cumulative). Written by the node's worker, read by the
// status thread: atomics. Until the first Set() the status carries -1 ("not reported").
class NodeCounts {
 public:
  void Set(uint64_t inputs, uint64_t outputs, uint64_t invalid, uint64_t failures) {
    outputs_.store(static_cast<int64_t>(outputs), std::memory_order_relaxed);
    invalid_.store(static_cast<int64_t>(invalid), std::memory_order_relaxed);
    failures_.store(static_cast<int64_t>(failures), std::memory_order_relaxed);
    // Last, release: the first report also says "the node is set up" (its endpoints and
    // transports exist) to a thread that saw reported() (the --ready-file watcher).
    inputs_.store(static_cast<int64_t>(inputs), std::memory_order_release);
  }
  void CopyTo(msg::ProcessStatus* s) const {
    s->inputs = inputs_.load(std::memory_order_relaxed);
    s->outputs = outputs_.load(std::memory_order_relaxed);
    s->invalid = invalid_.load(std::memory_order_relaxed);
    s->failures = failures_.load(std::memory_order_relaxed);
  }
  bool reported() const { return inputs_.load(std::memory_order_acquire) >= 0; }

 private:
  std::atomic<int64_t> inputs_{-1}, outputs_{-1}, invalid_{-1}, failures_{-1};
};

// Publishes the status of one process. The publisher may outlive the transport it came from
// (endpoints share its state), so the final status goes out after the node is gone.
class StatusReporter {
 public:
  static constexpr double kPeriodS = 1.0;  // s between statuses
  StatusReporter(std::string process, dds::Transport& transport,
                 std::vector<std::shared_ptr<dds::TransportState>> states,
                 std::shared_ptr<const NodeCounts> node, double period_s = kPeriodS);
  ~StatusReporter();
  StatusReporter(const StatusReporter&) = delete;
  StatusReporter& operator=(const StatusReporter&) = delete;

  // The counts now (transport totals summed over `states`, node counts).
  msg::ProcessStatus Snapshot() const;
  // Stops the periodic thread, publishes `last` marked exiting with exit_code and waits (up to
  // `ack_timeout`) until every matched reader acknowledged it. Returns false when not all did.
  bool PublishFinal(msg::ProcessStatus last, int exit_code,
                    std::chrono::milliseconds ack_timeout = std::chrono::milliseconds(1000));
  void Stop();  // stops the periodic thread (idempotent)
  uint32_t published() const { return seq_.load(); }

 private:
  void Loop();
  bool Send(msg::ProcessStatus s);
  std::string process_;
  std::vector<std::shared_ptr<dds::TransportState>> states_;
  std::shared_ptr<const NodeCounts> node_;
  double period_s_;
  int64_t start_ns_;
  std::unique_ptr<dds::Publisher<msg::ProcessStatus>> publisher_;
  std::atomic<uint32_t> seq_{0};
  std::mutex mutex_;  // guards stop_ and serialises Send
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace tonus::service
