<?xml version="1.0" encoding="UTF-8" ?>
<!-- Tonus DDS QoS profiles (Fast DDS 2.9 XML). QoS lives here, not in code (spec §3).
     Every endpoint profile exists as a data_writer AND a data_reader profile of the same name,
     so both ends of a topic load identical values (deadline and liveliness must be compatible:
     offered deadline <= requested, offered lease <= requested). Rationale of every value:
     docs/dds.md. Set in code instead (Fast DDS 2.9.1's XML has no element for them):
     data representation XCDR1 on every writer, and the replay flow controller. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- 2 MB segment: room for a replay burst (4096 samples of ~0.5 kB) -->
      <transport_descriptor>
        <transport_id>tonus_shm</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>tonus_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>tonus_udp_localhost</transport_id>
        <type>UDPv4</type>
        <!-- Unicast discovery sends to the ports of participant ids 0..range-1 of each initial
             peer (default 4): a pipeline has ~10 participants on one host. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Every process on one host: shared memory only (lowest latency; not visible to Cyclone DDS / other vendors) -->
    <participant profile_name="tonus_participant_shm">
      <rtps>
        <name>tonus</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>tonus_shm</transport_id></userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <!-- Processes across hosts: UDPv4 on every interface, multicast discovery (use DdsConfig.interface_whitelist to pin the NIC) -->
    <participant profile_name="tonus_participant_udp">
      <rtps>
        <name>tonus</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>tonus_udp</transport_id></userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <!-- One host over UDPv4 loopback only: tests, and Cyclone DDS / ROS 2 peers on the same host -->
    <participant profile_name="tonus_participant_udp_localhost">
      <rtps>
        <name>tonus</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>tonus_udp_localhost</transport_id></userTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration><sec>3</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <!-- Shared memory to local peers, UDPv4 to remote ones (Fast DDS picks SHM when both ends can) -->
    <participant profile_name="tonus_participant_shm_udp">
      <rtps>
        <name>tonus</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>tonus_shm</transport_id><transport_id>tonus_udp</transport_id></userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- EMG, ~200 Hz per armband (Myo: 2 samples per BLE notification at ~100 Hz): best effort, keep last 32, deadline 50 ms (~10 sample periods, 5 BLE notifications) -->
    <data_writer profile_name="tonus_sensor_emg">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- EMG (reader side, same values) -->
    <data_reader profile_name="tonus_sensor_emg">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- IMU, ~50 Hz per armband: best effort, keep last 8, deadline 100 ms (5 sample periods) -->
    <data_writer profile_name="tonus_sensor_imu">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- IMU, ~50 Hz per armband (reader side, same values) -->
    <data_reader profile_name="tonus_sensor_imu">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- Robot state, 100-1000 Hz: best effort, keep last 8, deadline 50 ms (5 periods at 100 Hz) -->
    <data_writer profile_name="tonus_sensor_robot">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- Robot state, 100-1000 Hz (reader side, same values) -->
    <data_reader profile_name="tonus_sensor_robot">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- Estimates (posture, coactivation, stiffness, impedance), 50-200 Hz: reliable keep last 10 (50 ms at 200 Hz), deadline 200 ms, automatic liveliness lease 1 s (announced every 250 ms) -->
    <data_writer profile_name="tonus_estimate">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>200000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- Estimates (posture, coactivation, stiffness, impedance), 50-200 Hz (reader side, same values) -->
    <data_reader profile_name="tonus_estimate">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>200000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- Admittance command to the robot, ~50 Hz: reliable keep last 10, deadline 100 ms, liveliness lease 500 ms (the robot side detects a dead retuner within 0.5 s) -->
    <data_writer profile_name="tonus_command">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>0</sec><nanosec>500000000</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>125000000</nanosec></announcement_period></liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- Admittance command to the robot, ~50 Hz (reader side, same values) -->
    <data_reader profile_name="tonus_command">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>0</sec><nanosec>500000000</nanosec></lease_duration></liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- Calibration: reliable, transient local, keep last 1 (late joiners get the current one), no deadline (published once) -->
    <data_writer profile_name="tonus_calibration">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- Calibration (reader side, same values) -->
    <data_reader profile_name="tonus_calibration">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- Process status (rt/tonus/status): 1 Hz and once on exit from every process. Reliable keep last 1 per writer, transient local: a late monitor gets each running process' latest status; a write never blocks (keep last). -->
    <data_writer profile_name="tonus_status">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- Process status (reader side): one history for every writer (the type has no key), so 64 deep: a reader taking at a few Hz keeps every process' statuses. -->
    <data_reader profile_name="tonus_status">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- Armband status (rt/tonus/myo/status): tonus-myo, one per armband each second and once on exit. As tonus_status, but the writer keeps the last 2 (one per armband: the type has no key), so a late reader gets both armbands' latest. -->
    <data_writer profile_name="tonus_myo_status">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- Armband status (reader side): 64 deep, a reader taking at a few Hz keeps every status. -->
    <data_reader profile_name="tonus_myo_status">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- Replay as fast as possible, without loss: reliable keep all (max 4096 samples in flight), SYNCHRONOUS writer (a heartbeat never announces a sample that is not on the wire yet: with an asynchronous writer a late-joining Cyclone DDS / ROS 2 reader skipped every announced-but-unsent sample, docs/dds.md), write() blocks up to 60 s while the history is full (end-to-end backpressure; a stalled reader holds the writers back), fast heartbeats (10 ms) so acks free the history quickly. Lossless processes also announce a 120 s participant lease (DdsConfig::lease_duration_s). -->
    <data_writer profile_name="tonus_replay_lossless">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos><resourceLimitsQos><max_samples>4096</max_samples><max_instances>1</max_instances><max_samples_per_instance>4096</max_samples_per_instance><allocated_samples>256</allocated_samples></resourceLimitsQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>60</sec><nanosec>0</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- Replay as fast as possible (reader side, same values) -->
    <data_reader profile_name="tonus_replay_lossless">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos><resourceLimitsQos><max_samples>4096</max_samples><max_instances>1</max_instances><max_samples_per_instance>4096</max_samples_per_instance><allocated_samples>256</allocated_samples></resourceLimitsQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
