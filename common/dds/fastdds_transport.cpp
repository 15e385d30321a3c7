#include "dds/fastdds_transport.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/flowcontrol/FlowControllerDescriptor.hpp>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <typeinfo>

#include "AdmittanceCommand_PubSubTypes.h"
#include "ArmImpedance_PubSubTypes.h"
#include "ArmPosture_PubSubTypes.h"
#include "ArmStiffness_PubSubTypes.h"
#include "Calibration_PubSubTypes.h"
#include "Coactivation_PubSubTypes.h"
#include "EmgSample_PubSubTypes.h"
#include "ImuSample_PubSubTypes.h"
#include "MyoStatus_PubSubTypes.h"
#include "ProcessStatus_PubSubTypes.h"
#include "RobotState_PubSubTypes.h"
#include "dds/convert.hpp"
#include "dds/fastdds_log.hpp"
#include "dds/fault_injection.hpp"
#include "dds/network_interfaces.hpp"
#include "dds/participant_id.hpp"

namespace tonus::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr char kFlowControllerName[] = "tonus_replay_flow";

template <class Msg>
struct PubSubTypeOf;
#define TONUS_DDS_PUBSUB_OF(T)              \
  template <>                               \
  struct PubSubTypeOf<msg::T> {             \
    using type = msg::dds_::T##_PubSubType; \
  };
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_PUBSUB_OF)
#undef TONUS_DDS_PUBSUB_OF

// XML files are loaded once per process (loading twice reports duplicated profiles).
void LoadProfilesOnce(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (path.empty() || loaded.count(path) != 0) return;
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("DDS QoS profiles file '" + path +
                             "' could not be loaded (missing or invalid XML; Fast DDS logs why)");
  loaded.insert(path);
}

// DDS Security with the builtin plugins of Fast DDS (authentication PKI-DH, access control
// Access-Permissions, cryptography AES-GCM-GMAC), on top of the profile's QoS and transports.
// Files from config.security_dir/<role>/ (deploy/security/tonus-security init); a missing one is
// a setup error naming it (CheckSecurityFiles, before anything else of the participant).
void CheckSecurityFiles(const DdsConfig& config) {
  if (config.security_dir.empty()) return;
  const std::string missing = MissingSecurityFile(config.security_dir, config.security_role);
  if (!missing.empty())
    throw std::runtime_error("DDS security: '" + missing + "' is missing or unreadable (role '" +
                             config.security_role + "', --secure " + config.security_dir +
                             "; deploy/security/tonus-security init DIR writes it)");
}

void ApplySecurity(const DdsConfig& config, fdds::DomainParticipantQos* pqos) {
  std::error_code ec;
  const std::string dir =
      std::filesystem::absolute(config.security_dir + "/" + config.security_role, ec).string();
  auto uri = [&dir](const char* file) { return "file://" + dir + "/" + file; };  // file:///abs
  auto& props = pqos->properties().properties();
  auto set = [&props](const std::string& name, const std::string& value) {
    props.emplace_back(name, value);
  };
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.";
  const std::string acl = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(pki + "identity_ca", uri("identity_ca.pem"));
  set(pki + "identity_certificate", uri("cert.pem"));
  set(pki + "private_key", uri("key.pem"));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(acl + "permissions_ca", uri("permissions_ca.pem"));
  set(acl + "governance", uri("governance.p7s"));
  set(acl + "permissions", uri("permissions.p7s"));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// Discovery Server client (docs/deployment-hosts.md): the participant announces itself to, and
// learns its peers from, one server at config.discovery_server instead of multicasting. The
// server's GUID prefix is the one `fastdds discovery -i ID` gives server ID.
// Returns the server's address, parsed.
DiscoveryServerAddress ApplyDiscoveryServer(const DdsConfig& config,
                                            fdds::DomainParticipantQos* pqos) {
  DiscoveryServerAddress address;
  const std::string error = ParseDiscoveryServer(config.discovery_server, &address);
  if (!error.empty()) throw std::runtime_error("DDS: discovery server " + error);
  frtps::RemoteServerAttributes server;
  if (!frtps::get_server_client_default_guidPrefix(config.discovery_server_id, server.guidPrefix))
    throw std::runtime_error("DDS: no default GUID prefix for discovery server id " +
                             std::to_string(config.discovery_server_id));
  eprosima::fastrtps::rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, address.ip);
  locator.port = static_cast<uint32_t>(address.port);
  server.metatrafficUnicastLocatorList.push_back(locator);
  auto& discovery = pqos->wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
  discovery.m_DiscoveryServers.clear();
  discovery.m_DiscoveryServers.push_back(server);
  return address;
}

