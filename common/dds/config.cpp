#include "dds/config.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "messages/cell.hpp"

namespace tonus::dds {

TransportKind ParseTransportKind(const std::string& text) {
  if (text == "profile") return TransportKind::kProfile;
  if (text == "shm") return TransportKind::kShm;
  if (text == "udp") return TransportKind::kUdp;
  if (text == "both") return TransportKind::kBoth;
  throw std::invalid_argument("dds.transport = '" + text +
                              "' must be one of profile, shm, udp, both");
}

const char* ToString(TransportKind kind) {
  switch (kind) {
    case TransportKind::kProfile:
      return "profile";
    case TransportKind::kShm:
      return "shm";
    case TransportKind::kUdp:
      return "udp";
    case TransportKind::kBoth:
      return "both";
  }
  return "?";
}

namespace {
bool IsIpv4(const std::string& s) {
  int parts = 0;
  std::size_t i = 0;
  while (i <= s.size()) {
    std::size_t j = s.find('.', i);
    if (j == std::string::npos) j = s.size();
    if (j == i || j - i > 3) return false;
    int v = 0;
    for (std::size_t k = i; k < j; ++k) {
      if (s[k] < '0' || s[k] > '9') return false;
      v = v * 10 + (s[k] - '0');
    }
    if (v > 255) return false;
    ++parts;
    i = j + 1;
  }
  return parts == 4;
}
}  // namespace

bool DdsConfig::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (domain_id < 0 || domain_id > kMaxDomainId)
    return fail("dds.domain_id = " + std::to_string(domain_id) + " must be in 0.." +
                std::to_string(kMaxDomainId));
  if (participant_profile.empty() && !profiles_xml.empty())
    return fail("dds.participant_profile is empty but dds.profiles_xml = '" + profiles_xml +
                "' is set: name the participant profile to use");
  for (const auto& ip : interface_whitelist) {
    if (!IsIpv4(ip))
      return fail("dds.interface_whitelist entry '" + ip + "' is not an IPv4 address");
  }
  if (!interface_whitelist.empty() && transport != TransportKind::kUdp &&
      transport != TransportKind::kBoth)
    return fail(std::string("dds.interface_whitelist is set but dds.transport = ") +
                ToString(transport) + ": a whitelist needs transport udp or both");
  if (flow_period_ms < 1)
    return fail("dds.flow_period_ms = " + std::to_string(flow_period_ms) + " must be >= 1");
  if (!(lease_duration_s >= 0.0) || lease_duration_s > 86400.0)
    return fail("dds.lease_duration_s = " + std::to_string(lease_duration_s) +
                " must be in [0, 86400] (0 = the participant profile's)");
  if (shm_healthy_check_timeout_ms > 3600000u)
    return fail(
        "dds.shm_healthy_check_timeout_ms = " + std::to_string(shm_healthy_check_timeout_ms) +
        " must be in [0, 3600000] ms (0 = Fast DDS's default)");
  if (shm_port_queue_capacity > 65536u)
    return fail("dds.shm_port_queue_capacity = " + std::to_string(shm_port_queue_capacity) +
                " must be in [0, 65536] messages (0 = the profile's)");
  if (shm_segment_size_bytes != 0 &&
      (shm_segment_size_bytes < 65536u || shm_segment_size_bytes > 1024u * 1024u * 1024u))
    return fail("dds.shm_segment_size_bytes = " + std::to_string(shm_segment_size_bytes) +
                " must be 0 (the profile's) or in [65536, 1073741824] bytes");
  if (!discovery_server.empty()) {
    DiscoveryServerAddress address;
    const std::string error = ParseDiscoveryServer(discovery_server, &address);
    if (!error.empty()) return fail("dds.discovery_server = " + error);
    if (transport == TransportKind::kShm)
      return fail("dds.discovery_server = '" + discovery_server +
                  "' is set but dds.transport = shm: the server is reached over UDP (transport "
                  "udp or both)");
  }
  if (!(network_wait_s >= 0.0 && network_wait_s <= 600.0))
    return fail("dds.network_wait_s = " + std::to_string(network_wait_s) +
                " must be in [0, 600] s");
  if (discovery_server_id < 0 || discovery_server_id > 255)
    return fail("dds.discovery_server_id = " + std::to_string(discovery_server_id) +
                " must be in 0..255");
  if (!security_dir.empty()) {
    if (security_role.empty())
      return fail("dds.security_dir = '" + security_dir +
                  "' is set but dds.security_role is empty");
    for (const char c : security_role)
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_'))
        return fail("dds.security_role = '" + security_role +
                    "' must be a role name (a-z, 0-9, '-', '_'), e.g. posture or observer");
  }
  if (const std::string bad = msg::CheckCellId(cell); !bad.empty()) return fail("dds.cell: " + bad);
  if (!cell.empty() && !security_dir.empty())
    return fail("dds.cell = '" + cell + "' with dds.security_dir = '" + security_dir +
                "': the permissions of tonus-security grant the default topic names only, not "
                "a cell's (docs/security.md)");
  return true;
}

