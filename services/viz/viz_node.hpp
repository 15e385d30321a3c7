#pragma once
// tonus-viz's node: a raw reader of every Tonus topic (dds/raw_subscriber.hpp) into one
// bounded queue, and one worker that forwards each sample's bytes unchanged to the Foxglove
// server (services/viz/server.hpp), decodes the ones the derived channels need and publishes
// what the view model (services/viz/view_model.hpp) derives from them.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "dds/fastdds_transport.hpp"
#include "dds/raw_subscriber.hpp"
#include "services/common/service.hpp"
#include "services/viz/protocol.hpp"
#include "services/viz/server.hpp"
#include "services/viz/view_model.hpp"

namespace tonus::viz_service {

struct VizNodeConfig {
  ViewConfig view;
  ServerConfig server;
  std::size_t dds_queue = 8192;  // samples between the DDS listeners and the worker (drop oldest)
  double transforms_period_s = 1.0;  // s between foxglove.FrameTransforms of the base frame
  double report_period_s = 10.0;     // s between log lines with the counts (when they changed)
  bool IsValid(std::string* why) const;
};

class VizNode {
 public:
  // Raw readers on `transport` (a transport of their own: see raw_subscriber.hpp), each on its
  // topic's live profile, or on `profile_override` when not empty (--lossless).
  VizNode(const VizNodeConfig& config, dds::FastDdsTransport& transport,
          const std::string& profile_override);
  // Starts the server, runs the worker until shutdown; returns the exit code.
  int Run(service::ShutdownFlag shutdown, service::NodeCounts* counts,
          const std::string& ports_file);

 private:
  void Handle(const dds::RawSample& s, std::vector<Derived>* derived);
  void Report(bool final);

  VizNodeConfig config_;
  dds::FastDdsTransport& transport_;  // its readers' status events are logged by Run
  ChannelTable table_;
  std::shared_ptr<dds::RawQueue> queue_;
  std::vector<std::unique_ptr<dds::RawSubscriber>> readers_;
  Server server_;
  ViewModel view_;
  uint64_t inputs_ = 0, undecodable_ = 0;
  uint64_t reported_dropped_ = 0;
};

}  // namespace tonus::viz_service
