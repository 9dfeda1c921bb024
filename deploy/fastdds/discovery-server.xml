<?xml version="1.0" encoding="UTF-8"?>
<!--
  col's Fast DDS profile for networks without multicast (clouds, container
  overlays, the netns test with multicast dropped): every col process is a
  Discovery Server CLIENT that sends its discovery data to one server
  (fast-discovery-server from fastdds-tools) and nothing to any multicast
  group; data goes by UDP unicast between the participants the server
  introduced. No shared memory: it cannot cross hosts, and network namespaces
  on one machine share /dev/shm, so it would silently bypass the network.

  As shipped the server is 127.0.0.1:11811 with server id 0 (GUID prefix
  44.53.00.5f.45.50.52.4f.53.49.4d.41) and the allow-list is 127.0.0.1, so an
  unrendered copy never leaves this machine. Render a copy per host:
    deploy/netns/dds-profile.sh discovery-server eth0 10.0.0.5:11811 > FILE
  The server address defaults to ROS_DISCOVERY_SERVER (ADDR:PORT, first entry)
  and the interface to COL_DDS_INTERFACE. Lines carrying the markers
  COL_DDS_INTERFACE, COL_DS_ADDRESS and COL_DS_PORT are the ones replaced.
  The server runs as: fast-discovery-server -i 0 -l ADDR -p 11811
  docs/deploy.md explains each setting. Every col process selects it with its
  dds-profile-file (the rendered copy) and dds-profile discovery-server flags.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- UDP on the allow-listed interface only, with 4 MiB socket buffers
           (pitfall 5: stock buffers overflow on bursts of fragments). -->
      <transport_descriptor>
        <transport_id>col_udp_ds</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address><!-- COL_DDS_INTERFACE -->
          <!-- Loopback too: Fast DDS sends to its own host's addresses through
               127.0.0.1, so without it processes on one host never match. -->
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="discovery-server" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- Server id 0 of fast-discovery-server. -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address><!-- COL_DS_ADDRESS -->
                      <port>11811</port><!-- COL_DS_PORT -->
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <!-- A client pings the server every 250 ms until it is matched,
                 so a host that comes back rejoins fast. -->
            <clientAnnouncementPeriod>
              <sec>0</sec>
              <nanosec>250000000</nanosec>
            </clientAnnouncementPeriod>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>col_udp_ds</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>

    <!-- The server process itself, UDP only so it leaves no shared-memory
         segments behind (its default transports include SHM):
           fast-discovery-server -i 0 -l ADDR -p 11811 -x discovery-server-process@FILE
         -i, -l and -p override the values here. -->
    <participant profile_name="discovery-server-process">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>col_udp_ds</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>

    <!-- Reliable-writer timing (same as local.xml): a 10 ms heartbeat repairs
         lost fragments quickly instead of on the 3 s default (pitfall 5);
         answering NACKs at once removes the 5 ms default delay (pitfall 6). -->
    <data_writer profile_name="col-writer" is_default_profile="true">
      <times>
        <initialHeartbeatDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </initialHeartbeatDelay>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
        <nackResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </nackResponseDelay>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <!-- Reliable-reader timing: acknowledge heartbeats at once (pitfall 6). -->
    <data_reader profile_name="col-reader" is_default_profile="true">
      <times>
        <initialAcknackDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </initialAcknackDelay>
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>
