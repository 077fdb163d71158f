<?xml version="1.0" encoding="UTF-8" ?>
<!-- QoS of every topic (DESIGN.md). State topics are reliable and transient-local so that
     late joiners get the last sample; liveliness (lease 6 s) lets a reader notice a dead
     writer, on the topics whose readers act on it (the hubs' ControlPlan, DispatchLog,
     GridState, GridEvents). Not on the per-house MeterStatus and DispatchSignal (one DDS
     topic per house, see common/dds/Endpoints.h; 170 writers asserting liveliness would
     cost more than they tell), nor on SimClock: its readers take grid_sim for gone when its
     clock writer is unmatched (its participant left or its 10 s lease ran out), and a
     reader of a writer with a lease restarted a timer on every sample it received, which
     woke the house's event thread once a step (a ranges phase at 340 houses is CPU-bound). The houses' own writers (FlexibilityRange, MeterReading,
     StepDone) announce none: a missing house is found by the step barrier's deadline, and
     85 participants asserting liveliness to 86 others every 2 s were 3,700 datagrams/s
     and most of the idle CPU.
     Positive acknowledgements are off everywhere (readers still NACK what they miss, at
     the writer's heartbeat): each sample to 85 houses brought 85 ACKNACK datagrams, and a
     system call costs tens of microseconds in this VM (barriers 38/69/38 -> 32/57/25 ms).
     Heartbeat piggybacking is off on every writer (disable_heartbeat_piggyback): each
     sample carried a heartbeat, and each heartbeat set a timer in the receiving process
     (its event thread woke ~7 times a step in every house; ranges barrier 20-22 -> 16-18
     ms, a house's CPU -15 %). A lost sample is then repaired at the writer's
     periodic heartbeat (3 s), well inside every barrier deadline (60 s):
     tests/common/dds/LossRepairTest.cpp drops first sends over real UDP and sees them
     back after 2.9-3.0 s. Loopback with 4 MiB buffers lost none in the runs measured.
     Keyed topics allow 512 instances (one per house: the default of 10 breaks them).
     The clock and the per-house topics (MeterStatus, FlexibilityRange, DispatchSignal,
     MeterReading) keep their samples' memory preallocated (PREALLOCATED_WITH_REALLOC, the
     rest DYNAMIC_REUSABLE): at 340 houses, seven A/B pairs, the phases' medians 26-33 / 16-18
     / 27-30 ms against 27-39 / 16-23 / 26-36 and every phase's mean under 50 ms in 6 of 7
     runs against 4 of 7, for about 80 MiB more PSS (docs/multinode.md).
     Transport: UDPv4 only (shared memory leaves files in /dev/shm after a crash and was slow
     and flaky at 90 participants, notes/toolchain.md); data sharing is off for the same
     reason (its segments also stay in /dev/shm). Discovery: simple by default; the
     launcher sets GEI_DISCOVERY_SERVER to make every participant a Discovery Server client.
     Participants are created from the profile "gei_participant" by name (Fast DDS 2.9 does
     not make is_default_profile the default QoS when the file is loaded at run time). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>gei_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>4</maxInitialPeersRange>
        <!-- 85 houses answer a phase at once: with the kernel's default 208 KiB each small
             datagram costs ~2 KiB of buffer and grid_sim's socket overflowed (RcvbufErrors),
             leaving the losses to reliable repair. 4 MiB is this machine's rmem_max. -->
        <receiveBufferSize>4194304</receiveBufferSize>
        <sendBufferSize>4194304</sendBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="gei_participant" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>gei_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="SimClock.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="SimClock.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="MeterStatus.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <!-- Asynchronous: grid_sim's 85 writes return at once and go out from Fast DDS's
             thread while grid_sim carries on (when the topic was shared by all houses, a
             synchronous writer sent 7,225 datagrams a step) -->
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="MeterStatus.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="FlexibilityRange.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="FlexibilityRange.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="DispatchSignal.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <!-- Synchronous: each dispatch has left the utility before its StepDone does, so a
             utility killed once grid_sim took its plan has sent every house its dispatch
             (asynchronous, a kill then lost them: the houses went without). One topic per
             house, so a write is two datagrams (the house and the recorder). -->
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="DispatchSignal.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="MeterReading.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="MeterReading.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2048</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="ControlPlan.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>6</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>4</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="ControlPlan.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>6</sec></lease_duration></liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>4</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- DispatchLog: the step's dispatches for the recorder, one instance per chunk of 64 houses (512 houses: 8). -->
    <data_writer profile_name="DispatchLog.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>6</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>32</max_samples>
          <max_instances>8</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="DispatchLog.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>6</sec></lease_duration></liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>32</max_samples>
          <max_instances>8</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="GridState.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>6</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>2</max_samples_per_instance>
          <allocated_samples>2</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="GridState.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>6</sec></lease_duration></liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>2</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>2</max_samples_per_instance>
          <allocated_samples>2</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- GridEvents: as GridState, but the last 256 steps kept (64 h of 15 min steps): a viewer that
         connects late, or ends its authentication handshake late, still lists every event. -->
    <data_writer profile_name="GridEvents.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>6</sec></lease_duration><announcement_period><sec>2</sec></announcement_period></liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="GridEvents.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>6</sec></lease_duration></liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="StepDone.writer">
      <qos>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <times><nackSupressionDuration><sec>1</sec></nackSupressionDuration></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="StepDone.reader">
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <disablePositiveAcks><enabled>true</enabled><duration><sec>5</sec></duration></disablePositiveAcks>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
