<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Fast DDS Discovery Server of a multi-host fleet (multihost.xml's clients), UDPv4 only:
       fast-discovery-server -i 0 -l <server ip> -p 11811 -x deploy/profiles/discovery-server.xml
     (deploy/launch-fleet.sh does this). Without it the server also opens Fast DDS's built-in
     shared-memory transport, and Debian's 2.9.1 tool leaves that segment in /dev/shm when it
     stops, on SIGTERM as on SIGKILL (seen: fastrtps_<id> and its _el file after every fleet);
     the clients reach it over UDP only anyway. -l and -p override nothing here. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>srmt_server_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="srmt_discovery_server" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>srmt_server_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
