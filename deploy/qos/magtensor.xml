<?xml version="1.0" encoding="UTF-8"?>
<!--
  magtensor QoS profiles (Fast DDS 2.9 XML). Every process loads this file and creates its
  entities by profile name (deploy/config/*.xml name the profiles; idl/TOPICS.md lists which
  profile each topic uses). In Fast DDS 2.x profiles the history QoS sits under <topic>.
  Each data_writer profile has a data_reader twin of the same name with the same QoS, so
  offered and requested QoS match by construction.

  Stream profiles come per rate (10 Hz, 100 Hz, 1 kHz): history depth in seconds of data,
  deadline 2.5 sample periods, heartbeat and NACK timing per rate (the comments of each).
  No writer ever waits for a reader in a real-time run: with KEEP_LAST a reader that falls
  behind by more than its history loses the oldest samples and reports them (sample_lost),
  the writer and every other reader go on at the source's pace. Every component's hand-off
  queue holds as many samples as its reader's history (the same seconds of data).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- Loopback-only transports for tests and the one-host demo: shared memory, and UDPv4 bound
         to 127.0.0.1 only, so no packet (discovery multicast included) leaves this host. -->
    <transport_descriptors>
      <!-- healthy_check_timeout_ms 50 (default 1000): Fast DDS marks a shared-memory port
           whose listener stopped responding (a process frozen or starved) as broken and then,
           inside the writer's send, re-checks it for up to this long. With the default a
           SIGSTOPped reader stalled every other reader of the same writer for 1 s, several
           times (tests/multiprocess: frozen_tensor_reader); 50 ms keeps that under one
           sample period at 10 Hz. Listeners wake every third of it (~17 ms) to prove they
           are alive: an idle magtensor-compensation used 17 ms of CPU per 10 s with it, 5 ms
           with Fast DDS's built-in transports (0.2 % of a core; issue 8 notes). -->
      <transport_descriptor>
        <transport_id>magtensor_loopback_shm</transport_id>
        <type>SHM</type>
        <healthy_check_timeout_ms>50</healthy_check_timeout_ms>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>magtensor_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <!-- For interoperating with other DDS implementations on one host (Cyclone DDS confined to
           loopback): UDPv4 on 127.0.0.1 only, no shared memory (other vendors do not speak Fast
           DDS's SHM). maxInitialPeersRange 16: discovery is sent to the first 16 participant
           ports of each initial peer, enough for a full suite plus tools on one host. -->
      <transport_descriptor>
        <transport_id>magtensor_interop_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>16</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <!-- Vehicle deployment (the three magtensor_participant profiles below): UDPv4 on every
           interface and NO shared memory, also between processes on the same computer. Fast DDS
           2.9.1's shared-memory transport leaves a crash-restarted process deaf to the peers of
           its own host: the restarted process reopens the dead one's port segment, while the
           surviving peers keep writing into their mapping of the old one (fixed upstream after
           2.9, Fast-DDS PR 4728). Measured with tests/deployment (kill_compensator: kill -9,
           supervisor restart): with shared memory the new compensator never received the
           calibration from the identifier beside it in 2 of 3 runs; with UDPv4 only, 2 of 2
           runs passed. A supervisor that restarts crashed components needs this; the cost is
           the UDP figures of tests/bench/PIPELINE.md instead of the SHM ones. -->
      <transport_descriptor>
        <transport_id>magtensor_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Every magtensor process. UDPv4 on every interface (no shared memory: see magtensor_udp
         above), so the processes run on one host or spread over several vehicle computers unchanged.
         The domain id is not part of the profile: each process config sets it. -->
    <participant profile_name="magtensor_participant">
      <rtps>
        <name>magtensor</name>
        <userTransports>
          <transport_id>magtensor_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Same, confined to this host (the loopback transports above, built-in transports off):
         what the tests and the demo use (magtensor_launch.py passes it with
         the participant-profile option), so they never send to any address but loopback. -->
    <participant profile_name="magtensor_participant_loopback">
      <rtps>
        <name>magtensor</name>
        <userTransports>
          <transport_id>magtensor_loopback_shm</transport_id>
          <transport_id>magtensor_loopback_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Vehicle networks without multicast (deploy/hosts/FORMAT.md, discovery mode="unicast"):
         discovery only on a unicast metatraffic locator (port chosen from the domain and
         participant id as usual), no multicast locator; the initial peers (every host's
         address) come from the host manifest, which magtensor-launch passes on (peers option).
         Participant ids 0..7 are probed at each peer (magtensor's Participant sets that range). -->
    <participant profile_name="magtensor_participant_unicast">
      <rtps>
        <name>magtensor</name>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4/>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <participantID>-1</participantID>
        <userTransports>
          <transport_id>magtensor_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Discovery through a Fast DDS Discovery Server (`fastdds discovery -i ID -l ADDR -p PORT`,
         started by magtensor-launch on the host whose manifest says run="true"): this
         participant is its CLIENT; the server's id and address come from the host manifest
         (discovery-server option). No multicast is sent. -->
    <participant profile_name="magtensor_participant_discovery_client">
      <rtps>
        <name>magtensor</name>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <clientAnnouncementPeriod>
              <sec>0</sec>
              <nanosec>250000000</nanosec>
            </clientAnnouncementPeriod>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>magtensor_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Interop on one host (idl/TOPICS.md, "Other DDS implementations"): UDPv4 on loopback
         only, discovery by unicast to the initial peer 127.0.0.1 (loopback carries no multicast
         here, and the default profile advertises only non-loopback addresses). Pair it with a
         Cyclone DDS config of AllowMulticast false and Peer 127.0.0.1. -->
    <participant profile_name="magtensor_participant_interop">
      <rtps>
        <name>magtensor</name>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>magtensor_interop_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Raw array samples, navigation and truth at 10 Hz. RELIABLE: identification and the sequence-complete tensor stream need every sample. KEEP_LAST 100: 10 s of samples at 10 Hz, enough to repair losses and to ride out a busy subscriber. Deadline 0.25 s = 2.5 sample periods: a stalled source is reported within three missed samples. -->
    <data_writer profile_name="sensor_10hz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>250000000</nanosec></period>
        </deadline>
      </qos>
      <!-- Heartbeat every 0.1 s (one sample period; default 3 s): a lost sample is repaired within about a period, and a fast-pace replay's bounded wait for acknowledgments (every half history) is answered within 0.1 s. NACK response delay 10 ms (default 5 ms): one repair answers the NACKs of every reader that missed the same sample, still a tenth of a period. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>10000000</nanosec></nackResponseDelay>
      </times>
    </data_writer>

    <!-- Gradient tensors at the 10 Hz sample rate. Same reasoning as sensor_10hz: RELIABLE so that recorders and the localiser see every tensor, KEEP_LAST 100 (10 s), deadline 0.25 s = 2.5 sample periods. -->
    <data_writer profile_name="tensor_10hz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>250000000</nanosec></period>
        </deadline>
      </qos>
      <!-- Heartbeat every 0.1 s (one sample period; default 3 s): a lost sample is repaired within about a period, and a fast-pace replay's bounded wait for acknowledgments (every half history) is answered within 0.1 s. NACK response delay 10 ms (default 5 ms): one repair answers the NACKs of every reader that missed the same sample, still a tenth of a period. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>10000000</nanosec></nackResponseDelay>
      </times>
    </data_writer>

    <!-- Raw array samples, navigation and truth at 100 Hz. RELIABLE: identification and the sequence-complete tensor stream need every sample. KEEP_LAST 1000: 10 s of samples at 100 Hz, enough to repair losses and to ride out a busy subscriber. Deadline 0.025 s = 2.5 sample periods: a stalled source is reported within three missed samples. -->
    <data_writer profile_name="sensor_100hz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>25000000</nanosec></period>
        </deadline>
      </qos>
      <!-- Heartbeat every 20 ms (two sample periods): repair within about two periods at 100 heartbeats/s less than the data rate; a fast replay is acknowledged every 20 ms. NACK response delay 5 ms (half a period, the Fast DDS default). -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>5000000</nanosec></nackResponseDelay>
      </times>
    </data_writer>

    <!-- Gradient tensors at the 100 Hz sample rate. Same reasoning as sensor_100hz: RELIABLE so that recorders and the localiser see every tensor, KEEP_LAST 1000 (10 s), deadline 0.025 s = 2.5 sample periods. -->
    <data_writer profile_name="tensor_100hz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>25000000</nanosec></period>
        </deadline>
      </qos>
      <!-- Heartbeat every 20 ms (two sample periods): repair within about two periods at 100 heartbeats/s less than the data rate; a fast replay is acknowledged every 20 ms. NACK response delay 5 ms (half a period, the Fast DDS default). -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>5000000</nanosec></nackResponseDelay>
      </times>
    </data_writer>

    <!-- Raw array samples, navigation and truth at 1 kHz. RELIABLE, KEEP_LAST 2000: 2 s of samples (a short outage is repaired from the history; a longer one shows as lost samples, counted and logged by the reader; 2 s, not 10 s as at the lower rates, keeps a writer's history near 1 MB). Deadline 2.5 ms = 2.5 sample periods (Fast DDS 2.9 re-arms the deadline timer after each sample for the whole milliseconds left, so in effect a gap of more than 2 ms is reported: DataReaderImpl/DataWriterImpl::deadline_timer_reschedule truncate to milliseconds). Its price at this rate: Fast DDS 2.9 restarts the deadline timer of every writer and reader on each sample, about one wake-up of the participant's event thread per sample per endpoint (the benchmark's bare relay at 1 kHz over shared memory, without the deadline: 5624 instead of 8520 event-thread wake-ups for 3000 samples, 15 to 25 % less CPU; in benchmark runs side by side with and without it, 11 to 21 % less for the relay and for magtensor-compensation; measured for issue 8 on a shared 2-core VM; a longer deadline period does not help, the cost is the re-arming on every sample); kept, because a stalled 1 kHz stream must be reported like the slower ones. -->
    <data_writer profile_name="sensor_1khz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>2000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>2500000</nanosec></period>
        </deadline>
      </qos>
      <!-- Heartbeat every 10 ms (ten sample periods): 100 heartbeats/s, a tenth of the data rate, repair within about 10 ms; a fast replay is acknowledged every 10 ms (half the history is 1 s). NACK response delay 1 ms (one period): repairs leave quickly, well inside the 2 s history. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>1000000</nanosec></nackResponseDelay>
      </times>
    </data_writer>

    <!-- Gradient tensors at 1 kHz. RELIABLE, KEEP_LAST 2000: 2 s of samples (a short outage is repaired from the history; a longer one shows as lost samples, counted and logged by the reader; 2 s, not 10 s as at the lower rates, keeps a writer's history near 1 MB). Deadline 2.5 ms = 2.5 sample periods. -->
    <data_writer profile_name="tensor_1khz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>2000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>2500000</nanosec></period>
        </deadline>
      </qos>
      <!-- Heartbeat every 10 ms (ten sample periods): 100 heartbeats/s, a tenth of the data rate, repair within about 10 ms; a fast replay is acknowledged every 10 ms (half the history is 1 s). NACK response delay 1 ms (one period): repairs leave quickly, well inside the 2 s history. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>1000000</nanosec></nackResponseDelay>
      </times>
    </data_writer>

    <!-- Calibration (identification output). RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1: the
         writer keeps the current parameters per array and hands them to any compensator that
         starts later; older versions are of no use to anyone. -->
    <data_writer profile_name="calibration">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <!-- Heartbeat every 0.1 s (default 3 s): a TRANSIENT_LOCAL reader that matches later is
           served at the next heartbeat, so a compensator or foreign reader joining late receives the current calibration within
           about a tenth of a second (measured by tests/interop, 3 s with the default). -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>

    <!-- Calibration requests (segment start/stop, identify now). RELIABLE: a lost "stop" would
         corrupt a segment. VOLATILE: an old request must not be replayed to an identifier that
         starts later. KEEP_LAST 32: a burst of requests is never overwritten before delivery. -->
    <data_writer profile_name="calibration_request">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_writer>

    <!-- Target estimates (localiser output, a few per pass). RELIABLE + TRANSIENT_LOCAL +
         KEEP_LAST 16: an operator console joining late still sees the recent estimates. -->
    <data_writer profile_name="target_estimate">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>16</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <!-- Heartbeat every 0.1 s (default 3 s): a TRANSIENT_LOCAL reader that matches later is
           served at the next heartbeat, so an operator console joining late receives the recent estimates within about a tenth
           of a second (measured by tests/interop, 3 s with the default). -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>

    <!-- Target list (issue 12): one instance per target (key array_id + target_id), rewritten
         while its anomaly is open and when it closes. RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1
         per instance: a reader joining late receives every listed target's latest state. -->
    <data_writer profile_name="target">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <!-- Fast DDS allows 10 instances by default: one per target, so room for a long survey's
             list (4096 targets), one sample each (only the latest state of a target matters). -->
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>4096</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <!-- Heartbeat every 0.1 s as for target_estimate: a late joiner has the list at once. -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>

    <!-- Component status, one instance per component, published about once a second.
         AUTOMATIC liveliness with a 3 s lease (announced every 1 s): a crashed or hung process
         is reported as not alive by every status reader within 3 s. TRANSIENT_LOCAL +
         KEEP_LAST 1: a monitor that starts late sees each component's last status at once.
         RELIABLE so the final STOPPING state is not lost. -->
    <data_writer profile_name="status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>1</sec><nanosec>0</nanosec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>

    <!-- Raw array samples, navigation and truth at 10 Hz. RELIABLE: identification and the sequence-complete tensor stream need every sample. KEEP_LAST 100: 10 s of samples at 10 Hz, enough to repair losses and to ride out a busy subscriber. Deadline 0.25 s = 2.5 sample periods: a stalled source is reported within three missed samples. -->
    <data_reader profile_name="sensor_10hz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>250000000</nanosec></period>
        </deadline>
      </qos>
      <!-- Reader answers a heartbeat within 10 ms (a tenth of a period). -->
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>10000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Gradient tensors at the 10 Hz sample rate. Same reasoning as sensor_10hz: RELIABLE so that recorders and the localiser see every tensor, KEEP_LAST 100 (10 s), deadline 0.25 s = 2.5 sample periods. -->
    <data_reader profile_name="tensor_10hz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>250000000</nanosec></period>
        </deadline>
      </qos>
      <!-- Reader answers a heartbeat within 10 ms (a tenth of a period). -->
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>10000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Raw array samples, navigation and truth at 100 Hz. RELIABLE: identification and the sequence-complete tensor stream need every sample. KEEP_LAST 1000: 10 s of samples at 100 Hz, enough to repair losses and to ride out a busy subscriber. Deadline 0.025 s = 2.5 sample periods: a stalled source is reported within three missed samples. -->
    <data_reader profile_name="sensor_100hz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>25000000</nanosec></period>
        </deadline>
      </qos>
      <!-- Reader answers a heartbeat within 5 ms (half a period, the Fast DDS default). -->
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>5000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Gradient tensors at the 100 Hz sample rate. Same reasoning as sensor_100hz: RELIABLE so that recorders and the localiser see every tensor, KEEP_LAST 1000 (10 s), deadline 0.025 s = 2.5 sample periods. -->
    <data_reader profile_name="tensor_100hz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>25000000</nanosec></period>
        </deadline>
      </qos>
      <!-- Reader answers a heartbeat within 5 ms (half a period, the Fast DDS default). -->
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>5000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Raw array samples, navigation and truth at 1 kHz: the twin of the data_writer profile of the same name. -->
    <data_reader profile_name="sensor_1khz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>2000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>2500000</nanosec></period>
        </deadline>
      </qos>
      <!-- Reader answers a heartbeat within 1 ms (one period). -->
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>1000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Gradient tensors at 1 kHz: the twin of the data_writer profile of the same name. -->
    <data_reader profile_name="tensor_1khz">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>2000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period><sec>0</sec><nanosec>2500000</nanosec></period>
        </deadline>
      </qos>
      <!-- Reader answers a heartbeat within 1 ms (one period). -->
      <times>
        <heartbeatResponseDelay><sec>0</sec><nanosec>1000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>

    <!-- Calibration (identification output). RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1: the
         writer keeps the current parameters per array and hands them to any compensator that
         starts later; older versions are of no use to anyone. -->
    <data_reader profile_name="calibration">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- Calibration requests (segment start/stop, identify now). RELIABLE: a lost "stop" would
         corrupt a segment. VOLATILE: an old request must not be replayed to an identifier that
         starts later. KEEP_LAST 32: a burst of requests is never overwritten before delivery. -->
    <data_reader profile_name="calibration_request">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- Target estimates (localiser output, a few per pass). RELIABLE + TRANSIENT_LOCAL +
         KEEP_LAST 16: an operator console joining late still sees the recent estimates. -->
    <data_reader profile_name="target_estimate">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>16</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- Target list (issue 12): see the data_writer profile of the same name. -->
    <data_reader profile_name="target">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <!-- Fast DDS allows 10 instances by default: one per target, so room for a long survey's
             list (4096 targets), one sample each (only the latest state of a target matters). -->
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>4096</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- Component status, one instance per component, published about once a second.
         AUTOMATIC liveliness with a 3 s lease (announced every 1 s): a crashed or hung process
         is reported as not alive by every status reader within 3 s. TRANSIENT_LOCAL +
         KEEP_LAST 1: a monitor that starts late sees each component's last status at once.
         RELIABLE so the final STOPPING state is not lost. -->
    <data_reader profile_name="status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>1</sec><nanosec>0</nanosec></announcement_period>
        </liveliness>
      </qos>
    </data_reader>

    <!-- One transport only, confined to this host: what magtensor-bench-pipeline compares
         (shared memory against UDP loopback). UDP discovery goes to 127.0.0.1 by unicast
         (no multicast on loopback). -->
    <participant profile_name="magtensor_participant_loopback_shm">
      <rtps>
        <name>magtensor</name>
        <userTransports>
          <transport_id>magtensor_loopback_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <!-- DDS Security on one host (tests/security; any secured run of the suite on one computer):
         UDPv4 on 127.0.0.1 only, initial peer 127.0.0.1 on the first 16 participant ports, NO
         shared memory. Over Fast DDS 2.9.1's SHM transport, secured participants that start
         together sometimes leave one pair that never authenticates: both discover each other,
         neither reports the handshake done or failed, for as long as they run (6 participants
         started at once: a stuck pair in 10 of 36 runs over SHM, 0 of 12 over this UDP; the
         secured pipeline under load: 2 of 90 runs over SHM, 0 of 64 over UDP; notes/10b.md).
         Not the SHM healthy check: also with its default 1000 ms. Vehicle deployments
         (magtensor_participant) use UDP only already. -->
    <participant profile_name="magtensor_participant_loopback_secure">
      <rtps>
        <name>magtensor</name>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>magtensor_interop_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <participant profile_name="magtensor_participant_loopback_udp">
      <rtps>
        <name>magtensor</name>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>magtensor_loopback_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

  </profiles>
</dds>
