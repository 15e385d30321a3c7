// The middleware layer seen by the services' nodes: typed publishers and subscribers over the
// PLAIN message structs of common/messages, created by a Transport. Implementations:
//   FastDdsTransport   (dds/fastdds_transport.hpp)   live, one DomainParticipant per process;
//   InMemoryTransport  (dds/in_memory_transport.hpp) in-process, for unit tests of nodes.
// Nodes never see Fast DDS types. Threading model: the middleware's threads only copy a sample
// into the subscriber's bounded queue (never blocking, never throwing) and notify the
// transport's Activity; the node's one worker thread waits on activity() and takes/drains.
// Deadline-missed and liveliness events reach the worker the same way (events()).
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "dds/bounded_queue.hpp"
#include "dds/cdr.hpp"
#include "messages/cell.hpp"
#include "messages/messages.hpp"
#include "messages/topics.hpp"

namespace tonus::dds {

// QoS profile names in deploy/qos/tonus_profiles.xml (each names a data_writer AND a data_reader
// profile). docs/dds.md explains every value.
inline constexpr char kProfileSensorEmg[] = "tonus_sensor_emg";
inline constexpr char kProfileSensorImu[] = "tonus_sensor_imu";
inline constexpr char kProfileSensorRobot[] = "tonus_sensor_robot";
inline constexpr char kProfileEstimate[] = "tonus_estimate";
inline constexpr char kProfileCommand[] = "tonus_command";
inline constexpr char kProfileCalibration[] = "tonus_calibration";
inline constexpr char kProfileReplayLossless[] = "tonus_replay_lossless";
inline constexpr char kProfileStatus[] = "tonus_status";
inline constexpr char kProfileMyoStatus[] = "tonus_myo_status";
inline constexpr char kParticipantShm[] = "tonus_participant_shm";
inline constexpr char kParticipantUdp[] = "tonus_participant_udp";
inline constexpr char kParticipantUdpLocalhost[] = "tonus_participant_udp_localhost";
inline constexpr char kParticipantBoth[] = "tonus_participant_shm_udp";

// The QoS profile a topic uses in live operation.
template <class Msg>
constexpr const char* DefaultProfile();
template <>
constexpr const char* DefaultProfile<msg::EmgSample>() {
  return kProfileSensorEmg;
}
template <>
constexpr const char* DefaultProfile<msg::ImuSample>() {
  return kProfileSensorImu;
}
template <>
constexpr const char* DefaultProfile<msg::RobotState>() {
  return kProfileSensorRobot;
}
template <>
constexpr const char* DefaultProfile<msg::ArmPosture>() {
  return kProfileEstimate;
}
template <>
constexpr const char* DefaultProfile<msg::Coactivation>() {
  return kProfileEstimate;
}
template <>
constexpr const char* DefaultProfile<msg::ArmStiffness>() {
  return kProfileEstimate;
}
template <>
constexpr const char* DefaultProfile<msg::ArmImpedance>() {
  return kProfileEstimate;
}
template <>
constexpr const char* DefaultProfile<msg::AdmittanceCommand>() {
  return kProfileCommand;
}
template <>
constexpr const char* DefaultProfile<msg::Calibration>() {
  return kProfileCalibration;
}
template <>
constexpr const char* DefaultProfile<msg::ProcessStatus>() {
  return kProfileStatus;
}
template <>
constexpr const char* DefaultProfile<msg::MyoStatus>() {
  return kProfileMyoStatus;
}

// Middleware status changes surfaced to the worker (the retuner's fail-safe needs the first two).
enum class StatusKind : uint8_t {
  kDeadlineMissed = 0,         // reader: no sample within the profile's deadline period
  kLivelinessLost = 1,         // reader: a matched writer stopped asserting liveliness (dead)
  kLivelinessRegained = 2,     // reader: a writer became alive (again)
  kMatched = 3,                // reader or writer: a peer matched
  kUnmatched = 4,              // reader or writer: a peer went away
  kSampleLost = 5,             // reader: DDS reports samples lost on the wire
  kIncompatibleQos = 6,        // reader or writer: a peer on the topic has incompatible QoS
  kOfferedDeadlineMissed = 7,  // writer: did not write within its deadline period
  kWriterLivelinessLost = 8,   // writer: failed to assert its own liveliness
  kQueueOverflow = 9,          // reader: the bounded queue dropped a sample (first of a burst)
};
const char* ToString(StatusKind kind);

struct StatusEvent {
  StatusKind kind = StatusKind::kMatched;
  msg::BoundedString<95> topic;  // topic name
  int32_t total_count = 0;       // cumulative count of this status (DDS semantics)
  int32_t current_count = 0;     // alive writers (liveliness) / matched peers (matching)
  int64_t steady_ns = 0;         // ns, std::chrono::steady_clock when surfaced
};

// Snapshot of a subscriber's counters.
struct SubscriberStatus {
  uint64_t received = 0;         // samples copied into the queue
  uint64_t dropped = 0;          // samples dropped by the bounded queue
  int32_t matched_writers = 0;   // currently matched writers
  int32_t alive_writers = 0;     // currently alive writers (liveliness)
  int32_t deadline_missed = 0;   // cumulative deadline-missed count
  int32_t liveliness_lost = 0;   // cumulative count of writers that went not-alive
  uint64_t listener_errors = 0;  // exceptions caught in middleware callbacks (should stay 0)
};

// Totals over every endpoint of one transport (every process prints them on exit,
// services/common/service.hpp). Each is a count of samples (events for `events_dropped`).
struct TransportCounters {
  uint64_t published = 0;        // samples the middleware accepted
  uint64_t publish_failed = 0;   // samples the middleware refused for good (e.g. a lossless
                                 // write still refused at its deadline): LOST downstream
  uint64_t publish_retried = 0;  // samples refused at first, then accepted by a retry (not lost)
  uint64_t received = 0;         // samples queued by subscribers
  uint64_t dropped = 0;          // samples a full subscriber queue dropped (kDropOldest/Newest)
  uint64_t listener_errors = 0;  // exceptions caught in middleware callbacks (should stay 0)
  uint64_t events_dropped = 0;   // status events lost because the event queue was full
  uint64_t unmatched = 0;        // times a matched peer went away (reader or writer side)
  uint64_t sample_lost = 0;      // samples DDS reported lost on the wire (reader side)
  std::string ToString() const;  // "published N (failed F), received R (dropped D), ..."
};

// The sensor inputs (rt/tonus/myo/emg, rt/tonus/myo/imu, rt/tonus/robot/state, in any cell): their
// writer (replay, acquisition, the robot) is started last or lives outside the pipeline, and the
// replay waits for its readers itself (--wait-subscribers); readiness does not wait for them.
bool IsSensorTopic(std::string_view topic);

// What a transport shares with its endpoints: the activity signal, the status-event queue and
// the counters. Endpoints hold it by shared_ptr, so an endpoint that outlives its transport
// still has valid ones (and the live transport's participant stays until its last endpoint).
class TransportState {
 public:
  static constexpr std::size_t kEventCapacity = 1024;
  TransportState() : events_(kEventCapacity, Overflow::kDropOldest, &activity_) {}
  Activity& activity() { return activity_; }
  BoundedQueue<StatusEvent>& events() { return events_; }
  // Pushes an event (counts unmatched / sample-lost ones). Never blocks, never throws.
  void PostEvent(StatusKind kind, std::string_view topic, int32_t total_count,
                 int32_t current_count) noexcept;
  TransportCounters counters() const;

