# A block of estimated spindle-bearing forces (docs/estimation.md), on `estimated_bearing_load`.
# Sample k is at header.stamp + k * sample_period; the layout of timeseries.npz's bearing_force.
std_msgs/Header header
float64 sample_period              # s
uint64 first_sample_index          # index of the first estimate since the acquisition started
uint32 samples                     # estimates in this block
float64[] bearing_force            # sample-major [k * 4 + j]: Fx1, Fy1, Fx2, Fy2 in N
float64[] bearing_force_std        # sample-major: one standard deviation of each, N
