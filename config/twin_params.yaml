# ROS 2 parameters of the twin's stage nodes (ros2 run ... --ros-args --params-file config/twin_params.yaml,
# launch/twin.launch.py). Every value here is the default; docs/ros.md lists them all. Configuration values
# are parameters too, as config.<section>.<key> (e.g. config.sensor.sample_rate), defaulting to what
# `condition` resolves to. test/ros/test_params_file.py checks this file against the declared parameters.
#
# Order matters: the node sections come first and `/**` (every node) last. rcl keeps one entry per section
# in file order and a node takes the entries that match it in that order, so a later entry wins; `-p k:=v`
# and launch's parameter dictionaries update the `/**` entry, so they win over this whole file, as a user
# expects (with `/**` first, the node sections would silently shadow `-p clock_rate:=...`).
# `/**/<node>` matches the node in any namespace (`-r __ns:=/twin2`).
/**/load_generator:
  ros__parameters:
    load_block_size: 400      # load samples per CuttingLoad (400 x 0.25 ms = 0.1 s)
    wrench_rate: 50.0         # Hz (sim time) of the WrenchStamped mirror
    max_blocks_ahead: 4       # fast mode: CuttingLoad blocks in flight beyond the last RotorState

/**/rotor_simulator:
  ros__parameters:
    clock_rate: 100.0         # Hz (sim time) of /clock ticks
    faults: []                # faults.* overrides switched on at the first load block; can change while it runs (docs/faults.md)

/**/monitor:                  # roadheader_twin.ros.monitor in any namespace (docs/monitoring.md); all can change at run time
  ros__parameters:
    window_s:            1.0                        # s, rolling window of the indicators
    velocity_band_hz:    [2.0, 1000.0]              # Hz, [lo, hi] of the velocity RMS (frequency-domain integration)
    band_edges_hz:       [2.0, 10.0, 100.0, 1000.0] # Hz, ascending edges of the acceleration band RMS
    order_window_s:      4.0                        # s, window of the order amplitudes
    rotation_orders:     6                          # orders k f_r, k = 1..N
    mesh_sidebands:      2                          # sidebands f_m +- k f_r, k = 0..N
    spectrum_period_s:   1.0                        # s of sim time between two spectra
    spectrum_record_s:   8.0                        # s of signal in each Welch spectrum (>= 4 s: 0.25 Hz segments, A-N8)
    zone_table:          group2_flexible            # ISO 10816-3 zone table (a convention): group1_rigid, group1_flexible, group2_rigid, group2_flexible
    alert_mm_s:          4.5                        # mm/s, velocity RMS of WARN (default: the table's B/C boundary)
    trip_mm_s:           7.1                        # mm/s, velocity RMS of ERROR (default: the table's C/D boundary)
    deadband:            0.1                        # fraction of a threshold the value must fall below it to leave a level
    min_duration_s:      0.5                        # s of sim time a new level must hold before it is taken
    latching:            false                      # levels stay until reset_alarms
    envelope:            false                      # envelope indicators per channel with the spectra: BPFO/BPFI±f_r/BSF/FTF levels, dB
    envelope_band_hz:    [0.0, 0.0]                 # Hz, [lo, hi] demodulation band of the envelope; [0, 0] = the fast kurtogram's
    envelope_alert_db:   20.0                       # dB over the envelope median, envelope_db of WARN (a baseline's first)
    envelope_trip_db:    30.0                       # dB over the envelope median, envelope_db of ERROR (a baseline's first)
    baseline:            ""                         # a baseline YAML (roadheader-twin baseline): its alert/trip levels
    stale_after_s:       2.0                        # wall s without data before the statuses turn STALE
    diagnostic_period_s: 1.0                        # wall s between two DiagnosticArray messages
    reliable_input:      false                      # subscribe reliable (lock-step tests); default best effort (never stalls the twin)

/**:
  ros__parameters:
    condition: fp6            # fp6, fp10 or an overlay YAML file on config/xtr260.yaml
    overrides: []             # KEY=VALUE configuration overrides, as roadheader-twin --set
    seed: 1                   # random seed of the pick loads and the sensor noise (A-N5)
    scenario: ""              # YAML file of timed operating points (docs/sync.md); "": the condition's, if any
    duration: 20.0            # s of analysed sim time; the run is integrator.warmup + duration
    random: true              # false: drive with the mean pick loads
    mode: paced               # paced (sim time at real_time_factor x wall clock) or fast (lock-step)
    real_time_factor: 1.0     # paced mode: sim s per wall s
    extra_subscribers: 0      # readers each output waits for beyond the pipeline's own (1: the twin's recorder)
    wait_timeout: 0.0         # s to wait for them; 0 waits for ever
    ack_timeout: 10.0         # s to wait at the end for reliable subscribers to acknowledge
    linger: 0.3               # s to stay after that, for best-effort subscribers
    summary_file: ""          # JSON rewritten every 0.5 s and at exit (messages per topic, sim time, lost samples)
