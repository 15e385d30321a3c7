#include "services/viz/viz_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "core/csv.hpp"
#include "dds/cdr.hpp"
#include "dds/transport.hpp"
#include "messages/topics.hpp"

namespace tonus::viz_service {

bool VizNodeConfig::IsValid(std::string* why) const {
  if (!view.IsValid(why) || !server.IsValid(why)) return false;
  if (dds_queue < 1) {
    *why = "viz.dds_queue = 0 must be >= 1";
    return false;
  }
  if (!(transforms_period_s > 0.0)) {
    *why = "viz.transforms_period_s = " + std::to_string(transforms_period_s) + " must be > 0 (s)";
    return false;
  }
  if (!(report_period_s > 0.0)) {
    *why = "viz.report_period_s = " + std::to_string(report_period_s) + " must be > 0 (s)";
    return false;
  }
  return true;
}

namespace {

// The live profile of a DDS topic (dds::DefaultProfile of its type).
std::string ProfileOf(const std::string& dds_type) {
  std::string profile;
#define TONUS_VIZ_PROFILE(T) \
  if (dds_type == msg::MessageTraits<msg::T>::kDdsType) profile = dds::DefaultProfile<msg::T>();
  TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_VIZ_PROFILE)
#undef TONUS_VIZ_PROFILE
  return profile;
}

template <class Msg>
bool Decode(const dds::RawSample& s, Msg* out) {
  std::string why;
  return dds::Deserialize(s.bytes.data(), s.size, out, &why);
}

}  // namespace

VizNode::VizNode(const VizNodeConfig& config, dds::FastDdsTransport& transport,
                 const std::string& profile_override)
    : config_(config),
      transport_(transport),
      table_(MakeChannelTable()),
      queue_(std::make_shared<dds::RawQueue>(config.dds_queue, dds::Overflow::kDropOldest,
                                             &transport.activity())),
      server_(config.server, table_, "tonus-viz"),
      view_(config.view,
            ChannelIds{table_.scene, table_.transforms, table_.log, table_.dashboard}) {
  for (std::size_t i = 0; i < table_.channels.size(); ++i) {
    if (table_.dds_topics[i].empty()) continue;  // a derived channel
    dds::RawEndpointOptions o;
    o.topic = table_.dds_topics[i];
    o.dds_type = table_.dds_types[i];
    // The status topics and the calibration keep their own profiles under --lossless too (as
    // their writers do: transient local, never replayed at replay speed).
    const bool diagnostics = o.topic == msg::kTopicStatus || o.topic == msg::kTopicMyoStatus;
    const bool own_profile = diagnostics || o.topic == msg::kTopicCalibration;
    o.profile = profile_override.empty() || own_profile ? ProfileOf(o.dds_type) : profile_override;
    o.stream = table_.channels[i].id;
    // Ready (--ready-file) once every pipeline topic's writer matched; the sensors' writer (the
    // replay) starts after, tonus-myo's status may never come.
    o.wait_for_writer = !dds::IsSensorTopic(o.topic) && !diagnostics;
    readers_.push_back(transport.CreateRawSubscriber(o, queue_));
  }
}

void VizNode::Handle(const dds::RawSample& s, std::vector<Derived>* derived) {
  ++inputs_;
  server_.Publish(
      s.stream, static_cast<uint64_t>(s.arrival_system_ns), s.arrival_steady_ns,
      std::make_shared<const std::string>(reinterpret_cast<const char*>(s.bytes.data()), s.size));
  const std::string& type = table_.dds_types[s.stream - 1];
  const int64_t steady = s.arrival_steady_ns, system = s.arrival_system_ns;
  bool ok = true;
  if (type == msg::MessageTraits<msg::EmgSample>::kDdsType) {
    msg::EmgSample m;
    if ((ok = Decode(s, &m))) view_.OnSensor(m.armband, true, steady);
  } else if (type == msg::MessageTraits<msg::ImuSample>::kDdsType) {
    msg::ImuSample m;
    if ((ok = Decode(s, &m))) view_.OnSensor(m.armband, false, steady);
  } else if (type == msg::MessageTraits<msg::Calibration>::kDdsType) {
    msg::Calibration m;
    if ((ok = Decode(s, &m))) view_.OnCalibration(m);
  } else if (type == msg::MessageTraits<msg::ArmPosture>::kDdsType) {
    msg::ArmPosture m;
    if ((ok = Decode(s, &m))) view_.OnPosture(m);
  } else if (type == msg::MessageTraits<msg::ArmStiffness>::kDdsType) {
    msg::ArmStiffness m;
    if ((ok = Decode(s, &m))) view_.OnStiffness(m, steady, derived);
  } else if (type == msg::MessageTraits<msg::AdmittanceCommand>::kDdsType) {
    msg::AdmittanceCommand m;
    if ((ok = Decode(s, &m))) view_.OnAdmittance(m, system, derived);
  } else if (type == msg::MessageTraits<msg::MyoStatus>::kDdsType) {
    msg::MyoStatus m;
    if ((ok = Decode(s, &m))) view_.OnMyoStatus(m, steady, system, derived);
  } else if (type == msg::MessageTraits<msg::ProcessStatus>::kDdsType) {
    msg::ProcessStatus m;
    if ((ok = Decode(s, &m))) view_.OnProcessStatus(m, system, derived);
  }
  if (!ok) ++undecodable_;  // forwarded all the same: Foxglove shows what arrived
}

