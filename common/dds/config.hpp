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
// ms. Fast DDS's shared-memory watchdog declares a port dead when a listener waiting on it has
// not ticked for its healthy-check timeout (1 s by default), and the writers then drop what is
// queued and regenerate the port. A SIGSTOPped (or swapped-out) subscriber looks exactly like
// that, and a regeneration racing the subscriber's own left it deaf for good (CI, stop 7: the
// monitor took nothing more after a 25 s stall). Lossless runs promise to survive a stall as
// long as a write may block (60 s, the lossless writer profiles), so the watchdog waits longer.
inline constexpr uint32_t kLosslessShmHealthyCheckMs = 90000;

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
  // DDS Security (docs/security.md): the directory written by deploy/security/tonus-security
  // init; empty = no security. The participant authenticates as `security_role` with the files
  // of security_dir/<role>/ (kSecurityFiles), on top of whatever profile and transport are set.
  std::string security_dir;
  std::string security_role;  // e.g. "posture", "replay", "observer"; needed with security_dir
  // The cell (messages/cell.hpp; docs/dds.md, "Cells") of every endpoint of the participant:
  // its Tonus topics become "rt/<cell>/tonus/...". "" = the default names. Not with security:
  // the permissions of tonus-security name the default topics.
  std::string cell;

  bool IsValid(std::string* why) const;
};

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
// stalled subscriber's ports to be given up).
void MakeLossless(DdsConfig* config);

// Overrides fields from the environment: TONUS_DOMAIN_ID (integer), TONUS_DDS_PROFILES (path),
// TONUS_DDS_TRANSPORT (profile|shm|udp|both), TONUS_SECURITY_DIR and TONUS_SECURITY_ROLE
// (security_dir / security_role; empty = keep). Throws std::invalid_argument on a malformed value.
void ApplyEnvironment(DdsConfig* config);

}  // namespace tonus::dds
