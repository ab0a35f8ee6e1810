# A block of 9-DOF rotor states (eq 22: q = [x1, y1, phi1, x2, y2, phi2, xh, yh, phih]),
# stamped at the first sample; sample k is at header.stamp + k * sample_period.
std_msgs/Header header
float64 sample_period              # s, output interval (A-N7: every 4 steps of 25 us = 100 us)
uint64 first_index                 # index of the first output sample since the start of the run
uint32 dof_count                   # 9
float64[] q                        # sample-major [k * 9 + j]: m or rad (phi: perturbation, A-T1)
float64[] qd                       # m/s or rad/s
float64[] qdd                      # m/s^2 or rad/s^2
float64[] bearing_force            # sample-major [k * 4 + j]: Fx1, Fy1, Fx2, Fy2 in N (eqs 19-20, E-M1)
float64[] head_load                # sample-major [k * 4 + j]: Ra, Rb, Rc in N, M in N*m as applied
uint8[] newton_iterations          # per sample: most Newton iterations taken in its interval (A-N1)
