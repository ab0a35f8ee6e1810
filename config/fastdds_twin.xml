<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of the twin's node processes (roadheader-twin up sets FASTDDS_DEFAULT_PROFILES_FILE to it
     unless it is set already). Only change: reliable writers send a heartbeat every 50 ms instead of every 3 s,
     so the last blocks of a run are acknowledged at once and the end of run (Publisher.wait_for_all_acked)
     takes milliseconds, not up to 3 s. Every ROS QoS setting still comes from the nodes. -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="roadheader_twin_writer" is_default_profile="true">
      <times>
        <heartbeat_period>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
