#pragma once
// Child processes for multi-process tests and benchmarks: real service binaries started on a
// private DDS domain, stopped with SIGTERM (or killed), their output captured in a log file.

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace tonus::launch {

class ChildProcess {
 public:
  // Exit code reported when the child was reaped by someone else (waitpid: ECHILD).
  static constexpr int kUnknownExit = -1000;
  // Starts argv[0] (a path) with stdout and stderr appended to `log_path`.
  ChildProcess(std::vector<std::string> argv, std::string log_path);
  ~ChildProcess();  // SIGKILL if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool Running();
  // SIGTERM, then SIGKILL after `grace`. Returns the exit code, or -signal if killed.
  int Stop(std::chrono::milliseconds grace = std::chrono::seconds(5));
  void Kill();  // SIGKILL, reaped; killed() says so afterwards
  bool killed() const { return killed_; }
  // Sends a signal (e.g. SIGSTOP / SIGCONT to stall a subscriber); false when not running.
  bool Signal(int sig);
  // Waits for exit; nullopt on timeout (the process keeps running).
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  std::string Log() const;
  const std::string& log_path() const { return log_path_; }
  std::string CommandLine() const;

 private:
  std::vector<std::string> argv_;
  std::string log_path_;
  pid_t pid_ = -1;
  std::optional<int> status_;
  bool killed_ = false;
};

// build/bin/<name>
std::string Bin(const std::string& name);
// A fresh directory under $TMPDIR (else /tmp): tonus_<name>_XXXXXX.
std::string MakeTempDir(const std::string& name);
// Removes a directory tree; false (and nothing thrown) when it could not.
bool RemoveTree(const std::string& path);
std::string ReadFile(const std::string& path);
// Polls `predicate` every 50 ms until true or timeout; returns its last value.
template <class Predicate>
bool WaitUntil(Predicate predicate, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (predicate()) return true;
    struct timespec ts {
      0, 50'000'000
    };
    nanosleep(&ts, nullptr);
  }
  return predicate();
}

}  // namespace tonus::launch
