<?xml version="1.0" encoding="UTF-8"?>
<!-- Loopback only: for simulation, tests and benchmarks. No builtin transports, a UDPv4
     transport restricted to 127.0.0.1, shared memory between local processes, and discovery by
     unicast to 127.0.0.1 (no multicast). An outside DDS tool joins by binding to lo with
     multicast off and 127.0.0.1 as its peer (docs/topics.md). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>facetrack_udp_lo</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- Unicast discovery probes participant ids 0..N-1 on 127.0.0.1: room for four
             components per robot, several robots, and observers. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>facetrack_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="facetrack" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>facetrack_udp_lo</transport_id>
          <transport_id>facetrack_shm</transport_id>
        </userTransports>
        <builtin>
          <!-- A unicast metatraffic locator means no default multicast locator is added. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
