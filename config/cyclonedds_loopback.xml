<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on loopback, to watch a deployment that uses config/fastdds_loopback.xml:
     CYCLONEDDS_URI=file://$PWD/config/cyclonedds_loopback.xml. Bound to lo, no multicast, and
     unicast discovery to 127.0.0.1 over the same 32 participant indexes Fast DDS probes. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
