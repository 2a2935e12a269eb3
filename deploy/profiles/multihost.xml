<?xml version="1.0" encoding="UTF-8" ?>
<!-- SRMT fleet DDS profiles across hosts: UDPv4 with 4 MB socket buffers and a Fast DDS
     Discovery Server instead of multicast. Start the server on one host
       fastdds discovery --server-id 0 --ip-address <server ip> --port 11811
     and point every process at it: edit the address below, or (Fast DDS 2.9) set
     ROS_DISCOVERY_SERVER=<server ip>:11811 which overrides it. Same profile names as local.xml
     (common/transport/topics.hpp); docs/transport.md says how to pick one. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>srmt_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
      <!-- The host's relay of the weights (launch-fleet.sh, option weights-relay): UDP on the
           loopback interface only, so it never leaves the host (shared memory was tried: with
           128 actors at nice 19 on two cores a process aborted on Fast DDS's interprocess
           mutex timeout, and network namespaces share /dev/shm). Discovery by unicast to the
           loopback ports of the first 64 participant ids. -->
      <transport_descriptor>
        <transport_id>srmt_host_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>64</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="srmt_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>srmt_udp</transport_id>
        </userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- The prefix of server id 0 as `fastdds discovery -i 0` uses it. -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- The weights relay's participant on each actor host (topics.hpp, kHostParticipantProfile):
         one actor forwards each version from the learner to the host's other actors over the
         loopback interface (docs/scale.md), on the fleet's domain + 1. -->
    <participant profile_name="srmt_host_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>srmt_host_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <!-- A killed relay is unmatched within 3 s (the default lease is 20 s), so its
                 host's actors turn to the learner soon after (srmt_actor's relay_fallback_s). -->
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>

    <!-- Weights: late joiners get the newest at once. -->
    <data_writer profile_name="srmt_weights_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>5</sec></max_blocking_time>
        </reliability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Heartbeats drive acknowledgements and repairs of lost fragments; the default
           3 s period left a 16 MB's last fragments waiting (measured: bench_transport). -->
      <times>
        <heartbeatPeriod><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <!-- Weights by multicast (deploy/launch-fleet.sh, option weights-multicast GROUP[:PORT], writes it
         into the run's copy of this file): a multicastLocatorList with the group's udpv4
         address and port as this profile's first element; the learner then sends a version
         once for all actors rather than once per actor (docs/scale.md). -->
    <data_reader profile_name="srmt_weights_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Trajectories: back-pressure, not loss. A full history blocks write() for
         max_blocking_time; TrajectoryWriter retries up to its push bound. TRANSIENT_LOCAL so
         a reader that matches the writer after the writer matched it still gets the chunks
         written in between (a VOLATILE reader would skip them); acknowledged chunks are
         removed only when the history needs room. -->
    <data_writer profile_name="srmt_trajectory_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <!-- 8 chunks in flight per actor: 16 gave 146 chunks/s, 8 about 215, 4 about 225,
               64 only 73 (the shared-memory segment fills; bench_transport, 4.5 MB chunks). -->
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>4</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Heartbeats drive acknowledgements and repairs of lost fragments; the default
           3 s period left a chunk's last fragments waiting (measured: bench_transport). -->
      <times>
        <heartbeatPeriod><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_writer profile_name="srmt_trajectory_writer_small">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <!-- The same writer for small chunks (srmt_actor picks it below 1 MiB a chunk): 64
               in flight per actor. Bottleneck chunks (17 KB) with 8 spent 9 of 29 s in Push,
               with 64 about 1 s (fleet 13.6k -> 19.7-23.9k agent-steps/s; 32 and 128 no
               better). -->
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Heartbeats drive acknowledgements and repairs of lost fragments; the default
           3 s period left a chunk's last fragments waiting (measured: bench_transport). -->
      <times>
        <heartbeatPeriod><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="srmt_trajectory_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Metrics: reliable, a short history; a slow monitor must not block anyone. -->
    <data_writer profile_name="srmt_metrics_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
          <announcement_period><sec>1</sec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="srmt_metrics_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>

    <!-- Decentralised execution (srmt_env_server <-> srmt_agent, docs/decentralised.md): one
         small sample per step and direction, each needed once. BEST_EFFORT: the reliable
         protocol's heartbeats, acknowledgements and timers cost more than the step itself at
         64 agents (bench_decentralised, 64 agents: 8.6 ms per step reliable, 4.3 ms best
         effort); the env server sends a step input again while answers are missing
         (its resend-ms option) and agents answer a repeated step from their cached answer, so a lost
         sample costs a resend, not a step. The reader's 256 holds an answer from each of 64+
         agents (and their hellos) between two takes. -->
    <data_writer profile_name="srmt_decent_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <!-- Step inputs are keyed by env_id: room for srmt_env_server with up to 1024 environments (the
             default of 10 instances refused an 11th environment). -->
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
      </qos>
    </data_writer>
    <data_reader profile_name="srmt_decent_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>262144</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
      </qos>
    </data_reader>

    <!-- Status / heartbeat: a writer whose lease (1 s) runs out is reported not alive, so
         the monitor shows a killed process dead within 2 s. AUTOMATIC liveliness is asserted
         by the participant every 250 ms (four chances per lease, for lossy links). The
         reader asks for more (2 s): Fast DDS 2.9 never reported a writer alive whose lease
         equalled the reader's (measured), though equal leases are compatible in DDS. -->
    <data_writer profile_name="srmt_status_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
          <announcement_period><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="srmt_status_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>2</sec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>
  </profiles>
</dds>
