# fp6 with the high-frequency path (docs/model.md S-HF1..S-HF4): the cantilever shell (S-H1), a housing under
# each bearing's outer ring on it (S-HF1, S-HF2), the accelerometers' mounted resonance at 28 kHz (S-HF3),
# sampled like a SCADAS at 25.6 kHz from the rotor record at every 25 us step (40 kHz, S-HF4). Overlay on
# xtr260.yaml; run it as `--condition fp6_hf`. NOT the MODEL.md default: that is fp6.
condition: fp6_hf
drive:
  speed_rpm: 55.0        # rev/min -> f_r = 0.9167 Hz [E-T5], as fp6
  swing_m_per_min: 1.5   # m/min [E-T6]
load:
  k_Y: 0.8               # [A-L3]
  V_Z: 0.5               # [A-L4]
  V_Y: 0.5               # [A-L4]
  rock_f: 6.0            # Protodyakonov f [S-O2]
shell:
  enabled: true          # [S-H1]
hf_path:
  enabled: true          # [S-HF1]
integrator:
  output_every: 1        # every 25 us step recorded: a 40 kHz record for the 25.6 kHz acquisition [S-HF4]
sensor:
  sample_rate: 25600.0   # Hz, a SCADAS rate; 51.2 / 102.4 kHz need integrator.dt <= 1/rate (S-HF4)
  block_size: 1024       # samples per AccelerationBlock: 25 messages per second per channel set
  mount_hz: 28000.0      # Hz, stud-mounted accelerometer's mounted resonance [S-HF3]