  std::atomic<uint64_t> published{0}, publish_failed{0}, publish_retried{0}, received{0},
      dropped{0}, listener_errors{0}, unmatched{0}, sample_lost{0};
  // Counted subscribers of pipeline topics (not the sensor inputs, see IsSensorTopic) that have
  // not matched a writer yet: 0 means every such reader of this process is wired (the
  // `--ready-file` of the services, which tonus-pipeline waits for under --lossless).
  std::atomic<int32_t> readers_awaiting_writer{0};

 private:
  Activity activity_;
  BoundedQueue<StatusEvent> events_;
};

// One serialized sample handed to a Recorder: what rosbag2 stores (CDR with its 4-byte
// encapsulation header, XCDR1 little endian).
struct RecordedSample {
  enum class Direction : uint8_t { kPublished = 0, kTaken = 1 };
  std::string_view topic;     // e.g. "rt/tonus/arm/stiffness"
  std::string_view dds_type;  // e.g. "tonus::msg::dds_::ArmStiffness_"
  std::string_view ros_type;  // e.g. "tonus/msg/ArmStiffness" (rosbag2 metadata type)
  std::string_view profile;   // QoS profile name of the endpoint
  const uint8_t* cdr = nullptr;
  std::size_t cdr_size = 0;  // bytes, including the encapsulation header
  int64_t stamp_ns = 0;      // ns, the message's stamp_ns (sensor time)
  int64_t log_time_ns = 0;   // ns since the Unix epoch (system clock) when tapped
  Direction direction = Direction::kPublished;
};

// Sink of serialized samples (e.g. a rosbag2 writer in another library). Called on the
// publishing thread (Publish) or on the worker thread (Take/Drain), never on a middleware
// thread. Must not throw.
class Recorder {
 public:
  virtual ~Recorder() = default;
  virtual void Record(const RecordedSample& sample) noexcept = 0;
};

// What Publisher::Publish does with a sample the middleware refused. A lossless write can be
// refused long before its profile's max_blocking_time (a full history, or the shared-memory
// transport recycling its buffers): retried, it is not lost. Live endpoints never retry (a write
// never waits there).
struct RetryPolicy {
  // Deadline, counted from the first try: retry until then, then give the sample up (counted in
  // publish_failed). 0 = never retry.
  std::chrono::nanoseconds give_up_after{0};
  std::chrono::nanoseconds pause{std::chrono::milliseconds(1)};  // between two tries
  // Checked between tries: true gives the sample up at once (e.g. SIGTERM). Empty = never.
  std::function<bool()> stop;
};

struct EndpointOptions {
  // empty = MessageTraits<Msg>::kTopic. A Tonus topic is put in the endpoint's cell whatever
  // cell the name has (a bag recorded in cell a replays into the replay's own cell); topic()
  // of the endpoint is then the name on the wire.
  std::string topic;
  std::string profile;                        // QoS profile name; empty = DefaultProfile<Msg>()
  std::size_t queue_capacity = 256;           // subscriber queue, samples
  Overflow overflow = Overflow::kDropOldest;  // what a full subscriber queue drops
  // false: the endpoint's samples stay out of the transport's totals (TransportCounters). For
  // the status topic, which reports those totals: its own traffic would change what it reports.
  bool counted = true;
  // The cell (messages/cell.hpp) of this endpoint; unset = the transport's (Transport::cell()).
  // Lets one process see several cells on one participant (tonus-monitor --cells).
  std::optional<std::string> cell = std::nullopt;
  RetryPolicy retry{};  // publishers only (ServiceContext::Endpoint sets it under --lossless)
};

// Serialization tap shared by publishers and subscribers when a Recorder is set.
class RecordTap {
 public:
  template <class Msg>
  void Tap(Recorder* recorder, const Msg& m, std::string_view topic, std::string_view profile,
           RecordedSample::Direction direction) noexcept;

