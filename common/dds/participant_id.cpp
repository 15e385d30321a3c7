#include "dds/participant_id.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace tonus::dds {

int DomainFirstPort(int domain) { return 7400 + kPortsPerDomain * domain; }
std::string ShmPortFile(int port, const std::string& dir) {
  return dir + "/fastrtps_port" + std::to_string(port);
}
int MetatrafficUnicastPort(int domain, int id) { return DomainFirstPort(domain) + 10 + 2 * id; }
int UserUnicastPort(int domain, int id) { return DomainFirstPort(domain) + 11 + 2 * id; }
int DiscoveryMulticastPort(int domain) { return DomainFirstPort(domain); }

const char* ToString(ShmPortState state) {
  switch (state) {
    case ShmPortState::kAbsent:
      return "free";
    case ShmPortState::kLive:
      return "live";
    case ShmPortState::kLeft:
      return "left by a dead participant";
  }
  return "?";
}

ParticipantIdChoice ChooseParticipantId(int domain, const ShmPortProbe& probe, int max_id) {
  ParticipantIdChoice choice;
  for (int id = 0; id <= max_id; ++id) {
    std::string why;
    for (const int port : {MetatrafficUnicastPort(domain, id), UserUnicastPort(domain, id)}) {
      const ShmPortState state = probe(port);
      if (state == ShmPortState::kAbsent) continue;
      why = "port " + std::to_string(port) + " " + ToString(state);
      break;  // one busy port is enough to skip the id
    }
    if (why.empty()) {
      choice.id = id;
      return choice;
    }
    choice.skipped += (choice.skipped.empty() ? "" : ", ") + std::to_string(id) + " (" + why + ")";
  }
  return choice;
}

bool AnyLiveParticipant(int domain, const ShmPortProbe& probe, int max_id) {
  for (int id = 0; id <= max_id; ++id)
    for (const int port : {MetatrafficUnicastPort(domain, id), UserUnicastPort(domain, id)})
      if (probe(port) == ShmPortState::kLive) return true;
  return false;
}

ShmPortState ProbeShmPort(int port, const std::string& dir) {
  const std::string segment = ShmPortFile(port, dir);
  const std::string lock = segment + "_el";
  // No O_CREAT: a probe must not leave a lock file that would make the port look left behind.
  const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    const bool free_lock = ::flock(fd, LOCK_EX | LOCK_NB) == 0;  // per open file: also in-process
    ::close(fd);  // releases the probe's own lock at once
    return free_lock ? ShmPortState::kLeft : ShmPortState::kLive;
  }
  if (errno != ENOENT) return ShmPortState::kLive;  // cannot tell: never take it
  struct stat st {};
  // A segment without a reader lock: a writer re-created the port of a participant that is gone
  // (or one is between creating and locking it). Reusing it would inherit its old settings.
  return ::stat(segment.c_str(), &st) == 0 ? ShmPortState::kLeft : ShmPortState::kAbsent;
}

ParticipantIdLock::ParticipantIdLock(int domain, double timeout_s, const std::string& dir) {
  const std::string path = dir + "/tonus_participant_ids_" + std::to_string(domain) + ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) {
    why_ = "cannot open '" + path + "': " + std::strerror(errno);
    return;
  }
  ::fchmod(fd, 0666);  // every user's participants share it (umask would narrow it)
  const auto start = std::chrono::steady_clock::now();
  const auto give_up = start + std::chrono::duration<double>(timeout_s);
  while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK && errno != EINTR) {
      why_ = "cannot lock '" + path + "': " + std::strerror(errno);
      ::close(fd);
      return;
    }
    if (std::chrono::steady_clock::now() >= give_up) {
      why_ = "'" + path + "' still locked by another process after " + std::to_string(timeout_s) +
             " s";
      ::close(fd);
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  fd_ = fd;
  waited_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

ParticipantIdLock::~ParticipantIdLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

SharedPortHold::SharedPortHold(int port, const std::string& dir) {
  const std::string path = ShmPortFile(port, dir) + "_sl";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);  // never created here
  if (fd < 0) return;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {  // only an exclusive holder refuses: Fast DDS's
    ::close(fd);                              // own brief zombie test; go on without it
    return;
  }
  fd_ = fd;
}

SharedPortHold::~SharedPortHold() {
  if (fd_ < 0) return;
  ::flock(fd_, LOCK_UN);
  ::close(fd_);  // the file stays: the participants that read the port hold it now
}

}  // namespace tonus::dds
