<?xml version="1.0" encoding="UTF-8"?>
<!-- The robot profile: Fast DDS's usual discovery with multicast on the robot's real interfaces,
     so components on the robot PC and tools on a laptop find each other. Never used by a test,
     a benchmark or a default config: those use fastdds_loopback.xml. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="facetrack">
      <rtps>
        <useBuiltinTransports>true</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