// A client of a server on another host needs an interface that host can reach before its
// participant exists (network_interfaces.hpp): waits for one, or throws naming what runs.
double WaitForNetworkOfRemoteServer(const DdsConfig& config,
                                    const DiscoveryServerAddress& address) {
  if (address.ip.rfind("127.", 0) == 0) return 0.0;  // the server is on this host
  const NetworkWait wait = WaitForReachableInterface(config.network_wait_s);
  if (!wait.reachable)
    throw std::runtime_error(
        "DDS: no network interface is up after waiting " + std::to_string(config.network_wait_s) +
        " s (dds.network_wait_s) for the discovery server " + config.discovery_server +
        " on another host: " + Describe(wait.interfaces) +
        ". A participant created now would announce only 127.0.0.1 and stay unreachable; start "
        "after the network is online (systemd: After=network-online.target)");
  return wait.waited_s;
}

// s a participant waits for another process of the host to finish choosing its id and creating its
// participant (~15-100 ms each here): past it, it goes on without the lock (noted in the log).
constexpr double kParticipantIdLockWaitS = 10.0;

bool UsesShm(const fdds::DomainParticipantQos& pqos) {
  if (pqos.transport().use_builtin_transports) return true;  // Fast DDS 2.9: UDPv4 and SHM
  for (const auto& descriptor : pqos.transport().user_transports)
    if (std::dynamic_pointer_cast<frtps::SharedMemTransportDescriptor>(descriptor)) return true;
  return false;
}

// Participant ids of this process' live participants, whatever their domain: Fast DDS 2.9
// refuses a second participant with an id already used in the process on any domain ("same ID
// already exists"), and the shared-memory files only show the ids of one domain. Fast DDS's
// automatic ids of UDP-only participants are in it too.
std::mutex ids_in_process_mutex;
std::set<int> ids_in_process;
std::mutex participant_creation_mutex;

// The participant id Fast DDS gave `participant`: GUID prefix bytes 8..11, little-endian (what
// RTPSDomain writes for the id).
int ParticipantIdOf(const fdds::DomainParticipant& participant) {
  const auto& prefix = participant.guid().guidPrefix.value;
  return static_cast<int>(
      static_cast<uint32_t>(prefix[8]) | (static_cast<uint32_t>(prefix[9]) << 8) |
      (static_cast<uint32_t>(prefix[10]) << 16) | (static_cast<uint32_t>(prefix[11]) << 24));
}

// Under shared memory, sets the participant id Tonus chooses (dds/participant_id.hpp), holding
// `lock` (to be kept until the participant exists and holds its ports). Returns what it did, for
// the log. A profile's explicit id is kept as it is.
std::string ApplyParticipantId(int domain, fdds::DomainParticipantQos* pqos,
                               std::unique_ptr<ParticipantIdLock>* lock,
                               std::unique_ptr<SharedPortHold>* discovery_port) {
  int32_t& id = pqos->wire_protocol().participant_id;
  if (id >= 0) return "participant id " + std::to_string(id) + " (from the participant profile)";
  if (!UsesShm(*pqos)) return "participant id chosen by Fast DDS (no shared-memory transport)";
  *lock = std::make_unique<ParticipantIdLock>(domain, kParticipantIdLockWaitS);
  std::set<int> ports_in_process;  // of ids other participants of this process hold
  {
    std::lock_guard<std::mutex> guard(ids_in_process_mutex);
    for (const int used : ids_in_process) {
      ports_in_process.insert(MetatrafficUnicastPort(domain, used));
      ports_in_process.insert(UserUnicastPort(domain, used));
    }
  }
  const ShmPortProbe probe = [ports_in_process](int port) {
    return ports_in_process.count(port) > 0 ? ShmPortState::kLive : ProbeShmPort(port);
  };
  if (AnyLiveParticipant(domain, probe))  // else nobody to be partitioned from
    *discovery_port = std::make_unique<SharedPortHold>(DiscoveryMulticastPort(domain));
  const ParticipantIdChoice choice = ChooseParticipantId(domain, probe);
  std::string note;
  if (choice.id >= 0) {
    id = choice.id;
    note = "participant id " + std::to_string(id) + " (shared memory; ids skipped: " +
           (choice.skipped.empty() ? std::string("none") : choice.skipped) + ")";
  } else {
    note = "participant id chosen by Fast DDS: no id 0.." + std::to_string(kMaxParticipantId) +
           " has free shared-memory ports (" + choice.skipped + ")";
  }
  if (!(*lock)->held()) note += "; chosen without the per-host id lock: " + (*lock)->why();
  return note;
}

}  // namespace