std::string ParseDiscoveryServer(const std::string& text, DiscoveryServerAddress* out) {
  const std::string rule = "'" + text + "' must be ADDR[:PORT], ADDR an IPv4 address (e.g. " +
                           "10.0.0.2 or 10.0.0.2:11811), PORT in 1..65535";
  const std::size_t colon = text.find(':');
  DiscoveryServerAddress a;
  a.ip = text.substr(0, colon);
  if (!IsIpv4(a.ip)) return rule;
  if (colon != std::string::npos) {
    const std::string port = text.substr(colon + 1);
    char* end = nullptr;
    errno = 0;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || port.size() > 5 || errno != 0 || *end != '\0' || p < 1 || p > 65535 ||
        port[0] == '+' || port[0] == '-' || port[0] == ' ')
      return rule;
    a.port = static_cast<int>(p);
  }
  if (out != nullptr) *out = a;
  return "";
}

std::string MissingSecurityFile(const std::string& dir, const std::string& role) {
  for (const char* file : kSecurityFiles) {
    const std::string path = dir + "/" + role + "/" + file;
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
      std::fclose(f);
    } else {
      return path;
    }
  }
  return "";
}

std::string CheckDomainIdText(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long id = std::strtol(text.c_str(), &end, 10);
  if (!text.empty() && errno == 0 && *end == '\0' && id >= 0 && id <= kMaxDomainId) return "";
  return "'" + text + "' must be an integer in 0.." + std::to_string(kMaxDomainId);
}

void MakeLossless(DdsConfig* config) {
  config->lease_duration_s = kLosslessLeaseDurationS;
  config->shm_healthy_check_timeout_ms = kLosslessShmHealthyCheckMs;
  config->shm_port_queue_capacity = kLosslessShmPortQueueCapacity;
  config->shm_segment_size_bytes = kLosslessShmSegmentBytes;
}

void ApplyEnvironment(DdsConfig* config) {
  if (const char* v = std::getenv("TONUS_DOMAIN_ID"); v != nullptr && *v != '\0') {
    const std::string error = CheckDomainIdText(v);
    if (!error.empty()) throw std::invalid_argument("TONUS_DOMAIN_ID = " + error);
    config->domain_id = std::stoi(v);
  }
  if (const char* v = std::getenv("TONUS_DDS_PROFILES"); v != nullptr && *v != '\0')
    config->profiles_xml = v;
  if (const char* v = std::getenv("TONUS_DDS_TRANSPORT"); v != nullptr && *v != '\0')
    config->transport = ParseTransportKind(v);
  if (const char* v = std::getenv("TONUS_SECURITY_DIR"); v != nullptr && *v != '\0')
    config->security_dir = v;
  if (const char* v = std::getenv("TONUS_SECURITY_ROLE"); v != nullptr && *v != '\0')
    config->security_role = v;
  if (const char* v = std::getenv("TONUS_DISCOVERY_SERVER"); v != nullptr && *v != '\0') {
    const std::string error = ParseDiscoveryServer(v, nullptr);
    if (!error.empty()) throw std::invalid_argument("TONUS_DISCOVERY_SERVER = " + error);
    config->discovery_server = v;
  }
}

}  // namespace tonus::dds