 private:
  std::mutex mutex_;
  std::vector<uint8_t> buffer_;
};

template <class Msg>
class Publisher {
 public:
  virtual ~Publisher() = default;
  // Publishes one sample; false when the middleware refused it for good: at once without a
  // retry policy, else still refused at the policy's deadline (or when its stop said so), and
  // then counted in publish_failed. Blocks the caller only while retrying. Never throws.
  bool Publish(const Msg& m) noexcept {
    const auto budget = retry_.give_up_after;
    const auto start = budget.count() > 0 ? std::chrono::steady_clock::now()
                                          : std::chrono::steady_clock::time_point{};
    if (TryPublish(m)) return true;
    if (budget.count() > 0) {
      // The deadline counts from the first try: a write that blocked for the whole
      // max_blocking_time before it was refused is given up at once.
      while (std::chrono::steady_clock::now() - start < budget && !(retry_.stop && retry_.stop())) {
        std::this_thread::sleep_for(retry_.pause);
        if (TryPublish(m)) {
          if (counted_) state_->publish_retried.fetch_add(1, std::memory_order_relaxed);
          retried_.fetch_add(1, std::memory_order_relaxed);
          return true;
        }
      }
    }
    CountRefused();
    return false;
  }
  // Publish for a caller that retries the same sample until it is accepted (the lossless
  // replay): a refusal is not counted, since the sample is not lost yet; a caller that gives up
  // on it calls CountRefused().
  bool TryPublish(const Msg& m) noexcept {
    const bool ok = DoPublish(m);
    if (ok) {
      if (counted_) state_->published.fetch_add(1, std::memory_order_relaxed);
      published_.fetch_add(1, std::memory_order_relaxed);
      if (Recorder* r = recorder_.load(std::memory_order_acquire); r != nullptr)
        tap_.Tap(r, m, topic_, profile_, RecordedSample::Direction::kPublished);
    }
    return ok;
  }
  // One sample refused for good (counted in publish_failed: LOST downstream).
  void CountRefused() noexcept {
    if (counted_) state_->publish_failed.fetch_add(1, std::memory_order_relaxed);
    failed_.fetch_add(1, std::memory_order_relaxed);
  }
  // Currently matched readers.
  virtual int32_t matched() const = 0;
  // Reliable profiles: blocks until every matched reader acknowledged every sample written so
  // far, or timeout; true when all were acknowledged. Call before exiting (e.g. end of a replay):
  // samples still in the writer's history are lost when the writer goes away.
  virtual bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) = 0;
  const std::string& topic() const { return topic_; }
  const std::string& profile() const { return profile_; }
  void set_recorder(Recorder* r) { recorder_.store(r, std::memory_order_release); }
  // Set before the first Publish (Transport::CreatePublisher does, from EndpointOptions).
  void set_retry(RetryPolicy policy) { retry_ = std::move(policy); }
  uint64_t published() const { return published_.load(std::memory_order_relaxed); }
  uint64_t failed() const { return failed_.load(std::memory_order_relaxed); }    // refused
  uint64_t retried() const { return retried_.load(std::memory_order_relaxed); }  // then accepted