// The participant and what its endpoints need. Shared (shared_ptr) by the transport and every
// endpoint: the participant is deleted when the last of them goes, so no destruction order of
// transport and endpoints can leave an endpoint with a deleted writer/reader factory.
struct FastDdsTransport::Impl {
  DdsConfig config;
  double network_waited_s = 0.0;
  int participant_id = -1;  // as set in the QoS (-1: Fast DDS chose)
  int id_in_process = -1;   // the id Fast DDS gave it (in ids_in_process)
  std::string participant_id_note;
  std::shared_ptr<TransportState> state;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::mutex mutex;  // topics
  std::map<std::string, fdds::Topic*> topics;

  ~Impl() {
    if (participant != nullptr) {
      participant->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
      std::lock_guard<std::mutex> guard(ids_in_process_mutex);
      ids_in_process.erase(id_in_process);
    }
  }

  fdds::Topic* GetTopic(const std::string& name, const fdds::TypeSupport& type) {
    std::lock_guard<std::mutex> lock(mutex);
    const std::string type_name = type.get_type_name();
    const fdds::TypeSupport registered = participant->find_type(type_name);
    if (registered.empty()) {
      if (type.register_type(participant) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("DDS: cannot register type '" + type_name + "'");
    } else if (typeid(*registered.get()) != typeid(*type.get())) {
      // A raw (bytes-only) and a typed support of one name would decode each other's samples.
      throw std::runtime_error("DDS: type '" + type_name +
                               "' is already registered with another type support in this "
                               "participant (raw and typed endpoints need two transports)");
    }
    auto it = topics.find(name);
    if (it != topics.end()) {
      if (it->second->get_type_name() != type_name)
        throw std::runtime_error("DDS topic '" + name + "' already exists with type '" +
                                 it->second->get_type_name() + "', requested '" + type_name + "'");
      return it->second;
    }
    fdds::Topic* t = participant->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr)
      throw std::runtime_error("DDS: cannot create topic '" + name + "' of type '" + type_name +
                               "'");
    topics[name] = t;
    return t;
  }

  void Post(StatusKind kind, const std::string& topic, int32_t total, int32_t current) noexcept {
    state->PostEvent(kind, topic, total, current);
  }
};

namespace testing {
namespace {
std::mutex join_loss_mutex;
JoinLoss join_loss;
}  // namespace
void SetJoinLoss(int every, int within) {
  if (every < 2 || within < 0 || within > 1000000)
    throw std::invalid_argument("join loss: every = " + std::to_string(every) +
                                ", within = " + std::to_string(within) +
                                " (want every >= 2 and within in [0, 1000000])");
  std::lock_guard<std::mutex> lock(join_loss_mutex);
  join_loss = JoinLoss{every, within};
}
JoinLoss GetJoinLoss() {
  std::lock_guard<std::mutex> lock(join_loss_mutex);
  return join_loss;
}
}  // namespace testing

