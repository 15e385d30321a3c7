#pragma once
// CPU time and memory of a running process from /proc (Linux): what `tonus-bench cells` prints
// per service. Header-only, benchmark use only.

#include <sys/types.h>
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

namespace tonus::bench {

struct ProcStats {
  bool ok = false;       // false: the process is gone (or /proc unreadable)
  double cpu_s = 0.0;    // s, user + system CPU time so far (/proc/<pid>/stat utime + stime)
  double rss_mb = 0.0;   // MB (2^20 bytes), resident set now (VmRSS of /proc/<pid>/status)
  double peak_mb = 0.0;  // MB, the largest resident set so far (VmHWM)
};

inline ProcStats ReadProcStats(pid_t pid) {
  ProcStats s;
  const std::string dir = "/proc/" + std::to_string(pid);
  std::ifstream stat(dir + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return s;
  // Fields after "(comm)": state is field 3, utime 14, stime 15 (man 5 proc); comm may hold
  // spaces, so count from the last ')'.
  const std::size_t close = line.rfind(')');
  if (close == std::string::npos) return s;
  std::istringstream fields(line.substr(close + 2));
  std::string field;
  uint64_t utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  s.cpu_s = static_cast<double>(utime + stime) / ticks;
  std::ifstream status(dir + "/status");
  while (std::getline(status, line)) {
    const auto kb = [&line](const char* key, double* out) {
      const std::string k(key);
      if (line.compare(0, k.size(), k) == 0) *out = std::stod(line.substr(k.size())) / 1024.0;
    };
    kb("VmRSS:", &s.rss_mb);
    kb("VmHWM:", &s.peak_mb);
  }
  s.ok = true;
  return s;
}

}  // namespace tonus::bench
