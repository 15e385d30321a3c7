#pragma once
// Fault injection for tests of the live transport: packets lost where a reader joins.
// Only test programs call this (dds_test_peer --join-loss); no service or config does.

namespace tonus::dds::testing {

// Every FastDdsTransport created after the call sends its UDPv4 traffic through Fast DDS's
// test_UDPv4Transport, which loses every `every`-th of the first `within` messages it sends to
// each destination (IP and port): the first packets a newly joined reader gets are lossy, as
// when its receive buffer overflows while it is still busy with discovery (the moment a late
// joiner is most exposed). Deterministic, per destination; everything after is delivered, so a
// reliable reader must recover. within = 0: off (the default). Throws std::invalid_argument
// naming the values unless every >= 2 and 0 <= within <= 1000000. A participant with no UDPv4
// transport then fails to start (the loss cannot apply to shared memory).
void SetJoinLoss(int every, int within);

struct JoinLoss {
  int every = 0;
  int within = 0;  // 0 = off
};
JoinLoss GetJoinLoss();

}  // namespace tonus::dds::testing
