// In-process Transport for unit tests of nodes: Publish copies the sample synchronously into the
// queue of every subscriber of the same topic and type (the same bounded queue path as live), so
// a test publishes, then runs the node's worker step, then checks its outputs. No QoS is emulated;
// tests drive the fail-safe paths with InjectStatus() (deadline missed, liveliness lost) and
// refused writes with RefuseWrites().
#pragma once

#include <memory>
#include <string_view>

#include "dds/transport.hpp"

namespace tonus::dds {

class InMemoryTransport final : public Transport {
 public:
  InMemoryTransport();
  ~InMemoryTransport() override;

  // Delivers a status event to every subscriber on topic (updates its status() counters) and
  // to events(), as the live transport does when DDS reports it.
  void InjectStatus(std::string_view topic, StatusKind kind);
  // The next `count` writes on topic are refused, as the middleware refuses a write when a
  // lossless history stays full or the transport has no buffer; later ones are accepted again.
  void RefuseWrites(std::string_view topic, uint64_t count);
  // Writes refused so far by RefuseWrites (every topic).
  uint64_t writes_refused() const;

  struct Registry;  // shared with the endpoints, so either may be destroyed first

 protected:
#define TONUS_DDS_OVERRIDE_FACTORY(T)                                                           \
  std::unique_ptr<Publisher<msg::T>> DoCreatePublisher(const msg::T*, const EndpointOptions&)   \
      override;                                                                                 \
  std::unique_ptr<Subscriber<msg::T>> DoCreateSubscriber(const msg::T*, const EndpointOptions&) \
      override;
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_OVERRIDE_FACTORY)
#undef TONUS_DDS_OVERRIDE_FACTORY

 private:
  std::shared_ptr<Registry> registry_;
};

}  // namespace tonus::dds