void VizNode::Report(bool final) {
  const ServerStats st = server_.stats();
  uint64_t dds_dropped = queue_->dropped();
  if (!final && st.frames_dropped == reported_dropped_) return;
  reported_dropped_ = st.frames_dropped;
  spdlog::log(final || st.frames_dropped == 0 ? spdlog::level::info : spdlog::level::warn,
              "viz: {} samples in ({} dropped before the worker, {} undecodable), {} frames sent "
              "to {} clients now ({} so far), {} dropped for slow clients; DDS arrival -> "
              "WebSocket write p50 {:.1f} us, p99 {:.1f} us, max {:.1f} us over {} frames",
              inputs_, dds_dropped, undecodable_, st.frames_sent, st.clients, st.connections,
              st.frames_dropped, static_cast<double>(st.latency_p50_ns) * 1e-3,
              static_cast<double>(st.latency_p99_ns) * 1e-3,
              static_cast<double>(st.latency_max_ns) * 1e-3, st.latency_count);
}

int VizNode::Run(service::ShutdownFlag shutdown, service::NodeCounts* counts,
                 const std::string& ports_file) {
  server_.Start();
  spdlog::info("viz: Foxglove WebSocket on ws://{}:{}, dashboard on http://{}:{}/ ({} channels)",
               config_.server.address, server_.ws_port(), config_.server.address,
               server_.http_port(), table_.channels.size());
  if (!ports_file.empty())
    core::WriteFileAtomically(ports_file,
                              "ws_port: " + std::to_string(server_.ws_port()) +
                                  "\nhttp_port: " + std::to_string(server_.http_port()) + "\n");
  auto period = [](double s) { return static_cast<int64_t>(s * 1e9); };
  int64_t next_tf = 0, next_report = service::SteadyNowNs() + period(config_.report_period_s);
  std::vector<Derived> derived;
  dds::RawSample sample;
  while (!shutdown.requested()) {
    queue_->WaitPop(&sample, std::chrono::milliseconds(100));
    derived.clear();
    do {
      if (sample.size > 0) Handle(sample, &derived);
      sample.size = 0;
    } while (queue_->TryPop(&sample));
    const int64_t now = service::SteadyNowNs();
    if (now >= next_tf) {
      view_.Transforms(service::SystemNowNs(), &derived);
      next_tf = now + period(config_.transforms_period_s);
    }
    const ServerStats st = server_.stats();
    view_.set_dropped(st.frames_dropped);
    const auto system = static_cast<uint64_t>(service::SystemNowNs());
    for (auto& d : derived)
      server_.Publish(d.channel, system, 0, std::make_shared<const std::string>(std::move(d.json)));
    // inputs: samples taken; outputs: frames handed to sockets; failures: frames dropped for
    // slow clients (the process status carries them, docs/viz.md).
    if (counts != nullptr) counts->Set(inputs_, st.frames_sent, undecodable_, st.frames_dropped);
    service::LogStatusEvents(transport_, "viz");  // matches, lost samples, incompatible QoS
    if (now >= next_report) {
      Report(false);
      next_report = now + period(config_.report_period_s);
    }
  }
  Report(true);
  server_.Stop();
  return 0;
}

}  // namespace tonus::viz_service
