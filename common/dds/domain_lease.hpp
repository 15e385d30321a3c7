// Exclusive DDS domain ids on one host, so that test runs (and tools that need a private domain)
// never talk to each other: a domain id is "taken" while a process holds an flock(2) on its lock
// file `<lock dir>/<id>.lock` (lock dir: $TONUS_DOMAIN_LOCK_DIR, default /tmp/tonus-dds-domains).
// The kernel releases the lock when the holder exits, also on a crash, so nothing goes stale.
// Child processes inherit the lock: the id stays taken until the last process using it exits.
//
// Tests run under ctest get their block from the wrapper `dds_with_domain` (it exports
// TONUS_TEST_DOMAIN_BASE and TONUS_TEST_DOMAIN_COUNT and holds the locks for the child's life);
// a test started by hand leases its own block. docs/dds.md, "Tests and measurement".
#pragma once

#include <string>
#include <vector>

namespace tonus::dds {

// Test domains live above the range users and the deployment use (0 by default).
inline constexpr int kFirstLeasedDomain = 100;
inline constexpr int kLastLeasedDomain = 232;  // RTPS default port mapping: 0..232

class DomainLease {
 public:
  // Leases `count` consecutive free domain ids in [first, last]. Throws std::runtime_error
  // naming the lock dir and range when none is free.
  static DomainLease Acquire(int count, int first = kFirstLeasedDomain,
                             int last = kLastLeasedDomain);
  DomainLease() = default;
  DomainLease(DomainLease&& other) noexcept;
  DomainLease& operator=(DomainLease&& other) noexcept;
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;
  ~DomainLease();  // releases the ids

  int base() const { return base_; }
  int count() const { return static_cast<int>(fds_.size()); }
  // The i-th id of the block; throws std::out_of_range naming i and the count.
  int at(int i) const;

 private:
  void Release() noexcept;
  int base_ = -1;
  std::vector<int> fds_;
};

std::string DomainLockDir();

// Removes Fast DDS's shared-memory port files (/dev/shm/fastrtps_port<P>, _el, _sl) of the RTPS
// port range of `domain` (DomainFirstPort .. + kPortsPerDomain - 1, dds/participant_id.hpp). Only
// for a domain this process holds a lease on (Acquire calls it for every id it leases): a killed
// process leaves its ports behind, and the next participant to take the same port id reuses the old
// port with the old settings (its 1 s shared-memory healthy check, docs/dds.md "Stalled subscribers
// and shared memory"). Returns how many files were removed.
int RemoveShmPortsOfDomain(int domain);

// The domain a test uses: TONUS_TEST_DOMAIN_BASE + offset when the ctest wrapper set it (offset
// must be < TONUS_TEST_DOMAIN_COUNT), else offset into a block of 16 this process leases once
// and holds until it exits. Throws std::runtime_error on a bad offset or environment.
int TestDomain(int offset = 0);

}  // namespace tonus::dds