 protected:
  Publisher(std::string topic, std::string profile, std::shared_ptr<TransportState> state,
            bool counted = true)
      : topic_(std::move(topic)),
        profile_(std::move(profile)),
        state_(std::move(state)),
        counted_(counted) {}
  virtual bool DoPublish(const Msg& m) noexcept = 0;

 private:
  std::string topic_, profile_;
  std::shared_ptr<TransportState> state_;
  std::atomic<uint64_t> published_{0}, failed_{0}, retried_{0};
  std::atomic<Recorder*> recorder_{nullptr};
  const bool counted_;  // EndpointOptions::counted
  RetryPolicy retry_;   // EndpointOptions::retry
  RecordTap tap_;
};

template <class Msg>
class Subscriber {
 public:
  virtual ~Subscriber() {
    if (awaiting_first_writer_.exchange(false)) state_->readers_awaiting_writer.fetch_sub(1);
  }

  // Takes the oldest queued sample; false when none. Worker thread.
  bool Take(Msg* out) {
    if (!queue_.TryPop(out)) {
      if (queue_.overflow() != Overflow::kBackpressure) return false;
      Refill();  // samples left in the middleware's history while the queue was full
      if (!queue_.TryPop(out)) return false;
    } else if (queue_.overflow() == Overflow::kBackpressure) {
      Refill();
    }
    if (Recorder* r = recorder_.load(std::memory_order_acquire); r != nullptr)
      tap_.Tap(r, *out, topic_, profile_, RecordedSample::Direction::kTaken);
    return true;
  }
  // Calls fn(const Msg&) for up to max queued samples on the calling (worker) thread; returns
  // how many.
  template <class Fn>
  std::size_t Drain(Fn&& fn, std::size_t max = std::numeric_limits<std::size_t>::max()) {
    std::size_t n = 0;
    Msg m;
    while (n < max && Take(&m)) {
      fn(static_cast<const Msg&>(m));
      ++n;
    }
    return n;
  }
  SubscriberStatus status() const {
    SubscriberStatus s;
    s.received = queue_.pushed();
    s.dropped = queue_.dropped();
    s.matched_writers = matched_writers_.load();
    s.alive_writers = alive_writers_.load();
    s.deadline_missed = deadline_missed_.load();
    s.liveliness_lost = liveliness_lost_.load();
    s.listener_errors = listener_errors_.load();
    return s;
  }
  const std::string& topic() const { return topic_; }
  const std::string& profile() const { return profile_; }
  void set_recorder(Recorder* r) { recorder_.store(r, std::memory_order_release); }

