// Participant ids chosen by Tonus under Fast DDS's shared-memory transport (docs/dds.md,
// "Participant ids under shared memory"). Fast DDS 2.9.1 starts every process at id 0 and moves
// a port that is in use on to the next id's; the first port it finds not in use may be one a
// SIGKILLed participant left behind (a "zombie"), which it resets: it removes that segment and
// creates a new one, while the processes that wrote to the dead one keep it open and keep
// pushing into it. The restarted process is deaf to them (eProsima/Fast-DDS PR #4728, issue
// #5053; not in 2.9.1). So Tonus picks an id whose two unicast ports nobody holds and nobody
// left behind, under a per-host, per-domain lock (simultaneous starts get distinct ids), and holds
// the shared discovery port's reader lock meanwhile (SharedPortHold).
// No Fast DDS here: the port files are read with open(2)/flock(2) only.
#pragma once

#include <functional>
#include <string>

namespace tonus::dds {

// RTPS default port mapping (PB 7400, DG 250): every port of `domain` lies in
// [DomainFirstPort(domain), DomainFirstPort(domain) + kPortsPerDomain).
inline constexpr int kPortsPerDomain = 250;
int DomainFirstPort(int domain);
// Fast DDS's shared-memory segment of `port` in `dir`; its lock files add "_el" (a unicast
// port's reader) or "_sl" (a shared port's readers).
std::string ShmPortFile(int port, const std::string& dir = "/dev/shm");
// The same mapping (PG 2, d1 10, d3 11): the unicast ports of participant `id` on `domain`.
// Fast DDS's SHM transport names a port's segment after it.
int MetatrafficUnicastPort(int domain, int id);
int UserUnicastPort(int domain, int id);
// The domain's discovery multicast port (d0 0): one segment every participant of the host reads.
int DiscoveryMulticastPort(int domain);
// Highest id whose ports stay in the domain's range of 250 ports (11 + 2 * 119 = 249).
inline constexpr int kMaxParticipantId = 119;

// What the files of one shared-memory port say about it.
enum class ShmPortState {
  kAbsent,  // no segment, no lock file: nobody has or had it
  kLive,    // a process holds its reader lock ("_el"): a live participant listens on it
  kLeft,    // files remain but nobody holds the lock: a dead participant's (Fast DDS: zombie)
};
const char* ToString(ShmPortState state);

using ShmPortProbe = std::function<ShmPortState(int port)>;

struct ParticipantIdChoice {
  int id = -1;          // lowest id whose two unicast ports are kAbsent; -1 if none
  std::string skipped;  // why lower ids were skipped, e.g. "0 (port 7410 live), 1 (port ... left)"
};

// The lowest id in 0..max_id whose metatraffic and user unicast ports are both kAbsent per
// `probe`. Ports of a live participant and ports a dead one left are skipped alike: a left one
// must never be reused while its files remain (the writers of the dead process may still hold
// its segment).
ParticipantIdChoice ChooseParticipantId(int domain, const ShmPortProbe& probe,
                                        int max_id = kMaxParticipantId);

// True when some id 0..max_id has a kLive unicast port: a participant of `domain` runs here.
bool AnyLiveParticipant(int domain, const ShmPortProbe& probe, int max_id = kMaxParticipantId);

// The state of port `port` from its files in `dir` (Fast DDS on Linux: /dev/shm):
// fastrtps_port<P> (the segment) and fastrtps_port<P>_el (flock(2)ed by the process reading
// it). Creates and removes nothing. An unreadable lock file counts as kLive (never taken).
ShmPortState ProbeShmPort(int port, const std::string& dir = "/dev/shm");

// Exclusive per-host lock on choosing and creating a participant of `domain`: flock(2) on
// `dir`/tonus_participant_ids_<domain>.lock, released by the destructor or when the process
// dies. Waits up to `timeout_s` (polling every 10 ms); held() is false if it timed out or the
// file could not be opened (why() says which): the caller goes on without it.
class ParticipantIdLock {
 public:
  ParticipantIdLock(int domain, double timeout_s, const std::string& dir = "/dev/shm");
  ~ParticipantIdLock();
  ParticipantIdLock(const ParticipantIdLock&) = delete;
  ParticipantIdLock& operator=(const ParticipantIdLock&) = delete;
  bool held() const { return fd_ >= 0; }
  const std::string& why() const { return why_; }
  double waited_s() const { return waited_s_; }

 private:
  int fd_ = -1;
  std::string why_;
  double waited_s_ = 0.0;
};

// A shared flock(2) on `dir`/fastrtps_port<port>_sl, the reader lock of a port every participant
// reads (the discovery multicast one), held while this process creates its participant. Fast DDS
// 2.9.1 takes a port whose "_sl" file nobody locks for a zombie and removes its segment without
// telling the processes that still read and write it (they can be left on an unlinked segment
// after a reader was killed): the new participant would be partitioned from them for good. With
// this lock held, Fast DDS opens the existing segment instead and checks its health; an unhealthy
// one it marks not ok before replacing it, so the others move to the new one. Only worth it while
// a participant of the domain lives (AnyLiveParticipant): with none, a reset gives a clean port.
// No file: held() is false and nothing is needed (Fast DDS creates the port).
class SharedPortHold {
 public:
  SharedPortHold(int port, const std::string& dir = "/dev/shm");
  ~SharedPortHold();
  SharedPortHold(const SharedPortHold&) = delete;
  SharedPortHold& operator=(const SharedPortHold&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace tonus::dds
