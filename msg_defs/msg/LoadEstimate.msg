# A block of estimated cutting-head loads (docs/estimation.md), on `estimated_load` in the watched namespace.
# Sample k is at header.stamp + k * sample_period. Quantities as timeseries.npz's head_load: the force on x_h
# (R_b, N), on y_h (R_a, N) and the load torque (M, N*m, positive resisting).
std_msgs/Header header
float64 sample_period              # s, estimator step (the sensor sample interval)
uint64 first_sample_index          # index of the first estimate since the acquisition started
uint32 samples                     # estimates in this block
float64[] force                    # sample-major [k * 3 + j]: Fx (N), Fy (N), M (N*m)
float64[] force_std                # sample-major: one standard deviation of each, same units
float64[9] covariance              # 3 x 3 row-major covariance of the block's last estimate (N^2, N^2*m, N^2*m^2)
string[] channels                  # the measured channels the estimate used, e.g. "shell.ax"