 protected:
  Subscriber(std::string topic, std::string profile, std::size_t capacity, Overflow overflow,
             std::shared_ptr<TransportState> state, bool counted = true)
      : topic_(std::move(topic)),
        profile_(std::move(profile)),
        state_(std::move(state)),
        queue_(capacity, overflow, &state_->activity()),
        counted_(counted) {
    if (counted_ && !IsSensorTopic(topic_)) {
      awaiting_first_writer_ = true;
      state_->readers_awaiting_writer.fetch_add(1);
    }
  }
  // Implementations call it when the middleware reports the matched writers (any thread).
  void SetMatchedWriters(int32_t current) noexcept {
    matched_writers_.store(current);
    if (current > 0 && awaiting_first_writer_.exchange(false))
      state_->readers_awaiting_writer.fetch_sub(1);
  }
  // Called by implementations on a middleware thread: copies, never blocks, never throws.
  // Returns false when the queue dropped a sample.
  bool Deliver(const Msg& m) noexcept {
    const bool kept_all = queue_.Push(m);
    if (!counted_) return kept_all;
    if (!kept_all) state_->dropped.fetch_add(1, std::memory_order_relaxed);
    if (kept_all || queue_.overflow() == Overflow::kDropOldest)  // the new one was queued
      state_->received.fetch_add(1, std::memory_order_relaxed);
    return kept_all;
  }
  void CountListenerError() noexcept {
    listener_errors_++;
    state_->listener_errors.fetch_add(1, std::memory_order_relaxed);
  }
  TransportState& state() { return *state_; }
  bool QueueFull() const { return queue_.full(); }
  // Overflow::kBackpressure: move samples that the middleware still holds into the queue while
  // it has room (called on the worker thread from Take).
  virtual void Refill() noexcept {}

  std::atomic<int32_t> matched_writers_{0};
  std::atomic<int32_t> alive_writers_{0};
  std::atomic<int32_t> deadline_missed_{0};
  std::atomic<int32_t> liveliness_lost_{0};
  std::atomic<uint64_t> listener_errors_{0};

 private:
  std::string topic_, profile_;
  std::shared_ptr<TransportState> state_;  // declared before queue_: outlives it
  BoundedQueue<Msg> queue_;
  std::atomic<Recorder*> recorder_{nullptr};
  const bool counted_;                              // EndpointOptions::counted
  std::atomic<bool> awaiting_first_writer_{false};  // counted in readers_awaiting_writer
  RecordTap tap_;
};

// Creates typed endpoints. One per process (FastDdsTransport owns the DomainParticipant).
// Endpoints may be destroyed before or after their transport (they share its state); a node
// should still destroy its endpoints first so the participant goes away with the transport.
class Transport {
 public:
  static constexpr std::size_t kEventCapacity = TransportState::kEventCapacity;
  Transport() : state_(std::make_shared<TransportState>()) {}
  virtual ~Transport() = default;
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  // Throws std::runtime_error naming topic and profile when the middleware cannot create it.
  template <class Msg>
  std::unique_ptr<Publisher<Msg>> CreatePublisher(EndpointOptions options = {}) {
    Complete<Msg>(&options);
    auto p = DoCreatePublisher(static_cast<const Msg*>(nullptr), options);
    p->set_recorder(recorder_);
    p->set_retry(options.retry);
    return p;
  }
  template <class Msg>
  std::unique_ptr<Subscriber<Msg>> CreateSubscriber(EndpointOptions options = {}) {
    Complete<Msg>(&options);
    auto s = DoCreateSubscriber(static_cast<const Msg*>(nullptr), options);
    s->set_recorder(recorder_);
    return s;
  }

