#include "tools/launch/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace tonus::launch {

ChildProcess::ChildProcess(std::vector<std::string> argv, std::string log_path)
    : argv_(std::move(argv)), log_path_(std::move(log_path)) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path_.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (auto& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);
  const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv_[0] + ": " + std::strerror(rc));
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) Kill();
}

bool ChildProcess::Running() {
  if (status_) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    return false;
  }
  if (r < 0 && errno == ECHILD) {
    // Reaped elsewhere: it is gone, and its pid may already belong to another process, which
    // Signal() and Kill() must never touch (pid_max is 32768 here).
    status_ = kUnknownExit;
    return false;
  }
  return true;
}

std::optional<int> ChildProcess::Wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (Running()) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return status_;
}

int ChildProcess::Stop(std::chrono::milliseconds grace) {
  if (!Running()) return *status_;
  kill(pid_, SIGCONT);
  kill(pid_, SIGTERM);
  if (auto code = Wait(grace)) return *code;
  Kill();
  return *status_;
}

bool ChildProcess::Signal(int sig) {
  if (!Running()) return false;
  return ::kill(pid_, sig) == 0;
}

void ChildProcess::Kill() {
  if (!Running()) return;
  killed_ = true;
  kill(pid_, SIGCONT);  // a stopped process must run to die promptly
  kill(pid_, SIGKILL);
  Wait(std::chrono::seconds(10));
}

std::string ChildProcess::Log() const { return ReadFile(log_path_); }

std::string ChildProcess::CommandLine() const {
  std::string s;
  for (const auto& a : argv_) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string Bin(const std::string& name) { return std::string(TONUS_LAUNCH_BIN_DIR) + "/" + name; }

std::string MakeTempDir(const std::string& name) {
  const char* tmp = std::getenv("TMPDIR");
  char pattern[512];
  std::snprintf(pattern, sizeof pattern, "%s/tonus_%s_XXXXXX", tmp && *tmp ? tmp : "/tmp",
                name.c_str());
  if (!mkdtemp(pattern)) throw std::runtime_error(std::string("mkdtemp failed for ") + pattern);
  return pattern;
}

bool RemoveTree(const std::string& path) {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
  return !ec;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace tonus::launch
