# A block of cutting-head loads (MODEL.md eqs 9-12 with E-L5, E-L6), stamped at the first sample.
# Sample k is at header.stamp + k * sample_period. Ra..M are evaluated at the nominal pick angles
# (phi_h = 0); the rotor re-projects the per-pick factors with its own phi_h (A-N3).
std_msgs/Header header
float64 sample_period              # s, load time step Delta t_L (A-N2, default 0.25 ms)
uint64 first_index                 # index of the first load sample since the start of the run
float64[] ra                       # N, lift force along +y (eq 9)
float64[] rb                       # N, transverse force along +x (eq 10)
float64[] rc                       # N, propulsion resistance (eq 11, not used by the rotor, A-N6)
float64[] m                        # N*m, load torque, positive resisting (eq 12, E-M8)
uint16[] engaged_count             # number of engaged picks (A-G5)
uint16 pick_count                  # picks per sample in the per-pick arrays (38)
float32[] pick_z_factor            # sample-major [k * pick_count + i]: Z_i / Zbar_i (E-L3, A-N4)
float32[] pick_y_factor            # sample-major: Y_i / Ybar_i (E-L3b, A-N4)
