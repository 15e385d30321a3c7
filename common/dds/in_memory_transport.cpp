#include "dds/in_memory_transport.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace tonus::dds {

// A type-erased subscription: the subscriber object, its type and two thunks.
struct InMemoryTransport::Registry {
  struct Entry {
    std::string topic;
    std::string_view type;
    void* subscriber;
    void (*deliver)(void* subscriber, const void* msg);
    void (*status)(void* subscriber, StatusKind kind);
  };
  std::mutex mutex;
  std::vector<Entry> entries;
  std::map<std::string, uint64_t, std::less<>> refusals;  // topic -> writes still to refuse
  uint64_t refused = 0;
  std::shared_ptr<TransportState> state;  // the transport's, shared: valid in either order

  int32_t Count(const std::string& topic, std::string_view type) {
    std::lock_guard<std::mutex> lock(mutex);
    return static_cast<int32_t>(std::count_if(entries.begin(), entries.end(), [&](const Entry& e) {
      return e.topic == topic && e.type == type;
    }));
  }
};

namespace {

template <class Msg>
class MemSubscriber final : public Subscriber<Msg> {
 public:
  MemSubscriber(std::shared_ptr<InMemoryTransport::Registry> reg, const EndpointOptions& o)
      : Subscriber<Msg>(o.topic, o.profile, o.queue_capacity, o.overflow, reg->state, o.counted),
        reg_(std::move(reg)) {
    std::lock_guard<std::mutex> lock(reg_->mutex);
    reg_->entries.push_back(
        {o.topic, msg::MessageTraits<Msg>::kDdsType, this, &DeliverThunk, &StatusThunk});
  }
  ~MemSubscriber() override {
    std::lock_guard<std::mutex> lock(reg_->mutex);
    auto& v = reg_->entries;
    v.erase(
        std::remove_if(v.begin(), v.end(), [this](const auto& e) { return e.subscriber == this; }),
        v.end());
  }

 private:
  static void DeliverThunk(void* self, const void* m) {
    auto* s = static_cast<MemSubscriber*>(self);
    // One event per burst of drops, with the burst's running count, as the live transport.
    if (!s->Deliver(*static_cast<const Msg*>(m))) {
      ++s->dropped_in_burst_;
      if (s->dropped_in_burst_ == 1)
        s->reg_->state->PostEvent(StatusKind::kQueueOverflow, s->topic(), 1, 0);
    } else {
      s->dropped_in_burst_ = 0;
    }
  }
  static void StatusThunk(void* self, StatusKind kind) {
    auto* s = static_cast<MemSubscriber*>(self);
    switch (kind) {
      case StatusKind::kDeadlineMissed:
        s->deadline_missed_++;
        break;
      case StatusKind::kLivelinessLost:
        s->liveliness_lost_++;
        if (s->alive_writers_ > 0) s->alive_writers_--;
        break;
      case StatusKind::kLivelinessRegained:
        s->alive_writers_++;
        break;
      default:
        break;
    }
  }
  std::shared_ptr<InMemoryTransport::Registry> reg_;
  uint64_t dropped_in_burst_ = 0;
};

template <class Msg>
class MemPublisher final : public Publisher<Msg> {
 public:
  MemPublisher(std::shared_ptr<InMemoryTransport::Registry> reg, const EndpointOptions& o)
      : Publisher<Msg>(o.topic, o.profile, reg->state, o.counted), reg_(std::move(reg)) {}
  int32_t matched() const override {
    return reg_->Count(this->topic(), msg::MessageTraits<Msg>::kDdsType);
  }
  bool WaitForAcknowledgments(std::chrono::nanoseconds) override { return true; }  // synchronous

 protected:
  bool DoPublish(const Msg& m) noexcept override {
    std::lock_guard<std::mutex> lock(reg_->mutex);
    if (auto r = reg_->refusals.find(this->topic()); r != reg_->refusals.end() && r->second > 0) {
      --r->second;
      ++reg_->refused;
      return false;
    }
    for (const auto& e : reg_->entries) {
      if (e.topic == this->topic() && e.type == msg::MessageTraits<Msg>::kDdsType)
        e.deliver(e.subscriber, &m);
    }
    return true;
  }

 private:
  std::shared_ptr<InMemoryTransport::Registry> reg_;
};

}  // namespace

InMemoryTransport::InMemoryTransport() : registry_(std::make_shared<Registry>()) {
  registry_->state = state();
}

InMemoryTransport::~InMemoryTransport() = default;

void InMemoryTransport::InjectStatus(std::string_view topic, StatusKind kind) {
  int32_t n = 0;
  {
    std::lock_guard<std::mutex> lock(registry_->mutex);
    for (const auto& e : registry_->entries) {
      if (e.topic == topic) {
        e.status(e.subscriber, kind);
        ++n;
      }
    }
  }
  PostEvent(kind, topic, 1, n);
}

void InMemoryTransport::RefuseWrites(std::string_view topic, uint64_t count) {
  std::lock_guard<std::mutex> lock(registry_->mutex);
  registry_->refusals[std::string(topic)] = count;
}

uint64_t InMemoryTransport::writes_refused() const {
  std::lock_guard<std::mutex> lock(registry_->mutex);
  return registry_->refused;
}

#define TONUS_DDS_DEFINE_MEM_FACTORY(T)                                      \
  std::unique_ptr<Publisher<msg::T>> InMemoryTransport::DoCreatePublisher(   \
      const msg::T*, const EndpointOptions& o) {                             \
    return std::make_unique<MemPublisher<msg::T>>(registry_, o);             \
  }                                                                          \
  std::unique_ptr<Subscriber<msg::T>> InMemoryTransport::DoCreateSubscriber( \
      const msg::T*, const EndpointOptions& o) {                             \
    return std::make_unique<MemSubscriber<msg::T>>(registry_, o);            \
  }
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_DEFINE_MEM_FACTORY)

}  // namespace tonus::dds
