#include "dds/domain_lease.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "dds/participant_id.hpp"

namespace tonus::dds {
namespace {

constexpr int kDefaultTestBlock = 16;  // ids a test process leases for itself

int ParseEnvInt(const char* name, int fallback) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return fallback;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (*end != '\0' || v < 0 || v > kLastLeasedDomain)
    throw std::runtime_error(std::string(name) + " = '" + text + "' must be an integer 0.." +
                             std::to_string(kLastLeasedDomain));
  return static_cast<int>(v);
}

}  // namespace

std::string DomainLockDir() {
  const char* env = std::getenv("TONUS_DOMAIN_LOCK_DIR");
  return env != nullptr && *env != '\0' ? env : "/tmp/tonus-dds-domains";
}

int RemoveShmPortsOfDomain(int domain) {
  const int first = DomainFirstPort(domain);
  int removed = 0;
  for (int port = first; port < first + kPortsPerDomain; ++port)
    for (const char* suffix : {"", "_el", "_sl"}) {
      const std::string path = ShmPortFile(port) + suffix;
      if (std::remove(path.c_str()) == 0) ++removed;
    }
  return removed;
}

DomainLease DomainLease::Acquire(int count, int first, int last) {
  if (count < 1 || first < 0 || last > kLastLeasedDomain || first + count - 1 > last)
    throw std::runtime_error("DomainLease: cannot lease " + std::to_string(count) +
                             " domain(s) in [" + std::to_string(first) + ", " +
                             std::to_string(last) + "]");
  const std::string dir = DomainLockDir();
  // World-writable and sticky (like /tmp): every user's runs share one set of locks.
  if (::mkdir(dir.c_str(), 01777) == 0) ::chmod(dir.c_str(), 01777);
  DomainLease lease;
  for (int base = first; base + count - 1 <= last; ++base) {
    lease.Release();
    bool ok = true;
    for (int i = 0; i < count && ok; ++i) {
      const std::string path = dir + "/" + std::to_string(base + i) + ".lock";
      // Not O_CLOEXEC: processes started by the holder inherit the lock, so the id stays taken
      // until the last of them exits (a killed test's orphaned services keep it reserved
      // instead of talking to the next run that would lease it).
      const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0666);
      if (fd < 0)
        throw std::runtime_error("DomainLease: cannot open '" + path +
                                 "': " + std::strerror(errno));
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd);
        ok = false;
        break;
      }
      lease.fds_.push_back(fd);
    }
    if (ok) {
      lease.base_ = base;
      for (int i = 0; i < count; ++i) RemoveShmPortsOfDomain(base + i);
      return lease;
    }
  }
  lease.Release();
  throw std::runtime_error("DomainLease: no " + std::to_string(count) +
                           " consecutive free DDS domain ids in [" + std::to_string(first) + ", " +
                           std::to_string(last) + "] (locks in " + dir + ")");
}

DomainLease::DomainLease(DomainLease&& other) noexcept
    : base_(other.base_), fds_(std::move(other.fds_)) {
  other.base_ = -1;
  other.fds_.clear();
}

DomainLease& DomainLease::operator=(DomainLease&& other) noexcept {
  if (this != &other) {
    Release();
    base_ = other.base_;
    fds_ = std::move(other.fds_);
    other.base_ = -1;
    other.fds_.clear();
  }
  return *this;
}

DomainLease::~DomainLease() { Release(); }

void DomainLease::Release() noexcept {
  for (int fd : fds_) ::close(fd);
  fds_.clear();
  base_ = -1;
}

int DomainLease::at(int i) const {
  if (i < 0 || i >= count())
    throw std::out_of_range("DomainLease: id #" + std::to_string(i) + " of a block of " +
                            std::to_string(count()));
  return base_ + i;
}

int TestDomain(int offset) {
  const int base = ParseEnvInt("TONUS_TEST_DOMAIN_BASE", -1);
  if (base >= 0) {
    const int count = ParseEnvInt("TONUS_TEST_DOMAIN_COUNT", 1);
    if (offset < 0 || offset >= count)
      throw std::runtime_error("TestDomain(" + std::to_string(offset) +
                               "): the ctest wrapper leased only " + std::to_string(count) +
                               " domain(s) (TONUS_TEST_DOMAIN_COUNT)");
    return base + offset;
  }
  static std::mutex mutex;
  static DomainLease own;  // held until the process exits
  std::lock_guard<std::mutex> lock(mutex);
  if (own.count() == 0) own = DomainLease::Acquire(kDefaultTestBlock);
  return own.at(offset);
}

}  // namespace tonus::dds
