<?xml version="1.0" encoding="UTF-8"?>
<!--
  col's Fast DDS profiles for one machine. Every packet stays on this host:
  UDP only on 127.0.0.1, discovery by unicast to 127.0.0.1 (no multicast), data
  over shared memory where possible. docs/transport.md explains each setting.
  Loaded explicitly by col::dds::Participant (load_XML_profiles_file).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- UDP restricted to the loopback interface, with 4 MiB socket buffers
           so bursts of fragments are not dropped (pitfall 5). -->
      <transport_descriptor>
        <transport_id>col_udp_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <!-- Initial peers 127.0.0.1 expand to this many participant ports per
             domain: enough for launcher, learner, replay and a dozen actors. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <!-- Shared memory with a 16 MiB segment: the 512 KiB default cannot hold
           a 1 MiB weight snapshot (pitfall 4). -->
      <transport_descriptor>
        <transport_id>col_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Default: UDP loopback + SHM. Discovery goes to 127.0.0.1 only. -->
    <participant profile_name="local" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>2</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- A unicast metatraffic locator with no multicast locator: the
               participant neither joins nor sends to 239.255.0.1. -->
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
        <userTransports>
          <transport_id>col_shm</transport_id>
          <transport_id>col_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>

    <!-- UDP on 127.0.0.1 only, no shared memory: for the transport benchmark and
         to rehearse what crosses hosts. -->
    <participant profile_name="local-udp">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>2</sec>
            </leaseAnnouncement>
          </discovery_config>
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
        <userTransports>
          <transport_id>col_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>

    <!-- Reliable-writer timing: a 5 ms heartbeat repairs losses quickly (the
         3 s default stalls, pitfall 5) and paces acknowledgments; answering
         NACKs at once is the biggest lever on SHM throughput (pitfall 6). No
         heartbeat piggybacked on data: in 2.9.1 each one makes the reader walk
         its writer proxy (measured: 2x the CPU per 5 KB chunk). -->
    <data_writer profile_name="col-writer" is_default_profile="true">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <times>
        <initialHeartbeatDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </initialHeartbeatDelay>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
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