namespace {

// testing::SetJoinLoss: each UDPv4 transport of the participant becomes a test_UDPv4Transport
// with the same interfaces and buffers that loses every `every`-th of the first `within` messages
// to each destination.
void UseJoinLoss(const testing::JoinLoss& loss, fdds::DomainParticipantQos* pqos) {
  struct Sent {
    std::mutex mutex;
    std::map<std::pair<std::string, uint32_t>, int> count;  // (address, port) -> messages
  };
  auto sent = std::make_shared<Sent>();
  bool replaced = false;
  // The descriptors from the XML are shared with the profile registry: replace, not modify.
  for (auto& descriptor : pqos->transport().user_transports) {
    const auto udp =
        std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(descriptor);
    if (!udp) continue;
    auto lossy = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
    lossy->interfaceWhiteList = udp->interfaceWhiteList;
    lossy->sendBufferSize = udp->sendBufferSize;
    lossy->receiveBufferSize = udp->receiveBufferSize;
    lossy->maxMessageSize = udp->maxMessageSize;
    lossy->locator_filter_ = [sent, loss](const eprosima::fastdds::rtps::Locator& to) {
      std::lock_guard<std::mutex> lock(sent->mutex);
      const int n = ++sent->count[{eprosima::fastrtps::rtps::IPLocator::toIPv4string(to), to.port}];
      return n <= loss.within && n % loss.every == 0;
    };
    descriptor = lossy;
    replaced = true;
  }
  if (!replaced)
    throw std::runtime_error(
        "DDS: a join loss needs a UDPv4 transport, and the participant has none (profile or "
        "dds.transport: use udp or both)");
}

// Under security a refused endpoint is most often one the role's permissions do not allow.
std::string NotPermittedHint(const FastDdsTransport::Impl& impl, const char* what) {
  if (impl.config.security_dir.empty()) return "";
  return std::string(": is role '") + impl.config.security_role + "' permitted to " + what +
         " it? (" + impl.config.security_dir + "/" + impl.config.security_role +
         "/permissions.xml; tonus-security roles lists every role's topics)";
}

// A reader of topic `name` (type support `type`) with the data_reader profile `profile`, every
// status to `listener`. Throws naming topic, type and profile.
fdds::DataReader* CreateReader(FastDdsTransport::Impl& impl, const std::string& name,
                               const fdds::TypeSupport& type, const std::string& profile,
                               fdds::DataReaderListener* listener) {
  fdds::Topic* topic = impl.GetTopic(name, type);
  fdds::DataReaderQos qos;
  if (impl.subscriber->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("DDS: no data_reader profile '" + profile + "' in '" +
                             impl.config.profiles_xml + "' (topic '" + name + "')");
  fdds::DataReader* reader =
      impl.subscriber->create_datareader(topic, qos, listener, fdds::StatusMask::all());
  if (reader == nullptr)
    throw std::runtime_error("DDS: cannot create a reader on '" + name + "' (type '" +
                             type.get_type_name() + "') with profile '" + profile + "'" +
                             NotPermittedHint(impl, "subscribe"));
  return reader;
}

template <class Msg>
class FastPublisher final : public Publisher<Msg>, private fdds::DataWriterListener {
  using D = typename DdsTypeOf<Msg>::type;

 public:
  FastPublisher(std::shared_ptr<FastDdsTransport::Impl> impl, const EndpointOptions& o)
      : Publisher<Msg>(o.topic, o.profile, impl->state, o.counted),
        impl_(std::move(impl)),
        stop_(o.retry.stop) {
    fdds::TypeSupport type(new typename PubSubTypeOf<Msg>::type());
    fdds::Topic* topic = impl_->GetTopic(o.topic, type);
    fdds::DataWriterQos qos;
    if (impl_->publisher->get_datawriter_qos_from_profile(o.profile, qos) !=
        ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS: no data_writer profile '" + o.profile + "' in '" +
                               impl_->config.profiles_xml + "' (topic '" + o.topic + "')");
    // XCDR1 on the wire whatever the profile says: Cyclone DDS and ROS 2 read plain CDR of
    // @final types; 2.9.1's XML parser has no data representation element.
    qos.representation().m_value.clear();
    qos.representation().m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
    if (o.profile == impl_->config.flow_controlled_profile &&
        impl_->config.flow_max_bytes_per_period > 0) {
      qos.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
      qos.publish_mode().flow_controller_name = kFlowControllerName;
    }
    // Keep-all reliable = a lossless stream: new readers are brought in sync before the next
    // write (SyncNewReaders).
    sync_new_readers_ = qos.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS &&
                        qos.history().kind == fdds::KEEP_ALL_HISTORY_QOS;
    writer_ = impl_->publisher->create_datawriter(topic, qos, this, fdds::StatusMask::all());
    if (writer_ == nullptr)
      throw std::runtime_error("DDS: cannot create a writer on '" + o.topic + "' with profile '" +
                               o.profile + "'" + NotPermittedHint(*impl_, "publish"));
  }
  ~FastPublisher() override { impl_->publisher->delete_datawriter(writer_); }
  int32_t matched() const override { return matched_.load(); }
  bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) override {
    const int64_t ns = timeout.count();
    const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ns / 1000000000),
                                           static_cast<uint32_t>(ns % 1000000000));
    return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }

 protected:
  bool DoPublish(const Msg& m) noexcept override {
    try {
      if (sync_new_readers_) SyncNewReaders();
      D d;
      ToDds(m, &d);
      return writer_->write(&d);
    } catch (...) {
      return false;
    }
  }

 private:
  // A reader that matched while the stream runs must see a heartbeat before any sample it can
  // take. Cyclone DDS (so ROS 2 on rmw_cyclonedds) accepts a non-Cyclone writer's samples
  // before its first heartbeat and, on that heartbeat, treats every sequence number up to the
  // announced last one as history: a sample lost on the wire in between (a full socket buffer
  // of a process that is still busy with discovery) is never asked for again, a silent hole.
  // So the first write after a match waits until every matched reader has acknowledged all
  // that was written (the new one can only do that after a heartbeat): nothing new is on the
  // wire before the new reader's join point, and everything after it is repaired as usual.
  // Costs one heartbeat round trip per match (10 ms heartbeats in tonus_replay_lossless);
  // bounded like a blocked write (kLosslessWriteDeadlineS) and by the retry policy's stop.
  // Worker thread (DoPublish), never a DDS callback.
  void SyncNewReaders() {
    const int32_t total = matches_total_.load(std::memory_order_acquire);
    if (total == matches_synced_) return;
    matches_synced_ = total;
    const auto start = std::chrono::steady_clock::now();
    const auto budget = std::chrono::duration<double>(kLosslessWriteDeadlineS);
    const eprosima::fastrtps::Duration_t slice(0, 100'000'000u);  // 100 ms: checks stop()
    while (writer_->wait_for_acknowledgments(slice) != ReturnCode_t::RETCODE_OK) {
      if (std::chrono::steady_clock::now() - start > budget || (stop_ && stop_())) return;
    }
  }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_.store(s.current_count);
    if (s.current_count_change > 0) matches_total_.store(s.total_count, std::memory_order_release);
    impl_->Post(s.current_count_change > 0 ? StatusKind::kMatched : StatusKind::kUnmatched,
                this->topic(), s.total_count, s.current_count);
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& s) override {
    impl_->Post(StatusKind::kOfferedDeadlineMissed, this->topic(), s.total_count, 0);
  }
  void on_offered_incompatible_qos(fdds::DataWriter*,
                                   const fdds::OfferedIncompatibleQosStatus& s) override {
    impl_->Post(StatusKind::kIncompatibleQos, this->topic(), s.total_count,
                static_cast<int32_t>(s.last_policy_id));
  }
  void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& s) override {
    impl_->Post(StatusKind::kWriterLivelinessLost, this->topic(), s.total_count, 0);
  }

  std::shared_ptr<FastDdsTransport::Impl> impl_;  // keeps the participant alive
  fdds::DataWriter* writer_ = nullptr;
  std::atomic<int32_t> matched_{0};
  bool sync_new_readers_ = false;          // keep-all reliable profile (SyncNewReaders)
  std::atomic<int32_t> matches_total_{0};  // readers ever matched (DDS total_count)
  int32_t matches_synced_ = 0;             // worker thread: matches already synced
  std::function<bool()> stop_;             // EndpointOptions::retry.stop (SIGTERM)
};

