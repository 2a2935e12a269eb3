<?xml version="1.0" encoding="UTF-8" ?>
<!-- SRMT fleet DDS profiles for one host, zero-copy (opt-in): local.xml's profiles plus the
     *_zero_copy twins, so weights and trajectory chunks go through Fast DDS data-sharing
     (docs/transport.md#zero-copy-on-one-host). Not the default, because in Fast DDS 2.9.1 a
     process SIGKILLed while it holds a peer's data-sharing notification mutex makes that
     peer abort ("Interprocess mutex timeout when locking. Possible deadlock: owner died
     without unlocking?"): a learner with this file died at the 12th of 40 SIGKILLs of an
     actor; with local.xml it survived 40 of 40 (docs/transport.md#a-killed-peer). Use it
     where no process is killed without warning (SIGINT and SIGTERM are safe).
     Every profiles file defines the same profile names (common/transport/topics.hpp);
     docs/transport.md says how to pick one. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- One segment per participant; a weights sample is ~16-20 MB, so 128 MiB holds a few
           in flight plus trajectory chunks. -->
      <transport_descriptor>
        <transport_id>srmt_shm</transport_id>
        <type>SHM</type>
        <segment_size>134217728</segment_size>
        <port_queue_capacity>1024</port_queue_capacity>
        <maxMessageSize>4194304</maxMessageSize>
      </transport_descriptor>
      <!-- For processes with small samples (srmt_small_participant, shared memory only): 64
           decentralised agents with a 128 MiB segment each would touch 8 GiB at start. 8 MiB
           holds the server's step inputs in flight (KEEP_LAST 4; 64 agents of the lifelong
           model: 225 KB each). Without the UDP transport a step costs less (64 agents: 7.0 ->
           4.3 ms, bench_decentralised); discovery runs over shared memory too. -->
      <transport_descriptor>
        <transport_id>srmt_shm_small</transport_id>
        <type>SHM</type>
        <segment_size>8388608</segment_size>
        <port_queue_capacity>1024</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>srmt_udp_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="srmt_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>srmt_shm</transport_id>
          <transport_id>srmt_udp_loopback</transport_id>
        </userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
      </rtps>
    </participant>
    <participant profile_name="srmt_small_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>srmt_shm_small</transport_id>
        </userTransports>
        <!-- A decentralised agent that dies is dropped after 8 s (Fast DDS's default lease is
             20 s; announced every 2 s: four chances per lease); the env server then stops
             waiting for its answers (remote_agents.hpp). The writers' own liveliness lease did
             not fire on these BEST_EFFORT topics in Fast DDS 2.9.1 (measured: the loss came
             with the participant's removal, 20 s after a kill). A 4 s lease announced every
             500 ms stalled the 64-agent evaluation on 2 cores (65 participants). -->
        <builtin>
          <discovery_config>
            <leaseDuration><sec>8</sec></leaseDuration>
            <leaseAnnouncement><sec>2</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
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
        <heartbeatPeriod><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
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
        <heartbeatPeriod><nanosec>20000000</nanosec></heartbeatPeriod>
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
        <heartbeatPeriod><nanosec>20000000</nanosec></heartbeatPeriod>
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

    <!-- Zero-copy weights on one host (docs/transport.md#zero-copy-on-one-host). A weights
         writer or reader made with profile P uses P_zero_copy when the file defines it: the
         plain block type WeightsBlock (idl/weights.idl) through Fast DDS data-sharing, the
         learner filling its loaned shared-memory blocks in place and every actor reading them
         where they lie. Data-sharing needs PREALLOCATED writer memory; the writer's pool is
         max_samples + extra_samples blocks of 16 MiB in /dev/shm (a block's pages are used
         only as far as written). Remove these two profiles to go back to the CDR path.
         The pool rule (Fast DDS 2.9.1): a data-sharing reader acknowledges a block when it
         enters its history, not when it is taken, so a writer may reuse a block a reader has
         not read yet. The pool therefore holds the writer's history, every block a reader's
         history can hold unread, and one loan: extra_samples >= the reader's depth + 1
         (tests/transport, ZeroCopyProfiles, checks it). Trajectory chunks have their own
         zero-copy profiles below. -->
    <!-- 6 blocks: weights of up to 24M floats (the lifelong model's 17.4M take 5); the writer
         keeps only the newest version's blocks, which a late joiner gets. -->
    <data_writer profile_name="srmt_weights_writer_zero_copy">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>6</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>6</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>6</max_samples_per_instance>
          <allocated_samples>6</allocated_samples>
          <extra_samples>7</extra_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>5</sec></max_blocking_time>
        </reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="srmt_weights_reader_zero_copy">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>6</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- Zero-copy trajectory chunks on one host (docs/transport.md#zero-copy-on-one-host): the
         plain TrajectoryBlock (idl/trajectory.idl, 8 MiB) through data-sharing, the actor
         encoding each chunk into loaned shared-memory blocks, the learner's listener copying
         each block out as it arrives. Credits (the small credits topic below) bound what an
         actor has outstanding: a window of W chunks the learner has not taken, where the pool
         (max_samples + extra_samples blocks) = 2 x max_samples + 2 + W x blocks per chunk
         (trajectory_blocks.cpp says why). Here W = 8 chunks of one block (8 MiB), as the CDR
         writer's 8 in flight; the lifelong model's chunk (rollout 8, 64 agents: about 11 MB) takes
         two blocks, so W = 4 for it. A block's pages are used only as far
         as written. VOLATILE: a writer writes only to readers whose credits it has. -->
    <data_writer profile_name="srmt_trajectory_writer_zero_copy">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
          <extra_samples>18</extra_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <!-- Small chunks (the Bottleneck's 17 KB): W = 64, as the CDR small writer's 64 in flight;
         82 blocks of 8 MiB of address space, 17 KB of each used. -->
    <data_writer profile_name="srmt_trajectory_writer_small_zero_copy">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
          <extra_samples>74</extra_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="srmt_trajectory_reader_zero_copy">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- Credits, learner -> actors: a small sample per change (at most one per 0.5 ms). -->
    <data_writer profile_name="srmt_trajectory_credits_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="srmt_trajectory_credits_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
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
        <!-- No liveliness lease of their own: AUTOMATIC liveliness with a lease made every
             write and every read restart a timer, a wake-up of each process's event thread per
             step (64 agents: a step 6.7-7.6 ms with a 10 s lease, 5.2-5.6 ms without;
             bench_decentralised). An agent that dies is seen when its participant is removed
             (srmt_small_participant's 8 s lease): its answer writer no longer matches. -->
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
