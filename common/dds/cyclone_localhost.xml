<?xml version="1.0" encoding="UTF-8" ?>
<!-- Cyclone DDS 0.10 configuration of the cross-vendor test peer: loopback only, no multicast,
     unicast discovery of the peers on 127.0.0.1 (Fast DDS's tonus_participant_udp_localhost
     does the same). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
