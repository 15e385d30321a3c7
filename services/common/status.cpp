#include "services/common/status.hpp"

#include <unistd.h>

#include <chrono>

namespace tonus::service {
namespace {
int64_t Now(bool steady) {
  const auto t = steady ? std::chrono::steady_clock::now().time_since_epoch()
                        : std::chrono::system_clock::now().time_since_epoch();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t).count();
}
}  // namespace

StatusReporter::StatusReporter(std::string process, dds::Transport& transport,
                               std::vector<std::shared_ptr<dds::TransportState>> states,
                               std::shared_ptr<const NodeCounts> node, double period_s)
    : process_(std::move(process)),
      states_(std::move(states)),
      node_(std::move(node)),
      period_s_(period_s),
      start_ns_(Now(true)) {
  dds::EndpointOptions options;
  options.counted = false;  // the status reports the totals: it must not change them
  publisher_ = transport.CreatePublisher<msg::ProcessStatus>(options);
  thread_ = std::thread([this] { Loop(); });
}

StatusReporter::~StatusReporter() { Stop(); }

void StatusReporter::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

msg::ProcessStatus StatusReporter::Snapshot() const {
  msg::ProcessStatus s;
  s.stamp_ns = Now(false);
  s.source_stamp_ns = s.stamp_ns;
  s.process.Set(process_);
  s.pid = static_cast<uint32_t>(::getpid());
  s.uptime_s = static_cast<double>(Now(true) - start_ns_) * 1e-9;
  for (const auto& state : states_) {
    const dds::TransportCounters c = state->counters();
    s.published += c.published;
    s.publish_failed += c.publish_failed;
    s.received += c.received;
    s.dropped += c.dropped;
    s.sample_lost += c.sample_lost;
    s.unmatched += c.unmatched;
    s.listener_errors += c.listener_errors;
    s.events_dropped += c.events_dropped;
  }
  if (node_) node_->CopyTo(&s);
  return s;
}

bool StatusReporter::Send(msg::ProcessStatus s) {
  s.seq = seq_.fetch_add(1);
  return publisher_->Publish(s);
}

void StatusReporter::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(period_s_));
  auto next = std::chrono::steady_clock::now();
  while (!stop_) {
    Send(Snapshot());  // keep last 1: never blocks for long
    next += period;
    wake_.wait_until(lock, next, [this] { return stop_; });
  }
}

bool StatusReporter::PublishFinal(msg::ProcessStatus last, int exit_code,
                                  std::chrono::milliseconds ack_timeout) {
  Stop();
  last.exiting = true;
  last.exit_code = exit_code;
  last.uptime_s = static_cast<double>(Now(true) - start_ns_) * 1e-9;
  const bool sent = Send(last);
  return publisher_->WaitForAcknowledgments(ack_timeout) && sent;
}

}  // namespace tonus::service
