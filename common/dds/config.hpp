// Middleware configuration of one process (spec §3: domain id, transports and interfaces come
// from configuration; QoS comes from the XML profiles file).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tonus::dds {

// Which transports the DomainParticipant uses.
enum class TransportKind : uint8_t {
  kProfile = 0,  // as the participant profile in the XML file says (default)
  kShm = 1,      // shared memory only: every process on one host
  kUdp = 2,      // UDPv4 only: processes across hosts (and the Cyclone DDS / ROS 2 peers)
  kBoth = 3,     // shared memory to local peers, UDPv4 to remote ones
};

// "profile", "shm", "udp", "both"; throws std::invalid_argument naming the text otherwise.
TransportKind ParseTransportKind(const std::string& text);
const char* ToString(TransportKind kind);

// RTPS default port mapping (PB 7400, DG 250, 16-bit ports): domain ids 0..232.
inline constexpr int kMaxDomainId = 232;

// The one rule for a domain id given as text (flags, environment): "" when `text` is an integer
// in 0..kMaxDomainId, else the error ("<text> must be an integer in 0..232"). An explicit -1 is
// an error, never "not set".
std::string CheckDomainIdText(const std::string& text);

inline constexpr double kLosslessLeaseDurationS = 120.0;  // s
// s. How long a lossless publisher keeps retrying a refused write (RetryPolicy::give_up_after,
// from its first try) before giving the sample up: the tonus_replay_lossless writers'
// max_blocking_time, so a refusal that comes at once (a full history, the shared-memory
// transport recycling buffers) is retried as long as a blocked write would have waited.
inline constexpr double kLosslessWriteDeadlineS = 60.0;
// ms. Fast DDS's shared-memory watchdog declares a port dead when a listener waiting on it has
// not ticked for its healthy-check timeout (1 s by default), and the writers then drop what is
// queued and regenerate the port. A SIGSTOPped (or swapped-out) subscriber looks exactly like
// that, and a regeneration racing the subscriber's own left it deaf for good (CI, stop 7: the
// monitor took nothing more after a 25 s stall). Lossless runs promise to survive a stall as
// long as a write may block (60 s, the lossless writer profiles), so the watchdog waits longer.
inline constexpr uint32_t kLosslessShmHealthyCheckMs = 90000;
// Messages a shared-memory listening port queues (Fast DDS's default: 512). A port that is full
// drops what is pushed on it, silently: the reliable protocol repairs it later (heartbeat,
// NACK, resend), and until then every later sample of that writer waits in the reader's
// out-of-order set, which Fast DDS 2.9 scans per message. A max-speed replay (tens of thousands of
// samples per second) and a node releasing a held burst overflowed 512 and spent most of the run
// on repairs (docs/benchmarks.md: 3-6x the CPU of the coactivation service). 4096 = the lossless
// histories' depth: a port can hold every sample a writer may have in flight.
inline constexpr uint32_t kLosslessShmPortQueueCapacity = 4096;
// bytes. A process' segment holds the buffers of what it sent until every receiving port took
// them: 4096 queued ~0.5 kB messages on each of a few ports do not fit the profile's 2 MB, and
// a full segment invalidates the oldest buffers (lost, repaired later, as above).
inline constexpr uint32_t kLosslessShmSegmentBytes = 8u * 1024u * 1024u;

