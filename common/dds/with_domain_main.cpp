// dds_with_domain: runs one test command on DDS domains nobody else on this host uses, in a
// private temp directory that is removed when the command passes.
//
//   dds_with_domain <count> <command> [args...]
//
// Leases <count> consecutive domain ids (dds/domain_lease.hpp) for the life of the command,
// replaces the tokens @DOMAIN@ (first id) and @DOMAIN+k@ (first id + k) in the arguments,
// exports TONUS_DOMAIN_ID (first id), TONUS_TEST_DOMAIN_BASE, TONUS_TEST_DOMAIN_COUNT and
// TMPDIR (a fresh directory), forwards SIGINT/SIGTERM, and exits with the command's exit code
// (128 + signal when it died of one). The temp directory is kept, and its path printed, when the
// command fails, so its logs can be read.
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "dds/domain_lease.hpp"

namespace {

pid_t g_child = -1;
extern "C" void Forward(int sig) {
  if (g_child > 0) ::kill(g_child, sig);
}

std::string Substitute(std::string arg, int base) {
  for (std::size_t at = arg.find("@DOMAIN"); at != std::string::npos;
       at = arg.find("@DOMAIN", at)) {
    const std::size_t end = arg.find('@', at + 1);
    if (end == std::string::npos) break;
    const std::string token = arg.substr(at + 7, end - at - 7);  // "" or "+k"
    int id = base;
    if (!token.empty()) {
      if (token[0] != '+') break;
      id += std::atoi(token.c_str() + 1);
    }
    const std::string value = std::to_string(id);
    arg.replace(at, end - at + 1, value);
    at += value.size();
  }
  return arg;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s <count> <command> [args...]\n", argv[0]);
    return 2;
  }
  const int count = std::atoi(argv[1]);
  tonus::dds::DomainLease lease;
  try {
    lease = tonus::dds::DomainLease::Acquire(count);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_with_domain: %s\n", e.what());
    return 2;
  }
  const char* parent_tmp = std::getenv("TMPDIR");
  std::string pattern =
      std::string(parent_tmp && *parent_tmp ? parent_tmp : "/tmp") + "/tonus_test_XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) {
    std::fprintf(stderr, "dds_with_domain: mkdtemp(%s): %s\n", pattern.c_str(),
                 std::strerror(errno));
    return 2;
  }
  const std::string tmp = pattern;
  const std::string base = std::to_string(lease.base());
  ::setenv("TONUS_DOMAIN_ID", base.c_str(), 1);
  ::setenv("TONUS_TEST_DOMAIN_BASE", base.c_str(), 1);
  ::setenv("TONUS_TEST_DOMAIN_COUNT", std::to_string(lease.count()).c_str(), 1);
  ::setenv("TMPDIR", tmp.c_str(), 1);
  std::vector<std::string> args;
  for (int i = 2; i < argc; ++i) args.push_back(Substitute(argv[i], lease.base()));
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  std::printf("dds_with_domain: domains %d..%d, TMPDIR %s\n", lease.base(),
              lease.base() + lease.count() - 1, tmp.c_str());
  std::fflush(stdout);

  struct sigaction action {};
  action.sa_handler = Forward;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  g_child = ::fork();
  if (g_child < 0) {
    std::perror("dds_with_domain: fork");
    return 2;
  }
  if (g_child == 0) {
    ::execvp(cargs[0], cargs.data());
    std::fprintf(stderr, "dds_with_domain: cannot run %s: %s\n", cargs[0], std::strerror(errno));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(g_child, &status, 0) < 0 && errno == EINTR) {
  }
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (rc == 0) {
    std::error_code ec;
    std::filesystem::remove_all(tmp, ec);
  } else {
    std::printf("dds_with_domain: exit %d; kept %s\n", rc, tmp.c_str());
  }
  return rc;
}
