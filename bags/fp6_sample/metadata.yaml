rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  relative_file_paths:
  - fp6_sample_0.mcap
  duration:
    nanoseconds: 4500000000
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 1425
  topics_with_message_count:
  - topic_metadata:
      name: /clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
    message_count: 451
  - topic_metadata:
      name: /roadheader/acceleration
      type: roadheader_twin_msgs/msg/AccelerationBlock
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_2e07eca96fea5cbc0609411f3510d5e4d2829e00862a2dc74bbff857805f47f9
    message_count: 73
  - topic_metadata:
      name: /roadheader/imu/head
      type: sensor_msgs/msg/Imu
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
    message_count: 225
  - topic_metadata:
      name: /roadheader/imu/spindle2
      type: sensor_msgs/msg/Imu
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
    message_count: 225
  - topic_metadata:
      name: /roadheader/imu/spindle1
      type: sensor_msgs/msg/Imu
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
    message_count: 225
  - topic_metadata:
      name: /roadheader/cutting_load/wrench
      type: geometry_msgs/msg/WrenchStamped
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
    message_count: 226
  compression_format: ''
  compression_mode: ''
  files:
  - path: fp6_sample_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 4500000000
    message_count: 1425
  custom_data:
    roadheader_twin.config: "condition: fp6\nrotor:\n  m1: 350.0\n  m2: 469.0\n  mh:\
      \ 1307.0\n  I1: 3.19\n  I2: 4.06\n  Ih: 93.53\n  kb: 614000000.0\n  kt: 23900000.0\n\
      \  kgc: 352000000.0\n  kh: 124000000.0\n  xi_spindle: 0.03\n  xi_gc: 0.1\n \
      \ xi_h: 0.03\n  xi_bearing: 0.02\n  spline_teeth: 49\n  spline_module: 0.005\n\
      \  eps_gc: 0.1\n  eps_h: 0.0\nbearings:\n  kc_scale: 1.0\n  b1:\n    n_rollers:\
      \ 24\n    kc: 652000000.0\n    clearance: 3.0e-05\n    inner_radius: 0.124\n\
      \    outer_radius: 0.156\n  b2:\n    n_rollers: 31\n    kc: 834000000.0\n  \
      \  clearance: 2.0e-05\n    inner_radius: 0.1365\n    outer_radius: 0.1635\n\
      head:\n  layout: helical\n  lines: 19\n  helices: 2\n  line_spacing: 0.05\n\
      \  r_tip: 0.2\n  r_max: 0.5\n  nose_length: 0.45\n  helix_pitch_deg: 25.0\n\
      \  engaged_from_deg: -30.0\n  engaged_to_deg: 90.0\ndrive:\n  speed_rpm: 55.0\n\
      \  swing_m_per_min: 1.5\n  slip: 0.02\nload:\n  P_cut: 260000.0\n  k_Y: 0.8\n\
      \  V_Z: 0.5\n  V_Y: 0.5\n  R_ZY: 0.8\n  alpha: auto\n  C1: 1.4\n  C2: 0.3\n\
      \  C3: 0.15\n  dt: 0.00025\n  rho_mode: ou\n  eta3_mode: ar1\nintegrator:\n\
      \  method: newmark\n  dt: 2.5e-05\n  tolerance: 1.0e-13\n  max_iterations: 12\n\
      \  output_every: 4\n  warmup: 0.5\n  max_displacement: 0.01\n  step_control:\
      \ fixed\n  period_error: 0.01\n  control_band_hz: 400.0\nsensor:\n  sample_rate:\
      \ 2048.0\n  block_size: 128\n  cutoff_ratio: 0.45\n  noise_density: 0.001\n\
      \  sensitivity: 0.0102\n  imu_rate: 50.0\n  seed_offset: 1000\n"
  ros_distro: kilted