  // Status events of every endpoint of this transport, for the worker.
  BoundedQueue<StatusEvent>& events() { return state_->events(); }
  // Notified whenever a sample or an event arrives on any endpoint of this transport.
  Activity& activity() { return state_->activity(); }
  // Totals over every endpoint this transport created (also after they are gone).
  TransportCounters counters() const { return state_->counters(); }
  const std::shared_ptr<TransportState>& state() const { return state_; }
  // Endpoints created AFTER this call hand their samples to recorder (not owned; nullptr = off).
  void set_recorder(Recorder* recorder) { recorder_ = recorder; }
  // The cell every endpoint created AFTER this call is in, unless its options name one: its
  // Tonus topics get the namespace "rt/<cell>/tonus/..." (docs/dds.md, "Cells"). "" = the
  // default names. Throws std::invalid_argument for an invalid id (msg::CheckCellId).
  void set_cell(const std::string& cell) {
    if (const std::string why = msg::CheckCellId(cell); !why.empty())
      throw std::invalid_argument(why);
    cell_ = cell;
  }
  const std::string& cell() const { return cell_; }

  // Pushes an event (implementations, and tests of nodes through InMemoryTransport).
  void PostEvent(StatusKind kind, std::string_view topic, int32_t total_count,
                 int32_t current_count) noexcept {
    state_->PostEvent(kind, topic, total_count, current_count);
  }

 protected:
#define TONUS_DDS_DECLARE_FACTORY(T)                                                        \
  virtual std::unique_ptr<Publisher<msg::T>> DoCreatePublisher(const msg::T*,               \
                                                               const EndpointOptions&) = 0; \
  virtual std::unique_ptr<Subscriber<msg::T>> DoCreateSubscriber(const msg::T*,             \
                                                                 const EndpointOptions&) = 0;
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_DECLARE_FACTORY)
#undef TONUS_DDS_DECLARE_FACTORY

 private:
  template <class Msg>
  void Complete(EndpointOptions* o) const {
    if (o->topic.empty()) o->topic = std::string(msg::MessageTraits<Msg>::kTopic);
    // The one place a cell turns into topic names: every node, the status reporter, the replay
    // and the monitor create their endpoints here.
    o->topic = msg::CellTopic(o->cell ? *o->cell : cell_, msg::BaseTopic(o->topic));
    if (o->profile.empty()) o->profile = DefaultProfile<Msg>();
  }
  std::shared_ptr<TransportState> state_;
  Recorder* recorder_ = nullptr;
  std::string cell_;
};

int64_t SteadyNowNs() noexcept;
int64_t SystemNowNs() noexcept;

template <class Msg>
void RecordTap::Tap(Recorder* recorder, const Msg& m, std::string_view topic,
                    std::string_view profile, RecordedSample::Direction direction) noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  if (buffer_.size() < MaxSerializedSize<Msg>()) buffer_.resize(MaxSerializedSize<Msg>());
  const std::size_t n = SerializeInto(m, buffer_.data(), buffer_.size());
  if (n == 0) return;
  RecordedSample s;
  s.topic = topic;
  s.dds_type = msg::MessageTraits<Msg>::kDdsType;
  s.ros_type = msg::MessageTraits<Msg>::kRosType;
  s.profile = profile;
  s.cdr = buffer_.data();
  s.cdr_size = n;
  s.stamp_ns = m.stamp_ns;
  s.log_time_ns = SystemNowNs();
  s.direction = direction;
  recorder->Record(s);
}

}  // namespace tonus::dds
