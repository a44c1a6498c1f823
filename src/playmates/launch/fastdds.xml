<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS (rmw_fastrtps_cpp, the ROS 2 Jazzy default) for playmates: a 16 MB shared-memory
     segment, so camera images (640x480 bgr8 is 0.9 MB a frame) go between processes of one
     host without being fragmented into the default 0.5 MB segment (p50 latency 15 ms -> 4 ms at
     30 Hz). The built-in transports stay: UDP reaches other hosts (the robots) unless
     ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST keeps discovery on this host, as the demo, the
     tests and CI do. Participants announce themselves every second (Fast DDS's default is 3 s,
     and a participant that missed the initial announcements waited that long to see a new
     node: tools and tests took up to 3 s to see a graph, 1 s with this). Loaded with
     FASTRTPS_DEFAULT_PROFILES_FILE (docs/runtime.md). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>playmates_shm</transport_id>
      <type>SHM</type>
      <segment_size>16777216</segment_size>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="playmates" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>10</count>
            <period><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
        </discovery_config>
      </builtin>
      <userTransports>
        <transport_id>playmates_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>true</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
