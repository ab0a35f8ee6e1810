# Working condition 1 (section 4): fp = 6, 55 rev/min, swing 1.5 m/min. Overlay on xtr260.yaml.
condition: fp6
drive:
  speed_rpm: 55.0        # rev/min -> f_r = 0.9167 Hz, f_m = 44.92 Hz [E-T5]
  swing_m_per_min: 1.5   # m/min [E-T6]
load:
  k_Y: 0.8               # [A-L3]
  V_Z: 0.5               # [A-L4]
  V_Y: 0.5               # [A-L4]
  rock_f: 6.0            # Protodyakonov f [S-O2]
