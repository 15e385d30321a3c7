#include "dds/transport.hpp"

#include <chrono>

namespace tonus::dds {

bool IsSensorTopic(std::string_view name) {
  const std::string topic = msg::BaseTopic(name);
  return topic == msg::kTopicEmg || topic == msg::kTopicImu || topic == msg::kTopicRobotState;
}

const char* ToString(StatusKind kind) {
  switch (kind) {
    case StatusKind::kDeadlineMissed:
      return "deadline_missed";
    case StatusKind::kLivelinessLost:
      return "liveliness_lost";
    case StatusKind::kLivelinessRegained:
      return "liveliness_regained";
    case StatusKind::kMatched:
      return "matched";
    case StatusKind::kUnmatched:
      return "unmatched";
    case StatusKind::kSampleLost:
      return "sample_lost";
    case StatusKind::kIncompatibleQos:
      return "incompatible_qos";
    case StatusKind::kOfferedDeadlineMissed:
      return "offered_deadline_missed";
    case StatusKind::kWriterLivelinessLost:
      return "writer_liveliness_lost";
    case StatusKind::kQueueOverflow:
      return "queue_overflow";
  }
  return "?";
}

int64_t SteadyNowNs() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int64_t SystemNowNs() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void TransportState::PostEvent(StatusKind kind, std::string_view topic, int32_t total_count,
                               int32_t current_count) noexcept {
  if (kind == StatusKind::kUnmatched) unmatched.fetch_add(1, std::memory_order_relaxed);
  StatusEvent e;
  e.kind = kind;
  e.topic.Set(topic);
  e.total_count = total_count;
  e.current_count = current_count;
  e.steady_ns = SteadyNowNs();
  events_.Push(e);
}

TransportCounters TransportState::counters() const {
  TransportCounters c;
  c.published = published.load();
  c.publish_failed = publish_failed.load();
  c.publish_retried = publish_retried.load();
  c.received = received.load();
  c.dropped = dropped.load();
  c.listener_errors = listener_errors.load();
  c.events_dropped = events_.dropped();
  c.unmatched = unmatched.load();
  c.sample_lost = sample_lost.load();
  return c;
}

std::string TransportCounters::ToString() const {
  return "published " + std::to_string(published) + " (failed " + std::to_string(publish_failed) +
         "), received " + std::to_string(received) + " (dropped " + std::to_string(dropped) +
         ", lost on the wire " + std::to_string(sample_lost) + "), unmatched " +
         std::to_string(unmatched) + ", listener errors " + std::to_string(listener_errors) +
         ", events dropped " + std::to_string(events_dropped) + ", writes retried " +
         std::to_string(publish_retried);
}

}  // namespace tonus::dds
