<?xml version="1.0" encoding="UTF-8"?>
<!-- The robot profile: for components and observers on several hosts. Shared memory between
     the processes of one host, UDPv4 between hosts, and Fast DDS's usual discovery by multicast.
     The UDP interfaces come from the config (dds.interfaces: the addresses of the robot's real
     interfaces); with none, every interface is used. Never used by a test's default or a
     benchmark: those use fastdds_loopback.xml (docs/deployment.md). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>facetrack_udp</transport_id>
        <type>UDPv4</type>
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
          <transport_id>facetrack_udp</transport_id>
          <transport_id>facetrack_shm</transport_id>
        </userTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
