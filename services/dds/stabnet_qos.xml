<?xml version="1.0" encoding="UTF-8" ?>
<!--
  stabnet's QoS, loaded by default by every service (services/dds/participant.cpp).
  Override: point FASTRTPS_DEFAULT_PROFILES_FILE at your own file with the same
  profile names, or pass qos_file / - -qos to the command.
  See docs/PROTOCOL.md for why each topic has the QoS it has.

  Data-sharing (Fast DDS's zero-copy path between processes on one host) is
  off on every topic. A process killed with SIGKILL can die holding the
  interprocess mutex of a data-sharing segment; the live peer's next write
  then waits on it ("Interprocess mutex timeout when locking. Possible
  deadlock: owner died without unlocking?") and hung the plant in 1 of 6
  kills measured, or ended it in std::terminate (boost interprocess_exception)
  without the SHM transport. Off, the same kill is survived every time
  (tests/services/services_killed_test.sh). The speed it costs is within
  this machine's noise in today's rounds and was 15-20 % process to process
  in an earlier one (docs/PERFORMANCE.md). Local processes still use the SHM
  transport, whose ports survive a dead peer.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>stabnet_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>stabnet_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <!-- Unicast discovery reaches participant ids 0..127 on this host
             (Fast DDS numbers participants per process without reuse). -->
        <maxInitialPeersRange>128</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Multi-host: Fast DDS's built-in transports (UDPv4 on every interface,
         multicast discovery, shared memory between local processes). -->
    <participant profile_name="stabnet_participant">
      <rtps>
        <name>stabnet</name>
        <builtin>
          <discovery_config>
            <!-- See the local profile below. -->
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- This host only (`--local`, the embedded mode and every test): shared
         memory, and UDP on 127.0.0.1 with unicast discovery; nothing leaves
         the machine. -->
    <participant profile_name="stabnet_participant_local">
      <rtps>
        <name>stabnet</name>
        <userTransports>
          <transport_id>stabnet_shm</transport_id>
          <transport_id>stabnet_loopback_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- A participant that stops announcing itself (a killed process)
               is dropped after 3 s, not Fast DDS's 20 s: its readers stop
               holding back reliable writers (a dead controller's record
               reader would block the plant's record writer until then;
               measured: the plant ended in std::terminate after the
               writer's 10 s max_blocking_time). Six announcements missed in
               a row, a margin for a loaded machine. -->
          <discovery_config>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>

    <!-- Per-step topics (plant_state, stabilizer_output). The writer is
         reliable so that reliable recorders get every state; the lockstep's
         own readers are best effort (lockstep_reader below). KEEP_ALL so
         that a slow recorder never loses a step (the writer blocks
         instead). No DEADLINE and no finite LIVELINESS lease here:
         Fast DDS 2.9 restarts a timer for them on every sample, which wakes
         its event thread at every step (most of an embedded run's context
         switches, docs/PERFORMANCE.md). A silent peer is caught by the
         lockstep's own stabilizer timeout and by the service status topic. -->
    <data_writer profile_name="step_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <!-- Keyless topic: one instance. The lockstep keeps one or two
             samples outstanding; the bound is for a lagging recorder (the
             writer blocks, up to max_blocking_time, when it is reached).
             -->
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- No data-sharing: see the note at the top. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>10</sec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Heartbeats every 50 ms (Fast DDS default 3 s): a writer learns
           promptly that its last samples were acknowledged, so the end of a
           run (wait_for_acknowledgments) costs milliseconds, not seconds. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- The plant's and the stabilizers' step readers (the lockstep itself).
         Best effort: the protocol is its own reliability. The plant sends
         a state again when an answer is missing after 20 ms, a stabilizer
         answers a repeated state with the same u(k), and duplicates are
         dropped and counted (docs/PROTOCOL.md). So a lost sample costs one
         retransmission, never the run, without Fast DDS's reliable reader,
         which as Debian builds it (assertions compiled in) makes about 14
         gettid system calls per sample: most of a step's transport cost on
         this machine (docs/PERFORMANCE.md). The lockstep keeps one or two
         samples outstanding. -->
    <data_reader profile_name="lockstep_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- No data-sharing: see the note at the top. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- The plant's record (stabnet/plant_record): chunks of up to 256
         states for recorders (stabnet run, the orchestrator, any logger).
         Reliable and KEEP_ALL: every state of the run, in order; a recorder
         that lags makes the plant's writer block, never lose a step. One
         reliable sample per chunk, not per step: see lockstep_reader for
         what a reliable sample costs. -->
    <data_writer profile_name="record_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>4</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- No data-sharing: see the note at the top. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>10</sec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="record_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
          <allocated_samples>4</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- No data-sharing: see the note at the top. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Run control, announcements, results, models: late joiners must see
         the latest sample of every instance (key). -->
    <data_writer profile_name="state_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <!-- One instance per run (run control, results), per service, per
             model: an experiment has many. Fast DDS's default is 10. -->
        <resourceLimitsQos>
          <max_samples>200000</max_samples>
          <max_instances>100000</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- No data-sharing: see the note at the top. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <!-- Heartbeats every 50 ms (Fast DDS default 3 s): a writer learns
           promptly that its last samples were acknowledged, so the end of a
           run (wait_for_acknowledgments) costs milliseconds, not seconds. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="state_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <!-- One instance per run (run control, results), per service, per
             model: an experiment has many. Fast DDS's default is 10. -->
        <resourceLimitsQos>
          <max_samples>200000</max_samples>
          <max_instances>100000</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- No data-sharing: see the note at the top. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- stabnet/service_heartbeat: one sample per service; what counts is
         the writer's liveliness. Each service asserts it from a thread of its
         own ten times per lease (a heartbeat with the liveliness flag), so a
         reader hears that the writer is gone once lease_duration passes
         without one (a killed process, a cut cable). The plant applies
         cosim.on_stabilizer_lost then (docs/PROTOCOL.md). MANUAL_BY_TOPIC,
         not AUTOMATIC: Fast DDS 2.9's reader side renews every AUTOMATIC
         writer it knows whenever any participant's liveliness message
         arrives (WLPListener calls assert_liveliness(AUTOMATIC) for all), so
         with a third service alive a dead one is never reported; a manual
         writer is renewed only by its own heartbeats (measured: see
         docs/PROTOCOL.md). A shorter lease notices sooner; one too short for
         a loaded machine declares a live service lost (with the default
         policy, wait, that costs nothing: the run goes on when its answer
         comes). Reader and writer must give the same lease (Fast DDS
         notifies a reader only of writers with its own lease). -->
    <data_writer profile_name="heartbeat_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <!-- No data-sharing: see the note at the top. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>100000000</nanosec></lease_duration>
        </liveliness>
      </qos>
      <!-- A reader that missed the sample (it matched while it was on its
           way) asks for it at the next regular heartbeat: 50 ms, not Fast
           DDS's 3 s, or a service found dead in that time has no name. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="heartbeat_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>10000</max_samples>
          <max_instances>10000</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- No data-sharing: see the note at the top. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>100000000</nanosec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>
  </profiles>
</dds>
