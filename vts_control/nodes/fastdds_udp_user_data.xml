<?xml version="1.0" encoding="UTF-8" ?>
<!-- The default Fast DDS profile of every vts_control process (vts_control/nodes/transport.py):
     one transport, UDP on the loopback interface (its sockets listen on 127.0.0.1, not on every
     address), and the user data announced on 127.0.0.1 only, so that no writer opens a
     shared-memory port of this participant (and waits for its health check inside a 1 kHz
     publish). Discovery stays as ROS_AUTOMATIC_DISCOVERY_RANGE sets it. A profile file of
     your own takes precedence. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>vts_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="vts_user_data_on_udp_loopback" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>vts_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <defaultUnicastLocatorList>
        <locator>
          <udpv4>
            <address>127.0.0.1</address>
          </udpv4>
        </locator>
      </defaultUnicastLocatorList>
    </rtps>
  </participant>
</profiles>
