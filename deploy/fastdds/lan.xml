<?xml version="1.0" encoding="UTF-8"?>
<!--
  col's Fast DDS profile for several hosts on one LAN: participants find each
  other by SPDP multicast (239.255.0.1) and exchange data by UDP unicast, only
  through the one interface named in the allow-list below. No shared memory:
  it cannot cross hosts, and network namespaces on one machine share /dev/shm,
  so it would silently bypass the network under test.

  The allow-list holds 127.0.0.1 as shipped, so an unrendered copy never leaves
  this machine. On a real host, render a copy with the host's LAN address:
    deploy/netns/dds-profile.sh lan eth0 > /etc/col/lan.xml
  (COL_DDS_INTERFACE=eth0 does the same; an interface name or an IPv4 address).
  The line carrying the COL_DDS_INTERFACE marker is the one that is replaced.
  docs/deploy.md explains each setting. Every col process selects it with
  its dds-profile-file (this file or the rendered copy) and dds-profile lan
  flags.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- UDP on the allow-listed interface only, with 4 MiB socket buffers:
           stock buffers overflow on bursts of fragments of weight snapshots
           and sample batches (pitfall 5). -->
      <transport_descriptor>
        <transport_id>col_udp_lan</transport_id>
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

    <participant profile_name="lan" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <!-- A host that stays silent for 10 s is dropped; announcements
                 every second let a host that comes back rejoin quickly. -->
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- SPDP on the standard multicast group (port 7400 + 250 * domain);
               everything else unicast. No explicit initial peers: the default
               is that group with the right port (an explicit locator without
               a port breaks discovery). -->
          <metatrafficMulticastLocatorList>
            <locator>
              <udpv4>
                <address>239.255.0.1</address>
              </udpv4>
            </locator>
          </metatrafficMulticastLocatorList>
        </builtin>
        <userTransports>
          <transport_id>col_udp_lan</transport_id>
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