struct DdsConfig {
  int domain_id = 0;         // DDS domain id, 0..232 (RTPS default port mapping)
  std::string profiles_xml;  // path of deploy/qos/tonus_profiles.xml; empty = only the
                             // Fast DDS defaults (env FASTRTPS_DEFAULT_PROFILES_FILE)
  std::string participant_profile = "tonus_participant_shm";  // participant profile name
  std::string participant_name = "tonus";  // DDS participant name (shown by discovery tools)
  TransportKind transport = TransportKind::kProfile;  // override of the profile's transports
  std::vector<std::string> interface_whitelist;       // IPv4 addresses the UDP transport may use
                                                      // (empty = all); needs transport udp or both
  // Flow controller for writers created with the profile `flow_controlled_profile` (Fast DDS
  // 2.9.1's XML parser has no flow-controller element, so it is configured here).
  std::string flow_controlled_profile = "tonus_replay_lossless";
  uint64_t flow_max_bytes_per_period = 0;  // bytes per period; 0 = no bandwidth limit (the
                                           // reliable keep-all history still paces the writer)
  uint64_t flow_period_ms = 10;            // ms, period of the byte budget, >= 1
  // s, participant lease announced to peers (they drop this participant, and unmatch its
  // endpoints, when it is silent this long); 0 = the participant profile's (3 s). Lossless runs
  // set kLosslessLeaseDurationS: a subscriber stalled for a few seconds must hold the writers
  // back, not be dropped (docs/dds.md, "Stalled subscribers").
  double lease_duration_s = 0.0;
  // ms, shared-memory port healthy-check timeout (see kLosslessShmHealthyCheckMs); 0 = Fast
  // DDS's default (1000 ms). Applies to every shared-memory transport of the participant.
  uint32_t shm_healthy_check_timeout_ms = 0;
  // Shared-memory port queue (messages) and segment size (bytes) of every shared-memory transport
  // of the participant; 0 = the profile's (see kLosslessShmPortQueueCapacity).
  uint32_t shm_port_queue_capacity = 0;
  uint32_t shm_segment_size_bytes = 0;
  // DDS Security (docs/security.md): the directory written by deploy/security/tonus-security
  // init; empty = no security. The participant authenticates as `security_role` with the files
  // of security_dir/<role>/ (kSecurityFiles), on top of whatever profile and transport are set.
  std::string security_dir;
  std::string security_role;  // e.g. "posture", "replay", "observer"; needed with security_dir
  // The cell (messages/cell.hpp; docs/dds.md, "Cells") of every endpoint of the participant:
  // its Tonus topics become "rt/<cell>/tonus/...". "" = the default names. Not with security:
  // the permissions of tonus-security name the default topics.
  std::string cell;
  // Fast DDS Discovery Server (docs/deployment-hosts.md): "ADDR[:PORT]" of the server this
  // participant discovers through as a CLIENT (IPv4 address; port default
  // kDefaultDiscoveryServerPort); "" = simple discovery (multicast). Needs UDP: transport udp,
  // both or a profile with UDP (shm alone cannot reach the server).
  std::string discovery_server;
  int discovery_server_id = 0;  // the server's -i of `fastdds discovery`: its GUID prefix, 0..255
  // s, 0..600. A client of a discovery server on another host (not 127.x) waits this long at
  // start for a running, non-loopback network interface, then refuses to start: Fast DDS reads
  // the interfaces once, and a participant created while only loopback runs announces 127.0.0.1
  // and is never reachable (a service started by boot before the network, or in a namespace
  // whose link is still coming up). network_interfaces.hpp.
  double network_wait_s = 10.0;

  bool IsValid(std::string* why) const;
};

inline constexpr int kDefaultDiscoveryServerPort = 11811;  // UDP, Fast DDS's default

struct DiscoveryServerAddress {
  std::string ip;  // dotted IPv4
  int port = kDefaultDiscoveryServerPort;
};
// Parses "ADDR[:PORT]" (ADDR a dotted IPv4 address, PORT 1..65535). Returns "" and fills *out,
// or the error naming the text ("'10.0.0.300' must be ADDR[:PORT], ...").
std::string ParseDiscoveryServer(const std::string& text, DiscoveryServerAddress* out);

// The files every secured participant reads from security_dir/<role>/.
inline constexpr const char* kSecurityFiles[] = {"identity_ca.pem", "cert.pem",
                                                 "key.pem",         "permissions_ca.pem",
                                                 "governance.p7s",  "permissions.p7s"};
// The first of kSecurityFiles missing (or unreadable) under dir/role/, as a path; "" when every
// one is there.
std::string MissingSecurityFile(const std::string& dir, const std::string& role);

// The lossless settings every participant of a lossless run needs, also a test's or a tool's own
// (docs/dds.md, "Stalled subscribers"): the long lease, and the long shared-memory healthy check
// (a port takes the timeout of the process that created it, and the first participant on the
// host creates the shared discovery port: one participant with the default 1 s is enough for a
// stalled subscriber's ports to be given up); and the deep shared-memory ports and large segment
// a max-speed replay needs not to drop on the way (docs/dds.md, "Max speed").
void MakeLossless(DdsConfig* config);

// Overrides fields from the environment: TONUS_DOMAIN_ID (integer), TONUS_DDS_PROFILES (path),
// TONUS_DDS_TRANSPORT (profile|shm|udp|both), TONUS_SECURITY_DIR and TONUS_SECURITY_ROLE
// (security_dir / security_role; empty = keep), TONUS_DISCOVERY_SERVER (discovery_server,
// ADDR[:PORT]; empty = keep). Throws std::invalid_argument on a malformed value.
void ApplyEnvironment(DdsConfig* config);

}  // namespace tonus::dds