template <class Msg>
class FastSubscriber final : public Subscriber<Msg>, private fdds::DataReaderListener {
  using D = typename DdsTypeOf<Msg>::type;

 public:
  FastSubscriber(std::shared_ptr<FastDdsTransport::Impl> impl, const EndpointOptions& o)
      : Subscriber<Msg>(o.topic, o.profile, o.queue_capacity, o.overflow, impl->state, o.counted),
        impl_(std::move(impl)),
        overflow_(o.overflow) {
    reader_ =
        CreateReader(*impl_, o.topic, fdds::TypeSupport(new typename PubSubTypeOf<Msg>::type()),
                     o.profile, this);
  }
  ~FastSubscriber() override { impl_->subscriber->delete_datareader(reader_); }

 private:
  // Middleware thread: take everything available, copy into the bounded queue. Never blocks on
  // the worker, never throws (an exception is counted in listener_errors).
  void on_data_available(fdds::DataReader* reader) override { TakeAvailable(reader, false); }
  void Refill() noexcept override { TakeAvailable(reader_, true); }

  // In kBackpressure mode the listener and the worker (Refill) both take; take_mutex_ keeps
  // samples in order. The listener only try-locks: Fast DDS calls it holding the reader's own
  // mutex, which the worker's take_next_sample needs (waiting would deadlock). When the worker
  // holds the lock it is taking anyway; the listener wakes it so it takes the new sample too.
  void TakeAvailable(fdds::DataReader* reader, bool worker) noexcept {
    if (reader == nullptr) return;
    const bool backpressure = overflow_ == Overflow::kBackpressure;
    std::unique_lock<std::mutex> lock(take_mutex_, std::defer_lock);
    if (backpressure) {
      if (worker) {
        lock.lock();
      } else if (!lock.try_lock()) {
        this->state().activity().Notify();
        return;
      }
    }
    try {
      D d;
      Msg m;
      fdds::SampleInfo info;
      while ((!backpressure || !this->QueueFull()) &&
             reader->take_next_sample(&d, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        FromDds(d, &m);
        if (!this->Deliver(m)) {
          if (!overflowing_) impl_->Post(StatusKind::kQueueOverflow, this->topic(), 1, 0);
          overflowing_ = true;
        } else {
          overflowing_ = false;
        }
      }
    } catch (...) {
      this->CountListenerError();
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    this->SetMatchedWriters(s.current_count);
    impl_->Post(s.current_count_change > 0 ? StatusKind::kMatched : StatusKind::kUnmatched,
                this->topic(), s.total_count, s.current_count);
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override {
    this->deadline_missed_.store(s.total_count);
    impl_->Post(StatusKind::kDeadlineMissed, this->topic(), s.total_count, 0);
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    this->alive_writers_.store(s.alive_count);
    if (s.not_alive_count_change > 0) {
      this->liveliness_lost_ += s.not_alive_count_change;
      impl_->Post(StatusKind::kLivelinessLost, this->topic(), this->liveliness_lost_.load(),
                  s.alive_count);
    }
    if (s.alive_count_change > 0)
      impl_->Post(StatusKind::kLivelinessRegained, this->topic(), s.alive_count, s.alive_count);
  }
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
    if (s.total_count_change > 0)
      this->state().sample_lost.fetch_add(static_cast<uint64_t>(s.total_count_change));
    impl_->Post(StatusKind::kSampleLost, this->topic(), s.total_count, 0);
  }
  void on_requested_incompatible_qos(fdds::DataReader*,
                                     const fdds::RequestedIncompatibleQosStatus& s) override {
    impl_->Post(StatusKind::kIncompatibleQos, this->topic(), s.total_count,
                static_cast<int32_t>(s.last_policy_id));
  }

  std::shared_ptr<FastDdsTransport::Impl> impl_;  // keeps the participant alive
  fdds::DataReader* reader_ = nullptr;
  Overflow overflow_;
  std::mutex take_mutex_;
  bool overflowing_ = false;  // listener thread only: one kQueueOverflow event per burst
};

// Bytes-only type support: keeps the serialized payload (encapsulation header included) as it
// came, for bridges that forward it (dds/raw_subscriber.hpp). Registered under the topic's
// own type name so it matches the typed writers of other participants.
struct RawBytes {
  uint32_t size = 0;
  std::array<uint8_t, RawSample::kCapacity> bytes{};
};

class RawPubSubType final : public fdds::TopicDataType {
 public:
  explicit RawPubSubType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = static_cast<uint32_t>(RawSample::kCapacity);
    m_isGetKeyDefined = false;
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto* raw = static_cast<const RawBytes*>(data);
    if (raw->size > payload->max_size || raw->size < 4) return false;
    std::memcpy(payload->data, raw->bytes.data(), raw->size);
    payload->length = raw->size;
    payload->encapsulation = raw->bytes[1] == 0x01 ? CDR_LE : CDR_BE;
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    auto* raw = static_cast<RawBytes*>(data);
    if (payload->length > raw->bytes.size()) {
      raw->size = 0;  // the listener counts it as oversize
      return true;
    }
    std::memcpy(raw->bytes.data(), payload->data, payload->length);
    raw->size = payload->length;
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto* raw = static_cast<const RawBytes*>(data);
    return [raw] { return raw->size; };
  }
  void* createData() override { return new RawBytes(); }
  void deleteData(void* data) override { delete static_cast<RawBytes*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

class FastRawSubscriber final : public RawSubscriber, private fdds::DataReaderListener {
 public:
  FastRawSubscriber(std::shared_ptr<FastDdsTransport::Impl> impl, const RawEndpointOptions& o,
                    std::shared_ptr<RawQueue> queue)
      : RawSubscriber(o.topic),
        impl_(std::move(impl)),
        queue_(std::move(queue)),
        stream_(o.stream) {
    if (!queue_) throw std::runtime_error("DDS raw reader on '" + o.topic + "': no queue");
    if (o.wait_for_writer) {
      awaiting_ = true;
      impl_->state->readers_awaiting_writer.fetch_add(1);
    }
    reader_ = CreateReader(*impl_, o.topic, fdds::TypeSupport(new RawPubSubType(o.dds_type)),
                           o.profile, this);
  }
  ~FastRawSubscriber() override {
    impl_->subscriber->delete_datareader(reader_);
    if (awaiting_.exchange(false)) impl_->state->readers_awaiting_writer.fetch_sub(1);
  }

 private:
  // Middleware thread: copy every available sample into the queue; never blocks beyond the
  // queue's lock, never throws.
  void on_data_available(fdds::DataReader* reader) override {
    try {
      fdds::SampleInfo info;
      while (reader->take_next_sample(&raw_, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        if (raw_.size == 0) {
          oversize_++;
          continue;
        }
        sample_.stream = stream_;
        sample_.size = raw_.size;
        sample_.arrival_steady_ns = SteadyNowNs();
        sample_.arrival_system_ns = SystemNowNs();
        std::memcpy(sample_.bytes.data(), raw_.bytes.data(), raw_.size);
        received_++;
        impl_->state->received.fetch_add(1, std::memory_order_relaxed);
        if (!queue_->Push(sample_)) {
          dropped_++;
          impl_->state->dropped.fetch_add(1, std::memory_order_relaxed);
        }
      }
    } catch (...) {
      impl_->state->listener_errors.fetch_add(1, std::memory_order_relaxed);
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    matched_.store(s.current_count);
    if (s.current_count > 0 && awaiting_.exchange(false))
      impl_->state->readers_awaiting_writer.fetch_sub(1);
    impl_->Post(s.current_count_change > 0 ? StatusKind::kMatched : StatusKind::kUnmatched, topic(),
                s.total_count, s.current_count);
  }
  // The typed subscribers' events, for the process that drains them (tonus-viz).
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
    impl_->Post(StatusKind::kSampleLost, topic(), s.total_count, 0);
  }
  void on_requested_incompatible_qos(fdds::DataReader*,
                                     const fdds::RequestedIncompatibleQosStatus& s) override {
    impl_->Post(StatusKind::kIncompatibleQos, topic(), s.total_count,
                static_cast<int32_t>(s.last_policy_id));
  }

  std::shared_ptr<FastDdsTransport::Impl> impl_;
  std::shared_ptr<RawQueue> queue_;
  std::atomic<bool> awaiting_{false};  // counted in readers_awaiting_writer
  fdds::DataReader* reader_ = nullptr;
  uint32_t stream_;
  RawBytes raw_;  // listener thread only (one listener thread per reader)
  RawSample sample_;
};

}  // namespace

std::unique_ptr<RawSubscriber> FastDdsTransport::CreateRawSubscriber(
    const RawEndpointOptions& options, std::shared_ptr<RawQueue> queue) {
  // In this transport's cell like every typed endpoint (Transport::Complete): tonus-viz --cell
  // names the default topics and must read its own cell's.
  RawEndpointOptions in_cell = options;
  in_cell.topic = msg::CellTopic(cell(), msg::BaseTopic(options.topic));
  return std::make_unique<FastRawSubscriber>(impl_, in_cell, std::move(queue));
}

FastDdsTransport::FastDdsTransport(const DdsConfig& config) : impl_(std::make_shared<Impl>()) {
  std::string why;
  if (!config.IsValid(&why)) throw std::runtime_error("DDS configuration: " + why);
  CheckSecurityFiles(config);
  impl_->config = config;
  impl_->state = state();
  set_cell(config.cell);
  LoadProfilesOnce(config.profiles_xml);
  InstallFastDdsLogOnce();
  auto* factory = fdds::DomainParticipantFactory::get_instance();

  fdds::DomainParticipantQos pqos = fdds::PARTICIPANT_QOS_DEFAULT;
  if (!config.participant_profile.empty() &&
      factory->get_participant_qos_from_profile(config.participant_profile, pqos) !=
          ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("DDS: no participant profile '" + config.participant_profile +
                             "' in '" + config.profiles_xml + "'");
  pqos.name(config.participant_name);
  if (config.lease_duration_s > 0.0) {
    auto& discovery = pqos.wire_protocol().builtin.discovery_config;
    const double lease = config.lease_duration_s;
    discovery.leaseDuration = eprosima::fastrtps::Duration_t(lease);
    // Announce at least three times per lease (the profile's 1 s stays when shorter).
    if (discovery.leaseDuration_announcementperiod.to_ns() * 3 > static_cast<int64_t>(lease * 1e9))
      discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(lease / 3.0);
  }
  if (config.transport != TransportKind::kProfile) {
    auto& t = pqos.transport();
    t.use_builtin_transports = false;
    t.user_transports.clear();
    if (config.transport == TransportKind::kShm || config.transport == TransportKind::kBoth)
      t.user_transports.push_back(std::make_shared<frtps::SharedMemTransportDescriptor>());
    if (config.transport == TransportKind::kUdp || config.transport == TransportKind::kBoth) {
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      for (const auto& ip : config.interface_whitelist) udp->interfaceWhiteList.emplace_back(ip);
      t.user_transports.push_back(udp);
    }
  }
  if (config.shm_healthy_check_timeout_ms > 0 || config.shm_port_queue_capacity > 0 ||
      config.shm_segment_size_bytes > 0) {
    // The descriptors from the XML are shared with the profile registry: replace, not modify.
    for (auto& descriptor : pqos.transport().user_transports) {
      const auto shm = std::dynamic_pointer_cast<frtps::SharedMemTransportDescriptor>(descriptor);
      if (!shm) continue;
      auto copy = std::make_shared<frtps::SharedMemTransportDescriptor>(*shm);
      if (config.shm_healthy_check_timeout_ms > 0)
        copy->healthy_check_timeout_ms(config.shm_healthy_check_timeout_ms);
      if (config.shm_port_queue_capacity > 0)
        copy->port_queue_capacity(config.shm_port_queue_capacity);
      if (config.shm_segment_size_bytes > 0) copy->segment_size(config.shm_segment_size_bytes);
      descriptor = copy;
    }
  }
  if (const testing::JoinLoss loss = testing::GetJoinLoss(); loss.within > 0)
    UseJoinLoss(loss, &pqos);
  if (config.flow_max_bytes_per_period > 0) {
    auto fc = std::make_shared<frtps::FlowControllerDescriptor>();
    fc->name = kFlowControllerName;
    fc->max_bytes_per_period = static_cast<int32_t>(config.flow_max_bytes_per_period);
    fc->period_ms = config.flow_period_ms;
    pqos.flow_controllers().push_back(fc);
  }
  if (!config.security_dir.empty()) ApplySecurity(config, &pqos);
  if (!config.discovery_server.empty())  // IsValid: never with transport shm
    impl_->network_waited_s =
        WaitForNetworkOfRemoteServer(config, ApplyDiscoveryServer(config, &pqos));
  {
    // One participant of this process at a time from the id choice until its id is recorded
    // (ids_in_process): two threads on different domains would otherwise choose the same id.
    std::lock_guard<std::mutex> creating(participant_creation_mutex);
    std::unique_ptr<ParticipantIdLock> id_lock;
    std::unique_ptr<SharedPortHold> discovery_port;
    impl_->participant_id_note =
        ApplyParticipantId(config.domain_id, &pqos, &id_lock, &discovery_port);
    impl_->participant_id = pqos.wire_protocol().participant_id;
    impl_->participant = factory->create_participant(config.domain_id, pqos);
    discovery_port.reset();  // the participant reads the discovery port now, with its own lock
    id_lock.reset();         // and holds its unicast ports: the next process sees them live
    if (impl_->participant != nullptr) {
      impl_->id_in_process = ParticipantIdOf(*impl_->participant);
      std::lock_guard<std::mutex> guard(ids_in_process_mutex);
      ids_in_process.insert(impl_->id_in_process);
    }
  }
  if (impl_->participant == nullptr)
    throw std::runtime_error(
        "DDS: cannot create a participant on domain " + std::to_string(config.domain_id) +
        " with profile '" + config.participant_profile + "' (transport " +
        ToString(config.transport) + ")" +
        (config.discovery_server.empty()
             ? std::string()
             : " as a client of the discovery server " + config.discovery_server) +
        (config.security_dir.empty()
             ? std::string()
             : " secured as role '" + config.security_role + "' from '" + config.security_dir +
                   "/" + config.security_role +
                   "/' (Fast DDS's [fastdds] error above says why: a certificate not from the "
                   "identity CA, expired, or a document not signed by the permissions CA)"));
  impl_->publisher = impl_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr)
    throw std::runtime_error("DDS: cannot create publisher/subscriber on domain " +
                             std::to_string(config.domain_id));
}

// The participant goes with the last of the transport and its endpoints (Impl::~Impl).
FastDdsTransport::~FastDdsTransport() = default;

const DdsConfig& FastDdsTransport::config() const { return impl_->config; }
double FastDdsTransport::network_waited_s() const { return impl_->network_waited_s; }
int FastDdsTransport::participant_id() const { return impl_->participant_id; }
const std::string& FastDdsTransport::participant_id_note() const {
  return impl_->participant_id_note;
}

#define TONUS_DDS_DEFINE_FAST_FACTORY(T)                                    \
  std::unique_ptr<Publisher<msg::T>> FastDdsTransport::DoCreatePublisher(   \
      const msg::T*, const EndpointOptions& o) {                            \
    return std::make_unique<FastPublisher<msg::T>>(impl_, o);               \
  }                                                                         \
  std::unique_ptr<Subscriber<msg::T>> FastDdsTransport::DoCreateSubscriber( \
      const msg::T*, const EndpointOptions& o) {                            \
    return std::make_unique<FastSubscriber<msg::T>>(impl_, o);              \
  }
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_DDS_DEFINE_FAST_FACTORY)

}  // namespace tonus::dds
