# Working condition 2 (section 4): fp = 10, 27 rev/min, swing 1.0 m/min. Overlay on xtr260.yaml.
condition: fp10
drive:
  speed_rpm: 27.0        # rev/min -> f_r = 0.45 Hz, f_m = 22.05 Hz [E-T5]
  swing_m_per_min: 1.0   # m/min
load:
  k_Y: 1.0               # [A-L3]
  V_Z: 0.6               # [A-L4]
  V_Y: 0.6               # [A-L4]
  rock_f: 10.0           # Protodyakonov f [S-O2]
